"""A gait policy judged in the fluid as a swimmer: turning toward any direction, holding a requested
speed, and the numbers biologists compare swimmers by (``swimkit gait-eval --full``).

Takes a policy (a ``FrozenPolicy``, a stroke prior: anything with ``act``), the run config to roll it out
under and ``AssessSettings``; hands on

    rows      one dict per start x desired speed x target direction (the JSON lines)
    summary   per start x speed: worst/best direction speed ratio, directions turned to in time,
              speed tracking, stroke frequency, Strouhal number, body lengths per second, cost of transport
    figures   ``targets16.png`` (trajectories toward 16 directions and speed per direction) and a video
              toward 4 targets over the vorticity (``targets4.mp4``)

Each episode starts at heading 0 with the target eased from the heading toward its goal as the policy
trained with (the run config's slerp, on or off, and its rate: ``Teacher.make_easing``), no aid velocity,
deterministic policy, in the grid fluid, stepped by the teacher's loop as training's env steps
(``Teacher.drive(as_trained=True)``, ``gait_rollouts.seeded_task``):
``rest`` starts straight and still; ``steady`` first swims straight ahead at the desired speed for
``steady_seconds`` and then gets its goal. Over the last ``window_seconds`` of each episode:

    cruise speed   COM displacement toward the goal / time (what a game sees of the speed)
    stroke         frequency f: the spectral peak of the joint that moves most; amplitude A: the largest
                   peak-to-peak lateral excursion of any capsule end relative to the COM, across the
                   swimming direction (2 sqrt 2 x its standard deviation: exact for a sinusoid)
    St = f A / U   U the cruise speed; fish and cetaceans cruise at 0.2-0.4
    CoT            positive joint work / distance (J/m; the 2D bodies are per metre of depth)

The heading is the root's, averaged over the trailing second (the beat rocks the head); an episode
turned in time when that heading comes within ``heading_tolerance_deg`` of the goal by
``heading_deadline_s``. The travel error is the angle between the COM's displacement over the window and
the goal: a body that points at its goal while crabbing past it has a small heading error and a large
travel error. The summary counts the goals it travels toward within ``travel_tolerance_deg`` (15°, the
distilled controllers' heading check).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from swimkit.gait.drivers import rest_start
from swimkit.gait.export import run_generator
from swimkit.gait.teacher import Teacher
from swimkit.simulate.swimmer_config import load_swimmer
from swimkit.simulate.task import SwimTask

from .body import stroke_amplitude, stroke_frequency
from .gait_rollouts import paths_panel, restart_ended, seeded_task

STARTS = ("rest", "steady")
SPEED_NAMES = ("slow", "cruise", "fast")
SPEED_FRACTIONS = (0.125, 0.5, 0.875)   # where in the trained speed range slow, cruise and fast lie
WORST_OVER_BEST_TARGET = 0.5   # the worst direction's speed toward its goal, as a share of the best's (targets_met)
CRUISE_BODY_LENGTHS_TARGET = 0.25   # body lengths per second at cruise from rest: the fish-like shapes' 0.26-0.29


@dataclass(frozen=True)
class AssessSettings:
    grid: int = 80
    directions: int = 16
    seconds: float = 10.0
    steady_seconds: float = 3.0
    window_seconds: float = 5.0
    heading_tolerance_deg: float = 20.0
    heading_deadline_s: float = 4.0
    travel_tolerance_deg: float = 15.0
    threads: int = 2
    seed: int = 321


def eval_speeds(speed_range: Any) -> list[tuple[str, float | None]]:
    """(name, m/s) of the slow, cruise and fast requests inside a trained range; a policy without a
    speed input is judged once, at whatever speed it swims (``None``)."""
    if speed_range is None:
        return [("own", None)]
    lo, hi = float(speed_range[0]), float(speed_range[1])
    return [(n, round(lo + f * (hi - lo), 6)) for n, f in zip(SPEED_NAMES, SPEED_FRACTIONS)]


def _capsule_ends(spec: Any, link_poses: np.ndarray) -> np.ndarray:
    """World positions (2 per link, 2) of every capsule's segment ends."""
    out = []
    for link, (x, y, a) in zip(spec.links, link_poses):
        c, s = math.cos(a), math.sin(a)
        for px, py in (link.a, link.b):
            out.append((x + c * px - s * py, y + s * px + c * py))
    return np.asarray(out)


