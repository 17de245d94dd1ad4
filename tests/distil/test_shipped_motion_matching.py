"""Every shipped motion-matching controller conforms to the contract, and the C++ runtime follows the
evaluation's designer path (curves and a U-turn) with it to the end, in the time the evaluation allows at
the controller's pace, on average within half a body length."""
from __future__ import annotations

from pathlib import Path

import onnx
import pytest

from swimkit.evaluate.compare import runtime_pace, runtime_path_row
from swimkit.evaluate.controller import JOINT_BEAT_FACTORS, JOINT_BEAT_MIN_RAD, joint_beat
from swimkit.export.checker import check_controller

ROOT = Path(__file__).resolve().parents[2]
LIB = ROOT / "build" / "runtime" / "libswimkit.so"
SHIPPED = sorted((ROOT / "models").glob("*/motion_matching.onnx"))


@pytest.mark.parametrize("path", SHIPPED, ids=[p.parent.name for p in SHIPPED])
def test_shipped_motion_matching_conforms(path):
    m = onnx.load(str(path))
    for profile in ("barracuda", "sentis"):
        assert check_controller(m, profile) == []
    assert path.with_suffix(".domain").is_file() and path.with_suffix(".json").is_file()


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
@pytest.mark.parametrize("path", SHIPPED, ids=[p.parent.name for p in SHIPPED])
def test_runtime_follows_the_designer_path(path):
    row = runtime_path_row(str(path))
    assert row["reached_end"], row
    assert row["mean_distance_bl"] <= 0.5, row


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
@pytest.mark.parametrize("path", SHIPPED, ids=[p.parent.name for p in SHIPPED])
@pytest.mark.parametrize("factor", JOINT_BEAT_FACTORS)
def test_shipped_motion_matching_beats_at_every_requested_pace(path, factor):
    """Straight ahead at ½, 1 and 1¼ of its nominal speed the controller must beat its joints: a
    goldfish candidate glided with them still at 1¼ (docs/results/2026-12-14-controllers-at-the-episodes-pace.md)."""
    beat = joint_beat(str(path), factor * runtime_pace(str(path)))
    assert beat >= JOINT_BEAT_MIN_RAD, f"joints still over seconds 5-10 (largest std {beat:.3f} rad): a glide, not a gait"
