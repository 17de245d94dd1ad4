"""The tie between a swimmer's pose and its root's motion, fitted on its teacher's dataset, and a loss
that holds a controller's rolled-out windows to it (``closed-loop-dd`` / ``closed-loop-mm --tie-weight``).

Takes a motion dataset and hands on ``PoseToRoot`` f: the joint angles and velocities now and ``lags``
control steps back -> the root's step-consistent velocity (``layouts.ROOT_LINEAR_VELOCITY`` and
``ROOT_ANGULAR_VELOCITY`` of the contract state), a small MLP. On held-out chains of five_link's
game-rate dataset f explains 0.91 / 0.97 / 0.99 of the forward / sideways / turning velocity's variance
per frame, and the root it carries keeps the teacher's sideslip (1.2° against 1.23°;
docs/results/2026-12-24-root-from-pose.md). A controller whose root moves otherwise than f says its
body would (a body that beats one way and travels another) is what ``tie_loss`` penalises: the
controller runs on its own predictions through a window from a visited state, and the loss is the
normalised gap between its root velocity and f of its predicted poses, with f frozen, so the gradient
reaches both the root and the pose (``tie_loss`` for DD, ``mm_tie_gap`` for MM). f is fitted with a seeded generator, so a resumed run refits the same one.
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.dataset import schema as DS

ROOT_MOTION = (L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY)
DEFAULT_LAGS = (3, 6)
FIT_STEPS = 4000
FIT_BATCH = 1024


def pose_inputs(angles, velocities, lags: Sequence[int]):
    """(..., T, F) angles and velocities at t and t - lag on the time axis -2 (clamped at 0); numpy or torch."""
    T = angles.shape[-2]
    cat = torch.cat if isinstance(angles, torch.Tensor) else np.concatenate
    cols = []
    for lag in (0, *lags):
        idx = np.maximum(np.arange(T) - lag, 0)
        cols += [angles[..., idx, :], velocities[..., idx, :]]
    return cat(cols, -1)


class PoseToRoot(nn.Module):
    """f: pose features (``pose_inputs``) -> root velocity (forward, sideways, turning), normalised inside."""

    def __init__(self, n_in: int, lags: Sequence[int], stats: Sequence[np.ndarray], hidden: int = 128):
        super().__init__()
        self.lags = tuple(int(x) for x in lags)
        for name, a in zip(("in_mean", "in_std", "out_mean", "out_std"), stats):
            self.register_buffer(name, torch.tensor(np.asarray(a), dtype=torch.float32))
        self.net = nn.Sequential(nn.Linear(n_in, hidden), nn.ELU(), nn.Linear(hidden, hidden), nn.ELU(),
                                 nn.Linear(hidden, 3))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out_mean + self.out_std * self.net((x - self.in_mean) / self.in_std)

    def predict(self, x: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self(torch.as_tensor(x, dtype=torch.float32)).numpy().astype(np.float64)


def chain_arrays(ds: DS.Dataset, chains: Sequence[np.ndarray], layout: L.Layout, lags: Sequence[int]):
    """Per chain: (pose features (T, F), root velocity (T, 3)) from the dataset's contract states."""
    out = []
    for ix in chains:
        st = ds.frames[DS.STATE][ix].astype(np.float64)
        out.append((pose_inputs(layout.get(st, L.JOINT_ANGLES), layout.get(st, L.JOINT_VELOCITIES), lags),
                    np.concatenate([layout.get(st, k) for k in ROOT_MOTION], -1)))
    return out


