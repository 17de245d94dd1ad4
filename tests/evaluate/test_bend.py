"""The held bend straight ahead as a closed-loop loss (``closed_loop/bend.py``): the spine's summed angle of
free runs from the start state, past their start-up, squared over its scale; its gradient straightens a held
bend; the start state has no side; ``closed-loop-dd --bend-weight`` logs it beside each straight run's bend."""
import json

import numpy as np
import pytest
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.closed_loop.bend import (BEND_SCALE_RAD, BEND_SETTLE_S, BEND_SECONDS, bend_gap, held_bend, straight_bend,
                                     straight_controls, visited_bend)
from swimkit.closed_loop.dagger import ClosedLoopConfig, WindowMirror, train
from swimkit.distil.direct import control_layout
from swimkit.evaluate.body import Body
from swimkit.evaluate.scenes import STRAIGHT_FACTORS
from swimkit.simulate.swimmer_config import load_swimmer

SPEC = load_swimmer("five_link")
SPINE = Body.from_spec(SPEC).spine_joints
LAY = L.controller_state_layout(L.KIND_DIRECT_DISTILLATION, len(SPEC.joints))


class Held(nn.Module):
    """A controller that holds its joints at ``angles`` after ``kick`` steps of holding them at ``first``."""

    def __init__(self, angles, first=None, kick: int = 0):
        super().__init__()
        self.state_layout = LAY
        self.angles = nn.Parameter(torch.as_tensor(angles, dtype=torch.float32))
        self.first = torch.as_tensor(angles if first is None else first, dtype=torch.float32)
        self.kick = kick

    def zero_memory(self, batch: int):
        return torch.zeros(batch)

    def step(self, state, control, t):
        held = self.first if int(t[0]) < self.kick else self.angles
        out = state.clone()
        out[:, LAY[L.JOINT_ANGLES].slice] = held.expand(state.shape[0], -1)
        return out, t + 1


def test_straight_controls_ask_the_evaluations_speeds_clamped_as_the_runtime_does():
    u = straight_controls(0.2, (0.12, 0.24))
    lay = control_layout(True)
    assert u.shape == (len(STRAIGHT_FACTORS), lay.total)
    assert np.allclose(lay.get(u.numpy(), L.TARGET_DIRECTION), [1.0, 0.0])
    assert np.allclose(lay.get(u.numpy(), L.DESIRED_SPEED)[:, 0], np.clip(np.asarray(STRAIGHT_FACTORS) * 0.2, 0.12, 0.24))
    assert straight_controls(0.2, None).shape == (1, control_layout(False).total)


def test_the_gap_is_the_held_bend_over_its_scale_and_skips_the_start_up():
    assert SPINE == (0, 1, 2, 3)
    start, u = torch.zeros(LAY.total), straight_controls(0.2, (0.1, 0.3))
    held = Held([0.02, 0.01, 0.0, 0.01])
    assert torch.allclose(straight_bend(held, start, u, SPINE), torch.full((3,), 0.04))
    assert float(bend_gap(held, start, u, SPINE)) == pytest.approx((0.04 / BEND_SCALE_RAD) ** 2, rel=1e-5)
    assert float(bend_gap(Held([0.1, -0.1, 0.05, -0.05]), start, u, SPINE)) < 1e-10   # a wave about straight
    # a start-up curl within the settling steps is not judged; one that lasts past them is
    settle = int(round(BEND_SETTLE_S * 30))
    assert float(bend_gap(Held([0.0] * 4, first=[0.3] * 4, kick=settle), start, u, SPINE)) < 1e-10
    assert float(bend_gap(Held([0.0] * 4, first=[0.3] * 4, kick=settle + 60), start, u, SPINE)) > 0.1
    with pytest.raises(ValueError, match="settling"):
        straight_bend(held, start, u, SPINE, steps=10, settle=10)
    assert float(bend_gap(held, start, u, ())) == 0.0


class Echo(nn.Module):
    """A controller whose next state is the state it is given (run free, it holds the last one fed)."""

    def __init__(self):
        super().__init__()
        self.state_layout = LAY
        self.w = nn.Parameter(torch.ones(()))

    def zero_memory(self, batch: int):
        return None

    def step(self, state, control, memory):
        return state * self.w, memory


