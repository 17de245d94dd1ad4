"""The pace as a closed-loop loss (``closed-loop-mm --pace-weight``): a controller running free from the
state where the teacher's window starts must travel as fast, over the window, as the teacher did in the fluid.

Takes a batch of the teacher's windows (``mm_dagger.teacher_mm_windows``: the controller's visited state,
then the teacher's next states in the fluid) and the network's free run from their first row
(``tie.mm_free_run``); hands on the gap: per window the mean root linear velocity (forward, sideways; root
frame) over the window, predicted against the teacher's, over the tie's spread of that velocity, squared and
averaged. The tie alone holds the root to what the poses give, and a stroke too small for the pace then
slows the root instead of growing the stroke (goldfish's and five_link's tied MMs swim at 0.63-0.85 of the
teacher's speed at the pace: docs/results/2026-12-24-tied-mm.md); with this term beside it, the pace has
to come from the stroke. Window means rather than steps, since a free run's phase drifts off the teacher's.
"""
from __future__ import annotations

import torch

from swimkit import layouts as L

from .tie import PoseToRoot


def pace_gap(f: PoseToRoot, layout: L.Layout, predicted: torch.Tensor, teacher: torch.Tensor) -> torch.Tensor:
    """((mean over the window of the predicted root linear velocity - the teacher's) / f's spread of it)²,
    averaged over the windows and both components: ``predicted`` (B, W, S) the free run's states after each
    step, ``teacher`` (B, W, S) the teacher's at the same steps (``layout``)."""
    if predicted.shape != teacher.shape:
        raise ValueError(f"pace gap: predicted windows {tuple(predicted.shape)} against the teacher's "
                         f"{tuple(teacher.shape)}")
    spread = f.out_std[: layout.size(L.ROOT_LINEAR_VELOCITY)]
    have = layout.get(predicted, L.ROOT_LINEAR_VELOCITY).mean(1)
    want = layout.get(teacher, L.ROOT_LINEAR_VELOCITY).mean(1).detach()
    return ((have - want) / spread).pow(2).mean()