def _heading_error(heading: np.ndarray, goal_angle: float, window: int) -> np.ndarray:
    """|trailing-window circular mean of the heading - goal| in degrees, per step."""
    c, s = np.cos(heading), np.sin(heading)
    k = np.ones(window) / window
    cm = np.convolve(c, k)[:len(c)]
    sm = np.convolve(s, k)[:len(s)]
    cnt = np.minimum(np.arange(1, len(c) + 1), window) / window   # start-up: mean over the steps so far
    mean = np.arctan2(sm / cnt, cm / cnt)
    return np.degrees(np.abs((mean - goal_angle + np.pi) % (2 * np.pi) - np.pi))


def _travel_error(displacement: np.ndarray, goal: np.ndarray) -> float:
    """Degrees between a displacement (2,) and the unit goal (2,)."""
    return math.degrees(abs(math.atan2(goal[0] * displacement[1] - goal[1] * displacement[0], displacement @ goal)))


def rollouts(act: Callable[[np.ndarray], np.ndarray], rc: dict[str, Any], st: AssessSettings, start: str,
             speed: float | None, angles: np.ndarray, recorder: Callable[[SwimTask, int, np.ndarray], None] | None = None
             ) -> dict[str, np.ndarray]:
    """Episodes toward ``angles`` (world, rad) from ``start``; per step: COM, heading, joint angles,
    capsule ends, joint power. ``recorder(task, step, goals)`` is called after every measured step."""
    n = len(angles)
    teacher = Teacher.acting(act, rc)
    pre = int(round(st.steady_seconds * 30)) if start == "steady" else 0
    steps = int(round(st.seconds * 30))
    task = seeded_task(teacher, n, st.grid, "cfd", st.threads, st.seed)
    spec = task.spec
    goals = np.stack([np.cos(angles), np.sin(angles)], 1)
    easing = teacher.make_easing(n)
    opts: dict[str, Any] = {"heading": 0.0, **rest_start(spec),
                            "target_direction": (1.0, 0.0), "reset_fluid": True}
    if speed is not None:
        opts["desired_speed"] = speed
    for i in range(n):
        task.reset_one(i, opts)
        easing.reset(i, np.array([1.0, 0.0]) if pre else goals[i], 0.0)
    rec = {k: [] for k in ("com", "heading", "joints", "ends", "power")}
    alive = np.ones(n, bool)

    def on_step(t: int, result: tuple) -> None:
        _, _, term, _, info = result
        alive[:] &= ~np.asarray(term, bool)
        restart_ended(task, result)
        if t + 1 == pre:   # the steady start's swim ahead is over: the goals ease in from the heading
            for i in range(n):
                easing.reset(i, goals[i], float(task.heading()[i]))
        if t < pre:
            return
        rec["com"].append(np.asarray(info["com_position"], float))
        rec["heading"].append(np.asarray(info["root_heading"], float))
        rec["joints"].append(task.joint_angles().copy())
        rec["ends"].append(np.stack([_capsule_ends(spec, task.sims[i].link_poses()) for i in range(n)]))
        rec["power"].append(np.asarray(info["power"], float))
        if recorder is not None:
            recorder(task, t - pre, goals)

    teacher.drive(task, easing, steps=pre + steps, on_step=on_step, as_trained=True)
    out = {k: np.asarray(v) for k, v in rec.items()}
    out.update({"goals": goals, "angles": angles, "alive": alive, "dt": task.control_dt, "length": spec.total_length})
    return out


def window_steps(ro: dict[str, np.ndarray], st: AssessSettings) -> int:
    """The steps of a ``rollouts`` result that ``measure`` averages over: the last ``window_seconds``."""
    return min(ro["com"].shape[0] - 1, int(round(st.window_seconds / ro["dt"])))


