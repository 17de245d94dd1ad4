"""The four-column evaluation (thesis Fig 4.1 and one more): ``swimkit eval-controllers``.

Takes a motion-matching controller, optionally a direct-distillation one, the dataset (for the search
baseline) and the gait policy (simulated in the fluid, or its direction rows reused from a card), and
hands on JSON-able rows and root paths, columns:

    gait_policy          the teacher in the fluid (``controller.policy_paths``), directions only
    direct_distillation  in the C++ runtime (``controller.controller_paths``)
    motion_matching      in the C++ runtime
    search_mm            classic search-based motion matching over the same dataset (``search``)

Rows: ``direction`` (16 goal directions, ``controller.path_metrics``), ``path`` (a designer path of curves
and a U-turn, ``scenes.designer_path``: mean / max distance of the root to the path while on it, in metres and
body lengths, and whether the end was reached), ``goal`` (a goal 4 m away at 120°: the closest approach
and the final distance); both get the time ``path_seconds`` / ``goal_seconds`` allow at the controller's pace, ``speed`` (speed commands of 0.5–1.25× nominal: speed reached, tail-beat frequency and amplitude,
``speed_rows``), ``beat`` (the MM's largest joint spread straight ahead at ``JOINT_BEAT_FACTORS`` of its
pace, ``controller.joint_beat``: the shipped-controller tests' check), ``long`` (10,000-frame runtime rollouts of the MM controller,
``controller.long_rollout``) and a ``summary`` checking the targets of docs/motion_matching.md.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

from swimkit.dataset import schema as DS
from swimkit.distil.search import SearchMatcher, path_target, route_trajectory
from swimkit.runtime import Controller

from .assess import eval_speeds

from .controller import (CONVERGE_ON, CONVERGED_DEG, JOINT_BEAT_FACTORS, JOINT_BEAT_MIN_RAD, median_time, _unit,
                         controller_paths, controller_speed_range, joint_beat, long_rollout, path_metrics,
                         policy_paths)
from .rollout import solo_run
from .scenes import PATH_SLACK, designer_path, path_seconds

RUNTIME_COLUMNS = ("direct_distillation", "motion_matching")
COLUMNS = ("gait_policy",) + RUNTIME_COLUMNS + ("search_mm",)
GOAL = (4.0 * math.cos(math.radians(120)), 4.0 * math.sin(math.radians(120)))
# Time allowed to the goal: at least GOAL_FLOOR_S, or the scenes' PATH_SLACK x what the distance takes at
# the controller's pace (the designer path and its time are the scenes': ``scenes.designer_path``,
# ``scenes.path_seconds``).
GOAL_FLOOR_S = 30.0
MM_PACE_TOLERANCE = 0.15   # the controllers issue's MM pace: within ±15 % of the requested speed


def goal_seconds(pace_m_s: float) -> float:
    """Seconds allowed to reach ``GOAL`` from the origin."""
    return max(GOAL_FLOOR_S, PATH_SLACK * float(np.hypot(*GOAL)) / max(pace_m_s, 1e-3))


def runtime_pace(model_path: str) -> float:
    """The speed the runtime asks of a controller on a course: its nominal speed (0.3 m/s if none)."""
    ctrl = Controller.load(model_path)
    pace = float(ctrl.info["nominal_speed"]) or 0.3
    ctrl.close()
    return pace


def control_dt(model_path: str) -> float:
    """A controller file's control step (s)."""
    ctrl = Controller.load(model_path)
    rate = float(ctrl.info["control_rate_hz"])
    ctrl.close()
    return 1.0 / rate


def body_length(model_path: str) -> float:
    """The evaluation's body length of a controller (m): the sum of its links' lengths."""
    ctrl = Controller.load(model_path)
    links = ctrl.links()
    ctrl.close()
    return float(sum(np.linalg.norm(l[2:4] - l[0:2]) for l in links))


