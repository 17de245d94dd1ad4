"""The pace as a closed-loop loss (``closed-loop-mm --pace-weight``): a controller running free through a
visited window must travel at the speed the window's command asks.

Takes the network's free run from a batch of visited windows (``tie.mm_free_run``, the run the tie already
takes) and the windows' desired trajectories (the command as the runtime built it: the straight line of the
desired velocity, ``mm_dagger.visited_mm_controls``); hands on the gap: per window the mean speed of the
root (the norm of its linear velocity) over the window against the mean speed asked, over the tie's spread
of the forward velocity, squared and averaged over the windows whose command lies within
``PACE_HEADING_RAD`` of the root's heading throughout (a swimmer turning toward its command slows, as the
teacher does). The tie alone holds the root to what the poses give, and a stroke too small for the pace
then slows the root instead of growing the stroke: goldfish's and five_link's tied MMs swim at 0.63-0.86
of the teacher's speed at the pace (docs/results/2026-12-24-tied-mm.md). Holding the free run instead to
the teacher's mean velocity over its windows from the same visited state was tried first and kept the
controller's own speed, whatever was asked, since over half a second the fluid's inertia decides it
(five_link: 0.30-0.33 m/s at every request from 0.13 to 0.33; docs/results/2026-12-24-mm-pace.md).
"""
from __future__ import annotations

import math

import torch

from swimkit import layouts as L

from .tie import PoseToRoot

PACE_HEADING_RAD = math.radians(30.0)   # a window is judged when its command stays this close to the heading


def asked_velocity(designer: torch.Tensor) -> torch.Tensor:
    """(B, T, 2) the desired velocity, root frame, of the first sample of desired trajectories
    ``designer`` (B, T, samples x ``TRAJECTORY_SAMPLE``)."""
    first = designer[..., : L.TRAJECTORY_SAMPLE.total]
    return L.TRAJECTORY_SAMPLE.get(first, L.SAMPLE_VELOCITY)


def straight_windows(predicted: torch.Tensor, designer: torch.Tensor, term: str) -> tuple[torch.Tensor, torch.Tensor]:
    """(mean speed asked (B,), judged (B,) bool) for predicted steps ``predicted`` (B, W, ·) run under
    desired trajectories ``designer`` (B, W+1, ·: one more row, the window's last): judged where the
    command stays within ``PACE_HEADING_RAD`` of the heading throughout and asks a speed (the pace's
    windows, and the stroke's: ``beat.py``). A shape mismatch raises, naming ``term``."""
    W = predicted.shape[1]
    if designer.shape[:2] != (predicted.shape[0], W + 1):
        raise ValueError(f"{term}: {tuple(predicted.shape[:2])} predicted steps against desired trajectories "
                         f"{tuple(designer.shape[:2])} (one more row: the window's last)")
    want_v = asked_velocity(designer[:, :W])
    asked = want_v.norm(dim=-1)
    off = torch.atan2(want_v[..., 1], want_v[..., 0]).abs()
    keep = ((off <= PACE_HEADING_RAD) | (asked <= 1e-6)).all(1) & (asked.mean(1) > 1e-6)
    return asked.mean(1), keep


def pace_gap(f: PoseToRoot, layout: L.Layout, predicted: torch.Tensor, designer: torch.Tensor) -> torch.Tensor:
    """((mean speed of ``predicted`` (B, W, S; ``layout``) - mean speed asked by ``designer`` (B, W+1, ·),
    the desired trajectories the steps were run under) / f's forward spread)², averaged over the windows
    ``straight_windows`` judges; 0 (with a graph) when none is."""
    asked, keep = straight_windows(predicted, designer, "pace gap")
    if not bool(keep.any()):
        return predicted.sum() * 0.0
    have = layout.get(predicted, L.ROOT_LINEAR_VELOCITY).norm(dim=-1).mean(1)
    return ((have - asked) / f.out_std[0])[keep].pow(2).mean()
