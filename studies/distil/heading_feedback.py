"""Would a heading correction in the runtime's steering close the travel-direction bias of a distilled
controller? One JSON line per gain.

    .venv/bin/python studies/distil/heading_feedback.py models/goldfish/motion_matching.onnx --speed 0.275

Takes a controller file (run in the C++ runtime through ``swimkit.runtime``) and hands on, per gain k, the
16-direction evaluation of ``swimkit.evaluate.controller`` measured on the root's path, as the cards
were when this study was made (median time to converge, directions never
converged, final heading error per direction, speed spread std/mean) when every tick the commanded
direction is the goal's turned by k times the error between the goal and the root's travel direction over
the last second (clamped to ``--limit-deg``, applied only once that error is below ``--active-deg`` and the
swimmer moves). k = 0 is the plain ``set_direction`` of the evaluation. The correction is computed here,
outside the runtime, from the root positions the runtime reports: a prototype of a steering option.
"""
from __future__ import annotations

import argparse
import json
import math
from typing import Any, Dict, List

import numpy as np

from swimkit.evaluate.controller import median_time, _unit, path_metrics
from swimkit.runtime import Controller, World


def corrected_angle(goal: float, xy: List[np.ndarray], window: int, speed: float, gain: float,
                    limit: float, active: float) -> float:
    """The commanded direction (rad) for the goal direction ``goal`` given the root positions so far."""
    if gain <= 0 or len(xy) <= window:
        return goal
    d = xy[-1] - xy[-1 - window]
    if np.linalg.norm(d) < 0.3 * speed * window / 30.0:
        return goal   # barely moving: no travel direction to correct
    err = math.remainder(goal - math.atan2(d[1], d[0]), 2 * math.pi)
    return goal + max(-limit, min(limit, gain * err)) if abs(err) < active else goal


def direction_runs(model: str, speed: float, gain: float, directions: int = 16, seconds: float = 10.0,
                   limit_deg: float = 30.0, active_deg: float = 45.0) -> List[np.ndarray]:
    """Root paths (T+1, 2) toward ``directions`` goals from the runtime's start state at heading 0."""
    ctrl = Controller.load(model)
    rate = float(ctrl.info["control_rate_hz"])
    window, steps = int(round(rate)), int(round(seconds * rate))
    out = []
    for k in range(directions):
        a = 2 * math.pi * k / directions
        world = World(projection=True)
        sw = world.add_swimmer(ctrl, 0.0, 0.0, 0.0)
        world.set_direction(sw, math.cos(a), math.sin(a), speed)
        xy = [world.root(sw)[:2].copy()]
        for _ in range(steps):
            c = corrected_angle(a, xy, window, speed, gain, math.radians(limit_deg), math.radians(active_deg))
            world.set_direction(sw, math.cos(c), math.sin(c), speed)
            world.step(1.0 / rate)
            xy.append(world.root(sw)[:2].copy())
        world.close()
        out.append(np.array(xy))
    ctrl.close()
    return out


def summary(paths: List[np.ndarray], dt: float) -> Dict[str, Any]:
    n = len(paths)
    ms = [path_metrics(p, _unit(2 * math.pi * k / n), dt) for k, p in enumerate(paths)]
    speeds = np.array([m["speed_mean"] for m in ms])
    return {"converge_s_median": median_time([m["converge_s"] for m in ms]),
            "never_converged": sum(m["converge_s"] is None for m in ms),
            "heading_error_deg": [round(m["final_heading_error_deg"], 1) for m in ms],
            "heading_error_max_deg": round(max(m["final_heading_error_deg"] for m in ms), 1),
            "speed_spread": round(float(speeds.std() / speeds.mean()), 4)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model")
    ap.add_argument("--speed", type=float, required=True, help="requested speed (m/s)")
    ap.add_argument("--gains", type=float, nargs="+", default=[0.0, 0.5, 1.0])
    ap.add_argument("--directions", type=int, default=16)
    ap.add_argument("--seconds", type=float, default=10.0)
    a = ap.parse_args()
    for g in a.gains:
        paths = direction_runs(a.model, a.speed, g, a.directions, a.seconds)
        print(json.dumps({"model": a.model, "speed": a.speed, "gain": g, **summary(paths, 1.0 / 30.0)}), flush=True)


if __name__ == "__main__":
    main()
