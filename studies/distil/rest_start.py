"""Direct distillation from the teacher's start state: the 16-direction convergence of a shipped DD
controller started, as its gait policy is in the evaluation, straight (joints mid-range) and still,
against the runtime's default start (the feasible domain's mean state). Prints one JSON line per start
with the convergence count within 1.2x of the gait-policy rows in the controller's card.

    .venv/bin/python studies/distil/rest_start.py models/five_link/direct_distillation.onnx
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any, Dict, List

import numpy as np

from swimkit import layouts as L
from swimkit.evaluate.compare import card_policy_rows
from swimkit.evaluate.controller import median_time, controller_paths, convergence_ok
from swimkit.simulate.swimmer_config import load_swimmer


def rest_state(swimmer: str) -> np.ndarray:
    """The contract's body state of a straight (joints mid-range), still swimmer: the teacher's start."""
    sc = load_swimmer(swimmer)
    layout = L.body_state_layout(sc)
    state = np.zeros(layout.total, np.float32)
    layout.set(state, L.JOINT_ANGLES, [0.5 * (j.lower + j.upper) for j in sc.joints])
    return state


def main(model: str) -> List[Dict[str, Any]]:
    card_path = str(Path(model).with_suffix(".json"))
    card = json.loads(Path(card_path).read_text())
    request = card["evaluation"].get("desired_speed_m_s")  # the cruise request of a speed-conditioned card
    teacher = card_policy_rows(card_path, card["dataset"]["policy_sha256"], card["evaluation"]["directions"],
                               "cruise" if request else None)
    goals = [np.array([math.cos(math.radians(r["direction_deg"])), math.sin(math.radians(r["direction_deg"]))])
             for r in teacher]
    lines = []
    for name, state in (("domain_mean", None), ("rest", rest_state(card["swimmer"]))):
        tracks = controller_paths(model, goals, 10.0, speed=request, state=state)
        student = tracks.metrics(goals, 10.0 / (tracks.root.shape[1] - 1))
        lines.append({"start": name, "swimmer": card["swimmer"], "directions": len(goals),
                      "converge_within_1p2x": int(sum(convergence_ok(student, teacher))),
                      "dd_converge_s_median": median_time([s["converge_s"] for s in student]),
                      "policy_converge_s_median": median_time([t["converge_s"] for t in teacher])})
        print(json.dumps(lines[-1]))
    return lines


if __name__ == "__main__":
    main(sys.argv[1])
