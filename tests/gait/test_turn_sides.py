"""studies/gait/turn_sides.py: which way a policy turns toward goals either side of straight behind, on a tiny grid."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_goals_either_side_of_behind_are_turned_to_from_either_side():
    out = subprocess.run([sys.executable, str(ROOT / "studies" / "gait" / "turn_sides.py"), "models/four_link/gait_policy.pt",
                          "--goals", "170", "190", "--grid", "16", "--seconds", "2"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    rows = [json.loads(x) for x in out.strip().splitlines()]
    assert [(r["speed_name"], r["goal_deg"]) for r in rows] == [(s, g) for s in ("slow", "cruise", "fast") for g in (170.0, 190.0)]
    for r in rows:
        assert len(r["heading_each_second_deg"]) == 2
        assert -180.0 <= r["late_heading_error_deg"] <= 180.0
        first = r["heading_each_second_deg"][0]
        assert first > 20.0 if r["goal_deg"] == 170.0 else first < -20.0, r   # left goal: counter-clockwise
        assert (r["along_at_turn_m"] is None) == (r["turn_time_s"] is None)


def test_ground_at_turn_is_measured_along_and_left_of_the_goal():
    import importlib.util

    import numpy as np

    spec = importlib.util.spec_from_file_location("turn_sides", ROOT / "studies" / "gait" / "turn_sides.py")
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    dt = 0.5
    # Swims 1 m the wrong way (+x, the goal is -x) and 0.5 m to the goal's right (+y) by step 2,
    # then 2 m toward the goal over the next 2 steps.
    com = np.array([[0.0, 0.0], [0.5, 0.2], [1.0, 0.5], [0.0, 0.5], [-1.0, 0.5]])
    g = study.ground_at_turn(com, np.array([-1.0, 0.0]), 2, dt)
    assert g == {"along_at_turn_m": -1.0, "left_at_turn_m": -0.5, "speed_after_turn_m_s": 2.0}
    assert study.ground_at_turn(com, np.array([-1.0, 0.0]), None, dt)["along_at_turn_m"] is None
