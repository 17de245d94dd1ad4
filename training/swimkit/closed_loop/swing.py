"""The limbs' swing as a closed-loop loss (``closed-loop-dd --swing-weight``): a controller's free-running
windows must swing each limb as far, within a stroke, as the teacher's recorded windows do.

Takes a batch of a ``DirectDistillation``'s free-running predicted states (``tie.free_run``) and a batch of
the dataset's recorded windows, with the limb joints (``evaluate.body.Body.limb_joints``: arms, legs, fins);
hands on the gap: per limb joint the log of its mean (over the batch) within-window spread of the angle,
predicted against recorded, squared and averaged over the limbs the teacher swings (recorded spread at least
``evaluate.model.LIMB_STILL_RAD``, the body card's still limb). The body card's ``limbs`` target holds the same
spread per scene; alien's closed-loop DDs halve it while the trunk's beat keeps the stroke's amplitude
(docs/results/2026-12-24-alien-dd-arm-swing.md). Matched over the batch rather than per window, since a
visited window's commands have no recorded twin.
"""
from __future__ import annotations

from typing import Sequence

import torch

from swimkit import layouts as L

SPREAD_FLOOR_RAD = 1e-3   # keeps the log finite for a limb the controller holds still


def limb_spread(layout: L.Layout, seq: torch.Tensor, limbs: Sequence[int], start: int) -> torch.Tensor:
    """Per limb joint, the mean over the batch of its angle's standard deviation over steps ``start``.. of
    ``seq`` (B, T, S; ``layout``)."""
    angles = layout.get(seq, L.JOINT_ANGLES)[:, start:, list(limbs)]
    return angles.std(1).mean(0)


def swing_gap(layout: L.Layout, predicted: torch.Tensor, recorded: torch.Tensor, limbs: Sequence[int],
              start: int, still_rad: float) -> torch.Tensor:
    """(log predicted spread - log recorded spread)², averaged over the limbs whose recorded spread is at
    least ``still_rad``; 0 (with a graph) for a body without such limbs."""
    if not limbs:
        return predicted.sum() * 0.0
    want = limb_spread(layout, recorded, limbs, start).detach()
    have = limb_spread(layout, predicted, limbs, start)
    keep = want >= still_rad
    if not bool(keep.any()):
        return predicted.sum() * 0.0
    return (torch.log(have[keep] + SPREAD_FLOOR_RAD) - torch.log(want[keep] + SPREAD_FLOOR_RAD)).pow(2).mean()
