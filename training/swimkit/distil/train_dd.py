"""Training the direct-distillation controller on a motion dataset (one readable file, CleanRL-style).

Takes ``DDConfig`` (dataset folder, run folder, sizes, schedule) and hands on a run folder:

    config.json        the configuration (and the command that made it)
    checkpoint.pt      model, optimiser, step and every RNG state (atomic): ``--resume`` continues exactly
    train.csv          step, loss, one-step and rollout validation errors, rollout probability, wall time
    tb/                the same scalars for TensorBoard
    model.pt           the final model with its normalisation statistics (input of ``export_dd``)

Training: windows of ``window`` consecutive frames of one dataset chain, batches of ``batch`` windows,
the control from ``direct.dataset_controls`` (with the desired speed for a speed-conditioned dataset);
the LSTM starts from zero memory and runs ``warmup`` frames teacher-forced without loss, then the loss
is the normalised MSE of the next state, back-propagated every ``tbptt`` frames (truncated BPTT: memory and
fed-back states are detached between chunks). Scheduled sampling keeps long rollouts stable: each frame,
each window feeds back its own previous prediction instead of the recorded state with probability p,
ramped from 0 to ``rollout_prob`` over the first half of training, so the loss covers the model's own
rollouts and gradients flow through them within a chunk. ``rollout_prob = 0`` is pure teacher forcing.
"""
from __future__ import annotations

import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np
import torch

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.files import atomic_torch_save, atomic_write_bytes

from .direct import DirectDistillation, NormStats, dataset_controls
from .run_folder import RunFolder, require_positive


@dataclass
class DDConfig:
    dataset: str
    out: str
    hidden: int = 64
    layers: int = 2
    encoder: int = 64
    window: int = 48
    warmup: int = 8
    tbptt: int = 32
    batch: int = 32
    steps: int = 8000            # optimiser steps (3,000 left goldfish's rollout error falling: docs/distillation.md)
    lr: float = 1e-3
    weight_decay: float = 1e-4
    rollout_prob: float = 0.5    # scheduled sampling: final probability of feeding back the own prediction
    root_weight: float = 5.0     # loss weight of the root's velocities (their errors integrate into the path)
    speed_weight: float = 0.0    # frames weighted by desired speed ** -speed_weight (a slow frame's errors are small)
    validation_frames: float = 0.05   # share of chains held out
    eval_every: int = 250
    seed: int = 0

    def check(self) -> None:
        require_positive(self, ("hidden", "layers", "encoder", "window", "tbptt", "batch", "steps", "eval_every"))
        if not 0 <= self.warmup < self.window:
            raise ValueError(f"--warmup: must be within [0, window), got {self.warmup}")
        if not 0 <= self.rollout_prob <= 1:
            raise ValueError(f"--rollout-prob: must be within [0, 1], got {self.rollout_prob}")
        if not self.root_weight > 0:
            raise ValueError(f"--root-weight: must be > 0, got {self.root_weight}")
        if not 0 <= self.speed_weight <= 4:
            raise ValueError(f"--speed-weight: must be within [0, 4], got {self.speed_weight}")


# Options added after runs were written: the value those runs trained with.
LEGACY_VALUES = {"root_weight": 1.0, "speed_weight": 0.0}


class Windows:
    """Consecutive (state, control, next state) windows of a dataset's chains, split train / validation."""

    def __init__(self, ds: DS.Dataset, window: int, validation: float, seed: int):
        controls = dataset_controls(ds)
        self.speed = ds.speed_range is not None
        self.states = torch.as_tensor(ds.frames[DS.STATE], dtype=torch.float32)
        self.controls = torch.as_tensor(controls, dtype=torch.float32)
        chains = [c for c in ds.chains() if c.size > window + 1]
        if not chains:
            raise DS.DatasetError(f"{ds.folder}: no chain longer than {window + 1} frames (the window); "
                                  f"make a bigger dataset or pass a smaller --window")
        order = np.random.default_rng(seed).permutation(len(chains))
        n_val = max(1, int(round(validation * len(chains)))) if len(chains) > 1 else 0
        self.val_chains = [chains[k] for k in order[:n_val]]
        self.train_chains = [chains[k] for k in order[n_val:]] or self.val_chains
        self.window = window
        self.starts = np.concatenate([c[: c.size - window - 1 + 1] for c in self.train_chains])
        pairs = np.concatenate([c[:-1] for c in self.train_chains])
        self.stats = NormStats.from_arrays(ds.frames[DS.STATE][pairs], controls[pairs],
                                           ds.frames[DS.STATE][pairs + 1])

    def batch(self, rng: np.random.Generator, size: int):
        idx = torch.as_tensor(rng.choice(self.starts, size)[:, None] + np.arange(self.window + 1)[None])
        return self.states[idx], self.controls[idx]


