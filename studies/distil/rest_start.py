"""Direct distillation from the teacher's start state: the 16-direction convergence of a shipped DD
controller started, as its gait policy is in the evaluation, straight (joints mid-range) and still,
against the runtime's default start (the feasible domain's mean state). Prints one JSON line per start
with the convergence count within 1.2x of the policy rows in the controller's card.

    .venv/bin/python studies/distil/rest_start.py models/five_link/direct_distillation.onnx
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from swimkit import layouts as L
from swimkit.distil.evaluate import _median_time, path_metrics
from swimkit.runtime import Controller, World
from swimkit.simulate.swimmer_config import load_swimmer


def paths(model: str, goals, seconds: float, state, speed: float) -> np.ndarray:
    ctrl = Controller.load(model)
    rate = float(ctrl.info["control_rate_hz"])
    out = np.zeros((len(goals), int(round(seconds * rate)) + 1, 2))
    for k, g in enumerate(goals):
        world = World()
        sw = world.add_swimmer(ctrl, 0.0, 0.0, 0.0, state=state)
        world.set_direction(sw, float(g[0]), float(g[1]), speed)
        for t in range(out.shape[1] - 1):
            world.step(1.0 / rate)
            out[k, t + 1] = world.root(sw)[:2]
        world.close()
    ctrl.close()
    return out, 1.0 / rate


def main(model: str) -> list:
    card = json.loads(Path(model).with_suffix(".json").read_text())
    swimmer = card["swimmer"]
    sc = load_swimmer(swimmer)
    lay = L.body_state_layout(sc)
    policy = {r["direction_deg"]: r for r in card["evaluation_rows"]
              if r.get("row") == "direction" and r.get("controller") == "gait_policy"
              and abs(r.get("desired_speed_m_s", 0) - card["evaluation"].get("desired_speed_m_s", 0)) < 1e-9}
    dirs = sorted(policy)
    request = float(card["evaluation"].get("desired_speed_m_s") or Controller.load(model).info["nominal_speed"])
    goals = [np.array([math.cos(math.radians(d)), math.sin(math.radians(d))]) for d in dirs]
    rest = np.zeros(lay.total, np.float32)
    lo, hi = np.array([j.lower for j in sc.joints]), np.array([j.upper for j in sc.joints])
    lay.set(rest[None], L.JOINT_ANGLES, (0.5 * (lo + hi))[None])
    lines = []
    for name, state in (("domain_mean", None), ("rest", rest)):
        xy, dt = paths(model, goals, 10.0, state, request)
        conv = [path_metrics(xy[k], goals[k], dt)["converge_s"] for k in range(len(goals))]
        # counted as evaluate.evaluate's summary does: a teacher that never converged accepts any convergence
        within = sum(1 for d, c in zip(dirs, conv) if c is not None and (policy[d]["converge_s"] is None
                     or c <= 1.2 * policy[d]["converge_s"]))
        lines.append({"start": name, "swimmer": swimmer, "directions": len(dirs), "converge_within_1p2x": within,
                      "dd_converge_s_median": _median_time(conv),
                      "policy_converge_s_median": _median_time([policy[d]["converge_s"] for d in dirs])})
        print(json.dumps(lines[-1]))
    return lines


if __name__ == "__main__":
    main(sys.argv[1])