def measure(ro: dict[str, np.ndarray], st: AssessSettings) -> list[dict[str, Any]]:
    """One row of numbers per episode of a ``rollouts`` result."""
    dt, T = ro["dt"], ro["com"].shape[0]
    w = window_steps(ro, st)
    deadline = int(round(st.heading_deadline_s / dt))
    rows = []
    for i, (ang, g) in enumerate(zip(ro["angles"], ro["goals"])):
        com = ro["com"][:, i]
        total = float((com[-1] - com[0]) @ g / (dt * (T - 1)))
        late = com[-1] - com[-1 - w]
        cruise = float(late @ g / (dt * w))
        err = _heading_error(ro["heading"][:, i], float(ang), int(round(1.0 / dt)))
        within = np.flatnonzero(err <= st.heading_tolerance_deg)
        t_turn = float(within[0] * dt + dt) if within.size else None
        direction = late / max(np.linalg.norm(late), 1e-9)
        travel_err = _travel_error(late, g)
        f = stroke_frequency(ro["joints"][-w:, i], dt)
        amp = stroke_amplitude(ro["ends"][-w:, i], com[-w:], direction)
        work = float(np.clip(ro["power"][-w:, i], 0.0, None).sum() * dt)
        dist = float(np.linalg.norm(late))
        rows.append({
            "direction_deg": round(math.degrees(float(ang)), 2),
            "speed_toward_target_m_s": round(total, 4),
            "cruise_speed_m_s": round(cruise, 4),
            "body_lengths_per_s": round(cruise / ro["length"], 4),
            "turn_time_s": None if t_turn is None else round(t_turn, 3),
            "turned_in_time": bool(within.size and within[0] < deadline),
            "final_heading_error_deg": round(float(err[-1]), 2),
            "travel_error_deg": round(travel_err, 2),
            "on_course": bool(travel_err <= st.travel_tolerance_deg),
            "stroke_hz": round(f, 3), "amplitude_m": round(amp, 4),
            "strouhal": round(f * amp / cruise, 3) if cruise > 1e-3 else None,
            "cost_of_transport_j_per_m": round(work / dist, 3) if dist > 1e-3 else None,
            "diverged": bool(not ro["alive"][i]),
        })
    return rows


def summarise(rows: list[dict[str, Any]], speed: float | None) -> dict[str, Any]:
    """The targets' numbers over one start x speed's directions."""
    sp = np.array([r["speed_toward_target_m_s"] for r in rows])
    cruise = np.array([r["cruise_speed_m_s"] for r in rows])
    st_vals = [r["strouhal"] for r in rows if r["strouhal"] is not None]
    cot = [r["cost_of_transport_j_per_m"] for r in rows if r["cost_of_transport_j_per_m"] is not None]
    out = {
        "directions": len(rows),
        "best_direction_speed_m_s": round(float(sp.max()), 4),
        "worst_direction_speed_m_s": round(float(sp.min()), 4),
        "worst_over_best": round(float(sp.min() / sp.max()), 3) if sp.max() > 0 else None,
        "turned_in_time": int(sum(r["turned_in_time"] for r in rows)),
        "on_course": int(sum(r["on_course"] for r in rows)),
        "mean_cruise_speed_m_s": round(float(cruise.mean()), 4),
        "body_lengths_per_s": round(float(np.mean([r["body_lengths_per_s"] for r in rows])), 4),
        "stroke_hz": round(float(np.median([r["stroke_hz"] for r in rows])), 3),
        "amplitude_m": round(float(np.median([r["amplitude_m"] for r in rows])), 4),
        "strouhal": round(float(np.median(st_vals)), 3) if st_vals else None,
        "cost_of_transport_j_per_m": round(float(np.median(cot)), 3) if cot else None,
        "diverged": int(sum(r["diverged"] for r in rows)),
    }
    if speed is not None:
        out["speed_error"] = round(float(abs(cruise.mean() - speed) / speed), 4)
    return out


