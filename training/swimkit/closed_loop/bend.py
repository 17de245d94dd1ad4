"""The body's held bend straight ahead as a closed-loop loss (``closed-loop-dd --bend-weight``): a controller
sent straight ahead from its start state must swim about a straight spine, not curled to one side.

Takes a ``DirectDistillation``, its start state (the dataset's mean state made left-right symmetric: the
runtime starts a swimmer from its domain's mean), the straight controls at the evaluation's speeds
(``STRAIGHT_FACTORS`` of the pace; ``straight_controls``) and the spine's joints (``evaluate.body.Body``);
hands on the gap: per speed, the spine's joint angles summed and averaged over a free run's steps after
``BEND_SETTLE_S`` (the body card's persistent bend, over more than one stroke at half the pace), over
``BEND_SCALE_RAD``, squared and averaged over the speeds.

Why: the visited windows' losses (labels, the tie) act on windows of 48 steps from states the runtime
visited, and half of every batch is reflected, so a bend the controller holds to either side is as likely
in its data as its mirror image; the tied DDs still hold one straight ahead, five_link's −0.077 rad at
half the pace and four_link's 0.053 rad at 1¼ (docs/results/2026-12-24-tied-dd-seeds.md). From a
symmetric start and a straight command, a body that reflects its inputs correctly has no side to bend to,
so the term asks for no bend at all; the teacher's own small one-sided bend is not asked for.
"""
from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.distil.direct import control_layout
from swimkit.distil.export import CONTROL_RATE_HZ
from swimkit.evaluate.scenes import STRAIGHT_FACTORS

BEND_SECONDS = 4.0      # length of each free run from the start state
BEND_SETTLE_S = 1.5     # steps before this are the start-up and not judged
BEND_SCALE_RAD = 0.05   # a held bend this large costs 1 (five_link's and four_link's teachers' 5-95 % ranges
                        # straight ahead are 0.035-0.39 rad wide)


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
    """(F,) per control row of ``controls`` (F, C), the spine's summed joint angle averaged over steps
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
    return torch.stack(sums, 1).mean(1)


def bend_gap(model: nn.Module, start: torch.Tensor, controls: torch.Tensor, spine_joints: Sequence[int]) -> torch.Tensor:
    """Mean over ``controls``' rows of (``straight_bend`` / ``BEND_SCALE_RAD``)²; 0 (with a graph) without a spine joint."""
    if not spine_joints:
        return sum(p.sum() for p in model.parameters()) * 0.0
    return (straight_bend(model, start, controls, spine_joints) / BEND_SCALE_RAD).pow(2).mean()
