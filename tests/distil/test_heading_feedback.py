"""studies/distil/heading_feedback.py: the steering-correction prototype on a shipped controller, in the
real runtime library. Gain 0 must be exactly the evaluation's own direction runs."""
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
MODEL = str(ROOT / "models" / "goldfish" / "motion_matching.onnx")


@pytest.fixture(scope="module")
def study(distil_study):
    return distil_study("heading_feedback")


def test_corrected_angle_turns_toward_the_goal_within_its_limits(study):
    w, lim, act = 30, math.radians(30), math.radians(45)
    travel_at = lambda deg: [np.zeros(2)] + [np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))]) * 0.01 * k
                                           for k in range(1, w + 1)]
    assert study.corrected_angle(0.3, travel_at(0.0)[:w], w, 0.3, 1.0, lim, act) == 0.3      # no second of history
    assert study.corrected_angle(0.0, travel_at(-10.0), w, 0.3, 0.5, lim, act) == pytest.approx(math.radians(5.0))
    assert study.corrected_angle(0.0, travel_at(-40.0), w, 0.3, 1.0, lim, act) == pytest.approx(lim)  # clamped
    assert study.corrected_angle(0.0, travel_at(-60.0), w, 0.3, 1.0, lim, act) == 0.0        # turning: left alone


def test_gain_zero_is_the_evaluations_run_and_a_gain_changes_it(study):
    from swimkit.evaluate.controller import _unit, controller_paths
    plain = study.direction_runs(MODEL, 0.275, 0.0, directions=2, seconds=3.0)
    ref = controller_paths(MODEL, [_unit(0.0), _unit(math.pi)], 3.0, speed=0.275)
    assert np.array_equal(np.stack(plain), ref.root)
    fed = study.direction_runs(MODEL, 0.275, 1.0, directions=2, seconds=3.0)
    assert not np.array_equal(np.stack(fed), ref.root)
    s = study.summary(fed, 1.0 / 30.0)
    assert len(s["heading_error_deg"]) == 2 and s["speed_spread"] >= 0.0
