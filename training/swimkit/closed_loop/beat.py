"""The stroke as a closed-loop loss (``closed-loop-mm --beat-weight``): a controller running free through a
visited window must beat its joints at least as the teacher's recorded windows do at the speed asked.

Takes the motion-matching network's free run from a batch of visited windows (``tie.mm_free_run``, the run
the tie and the pace already take), the windows' desired trajectories, and ``BeatTable``: the recorded
windows' beat against the speed their command asks, fitted once from the base run's training windows
(``fit_beat_table``). A window's beat is the mean over the joints of each joint angle's standard deviation
over the window's steps (``window_beat``); the table holds its median per quantile bin of the asked speed
and reads between bins linearly. Hands on the gap: per window, the log of the beat wanted
(the table's at the window's asked speed, over ``BEAT_SLACK``) above the log of the free run's, squared
where positive (a controller may beat harder than the median, never stiller), averaged over the windows
``pace.straight_windows`` judges whose wanted beat is at least ``BEAT_STILL_RAD``.

Why: with the pace beside the tie, five_link's MM reaches every speed asked straight ahead within 3.4 %,
and at half the pace it does so gliding, its tail held bent and its joints still (0.001 rad against the
shipped-file check's 0.1): the pace wins where the tie's map does not hold a held pose's coasting to zero
(docs/results/2026-12-24-mm-pace.md). The pace asks for a speed; this asks that the speed come from a stroke.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from swimkit import layouts as L

from .pace import straight_windows

BEAT_BINS = 8            # quantile bins of the asked speed in the table
BEAT_SLACK = 1.25        # the beat wanted: the table's median over this (a stroke this much stiller is free)
BEAT_STILL_RAD = 0.01    # windows whose wanted beat is below this are not judged (the recorded ones glide too)
BEAT_FLOOR_RAD = 1e-3    # keeps the log finite for a free run that holds its joints still
TABLE_WINDOWS = 8192     # recorded windows the table is fitted on
TABLE_BATCH = 512


def window_beat(layout: L.Layout, seq: torch.Tensor) -> torch.Tensor:
    """(B,) the mean over the joints of each joint angle's standard deviation over the steps of ``seq``
    (B, T, S; ``layout``)."""
    return layout.get(seq, L.JOINT_ANGLES).std(1).mean(-1)


@dataclass
class BeatTable:
    """The recorded windows' median beat (rad) at each bin's median asked speed (m/s), speeds increasing."""
    speed: torch.Tensor
    beat: torch.Tensor

    def __call__(self, asked: torch.Tensor) -> torch.Tensor:
        """(B,) the beat at asked speeds (B,): linear between bins, the end bins' beyond them."""
        s = asked.clamp(float(self.speed[0]), float(self.speed[-1]))
        hi = torch.searchsorted(self.speed, s.contiguous()).clamp(1, len(self.speed) - 1)
        lo = hi - 1
        span = (self.speed[hi] - self.speed[lo]).clamp_min(1e-9)
        w = ((s - self.speed[lo]) / span).clamp(0.0, 1.0)
        return self.beat[lo] * (1 - w) + self.beat[hi] * w


def fit_beat_table(data, layout: L.Layout, seed: int, windows: int = TABLE_WINDOWS) -> BeatTable:
    """``BeatTable`` of ``windows`` recorded training windows of ``data`` (``train_mm.MMData``; its own
    generator seeded with ``seed``, so the training's stream is untouched and a resumed run refits the same
    table), over the windows ``pace.straight_windows`` judges."""
    rng = np.random.default_rng(seed)
    speeds, beats = [], []
    with torch.no_grad():
        for _ in range(max(1, windows // TABLE_BATCH)):
            b = data.batch(rng, TABLE_BATCH)
            steps = b["state"][:, 1:]
            asked, keep = straight_windows(steps, b["designer"], "beat table")
            speeds.append(asked[keep])
            beats.append(window_beat(layout, steps)[keep])
    speed, beat = torch.cat(speeds), torch.cat(beats)
    if speed.numel() < BEAT_BINS:
        raise ValueError(f"--beat-weight: {speed.numel()} recorded windows ask a speed straight ahead, "
                         f"too few for a table of {BEAT_BINS} bins")
    order = torch.argsort(speed)
    bins = torch.tensor_split(order, BEAT_BINS)
    return BeatTable(torch.stack([speed[i].median() for i in bins]), torch.stack([beat[i].median() for i in bins]))


def beat_gap(table: BeatTable, layout: L.Layout, predicted: torch.Tensor, designer: torch.Tensor) -> torch.Tensor:
    """relu(log wanted beat - log ``window_beat`` of ``predicted`` (B, W, S; ``layout``))², the wanted beat
    ``table`` at the mean speed ``designer`` (B, W+1, ·) asks over ``BEAT_SLACK``, averaged over the judged
    windows (module docstring); 0 (with a graph) when none is."""
    asked, keep = straight_windows(predicted, designer, "beat gap")
    want = table(asked) / BEAT_SLACK
    keep = keep & (want >= BEAT_STILL_RAD)
    if not bool(keep.any()):
        return predicted.sum() * 0.0
    have = window_beat(layout, predicted)
    short = torch.log(want + BEAT_FLOOR_RAD) - torch.log(have + BEAT_FLOOR_RAD)
    return short.clamp_min(0.0)[keep].pow(2).mean()
