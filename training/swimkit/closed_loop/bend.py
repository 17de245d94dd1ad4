"""The body's held bend straight ahead as a closed-loop loss (``closed-loop-dd --bend-weight``): a controller
sent straight ahead must swim about a straight spine, not curled to one side.

Takes a ``DirectDistillation``, the straight controls at the evaluation's speeds (``STRAIGHT_FACTORS`` of
the pace; ``straight_controls``), the spine's joints (``evaluate.body.Body``) and where its free runs
start: its start state (the dataset's mean state made left-right symmetric: the runtime starts a
swimmer from its domain's mean; ``straight_bend``) and a random state of each of the iteration's
straight runs in the runtime, after a warm-up on the states before it, half of them reflected
(``visited_bend``). Hands on the gap: per free run, the spine's joint angles summed and averaged over
its steps after ``BEND_SETTLE_S`` with Hann weights (``held_bend``: the body card's persistent bend,
blind to a stroke of two periods or more), over ``BEND_SCALE_RAD``, squared and averaged over the runs.

Why: the visited windows' losses (labels, the tie) act on windows of 48 steps from states the runtime
visited, and half of every batch is reflected, so a bend the controller holds to either side is as likely
in its data as its mirror image; the tied DDs still hold one straight ahead, five_link's −0.077 rad at
half the pace and four_link's 0.053 rad at 1¼ (docs/results/2026-12-24-tied-dd-seeds.md). From a
symmetric start and a straight command a body that reflects its inputs correctly has no side to bend
to, and from a bent state of its own straight run it must straighten; so the term asks for no held bend
at all (docs/results/2026-12-25-bend-term.md).
"""
from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.distil.direct import control_layout
from swimkit.distil.export import CONTROL_RATE_HZ
from swimkit.evaluate.scenes import STRAIGHT_FACTORS

from .tie import free_run

BEND_SECONDS = 6.0      # length of each free run
BEND_SETTLE_S = 1.0     # steps before this are the start-up and not judged; the 5 s after it hold two of
                        # five_link's strokes at half the pace (0.44 Hz)
BEND_SCALE_RAD = 0.05   # a held bend this large costs 1 (five_link's and four_link's teachers' 5-95 % ranges
                        # straight ahead are 0.035-0.39 rad wide)


def held_bend(angles: torch.Tensor) -> torch.Tensor:
    """(B,) the Hann-weighted mean over the time axis 1 of summed spine angles ``angles`` (B, T): a bend held
    through the window counts whole, while a stroke of two periods or more within it counts for a few
    per cent of its amplitude at most (the window's side lobes), so the term does not shrink the beat
    (the plain mean over a free run of 2.5 s, the first version, halved five_link's stroke at every
    speed and slowed it to 0.78 of its teacher)."""
    T = angles.shape[1]
    w = torch.hann_window(T + 2, periodic=False, dtype=angles.dtype)[1:-1]
    return (angles * w).sum(1) / w.sum()


def straight_controls(pace: float, speed_range: Optional[Tuple[float, float]]) -> torch.Tensor:
    """(F, C) the runtime's control straight ahead at each of ``STRAIGHT_FACTORS`` of ``pace`` (one, at the
    pace, for a controller without a speed input), the speed clamped into ``speed_range`` as the runtime does."""
    lay = control_layout(speed_range is not None)
    factors = STRAIGHT_FACTORS if speed_range is not None else (1.0,)
    parts = {L.TARGET_DIRECTION: np.tile([1.0, 0.0], (len(factors), 1))}
    if speed_range is not None:
        parts[L.DESIRED_SPEED] = np.clip(np.asarray(factors) * pace, *speed_range)[:, None]
    return torch.as_tensor(lay.pack(parts), dtype=torch.float32)