def assess(policy: Any, rc: dict[str, Any], st: AssessSettings = AssessSettings(), starts=STARTS,
           progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Every start x speed x direction; returns rows, summaries and the rest-start trajectories."""
    angles = np.arange(st.directions) * 2 * math.pi / st.directions
    rows, summary, paths = [], [], {}
    for start in starts:
        for name, speed in eval_speeds(rc.get("speed_range")):
            if progress:
                progress(f"{rc['swimmer']}: {start}, {name} ({speed if speed is not None else 'own'} m/s)")
            ro = rollouts(policy.act, rc, st, start, speed, angles)
            r = measure(ro, st)
            head = {"swimmer": rc["swimmer"], "start": start, "speed_name": name, "desired_speed_m_s": speed}
            rows += [{**head, **x} for x in r]
            summary.append({**head, **summarise(r, speed)})
            if start == "rest":
                paths[name] = ro["com"] - ro["com"][:1]
    frequencies = [s["stroke_hz"] for s in summary if s["start"] == "rest"]
    verdict: dict[str, Any] = {
        "frequency_rises_with_speed": bool(len(frequencies) > 1 and all(np.diff(frequencies) > 0)),
        "settings": asdict(st),
    }
    verdict["targets"] = targets_met(summary, verdict, rc["swimmer"])
    verdict["score"] = list(score(verdict["targets"], summary))
    return {"rows": rows, "summary": summary, "verdict": verdict, "paths": paths, "angles": angles}


FISH_LIKE = ("five_link", "four_link", "goldfish")   # the shapes whose Strouhal number is judged


def cruise_row(summary: list[dict[str, Any]], start: str) -> dict[str, Any] | None:
    """The summary row from ``start`` ("rest" or "steady") at the cruise request (or, without a speed
    input, at the policy's own pace); None if there is none."""
    return next((s for s in summary if s["start"] == start and s["speed_name"] in ("cruise", "own")), None)


def cruise_from_rest(summary: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The summary row the targets judge at cruise: from rest (``cruise_row``)."""
    return cruise_row(summary, "rest")


def most_of(directions: int) -> int:
    """The share of the directions a target asks for: 15 of 16 (at least 1)."""
    return max(1, int(math.ceil(directions * 15 / 16)))


def targets_met(summary: list[dict[str, Any]], verdict: dict[str, Any], swimmer: str) -> dict[str, bool | None]:
    """The evaluation's targets, from rest: at every requested speed the worst direction swims at least
    half as fast toward its target as the best and at least 15 of 16 directions are turned to within
    4 s; each speed is held within 15 %; the stroke frequency rises with speed; the cruise covers at
    least ``CRUISE_BODY_LENGTHS_TARGET`` body lengths a second; a fish-like shape cruises at
    0.15 <= St <= 0.5. ``None``: not applicable (no speed input; not fish-like)."""
    rest = [s for s in summary if s["start"] == "rest"]
    need_turned = most_of(rest[0]["directions"]) if rest else 1
    speed_in = all(s["desired_speed_m_s"] is not None for s in rest)
    cruise = cruise_from_rest(summary)
    return {
        "worst_over_best_ge_0.5": all((s["worst_over_best"] or 0.0) >= WORST_OVER_BEST_TARGET for s in rest),
        "turned_in_time_15_of_16": all(s["turned_in_time"] >= need_turned for s in rest),
        "speed_within_15pct": all(s["speed_error"] <= 0.15 for s in rest) if speed_in else False,
        "frequency_rises_with_speed": bool(verdict.get("frequency_rises_with_speed")) if speed_in else False,
        "cruise_0.25_body_lengths_per_s": (cruise is not None and cruise.get("body_lengths_per_s") is not None
                                           and cruise["body_lengths_per_s"] >= CRUISE_BODY_LENGTHS_TARGET),
        "strouhal_0.15_to_0.5_at_cruise": (None if swimmer not in FISH_LIKE or cruise is None or cruise["strouhal"] is None
                                           else bool(0.15 <= cruise["strouhal"] <= 0.5)),
    }


def course_lost(new: list[dict[str, Any]], shipped: list[dict[str, Any]]) -> str | None:
    """Why a candidate that scores higher must still not replace the shipped policy, or None: the score
    does not see a body that points at its goal while sliding past it, so a shipped policy that travels
    toward >= 15 of 16 goals at cruise (the distilled controllers' heading check) holds its place against
    one that does not, from rest and from a steady start alike: a dataset's episodes steer while swimming,
    and alien's average that held the course from rest only taught a controller that reached 9 of 16
    headings where the shipped one reached 13. Summaries without ``on_course`` (older cards) never refuse."""
    for start in ("rest", "steady"):
        a, b = cruise_row(new, start), cruise_row(shipped, start)
        if a is None or b is None or "on_course" not in a or "on_course" not in b:
            continue
        if b["on_course"] >= most_of(b["directions"]) > a["on_course"]:
            return (f"at cruise from {start} it is on course to {a['on_course']} of {a['directions']} goals, "
                    f"the shipped policy to {b['on_course']}")
    return None


def score(met: dict[str, bool | None], summary: list[dict[str, Any]]) -> tuple[int, int, float]:
    """What ``gait-publish --if-better`` compares, in this order: targets met; requested speeds held
    within 15 % from rest, counted only when the speed reached rises with the request (a policy that
    swims at one speed whatever it is asked holds none; 0 without a speed input); the cruise worst/best
    direction ratio."""
    rest = [s for s in summary if s["start"] == "rest"]
    cruise = cruise_from_rest(summary) or (rest[0] if rest else {})
    reached = [s["mean_cruise_speed_m_s"] for s in rest]
    follows = len(reached) > 1 and all(np.diff(reached) > 0)
    held = sum(1 for s in rest if s.get("speed_error") is not None and s["speed_error"] <= 0.15) if follows else 0
    return int(sum(bool(v) for v in met.values())), held, float(cruise.get("worst_over_best") or 0.0)


SPEED_TABLE_COLUMNS = (  # (header, summary key, format): the speed table, one row per start x speed
    ("start", "start", "{}"), ("speed", "speed_name", "{}"), ("asked m/s", "desired_speed_m_s", "{:.3f}"),
    ("cruise m/s", "mean_cruise_speed_m_s", "{:.3f}"), ("error", "speed_error", "{:.0%}"),
    ("worst/best", "worst_over_best", "{:.2f}"), ("turned ≤4 s", "turned_in_time", "{}"),
    ("on course", "on_course", "{}"),
    ("stroke Hz", "stroke_hz", "{:.2f}"), ("A m", "amplitude_m", "{:.3f}"), ("St", "strouhal", "{:.2f}"),
    ("BL/s", "body_lengths_per_s", "{:.2f}"), ("CoT J/m", "cost_of_transport_j_per_m", "{:.0f}"))


def speed_table_markdown(record: dict[str, Any], title: str = "", rows: list[dict[str, Any]] | None = None) -> str:
    """An evaluation record (``assess.json`` / ``gait_eval.json``: ``summary`` and ``verdict``) as a
    Markdown page: the speed table (``SPEED_TABLE_COLUMNS``) and the targets met, then, given the
    evaluation's per-episode ``rows``, the per-direction tables (``direction_tables_markdown``)."""
    def cell(s: dict[str, Any], key: str, fmt: str) -> str:
        v = s.get(key)
        return "–" if v is None else fmt.format(v)
    head = [h for h, _, _ in SPEED_TABLE_COLUMNS]
    lines = [f"# {title}", ""] if title else []
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s in record["summary"]:
        lines.append("| " + " | ".join(cell(s, k, f) for _, k, f in SPEED_TABLE_COLUMNS) + " |")
    v = record["verdict"]
    lines += ["", f"{record['summary'][0]['directions']} directions, {v['settings']['seconds']:g} s each, "
              f"{v['settings']['grid']}² fluid; targets (from rest):", ""]
    lines += [f"- {name}: {'n/a' if ok is None else ('met' if ok else 'not met')}" for name, ok in v["targets"].items()]
    lines += ["", f"score {v['score']}", ""]
    if rows is not None:
        lines += [direction_tables_markdown(rows)]
    return "\n".join(lines)


DIRECTION_COLUMNS = (  # (title, row key, format): one table per field, a row per direction, a column per start x speed
    ("speed toward the target over the episode, m/s", "speed_toward_target_m_s", "{:.3f}"),
    ("stroke Hz", "stroke_hz", "{:.2f}"), ("time to face the target, s", "turn_time_s", "{:.1f}"),
    ("travel off the target at the end, degrees", "travel_error_deg", "{:.0f}"))


def direction_tables_markdown(rows: list[dict[str, Any]]) -> str:
    """The rows of an evaluation (one per start x speed x direction) as Markdown tables, one per
    ``DIRECTION_COLUMNS`` field: where a policy loses its worst direction (a side that keeps another stroke,
    a turn that comes late, a crab) reads off them without a script. A missing value (never faced) is –."""
    runs = list(dict.fromkeys((r["start"], r["speed_name"]) for r in rows))
    degs = sorted({r["direction_deg"] for r in rows})
    at = {(r["start"], r["speed_name"], r["direction_deg"]): r for r in rows}
    lines = ["## Per direction", ""]
    for title, key, fmt in DIRECTION_COLUMNS:
        lines += [f"{title}:", "", "| direction ° | " + " | ".join(f"{a} {b}" for a, b in runs) + " |",
                  "|" + "---|" * (len(runs) + 1)]
        for d in degs:
            vals = [at.get((a, b, d), {}).get(key) for a, b in runs]
            lines.append(f"| {d:g} | " + " | ".join("–" if v is None else fmt.format(v) for v in vals) + " |")
        lines.append("")
    return "\n".join(lines)


def evaluation_rows(out_dir: str | Path, record: dict[str, Any]) -> list[dict[str, Any]] | None:
    """The per-episode rows of ``out_dir/assess.jsonl`` when they are those of the evaluation ``record``
    (``assess.json``: the same summaries, reached with the same settings but ``threads``, which only splits
    the episodes over cores), else None."""
    import json

    path = Path(out_dir) / "assess.jsonl"
    if not path.is_file():
        return None
    lines = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    verdict = next((x["verdict"] for x in lines if "verdict" in x), {})
    summary = [x["summary"] for x in lines if "summary" in x]

    def setting(v: dict[str, Any]) -> dict[str, Any]:
        return {k: x for k, x in v.get("settings", {}).items() if k != "threads"}

    if setting(verdict) != setting(record["verdict"]) or summary != record["summary"]:
        return None
    return [x for x in lines if "direction_deg" in x]


def targets16_figure(result: dict[str, Any], png: str | Path, title: str = "") -> None:
    """Left: COM paths from rest toward every direction at the cruise (or own) speed. Right: speed
    toward the target per direction for each requested speed (polar)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    angles, paths = result["angles"], result["paths"]
    key = "cruise" if "cruise" in paths else next(iter(paths))
    fig = plt.figure(figsize=(10.5, 5.2))
    ax = fig.add_subplot(1, 2, 1)
    paths_panel(ax, paths[key], angles)
    secs, n = result["verdict"]["settings"]["seconds"], len(angles)
    ax.set_title(f"from rest, heading 0, {key} speed: {secs:g} s toward {n} targets", fontsize=9)
    ax2 = fig.add_subplot(1, 2, 2, projection="polar")
    closed = np.append(angles, angles[0])
    for s in result["summary"]:
        if s["start"] != "rest":
            continue
        sp = [r["speed_toward_target_m_s"] for r in result["rows"]
              if r["start"] == "rest" and r["speed_name"] == s["speed_name"]]
        label = s["speed_name"] + ("" if s["desired_speed_m_s"] is None else f" ({s['desired_speed_m_s']:.2f} m/s)")
        sp = np.clip(sp, 0.0, None)
        ax2.plot(closed, np.append(sp, sp[0]), marker="o", ms=3, label=label)
    ax2.set_rmin(0.0)
    ax2.set_title(f"speed toward the target over {secs:g} s (m/s; away from it drawn as 0)", fontsize=9)
    ax2.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.15), fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def targets4_video(policy: Any, rc: dict[str, Any], path: str | Path, st: AssessSettings = AssessSettings(),
                   seconds: float = 6.0) -> dict[str, Any]:
    """The policy from rest toward 0, 90, 180 and 270 degrees at the cruise (or own) speed, one clip
    after the other, over the vorticity (``swimkit.simulate.render.FrameRecorder``)."""
    from swimkit.simulate.render import FrameRecorder

    name, speed = eval_speeds(rc.get("speed_range"))[len(eval_speeds(rc.get("speed_range"))) // 2]
    rec = FrameRecorder(size_px=400, title=f"{rc['swimmer']} in the {st.grid}² fluid")
    one = AssessSettings(**{**asdict(st), "seconds": seconds, "threads": 1})
    for deg in (0, 90, 180, 270):
        trail: list[np.ndarray] = []

        def draw(task: SwimTask, t: int, goals: np.ndarray, deg: int = deg) -> None:
            s = task.sims[0]
            trail.append(s.com()[0])
            rec.capture(s, target=goals[0], trail=np.array(trail),
                        caption=f"target {deg}°, {name} {'' if speed is None else f'{speed:.2f} m/s '}t={t / 30:.1f}s")

        rollouts(policy.act, rc, one, "rest", speed, np.array([math.radians(deg)]), recorder=draw)
    rec.save_video(path)
    rec.save_png(Path(path).with_suffix(".png"), index=len(rec.frames) // 8)
    frames = len(rec.frames)
    rec.close()
    return {"video": str(path), "frames": frames}


def body_mismatch(policy: Any, swimmer: str | Path, where: str | Path = "") -> str | None:
    """Why a loaded policy (``FrozenPolicy``) cannot swim ``swimmer`` (a name or a swimmer YAML), or None:
    it moves one action per joint (a stroke generator's policy: four per joint group), so a body with other
    joints (an added spine) cannot even be run."""
    spec = load_swimmer(swimmer)
    gen, moves = run_generator(policy.run_config, spec), policy.act_map.env_dim
    if gen is not None:
        return None if gen.action_dim == moves else (
            f"{swimmer}: {gen.groups} joint groups ({gen.action_dim} stroke-generator numbers), but the policy in "
            f"{where} sets {moves}")
    joints = len(spec.joint_names)
    return None if joints == moves else f"{swimmer}: {joints} joints, but the policy in {where} moves {moves}"


def assess_run(run: str | Path, st: AssessSettings = AssessSettings(), out_dir: str | Path | None = None,
               video: bool = True, log: Callable[[str], None] | None = None, swimmer: str | None = None):
    """``assess`` for a run folder or checkpoint: yields the JSON lines (rows, then summaries, then the
    verdict) and writes ``assess.json``, ``assess.jsonl``, ``targets16.png`` (and ``targets4.mp4``).
    ``swimmer`` (a name or a swimmer YAML) swims the policy on that body instead of the one it recorded:
    a body study (a wider spine) without retraining; it must move as many joints."""
    import hashlib
    import json

    from swimkit.files import atomic_write_bytes

    from swimkit.gait.export import FrozenPolicy

    run = Path(run)
    out = Path(out_dir) if out_dir else (run if run.is_dir() else run.parent)
    out.mkdir(parents=True, exist_ok=True)
    policy = FrozenPolicy.load(run)
    source = run / "checkpoint.pt" if run.is_dir() else run
    rc = policy.run_config
    if not rc.get("swimmer"):
        raise ValueError(f"{run}: no swimmer run config recorded; cannot evaluate it in the fluid")
    if swimmer is not None:
        if (why := body_mismatch(policy, swimmer, run)) is not None:
            raise ValueError(f"--swimmer {why}; it can only swim a body with as many")
        rc = {**rc, "swimmer": str(swimmer)}
    res = assess(policy, rc, st, progress=log)
    lines = res["rows"] + [{"summary": s} for s in res["summary"]] + [{"verdict": res["verdict"]}]
    atomic_write_bytes(out / "assess.jsonl", "".join(json.dumps(x) + "\n" for x in lines).encode())
    record = {"policy": str(source), "policy_sha256": hashlib.sha256(source.read_bytes()).hexdigest(),
              "hydro_trained": rc.get("hydro"), "grid_trained": rc.get("grid"),
              "speed_range": rc.get("speed_range"), "summary": res["summary"], "verdict": res["verdict"]}
    atomic_write_bytes(out / "assess.json", json.dumps(record, indent=2).encode())
    atomic_write_bytes(out / "assess.md", speed_table_markdown(record, f"{rc['swimmer']}: {source.name}",
                                                               res["rows"]).encode())
    targets16_figure(res, out / "targets16.png", title=f"{rc['swimmer']} gait policy (trained: {rc.get('hydro')}, "
                                                       f"shown: {st.grid}² fluid)")
    if video:
        if log:
            log(f"{rc['swimmer']}: video toward 4 targets")
        res["verdict"]["video"] = targets4_video(policy, rc, out / "targets4.mp4", st)
    yield from lines
