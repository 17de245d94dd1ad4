"""The seeds of one recipe side by side: one JSON line per controller card, and a markdown table with
``--table``.

Takes DD or MM cards (``models/<swimmer>/<kind>.json`` for a shipped file, ``<run>/publish/<kind>.json`` for
one the gate staged); hands on per card the swimmer, the run and seed its training command names, the root
path's counts of 16 directions (DD: speed within 10 % of the teacher, convergence within 1.2×, heading; MM:
the summary's flags), the body targets missed and in which scenes, and whether it was published and why.
A seed *passes* the controllers issue's DD row when speed and convergence hold in at least
``DD_DIRECTIONS_NEEDED`` of 16 directions.

    .venv/bin/python studies/evaluate/seed_rows.py models/four_link/direct_distillation.json \\
        runs/cl/four_link_mix_tie1_s1/publish/direct_distillation.json --table
"""
from __future__ import annotations

import argparse
import json
import shlex
from pathlib import Path
from typing import Any

DD_DIRECTIONS_NEEDED = 14


def command_arg(command: str, flag: str) -> str:
    """The value after ``flag`` in a training command line, or "" when it is absent."""
    words = shlex.split(command)
    return words[words.index(flag) + 1] if flag in words[:-1] else ""


def seed_row(card_path: Path) -> dict[str, Any]:
    """One card's row (module docstring)."""
    card = json.loads(card_path.read_text())
    ev, pub = card.get("evaluation", {}), card.get("publish", {})
    body = pub.get("body_summary", {})
    command = card.get("training", {}).get("command", "")
    row = {"card": str(card_path), "swimmer": card["swimmer"], "kind": card["kind"],
           "run": command_arg(command, "--out"), "seed": command_arg(command, "--seed"),
           "targets_missed": body.get("targets_missed"),
           "scenes_missed": {k: v for k, v in body.get("scenes", {}).items() if v != "pass"},
           "published": pub.get("published"), "why": pub.get("why", "")}
    if card["kind"] == "direct_distillation":
        row.update({k: ev.get(k) for k in ("speed_within_10pct", "converge_within_1p2x", "heading_error_below_15deg")})
        row["cruise_m_s"] = {"teacher": round(ev.get("policy_speed_mean", 0.0), 3), "dd": round(ev.get("dd_speed_mean", 0.0), 3)}
        row["dd_row_passes"] = min(ev.get("speed_within_10pct", 0), ev.get("converge_within_1p2x", 0)) >= DD_DIRECTIONS_NEEDED
    else:
        row.update({k: v for k, v in ev.items() if k.startswith("mm_") and isinstance(v, bool)})
    return row


def table_markdown(rows: list[dict[str, Any]]) -> str:
    """The rows as a markdown table, one line per card."""
    out = ["| swimmer | run (seed) | speed / converge / heading of 16 | body targets missed | where | gate |",
           "| --- | --- | --- | ---: | --- | --- |"]
    for r in rows:
        counts = " / ".join(str(r.get(k, "–")) for k in ("speed_within_10pct", "converge_within_1p2x",
                                                          "heading_error_below_15deg"))
        where = ", ".join(f"{k} ({v.removeprefix('miss: ')})" for k, v in r["scenes_missed"].items()) or "–"
        gate = "published" if r["published"] else "refused"
        out.append(f"| {r['swimmer']} | `{r['run']}` ({r['seed']}) | {counts} | {r['targets_missed']} | {where} | {gate} |")
    return "\n".join(out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cards", nargs="+", type=Path)
    p.add_argument("--table", action="store_true", help="print a markdown table after the JSON lines")
    a = p.parse_args()
    missing = [str(c) for c in a.cards if not c.is_file()]
    if missing:
        p.error(f"no card at {', '.join(missing)}")
    rows = [seed_row(c) for c in a.cards]
    for r in rows:
        print(json.dumps(r), flush=True)
    if a.table:
        print(table_markdown(rows))


if __name__ == "__main__":
    main()