def runtime_path_row(model_path: str) -> Dict[str, Any]:
    """``path_row`` of the runtime following the designer path (``scenes.designer_path``) at the controller's
    pace, for the time the evaluation allows; with ``allowed_s``."""
    dt = control_dt(model_path)
    course = designer_path()
    seconds = path_seconds(course, runtime_pace(model_path))
    row = path_row(runtime_course(model_path, seconds, course), course, body_length(model_path), dt)
    return {"allowed_s": seconds, **row}


def distance_to_polyline(xy: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance of every point (T, 2) to the polyline (N, 2)."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(((xy[:, None] - a[None]) * ab[None]).sum(2) / np.maximum((ab * ab).sum(1), 1e-12)[None], 0, 1)
    return np.linalg.norm(xy[:, None] - (a[None] + t[..., None] * ab[None]), axis=2).min(1)


def path_row(xy: np.ndarray, poly: np.ndarray, body_length: float, dt: float) -> Dict[str, Any]:
    """Path following of one root path: distances while on the path (until the end is reached, or all), and
    how near the end it came (how far short a controller that runs out of time falls)."""
    end = np.linalg.norm(xy - poly[-1], axis=1)
    reached = np.nonzero(end <= 0.5)[0]
    stop = int(reached[0]) + 1 if reached.size else xy.shape[0]
    d = distance_to_polyline(xy[:stop], np.concatenate([[[0.0, 0.0]], poly]))
    return {"mean_distance_m": float(d.mean()), "max_distance_m": float(d.max()),
            "mean_distance_bl": float(d.mean() / body_length), "max_distance_bl": float(d.max() / body_length),
            "reached_end": bool(reached.size), "closest_to_end_m": float(end.min()), "time_s": stop * dt}


def goal_row(xy: np.ndarray, body_length: float) -> Dict[str, Any]:
    d = np.linalg.norm(xy - np.asarray(GOAL), axis=1)
    return {"closest_m": float(d.min()), "final_m": float(d[-1]), "closest_bl": float(d.min() / body_length),
            "final_bl": float(d[-1] / body_length)}


def runtime_course(model_path: str, seconds: float, path: Optional[np.ndarray] = None) -> np.ndarray:
    """Root path (T+1, 2) of a runtime controller from the origin at heading 0, following ``path`` (or
    swimming to ``GOAL`` when None) at its nominal speed."""
    speed = runtime_pace(model_path)
    ctrl = Controller.load(model_path)
    rate = float(ctrl.info["control_rate_hz"])

    def command(world: Any, sw: int, t: int) -> None:
        if t == 0 and path is None:
            world.set_goal(sw, GOAL[0], GOAL[1], speed)
        elif t == 0:
            world.set_path(sw, path, speed)

    rec, _ = solo_run(ctrl, int(round(seconds * rate)), command)
    ctrl.close()
    return rec.root[:, 0, :2].astype(np.float64)


def search_course(matcher, seconds: float, path: Optional[np.ndarray] = None,
                  goal_dir: Optional[np.ndarray] = None) -> np.ndarray:
    """Root path (T+1, 2) of the search baseline steered like the runtime steers a motion-matching
    network: a goal direction (straight line), the path (its remaining waypoints), or ``GOAL``."""
    speed, times = matcher.nominal_speed, matcher.future_times
    state = {"next": 0}

    def desired(pose: np.ndarray) -> np.ndarray:
        if goal_dir is not None:
            local = goal_dir[0] * math.cos(pose[2]) + goal_dir[1] * math.sin(pose[2]), \
                -goal_dir[0] * math.sin(pose[2]) + goal_dir[1] * math.cos(pose[2])
            return np.concatenate([[speed * t * local[0], speed * t * local[1], speed * local[0], speed * local[1]]
                                   for t in times])
        if path is None:
            d = float(np.linalg.norm(np.asarray(GOAL) - pose[:2]))
            return route_trajectory(pose, np.asarray([GOAL]), speed * min(1.0, d / 0.5), times)
        state["next"] = path_target(path, state["next"], pose[:2], 0.4)
        d = float(np.linalg.norm(path[-1] - pose[:2]))
        final = state["next"] + 1 == len(path)
        return route_trajectory(pose, path[state["next"]:], speed * (min(1.0, d / 0.5) if final else 1.0), times)

    frames = int(round(seconds / matcher.dt))
    return matcher.run(desired, frames)[:, :2]


def speed_rows(model_path: str, factors=(0.5, 0.75, 1.0, 1.25), seconds: float = 10.0) -> List[Dict[str, Any]]:
    """The response to a speed command (``factors`` × the nominal speed, straight ahead): speed over the
    last half, and the tail beat (last joint): frequency from its zero crossings, amplitude √2 × its
    standard deviation. A gait that changes shows in frequency or amplitude; one that slides does not."""
    ctrl = Controller.load(model_path)
    rate = float(ctrl.info["control_rate_hz"])
    nominal = float(ctrl.info["nominal_speed"]) or 0.3
    steps = int(round(seconds * rate))
    rows = []
    for f in factors:
        rec, _ = solo_run(ctrl, steps, lambda world, sw, t, f=f: world.set_direction(sw, 1.0, 0.0, f * nominal)
                          if t == 0 else None)
        xy, tail = rec.root[:, 0, :2].astype(np.float64), rec.joints[1:, 0, -1].astype(np.float64)
        h = steps // 2
        a = tail[h:] - tail[h:].mean()
        crossings = int(np.sum(np.signbit(a[1:]) != np.signbit(a[:-1])))
        rows.append({"row": "speed", "controller": ctrl.info["kind"], "requested_m_s": f * nominal,
                     "speed_m_s": float(np.linalg.norm(xy[-1] - xy[h]) / ((steps - h) / rate)),
                     "tail_beat_hz": crossings / 2 / ((steps - h) / rate),
                     "tail_amplitude_rad": float(np.sqrt(2) * a.std())})
    ctrl.close()
    return rows


def beat_rows(model_path: str) -> List[Dict[str, Any]]:
    """``joint_beat`` straight ahead at each of ``JOINT_BEAT_FACTORS`` × the controller's pace."""
    pace = runtime_pace(model_path)
    return [{"row": "beat", "controller": "motion_matching", "factor": f, "requested_m_s": f * pace,
             "joint_beat_rad": joint_beat(model_path, f * pace)} for f in JOINT_BEAT_FACTORS]


def card_policy_rows(card_path: str, policy_sha256: str, directions: int,
                     speed_name: Optional[str] = None) -> List[Dict[str, Any]]:
    """The gait policy's direction rows of a DD card (``models/<swimmer>/direct_distillation.json``), at
    the request ``speed_name`` when the card evaluated several speeds. Errors name the card when it
    evaluated another policy (sha256 of the dataset's policy), holds another number of directions, or
    measured its rows on another track than ``CONVERGE_ON`` (an older card: ``swimkit refresh-cards``)."""
    card = json.loads(open(card_path).read())
    theirs = card.get("dataset", {}).get("policy_sha256")
    if theirs != policy_sha256:
        raise ValueError(f"{card_path}: its gait policy (sha256 {theirs}) is not the dataset's ({policy_sha256})")
    measured = card.get("evaluation", {}).get("converge_measured_on", "root")
    if measured != CONVERGE_ON:
        raise ValueError(f"{card_path}: its rows were measured on the {measured}, not on the {CONVERGE_ON}; "
                         f"refresh it first (swimkit refresh-cards {Path(card_path).parent})")
    rows = [r for r in card.get("evaluation_rows", [])
            if r.get("row") == "direction" and r.get("controller") == "gait_policy"
            and r.get("speed_name") in (None, speed_name)]
    if len(rows) != directions:
        at = f" at the {speed_name} request" if speed_name else ""
        raise ValueError(f"{card_path}: has {len(rows)} gait_policy direction rows{at}, not {directions}")
    return rows


def evaluate_controllers(mm: str, dataset: Optional[str] = None, dd: Optional[str] = None, policy: Optional[str] = None,
                         policy_rows: Optional[str] = None, directions: int = 16, seconds: float = 10.0,
                         grid: int = 80, long_frames: int = 10_000, threads: int = 2,
                         search_rows: Optional[List[Dict[str, Any]]] = None, policy_sha256: Optional[str] = None):
    """(rows, paths): module docstring. ``paths[column]`` holds the direction runs (``Tracks``; the search
    baseline's: root paths (directions, T+1, 2)), ``paths["course"]`` the path-following runs per column.
    With ``search_rows`` (a card's search_mm rows, which no body measure changes) the search baseline is
    not run again and no dataset is needed; ``policy_sha256`` then names the teacher ``policy_rows`` must
    hold (else the dataset's)."""

    if search_rows is None and dataset is None:
        raise ValueError("eval-controllers: the search baseline needs --dataset (or a card's search rows)")
    ds = DS.load_dataset(dataset) if search_rows is None else None
    dt = float(ds.manifest["control_dt"]) if ds is not None else control_dt(mm)
    policy_sha256 = policy_sha256 or (ds.manifest["policy"]["sha256"] if ds is not None else None)
    length = body_length(mm)
    angles = [2 * math.pi * k / directions for k in range(directions)]
    goals = [_unit(a) for a in angles]
    rows: List[Dict[str, Any]] = []
    paths: Dict[str, Any] = {}
    per: Dict[str, List[Dict[str, Any]]] = {}
    # a speed-conditioned DD (and its teacher's card) is compared at its cruise request, MM at the same pace
    speeds = eval_speeds(controller_speed_range(dd)) if dd else [(None, None)]
    cruise_name, cruise = speeds[len(speeds) // 2]
    if policy_rows:
        per["gait_policy"] = card_policy_rows(policy_rows, policy_sha256, directions, cruise_name)
        rows += [dict(r, source=policy_rows) for r in per["gait_policy"]]
    elif policy:
        paths["gait_policy"] = policy_paths(policy, goals, seconds, grid, threads=threads, speed=cruise)
    if dd:
        paths["direct_distillation"] = controller_paths(dd, goals, seconds, speed=cruise)
    paths["motion_matching"] = controller_paths(mm, goals, seconds, speed=cruise)
    matcher = SearchMatcher(ds) if ds is not None else None
    if matcher is not None:
        paths["search_mm"] = np.stack([search_course(matcher, seconds, goal_dir=g) for g in goals])
    for name in COLUMNS:
        if name not in paths:
            continue
        if name == "search_mm":   # recorded frames played back: its root path is all the search gives
            per[name] = [dict(path_metrics(p, g, dt), measured_on="root") for g, p in zip(goals, paths[name])]
        else:
            per[name] = paths[name].metrics(goals, dt)
        rows += [{"row": "direction", "controller": name, "direction_deg": round(math.degrees(a), 2), **m}
                 for a, m in zip(angles, per[name])]
    if search_rows is not None:
        # kept rows say what they were measured on: the root (cards from before the body's track lack it)
        per["search_mm"] = [{**r, "measured_on": r.get("measured_on", "root")} for r in search_rows
                            if r["row"] == "direction" and r["controller"] == "search_mm"]
        rows += per["search_mm"]
    course = designer_path()
    paths["course"] = {"waypoints": course}
    for name in RUNTIME_COLUMNS + ("search_mm",):
        model = {"direct_distillation": dd, "motion_matching": mm}.get(name)
        if name != "search_mm" and not model:
            continue
        if name == "search_mm" and matcher is None:
            rows += [r for r in search_rows if r["row"] in ("path", "goal") and r["controller"] == "search_mm"]
            continue
        pace = runtime_pace(model) if model else matcher.nominal_speed
        path_s, goal_s = path_seconds(course, pace), goal_seconds(pace)
        on_path = runtime_course(model, path_s, course) if model else search_course(matcher, path_s, path=course)
        to_goal = runtime_course(model, goal_s) if model else search_course(matcher, goal_s)
        paths["course"][name] = on_path
        rows.append({"row": "path", "controller": name, "allowed_s": path_s,
                     **path_row(on_path, course, length, dt)})
        rows.append({"row": "goal", "controller": name, "goal": list(GOAL), "allowed_s": goal_s,
                     **goal_row(to_goal, length)})
    rows += speed_rows(mm) + (speed_rows(dd) if dd else []) + beat_rows(mm)
    longs = [long_rollout(mm, long_frames, proj) for proj in (True, False)] if long_frames else []
    rows += [{"row": "long", "controller": "motion_matching", **r} for r in longs]
    rows.append(summary(rows, per, length, directions))
    return rows, paths


def summary(rows: List[Dict[str, Any]], per: Dict[str, List[Dict[str, Any]]], body_length: float,
            directions: int) -> Dict[str, Any]:
    """The targets, each a number beside its check."""
    out: Dict[str, Any] = {"row": "summary", "directions": directions, "body_length_m": body_length,
                           "converge_measured_on": CONVERGE_ON}
    for name, d in per.items():
        sp = np.array([r["speed_mean"] for r in d])
        out[f"{name}_speed_mean"] = float(sp.mean())
        out[f"{name}_speed_spread"] = float(sp.std() / max(sp.mean(), 1e-9))
        out[f"{name}_converge_s_median"] = median_time([r["converge_s"] for r in d])
        out[f"{name}_heading_error_below_15deg"] = int(sum(r["final_heading_error_deg"] < CONVERGED_DEG for r in d))
        out[f"{name}_converged"] = int(sum(r["converge_s"] is not None for r in d))
    mm_t = out.get("motion_matching_converge_s_median")
    others = [out.get(f"{n}_converge_s_median", None) for n in ("gait_policy", "direct_distillation") if n in per]
    out["mm_converges_fastest"] = mm_t is not None and all(o is None or mm_t < o for o in others)
    if "gait_policy" in per:
        out["mm_speed_spread_below_policy"] = out["motion_matching_speed_spread"] < out["gait_policy_speed_spread"]
    paths = {r["controller"]: r for r in rows if r["row"] == "path"}
    goals = {r["controller"]: r for r in rows if r["row"] == "goal"}
    if "motion_matching" in paths:
        out["mm_path_mean_bl"] = paths["motion_matching"]["mean_distance_bl"]
        out["mm_path_within_half_bl"] = paths["motion_matching"]["mean_distance_bl"] <= 0.5
        out["mm_goal_final_bl"] = goals["motion_matching"]["final_bl"]
        out["mm_goal_within_half_bl"] = goals["motion_matching"]["final_bl"] <= 0.5
        out["mm_reached_path_end"] = bool(paths["motion_matching"]["reached_end"])
    beats = [r["joint_beat_rad"] for r in rows if r["row"] == "beat" and r["controller"] == "motion_matching"]
    if beats:
        out["mm_joint_beat_min_rad"] = float(min(beats))
        out["mm_beats_at_every_pace"] = min(beats) >= JOINT_BEAT_MIN_RAD
    # The speed asked straight ahead (``speed_rows``: ½ to 1¼ of the pace) against the speed swum.
    speeds = [r for r in rows if r["row"] == "speed" and r["controller"] == "motion_matching"]
    if speeds:
        out["mm_speed_error_max"] = float(max(abs(r["speed_m_s"] / r["requested_m_s"] - 1.0) for r in speeds))
        out["mm_pace_within_15pct"] = out["mm_speed_error_max"] <= MM_PACE_TOLERANCE
    if "search_mm" in paths and "motion_matching" in paths:
        out["search_path_mean_bl"] = paths["search_mm"]["mean_distance_bl"]
        out["mm_path_error_vs_search"] = paths["motion_matching"]["mean_distance_m"] / max(
            paths["search_mm"]["mean_distance_m"], 1e-9)
    longs = [r for r in rows if r["row"] == "long" and r["projection"]]
    if longs:
        r = longs[0]
        out["long_projection_ok"] = bool(r["nonfinite_frames"] == 0 and r["max_abs_state"] < 1e3 and r["mean_speed"] > 0.05)
    return out


def resummarise(card: Dict[str, Any]) -> Dict[str, Any]:
    """An MM card's summary computed again from its stored rows (no rollouts), so that a target added to
    ``summary`` since the card was written can be read from it; the card's own definitions stand."""
    rows = card["evaluation_rows"]
    old = card["evaluation"]
    per = {name: [r for r in rows if r["row"] == "direction" and r.get("controller") == name] for name in COLUMNS}
    per = {name: d for name, d in per.items() if d}
    out = summary(rows, per, old["body_length_m"], old["directions"])
    out["converge_measured_on"] = old.get("converge_measured_on", "root")
    return out


def figure_controllers(rows: List[Dict[str, Any]], paths: Dict[str, Any], png: str, title: str = "") -> None:
    """Fig 4.1 with four columns: top, speed mean (red) and std (blue) per direction; middle, time to
    converge; bottom, the path-following runs on the designer path (the policy: direction paths)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, len(COLUMNS), figsize=(4.2 * len(COLUMNS), 10), squeeze=False)
    dirs = [r for r in rows if r["row"] == "direction"]
    course = paths.get("course", {})
    for col, name in enumerate(COLUMNS):
        d = [r for r in dirs if r["controller"] == name]
        ax = axes[0, col]
        ax.set_title(name.replace("_", " ") + (" (its root: recorded frames)" if name == "search_mm" else ""), fontsize=10)
        if d:
            a = [r["direction_deg"] for r in d]
            ax.plot(a, [r["speed_mean"] for r in d], "o-", color="tab:red", ms=3, label="mean")
            ax.plot(a, [r["speed_std"] for r in d], "s-", color="tab:blue", ms=3, label="std")
            axes[1, col].bar(a, [12.0 if r["converge_s"] is None else min(r["converge_s"], 12.0) for r in d],
                             width=360 / max(len(d), 1) * 0.7, color="tab:gray")
        ax.set_ylim(bottom=0)
        ax.set_xlabel("goal direction (°)")
        ax.legend(fontsize=7)
        axes[1, col].set_ylim(0, 12)
        axes[1, col].set_xlabel("goal direction (°)")
        bx = axes[2, col]
        if name in course:
            w = course["waypoints"]
            bx.plot(w[:, 0], w[:, 1], color="0.6", lw=3, alpha=0.6)
            bx.plot(course[name][:, 0], course[name][:, 1], color="tab:green", lw=1.2)
        elif name in paths:
            cmap = plt.get_cmap("hsv")
            centres = paths[name].centre
            for k, p in enumerate(centres):
                bx.plot(p[:, 0] - p[0, 0], p[:, 1] - p[0, 1], color=cmap(k / len(centres)), lw=1)
        else:
            bx.text(0.5, 0.5, "direction rows from its card;\nno path run" if d else "not run", ha="center",
                    va="center", transform=bx.transAxes, fontsize=9)
        bx.set_aspect("equal")
        bx.set_xlabel("x (m)")
    axes[0, 0].set_ylabel("speed (m/s)")
    axes[1, 0].set_ylabel("time to converge (s; 12 = never)")
    axes[2, 0].set_ylabel("path following (y, m)")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)