def test_free_runs_from_the_straight_runs_start_past_their_start_up_and_half_are_reflected():
    T1, warmup = 400, 8
    runs = torch.zeros(16, T1, LAY.total)
    runs[:, :, LAY[L.JOINT_ANGLES].slice] = 1e-3 * torch.arange(T1, dtype=torch.float32)[None, :, None]
    u = straight_controls(0.2, (0.1, 0.3))[:1].expand(16, -1)
    rng = np.random.default_rng(0)
    bends = visited_bend(Echo(), runs, u, SPINE, rng, warmup)
    t = bends.detach().numpy() / 4e-3            # the visited step the free run held: t0 + warmup
    settle, steps = int(round(BEND_SETTLE_S * 30)), int(round(BEND_SECONDS * 30))
    assert np.allclose(t, np.round(t), atol=1e-3)
    assert t.min() >= settle + 2 * warmup and t.max() <= T1 - (steps + 1)
    mirror = WindowMirror(SPEC, LAY, control_layout(True))
    signs = np.sign(visited_bend(Echo(), runs, u, SPINE, rng, warmup, mirror).detach().numpy())
    assert (signs > 0).any() and (signs < 0).any()
    with pytest.raises(ValueError, match="too short"):
        visited_bend(Echo(), runs[:, :200], u, SPINE, rng, warmup)
    both = bend_gap(Echo(), torch.zeros(LAY.total), u[:3], SPINE,     # 3 from the start (no bend) and 16 visited
                    {"runs": runs, "controls": u, "rng": np.random.default_rng(7), "warmup": warmup})
    alone = visited_bend(Echo(), runs, u, SPINE, np.random.default_rng(7), warmup)
    assert float(both) == pytest.approx(float((alone / BEND_SCALE_RAD).pow(2).sum()) / 19, rel=1e-6)


def test_the_held_bend_is_blind_to_a_stroke_of_two_periods_and_sees_a_bias():
    T = int(round((BEND_SECONDS - BEND_SETTLE_S) * 30))
    t = torch.arange(T) / 30.0
    stroke = torch.stack([0.8 * torch.sin(2 * np.pi * 0.44 * t + p) for p in np.linspace(0, 6, 12)])  # five_link at ½ pace
    plain = stroke.mean(1).abs().max()
    assert float(held_bend(stroke).abs().max()) < 0.03 * 0.8 < float(plain)   # the plain mean leaks several times more
    assert torch.allclose(held_bend(stroke + 0.05), held_bend(stroke) + 0.05, atol=1e-6)


def test_descending_the_gap_straightens_a_held_bend():
    held = Held([0.05, 0.03, 0.02, 0.02])
    start, u = torch.zeros(LAY.total), straight_controls(0.2, (0.1, 0.3))
    opt = torch.optim.SGD(held.parameters(), lr=1e-4)
    before = float(bend_gap(held, start, u, SPINE))
    for _ in range(20):
        opt.zero_grad()
        bend_gap(held, start, u, SPINE).backward()
        opt.step()
    assert float(bend_gap(held, start, u, SPINE)) < 0.5 * before


def test_the_start_state_made_symmetric_is_its_own_reflection():
    mirror = WindowMirror(SPEC, LAY, control_layout(True))
    s = torch.as_tensor(np.random.default_rng(0).normal(size=LAY.total), dtype=torch.float32)
    sym = mirror.symmetric_state(s)
    index, scale = mirror.parts[0]
    assert torch.allclose(sym[index] * scale, sym)
    assert torch.allclose(LAY.get(sym, L.JOINT_ANGLES), torch.zeros(len(SPEC.joints)))   # no side to bend to
    assert not torch.allclose(sym, torch.zeros_like(sym))


def test_closed_loop_dd_logs_the_bend(tiny):
    tmp, _ = tiny
    cfg = ClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "cl_bend"), iterations=1, steps=2, runs=1,
                           seconds=8.0, startups=0, bend_weight=1.0)
    with pytest.raises(ValueError, match="--seconds: --bend-weight"):
        train(ClosedLoopConfig(**{**cfg.__dict__, "seconds": 6.0}), progress=False)
    train(cfg, progress=False)
    rows = [json.loads(x) for x in (tmp / "cl_bend" / "iterations.jsonl").read_text().splitlines()]
    assert rows[0]["bend_gap"] > 0 and "bend_gap" not in rows[-1]
    assert all(len(r["straight_bend_rad_median"]) == 1 for r in rows)   # the tiny DD takes no speed: one straight run
    with pytest.raises(ValueError, match="--bend-weight"):
        ClosedLoopConfig(base="", out="", bend_weight=-1.0).check()
