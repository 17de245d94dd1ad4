"""The limbs' swing as a closed-loop loss (``closed_loop/swing.py``): zero when a free run swings each limb
as far as the recorded windows do, larger the more it folds them, and its gradient opens a folded limb; a
body without limbs has nothing to hold; ``closed-loop-dd --swing-weight`` logs it."""
import json
import math

import pytest
import torch

from swimkit import layouts as L
from swimkit.closed_loop.dagger import ClosedLoopConfig, train
from swimkit.closed_loop.swing import limb_spread, swing_gap
from swimkit.evaluate.body import Body
from swimkit.simulate.swimmer_config import load_swimmer

SPEC = load_swimmer("alien")
LAY = L.body_state_layout(SPEC)
LIMBS = Body.from_spec(SPEC).limb_joints          # the shoulders and elbows


def windows(amplitude: float, batch: int = 4, steps: int = 40) -> torch.Tensor:
    """(batch, steps, S) states whose limb joints beat at ``amplitude`` rad, 1 Hz at 30 Hz, phases apart."""
    seq = torch.zeros(batch, steps, LAY.total)
    t = torch.arange(steps) / 30.0
    angles = LAY[L.JOINT_ANGLES]
    for b in range(batch):
        for j in LIMBS:
            seq[b, :, angles.start + j] = amplitude * torch.sin(2 * math.pi * t + b)
    return seq


def test_the_gap_is_zero_at_the_recorded_swing_and_grows_as_limbs_fold():
    assert LIMBS == (0, 1, 2, 3)
    rec = windows(0.2)
    assert float(limb_spread(LAY, rec, LIMBS, 5).mean()) == pytest.approx(0.2 / math.sqrt(2), rel=0.1)
    assert float(swing_gap(LAY, windows(0.2), rec, LIMBS, 5, 0.05)) < 1e-8
    half, tenth = (float(swing_gap(LAY, windows(a), rec, LIMBS, 5, 0.05)) for a in (0.1, 0.02))
    assert half == pytest.approx(math.log(2) ** 2, rel=0.05) and tenth > half
    assert float(swing_gap(LAY, windows(0.4), rec, LIMBS, 5, 0.05)) == pytest.approx(half, rel=0.05)   # either way


def test_its_gradient_opens_a_folded_limb_and_a_still_teacher_holds_nothing():
    folded = windows(0.05).requires_grad_(True)
    gap = swing_gap(LAY, folded, windows(0.2), LIMBS, 0, 0.05)
    gap.backward()
    angles = LAY[L.JOINT_ANGLES]
    g = folded.grad[0, :, angles.start]              # a descent step moves the angle along its own beat
    x = folded.detach()[0, :, angles.start]
    assert float(((x - x.mean()) * -g).sum()) > 0     # ... outward: its spread grows
    still = swing_gap(LAY, windows(0.3), windows(0.01), LIMBS, 0, 0.05)
    assert float(still) == 0.0                        # the teacher holds its limbs still: nothing to hold
    assert float(swing_gap(LAY, windows(0.3), windows(0.2), (), 0, 0.05)) == 0.0


def test_closed_loop_dd_logs_the_swing(tiny):
    tmp, _ = tiny
    cfg = ClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "cl_swing"), iterations=1, steps=2, runs=1,
                           seconds=6.0, startups=0, tie_weight=1.0, swing_weight=1.0)
    train(cfg, progress=False)
    rows = [json.loads(x) for x in (tmp / "cl_swing" / "iterations.jsonl").read_text().splitlines()]
    # five_link has no limbs: nothing to hold, while the tie on the same free run is logged
    assert rows[0]["swing_gap"] == 0.0 and rows[0]["tie_gap"] > 0 and "swing_gap" not in rows[-1]
    with pytest.raises(ValueError, match="--swing-weight"):
        ClosedLoopConfig(base="", out="", swing_weight=-1.0).check()