def straight_bend(model: nn.Module, start: torch.Tensor, controls: torch.Tensor, spine_joints: Sequence[int],
                  steps: int = int(round(BEND_SECONDS * CONTROL_RATE_HZ)),
                  settle: int = int(round(BEND_SETTLE_S * CONTROL_RATE_HZ))) -> torch.Tensor:
    """(F,) per control row of ``controls`` (F, C), the spine's summed joint angle (``held_bend``) over steps
    ``settle``.. of a free run of ``steps`` from ``start`` (S,) under that control, with its graph."""
    if not 0 <= settle < steps:
        raise ValueError(f"bend: the settling steps ({settle}) must be fewer than the run's ({steps})")
    F = controls.shape[0]
    memory = model.zero_memory(F)
    state = start.expand(F, -1)
    sums = []
    for t in range(steps):
        state, memory = model.step(state, controls, memory)
        if t >= settle:
            sums.append(model.state_layout.get(state, L.JOINT_ANGLES)[:, list(spine_joints)].sum(-1))
    return held_bend(torch.stack(sums, 1))


def shortest_run_s(warmup: int, steps: int = int(round(BEND_SECONDS * CONTROL_RATE_HZ)),
                   settle: int = int(round(BEND_SETTLE_S * CONTROL_RATE_HZ))) -> float:
    """The shortest straight run (s) ``visited_bend`` can start a free run in, for a controller's ``warmup``."""
    return (settle + 2 * warmup + steps) / CONTROL_RATE_HZ


def visited_bend(model: nn.Module, runs: torch.Tensor, controls: torch.Tensor, spine_joints: Sequence[int],
                 rng: np.random.Generator, warmup: int, mirror: Optional[Any] = None,
                 steps: int = int(round(BEND_SECONDS * CONTROL_RATE_HZ)),
                 settle: int = int(round(BEND_SETTLE_S * CONTROL_RATE_HZ))) -> torch.Tensor:
    """(R,) per straight run of ``runs`` (R, T+1, S: the states the runtime visited in the iteration's
    straight runs, under ``controls`` (R, C)), the spine's summed angle (``held_bend``) over steps ``settle``.. of a
    free run of ``steps`` (``tie.free_run``) after ``warmup`` steps on its visited states from a random
    step past the start-up; ``mirror`` (``dagger.WindowMirror``) reflects a random half of them."""
    if not 0 <= settle < steps:
        raise ValueError(f"bend: the settling steps ({settle}) must be fewer than the run's ({steps})")
    R, T1 = runs.shape[:2]
    length = warmup + steps + 1
    first = settle + warmup   # the run's own start-up is not a state to start from
    if T1 < first + length:   # shortest_run_s
        raise ValueError(f"bend: straight runs of {T1} states are too short for free runs of {length}")
    t0 = rng.integers(first, T1 - length + 1, R)
    states = torch.stack([runs[r, t:t + length] for r, t in enumerate(t0)])
    u = controls[:, None].expand(R, length - 1, controls.shape[-1])
    if mirror is not None:
        states, u = mirror.apply(rng, states, u)
    pred = free_run(model, states, u, warmup)[:, warmup + settle:]
    return held_bend(model.state_layout.get(pred, L.JOINT_ANGLES)[..., list(spine_joints)].sum(-1))


def bend_gap(model: nn.Module, start: torch.Tensor, controls: torch.Tensor, spine_joints: Sequence[int],
             visited: Optional[dict] = None) -> torch.Tensor:
    """Mean over the free runs of (held bend / ``BEND_SCALE_RAD``)²: ``straight_bend``'s from ``start`` under
    each row of ``controls`` and, with ``visited`` (``visited_bend``'s arguments past the model), as many from
    the iteration's straight runs; 0 (with a graph) without a spine joint."""
    if not spine_joints:
        return sum(p.sum() for p in model.parameters()) * 0.0
    bends = [straight_bend(model, start, controls, spine_joints)]
    if visited is not None:
        bends.append(visited_bend(model, spine_joints=spine_joints, **visited))
    return (torch.cat(bends) / BEND_SCALE_RAD).pow(2).mean()
