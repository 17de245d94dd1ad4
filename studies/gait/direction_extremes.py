"""Where the worst/best direction ratio of many gait evaluations comes from: worst and best directions side by side.

    .venv/bin/python studies/gait/direction_extremes.py runs/gait_fluid/four_legged_* --start rest

Takes evaluation folders (a run folder or a ``gait-eval --out`` folder, each with the ``assess.jsonl`` of a
16-direction ``gait-eval --full``); folders without one, or with other directions, are skipped and named on
stderr. Hands on one JSON line per folder × requested speed (the chosen start): the best and the worst
direction, each with its speed toward the target over the episode (what the ratio uses), its time to face
the goal and its cruise speed (the last 5 s), and the worst speed that a ratio of 0.5 would need. Then one
line per requested speed over all folders: the highest worst-direction speed any folder reached and the
range of the best. A ratio that rises only as the best direction slows shows up there as a ceiling on the
worst direction's speed.
"""
import argparse
import json
import sys
from pathlib import Path

from swimkit.evaluate.assess import WORST_OVER_BEST_TARGET, AssessSettings

DIRECTIONS = AssessSettings().directions  # the full evaluation's grid of goals


def episode_rows(folder: Path) -> list[dict] | None:
    """The per-episode rows of a folder's assess.jsonl, or None (named on stderr) when it has none of 16 directions."""
    path = folder / "assess.jsonl"
    if not folder.is_dir():
        print(f"{folder}: not a folder, skipped", file=sys.stderr)
        return None
    if not path.is_file():
        print(f"{folder}: no assess.jsonl, skipped", file=sys.stderr)
        return None
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    rows = [r for r in rows if "direction_deg" in r]
    if len({r["direction_deg"] for r in rows}) != DIRECTIONS:
        print(f"{path}: not a {DIRECTIONS}-direction evaluation, skipped", file=sys.stderr)
        return None
    return rows


def direction_brief(row: dict) -> dict:
    """The numbers of one episode that the comparison needs."""
    return {"direction_deg": row["direction_deg"], "speed_toward_target_m_s": row["speed_toward_target_m_s"],
            "turn_time_s": row["turn_time_s"], "cruise_speed_m_s": row["cruise_speed_m_s"]}


def extremes(rows: list[dict], start: str) -> list[dict]:
    """Per requested speed of one evaluation: its best and worst direction, and the worst speed 0.5 needs."""
    out = []
    for speed_name in dict.fromkeys(r["speed_name"] for r in rows if r["start"] == start):
        at = [r for r in rows if r["start"] == start and r["speed_name"] == speed_name]
        best = max(at, key=lambda r: r["speed_toward_target_m_s"])
        worst = min(at, key=lambda r: r["speed_toward_target_m_s"])
        out.append({"speed_name": speed_name, "desired_speed_m_s": at[0]["desired_speed_m_s"],
                    "worst_over_best": round(worst["speed_toward_target_m_s"] / best["speed_toward_target_m_s"], 3),
                    "best": direction_brief(best), "worst": direction_brief(worst),
                    "worst_needed_m_s": round(WORST_OVER_BEST_TARGET * best["speed_toward_target_m_s"], 4)})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folders", nargs="+", type=Path, help="evaluation folders holding assess.jsonl")
    ap.add_argument("--start", default="rest", choices=("rest", "steady"), help="which start to compare (rest)")
    args = ap.parse_args()
    per_speed: dict[str, list[dict]] = {}
    for folder in args.folders:
        rows = episode_rows(folder)
        if rows is None:
            continue
        for line in extremes(rows, args.start):
            line = {"folder": str(folder), "start": args.start, **line}
            print(json.dumps(line))
            per_speed.setdefault(line["speed_name"], []).append(line)
    if not per_speed:
        raise SystemExit("no folder held a 16-direction assess.jsonl")
    for speed_name, lines in per_speed.items():
        top = max(lines, key=lambda x: x["worst"]["speed_toward_target_m_s"])
        bests = [x["best"]["speed_toward_target_m_s"] for x in lines]
        print(json.dumps({"over_folders": len(lines), "start": args.start, "speed_name": speed_name,
                          "highest_worst_m_s": top["worst"]["speed_toward_target_m_s"],
                          "highest_worst_folder": top["folder"], "best_m_s_range": [min(bests), max(bests)],
                          "ratio_range": [min(x["worst_over_best"] for x in lines),
                                          max(x["worst_over_best"] for x in lines)]}))


if __name__ == "__main__":
    main()