def fit_pose_to_root(ds: DS.Dataset, layout: L.Layout, chains: Sequence[np.ndarray],
                     lags: Sequence[int] = DEFAULT_LAGS, steps: int = FIT_STEPS, seed: int = 0) -> PoseToRoot:
    """f fitted on ``chains`` of ``ds`` (Adam, ``steps`` batches of ``FIT_BATCH`` frames), frozen."""
    pairs = chain_arrays(ds, chains, layout, lags)
    X = np.concatenate([p[0] for p in pairs])
    Y = np.concatenate([p[1] for p in pairs])
    gen = torch.Generator().manual_seed(seed)
    with torch.random.fork_rng():
        torch.manual_seed(seed)
        f = PoseToRoot(X.shape[1], lags, (X.mean(0), X.std(0) + 1e-6, Y.mean(0), Y.std(0) + 1e-6))
    opt = torch.optim.Adam(f.parameters(), lr=1e-3)
    Xt, Yt = torch.as_tensor(X, dtype=torch.float32), torch.as_tensor(Y, dtype=torch.float32)
    for _ in range(steps):
        i = torch.randint(0, Xt.shape[0], (FIT_BATCH,), generator=gen)
        loss = ((f(Xt[i]) - Yt[i]) / f.out_std).pow(2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    f.eval()
    for p in f.parameters():
        p.requires_grad_(False)
    return f


def tie_gap(f: PoseToRoot, layout: L.Layout, seq: torch.Tensor, start: int) -> torch.Tensor:
    """Mean over steps ``start``.. of rolled-out states ``seq`` (B, T, S; ``layout``) of
    ((root velocity - f(poses)) / f's output spread)²."""
    if start >= seq.shape[1]:
        raise ValueError(f"tie loss: a window of {seq.shape[1]} steps leaves nothing past step {start} "
                         f"(the warmup and f's longest lag {max(f.lags, default=0)})")
    feats = pose_inputs(layout.get(seq, L.JOINT_ANGLES), layout.get(seq, L.JOINT_VELOCITIES), f.lags)
    root = torch.cat([layout.get(seq, k) for k in ROOT_MOTION], -1)
    return ((root[:, start:] - f(feats[:, start:])) / f.out_std).pow(2).mean()


def free_run(model: nn.Module, states: torch.Tensor, controls: torch.Tensor, warmup: int) -> torch.Tensor:
    """A ``DirectDistillation`` runs ``warmup`` steps on ``states`` (B, W+1, S), then on its own predictions
    under ``controls``: its predicted states (B, W, S), with their graph."""
    memory = model.zero_memory(states.shape[0])
    pred = states[:, 0]
    preds = []
    for t in range(states.shape[1] - 1):
        inp = states[:, t] if t <= warmup else pred
        pred, memory = model.step(inp, controls[:, t], memory)
        preds.append(pred)
    return torch.stack(preds, 1)


def tie_loss(model: nn.Module, f: PoseToRoot, states: torch.Tensor, controls: torch.Tensor, warmup: int,
             weight: float, backward: bool = False) -> float:
    """``tie_gap`` over ``free_run``'s steps past f's longest lag, times ``weight`` (back-propagated with
    ``backward``); returns the gap."""
    gap = tie_gap(f, model.state_layout, free_run(model, states, controls, warmup), warmup + max(f.lags, default=0))
    if backward:
        (weight * gap).backward()
    return float(gap.detach())


def mm_free_run(model: nn.Module, b: dict) -> torch.Tensor:
    """A ``MotionMatching`` network runs free from the first row of windows ``b`` (``train_mm.window_loss``'s
    inputs: its own state, phase and frequency fed back, the windows' past and designer trajectories as
    given): its predicted states (B, W, S), with their graph."""
    s, ph, fr = b["state"][:, 0], b["features"][:, 0], b["frequency"][:, 0]
    preds = []
    for t in range(b["state"].shape[1] - 1):
        out = model.step(s, b["past"][:, t], b["designer"][:, t], ph, fr)
        s, ph, fr = out["next_state"], out["phase"], out["frequency"]
        preds.append(s)
    return torch.stack(preds, 1)


def mm_tie_gap(model: nn.Module, f: PoseToRoot, b: dict, run: Optional[torch.Tensor] = None) -> torch.Tensor:
    """``tie_gap`` of ``mm_free_run`` on windows ``b`` (or of its result ``run``, taken already) past f's
    longest lag (the phase is explicit, so no warm-up)."""
    return tie_gap(f, model.state_layout, mm_free_run(model, b) if run is None else run, max(f.lags, default=0))