def loss_weights(model: DirectDistillation, root_weight: float) -> torch.Tensor:
    """Per state entry: ``root_weight`` on the root's linear and angular velocity, 1 elsewhere, scaled to
    mean 1 (so losses of different weightings stay comparable)."""
    w = torch.ones(model.state_layout.total)
    for name in (L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY):
        w[model.state_layout[name].slice] = root_weight
    return w / w.mean()


def frame_weights(model: DirectDistillation, controls: torch.Tensor, speed_weight: float) -> Optional[torch.Tensor]:
    """(B, W+1) weight of each frame of windows of ``controls``: its desired speed ** -``speed_weight``, scaled to
    mean 1 over the batch (None for 0: every frame alike). A slow frame's velocity errors are small in m/s, so
    under a plain MSE the slow requests are fitted least; this weighs errors relative to the request."""
    if speed_weight == 0:
        return None
    if L.DESIRED_SPEED not in model.control_layout:
        raise ValueError("--speed-weight: the dataset has no desired speed (not speed-conditioned)")
    v = controls[..., model.control_layout[L.DESIRED_SPEED].slice].squeeze(-1)
    w = v.clamp_min(1e-3).pow(-speed_weight)
    return w / w.mean()


def rollout_loss(model: DirectDistillation, states: torch.Tensor, controls: torch.Tensor, warmup: int,
                 prob: float, gen: Optional[torch.Generator], tbptt: int = 0, backward: bool = False,
                 weights: Optional[torch.Tensor] = None, frames: Optional[torch.Tensor] = None,
                 targets: Optional[torch.Tensor] = None) -> float:
    """Normalised next-state MSE over windows (B, W+1, S), entries weighted by ``weights`` (default
    equal) and frames by ``frames`` (B, W+1; ``frame_weights``); see the module docstring. The state
    after frame t is ``targets[:, t + 1]`` where given (closed-loop windows: the visited states are the
    inputs, an expert's labels the targets), else the recorded ``states[:, t + 1]``. With ``backward``
    the loss is back-propagated chunk by chunk; returns the mean loss."""
    B, W = states.shape[0], states.shape[1] - 1
    targets = states if targets is None else targets
    memory = model.zero_memory(B)
    pred = states[:, 0]
    total, count, chunk, chunk_n = 0.0, 0, 0.0, 0
    inv = 1.0 / model.d_std
    if weights is not None:
        inv = inv * weights.sqrt()
    for t in range(W):
        inp = states[:, t]
        if t > warmup and prob > 0:
            own = (torch.rand(B, 1, generator=gen) < prob).float()
            inp = own * pred + (1 - own) * inp
        pred, memory = model.step(inp, controls[:, t], memory)
        if t >= warmup:
            per = ((pred - targets[:, t + 1]) * inv).pow(2).mean(-1)
            err = (per * frames[:, t + 1]).mean() if frames is not None else per.mean()
            chunk = chunk + err
            chunk_n += 1
            if backward and (chunk_n == tbptt or t == W - 1):
                (chunk / (W - warmup)).backward()
                total += float(chunk.detach())
                count += chunk_n
                chunk, chunk_n = 0.0, 0
                memory = [(h.detach(), c.detach()) for h, c in memory]
                pred = pred.detach()
    if not backward:
        total, count = float(chunk), chunk_n
    return total / max(count, 1)


@torch.no_grad()
def validation_errors(model: DirectDistillation, win: Windows, frames: int = 240) -> Dict[str, float]:
    """One-step (teacher-forced) and open-loop rollout errors (normalised RMS) on held-out chains, the
    first ``frames`` frames of each (shorter chains: all of theirs), batched by length."""
    model.eval()
    n = min(frames, min(c.size for c in win.val_chains) - 1)
    idx = torch.as_tensor(np.stack([c[: n + 1] for c in win.val_chains]))
    s, u = win.states[idx], win.controls[idx]
    one = rollout_loss(model, s, u, warmup=0, prob=0.0, gen=None)
    free = rollout_loss(model, s, u, warmup=min(8, n - 1), prob=1.0, gen=None)
    model.train()
    return {"val_one_step_rms": float(np.sqrt(one)), "val_rollout_rms": float(np.sqrt(free))}


