"""Times to converge with the body facing its goal (``evaluate.controller.path_metrics``' ``axis``) and
studies/evaluate/converge_facing.py, which reports them beside the root's and the body centre's."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from swimkit.evaluate.controller import path_metrics

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "studies" / "evaluate" / "converge_facing.py"


def test_a_body_sliding_sideways_toward_the_goal_converges_on_its_path_but_never_faces_it():
    dt, goal = 1.0 / 30.0, np.array([0.0, 1.0])
    t = np.arange(301) * dt
    xy = np.stack([np.zeros_like(t), 0.3 * t], 1)                       # straight toward the goal
    along = np.repeat(goal[None], len(t), 0)
    across = np.repeat(np.array([[1.0, 0.0]]), len(t), 0)               # the body lies across its travel
    converge = lambda axis=None: path_metrics(xy, goal, dt, axis)["converge_s"]  # noqa: E731
    assert converge() == converge(along) == 1.0
    assert converge(across) is None
    turning = along.copy()
    turning[:90] = [1.0, 0.0]                                           # faces the goal from 3 s on
    # converged once its last second's mean axis is within 15° of the goal: 24 of the 30 frames facing it
    assert abs(converge(turning) - 113 * dt) < 1e-9


def test_the_study_reports_each_file_and_facing_is_never_sooner_than_the_centre():
    model = ROOT / "models" / "five_link" / "direct_distillation.onnx"
    out = subprocess.run([sys.executable, str(STUDY), str(model)], capture_output=True, text=True, check=True,
                         cwd=ROOT).stdout
    (row,) = [json.loads(line) for line in out.strip().splitlines()]
    assert row["file"] == str(model) and len(row["facing_converge_s"]) == 16
    assert row["root_converge_s_median"] is not None and row["root_converge_s_median"] >= 1.0
    if row["facing_converge_s_median"] is not None:
        assert row["facing_converge_s_median"] >= row["centre_converge_s_median"]