def train(cfg: DDConfig, resume: bool = False, progress: bool = True, command: Optional[List[str]] = None,
          for_steps: Optional[int] = None, restart_stale: bool = False, allow_incomplete: bool = False) -> Dict[str, Any]:
    """Train (or, with ``resume``, continue) the run ``cfg.out``. ``for_steps`` stops after that many
    steps of this call, with a checkpoint, as a time-boxed slice of a longer run (resume it later).
    A run made with other settings or another dataset is an error, or with ``restart_stale`` moved
    aside to ``<out>.stale-N`` and started over (what ``make distil-<swimmer>`` does after a new
    dataset). An incomplete dataset is refused unless ``allow_incomplete`` (recorded in config.json)."""
    from tqdm import tqdm

    cfg.check()
    torch.set_num_threads(1)
    out = Path(cfg.out)
    ds = DS.load_dataset(cfg.dataset, allow_incomplete=allow_incomplete)
    spec_joints = int(ds.manifest["schema"]["joints"])
    win = Windows(ds, cfg.window, cfg.validation_frames, cfg.seed)
    torch.manual_seed(cfg.seed)
    model = DirectDistillation(spec_joints, win.stats, cfg.hidden, cfg.layers, cfg.encoder, speed=win.speed)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, cfg.steps, eta_min=cfg.lr * 0.05)
    rng = np.random.default_rng(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    weights = loss_weights(model, cfg.root_weight)
    manifest_sha = DS.file_sha256(Path(cfg.dataset) / DS.MANIFEST)
    fields = ["step", "loss", "rollout_prob", "lr", "val_one_step_rms", "val_rollout_rms", "wall_s"]
    run = RunFolder(out, dataclasses.asdict(cfg), fields, resume, dataset_sha256=manifest_sha,
                    restart_stale=restart_stale, legacy=LEGACY_VALUES)
    step, wall = run.restore(model, opt, sched, rng, gen)
    meta = {"config": dataclasses.asdict(cfg), "command": command or [], "dataset_manifest_sha256":
            manifest_sha, "dataset_frames": ds.num_frames, "allow_incomplete": allow_incomplete,
            "swimmer": ds.manifest["schema"]["swimmer"]}
    atomic_write_bytes(out / "config.json", json.dumps(meta, indent=1).encode())
    run.open_logs(step)
    t0 = time.perf_counter() - wall
    loss_acc, n_acc = 0.0, 0
    stop_at = cfg.steps if for_steps is None else min(cfg.steps, step + for_steps)
    with tqdm(total=cfg.steps, initial=step, unit="step", desc=f"distil {meta['swimmer']}", disable=not progress,
              file=sys.stderr) as bar:
        while step < stop_at:
            prob = cfg.rollout_prob * min(1.0, step / max(1, cfg.steps // 2))
            s, u = win.batch(rng, cfg.batch)
            opt.zero_grad()
            loss = rollout_loss(model, s, u, cfg.warmup, prob, gen, cfg.tbptt, backward=True, weights=weights,
                                frames=frame_weights(model, u, cfg.speed_weight))
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
            sched.step()
            step += 1
            loss_acc += loss
            n_acc += 1
            bar.update(1)
            if step % cfg.eval_every == 0 or step == stop_at:
                row = {"step": step, "loss": loss_acc / n_acc, "rollout_prob": prob, "lr": sched.get_last_lr()[0],
                       **validation_errors(model, win), "wall_s": time.perf_counter() - t0}
                loss_acc, n_acc = 0.0, 0
                run.log(row)
                bar.set_postfix_str(f"loss {row['loss']:.4f} rollout {row['val_rollout_rms']:.3f}")
                run.checkpoint(model, opt, sched, rng, gen, step, time.perf_counter() - t0)
    run.close()
    wall = time.perf_counter() - t0
    if step < cfg.steps:
        return {"run": str(out), "steps": step, "of": cfg.steps, "wall_s": round(wall, 1), "partial": True}
    final = {"joints": spec_joints, "model_config": model.config(), "stats": win.stats.to_dict(),
             "state_dict": model.state_dict(), "swimmer": meta["swimmer"], "wall_s": wall,
             **validation_errors(model, win)}
    atomic_torch_save(final, out / "model.pt")
    return {"run": str(out), "steps": step, "wall_s": round(wall, 1), "swimmer": meta["swimmer"],
            "val_one_step_rms": final["val_one_step_rms"], "val_rollout_rms": final["val_rollout_rms"]}


def load_model(path: str | Path) -> DirectDistillation:
    """The trained model of a run folder (its model.pt) or of a model.pt file."""
    path = Path(path)
    if path.is_dir():
        path = path / "model.pt"
    d = torch.load(path, map_location="cpu", weights_only=False)
    m = DirectDistillation(d["joints"], NormStats.from_dict(d["stats"]), **d["model_config"])
    m.load_state_dict(d["state_dict"])
    return m.eval()
