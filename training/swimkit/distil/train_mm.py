"""Training the motion-matching controller on a motion dataset and its periodic-autoencoder phases.

Takes ``MMConfig`` (dataset, ``train-phase`` run, run folder, sizes, schedule) and hands on a run folder
laid out like ``distil-dd``'s (``train_dd``): config.json, checkpoint.pt (atomic; ``--resume`` continues
exactly), train.csv, tb/ and model.pt (the model, its statistics, the start phase, the settings).

Data per frame t (``mm.trajectory_features``, ``phase.label_dataset``): state, past trajectory, the true
future trajectory, a designer trajectory (per window, the ``designer_path`` one with probability
``path_share``, else the ``designer_direction`` one), phase features and frequency; targets are the
state, phase features and frequency at t+1 and the future trajectory at t. Frames qualify when every
trajectory sample and both phase windows lie in their chain. Batches of ``batch`` windows of
``window`` consecutive frames are rolled out; the loss is the normalised MSE of next state, future
trajectory, next phase features and frequency, and (with the trajectory transform) of the transformed
designer trajectory against the true future one. AdamW, cosine schedule, gradient clipping, and the
direct-distillation controller's scheduled sampling: after the first frame each window feeds back its
own predicted state and phase instead of the recorded ones with probability p, ramped from 0 to
``rollout_prob`` over the first half of training. (Projecting the fed-back states onto the feasible
domain, as the runtime does, changed no measurement: docs/results/2026-12-13-motion-matching.md.)
The chains held out are ``train_dd.Windows``'s.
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

from swimkit.dataset import schema as DS
from swimkit.files import atomic_torch_save, atomic_write_bytes

from swimkit import layouts as L
from swimkit.body_mirror import observation_mirror
from swimkit.simulate.swimmer_config import load_swimmer

from . import mm as M
from .phase import label_dataset, load_phase_model
from .run_folder import RunFolder, require_positive
from .train_dd import Windows


@dataclass
class MMConfig:
    dataset: str
    phase: str                   # train-phase run folder (or its model.pt)
    out: str
    experts: int = 4
    hidden: int = 64
    gate_hidden: int = 32
    transform: int = 64          # trajectory transform width; 0: none
    window: int = 16
    batch: int = 32
    steps: int = 3000
    lr: float = 1e-3
    weight_decay: float = 1e-4
    rollout_prob: float = 0.5
    direction_speed: str = M.DIRECTION_SPEEDS[0]  # mm.trajectory_features: the pace of the designer_direction samples
    path_share: float = 0.75     # windows trained on designer_path (the rest on designer_direction)
    mirror_share: float = 0.0    # windows reflected left-right (``WindowMirror``); 0: none
    validation_frames: float = 0.05
    eval_every: int = 250
    seed: int = 0

    def check(self) -> None:
        require_positive(self, ("experts", "hidden", "gate_hidden", "window", "batch", "steps", "eval_every"))
        if self.transform < 0:
            raise ValueError(f"--transform: must be 0 (none) or a width, got {self.transform}")
        if self.direction_speed not in M.DIRECTION_SPEEDS:
            raise ValueError(f"--direction-speed: one of {M.DIRECTION_SPEEDS}, got {self.direction_speed!r}")
        if not 0 <= self.rollout_prob <= 1:
            raise ValueError(f"--rollout-prob: must be within [0, 1], got {self.rollout_prob}")
        if not 0 <= self.path_share <= 1:
            raise ValueError(f"--path-share: must be within [0, 1], got {self.path_share}")
        if not 0 <= self.mirror_share <= 1:
            raise ValueError(f"--mirror-share: must be within [0, 1], got {self.mirror_share}")


class WindowMirror:
    """The left-right reflection of a batch of windows (``MMData.batch``): the body state by
    ``body_mirror.observation_mirror`` (joints swapped with their images and negated, lateral velocities
    and the turn rate negated), every trajectory sample's y and vy negated, the phase features negated
    and the frequencies kept: under the reflection each learned channel's phase moves by half a cycle, at
    the same amplitude and frequency (measured: ``studies/distil/phase_mirror.py``)."""

    def __init__(self, spec: Any):
        index, scale, shift = observation_mirror(spec, L.body_state_layout(spec))
        self.index = torch.as_tensor(index)
        self.scale, self.shift = (torch.as_tensor(v, dtype=torch.float32) for v in (scale, shift))
        w = L.TRAJECTORY_SAMPLE
        flip = np.ones(w.total)
        for name in (L.SAMPLE_POSITION, L.SAMPLE_VELOCITY):
            flip[w[name].stop - 1] = -1.0          # each sample's y component
        self.flip = torch.as_tensor(flip, dtype=torch.float32)

    def trajectory(self, t: torch.Tensor) -> torch.Tensor:
        """(..., samples * 4) trajectories reflected."""
        shape = t.shape
        return (t.reshape(*shape[:-1], -1, self.flip.numel()) * self.flip).reshape(shape)

    def __call__(self, b: Dict[str, torch.Tensor]) -> Dict[str, torch.Tensor]:
        out = dict(b)
        out["state"] = self.shift + self.scale * b["state"][..., self.index]
        for k in ("past", "future", "designer"):
            out[k] = self.trajectory(b[k])
        out["features"] = -b["features"]
        return out


class MMData:
    """Every per-frame array of training, as tensors, and the window starts of both splits."""

    def __init__(self, ds: DS.Dataset, phase_model, window: int, validation: float, seed: int,
                 direction_speed: str = MMConfig.direction_speed, path_share: float = MMConfig.path_share,
                 mirror_share: float = MMConfig.mirror_share):
        self.path_share, self.mirror_share = path_share, mirror_share
        self.mirror = WindowMirror(load_swimmer(ds.manifest["settings"]["swimmer"])) if mirror_share > 0 else None
        self.joints = int(ds.manifest["schema"]["joints"])
        self.dt = float(ds.manifest["control_dt"])
        self.nominal_speed = max(float(ds.manifest["summary"]["speed_toward_target_m_s"]["mean"] or 0.0), 0.05)
        labels = label_dataset(phase_model, ds)
        traj = M.trajectory_features(ds, nominal_speed=self.nominal_speed, direction_speed=direction_speed)
        T = ds.num_frames
        chain = ds.frames[DS.CHAIN]
        ok = traj["valid"] & labels.valid
        ok[:-1] &= labels.valid[1:] & (chain[1:] == chain[:-1])
        ok[-1] = False
        self.ok = ok
        f32 = lambda a: torch.as_tensor(np.asarray(a, np.float32))  # noqa: E731
        self.state = f32(ds.frames[DS.STATE])
        self.past, self.future = f32(traj["past"]), f32(traj["future"])
        self.designers = torch.stack([f32(traj["designer_direction"]), f32(traj["designer_path"])])
        self.features, self.frequency = f32(labels.features), f32(labels.frequency)
        self.channels = labels.frequency.shape[1]
        split = Windows(ds, window, validation, seed)
        self.train_chains = split.train_chains     # closed_loop.tie fits on these
        # a window start t needs frames t .. t+window-1 to qualify (their targets at t+1 included)
        run = np.convolve(ok.astype(int), np.ones(window, int), "full")[window - 1: window - 1 + T]
        starts = np.nonzero(run == window)[0]
        in_val = np.zeros(T, bool)
        for c in split.val_chains:
            in_val[c] = True
        self.train_starts, self.val_starts = starts[~in_val[starts]], starts[in_val[starts]]
        if self.train_starts.size == 0 or self.val_starts.size == 0:
            raise DS.DatasetError(f"{ds.folder}: too few frames with a full trajectory and phase window for "
                                  f"windows of {window}; make a bigger dataset or pass a smaller --window")
        self.window = window
        idx = np.nonzero(ok)[0]
        d = np.asarray(self.designers[:, idx].reshape(-1, self.designers.shape[-1]))
        rep = lambda a: np.concatenate([np.asarray(a[idx])] * 2)  # noqa: E731
        x = np.concatenate([rep(self.state), rep(self.past), d, rep(self.features)], 1)
        self.stats = M.MMStats.from_arrays(x, np.asarray(self.state[idx + 1] - self.state[idx]),
                                           np.asarray(self.future[idx]), np.asarray(self.frequency[idx]))
        self.start_features, self.start_frequency = M.start_phase(ds.frames[DS.STATE], labels.features,
                                                                  labels.frequency, ok)

    def batch(self, rng: np.random.Generator, size: int, starts: Optional[np.ndarray] = None) -> Dict[str, torch.Tensor]:
        """Windows (B, window + 1, ...) of every array; ``designer`` is one designer kind per window
        (``designer_path`` with probability ``path_share``); a window is reflected (``WindowMirror``) with
        probability ``mirror_share``."""
        t0 = rng.choice(self.train_starts, size) if starts is None else starts
        idx = torch.as_tensor(t0[:, None] + np.arange(self.window + 1)[None])
        kind = torch.as_tensor((rng.random(len(t0)) < self.path_share).astype(np.int64))  # 1: designer_path
        b = {"state": self.state[idx], "past": self.past[idx], "future": self.future[idx],
             "designer": self.designers[kind[:, None], idx], "features": self.features[idx],
             "frequency": self.frequency[idx]}
        if self.mirror is None:
            return b
        flip = torch.as_tensor(rng.random(len(t0)) < self.mirror_share)
        mirrored = self.mirror(b)
        return {k: torch.where(flip.view(-1, *([1] * (v.dim() - 1))), mirrored[k], v) for k, v in b.items()}


def window_loss(model: M.MotionMatching, b: Dict[str, torch.Tensor], prob: float,
                gen: Optional[torch.Generator], targets: Optional[Dict[str, torch.Tensor]] = None
                ) -> Dict[str, torch.Tensor]:
    """Mean normalised MSE of every output over the windows' rollouts (module docstring). ``targets``
    (``state``, ``features``, ``frequency`` at rows 1..W, ``future`` at rows 0..W-1) replaces the
    window's own next rows as what each step is trained toward (closed-loop labels, ``closed_loop.mm_dagger``)."""
    B, W = b["state"].shape[0], b["state"].shape[1] - 1
    fstd = model.p_std
    tg = b if targets is None else targets
    s, ph, fr = b["state"][:, 0], b["features"][:, 0], b["frequency"][:, 0]
    terms = {"state": 0.0, "trajectory": 0.0, "phase": 0.0, "transform": 0.0}
    for t in range(W):
        if t > 0:
            if prob > 0:
                own = (torch.rand(B, 1, generator=gen) < prob).float()
                s = own * s + (1 - own) * b["state"][:, t]
                ph = own * ph + (1 - own) * b["features"][:, t]
                fr = own * fr + (1 - own) * b["frequency"][:, t]
            else:
                s, ph, fr = b["state"][:, t], b["features"][:, t], b["frequency"][:, t]
        out = model.step(s, b["past"][:, t], b["designer"][:, t], ph, fr)
        terms["state"] = terms["state"] + ((out["next_state"] - tg["state"][:, t + 1]) / model.d_std).pow(2).mean()
        terms["trajectory"] = terms["trajectory"] + ((out["trajectory"] - tg["future"][:, t]) / model.t_std).pow(2).mean()
        terms["phase"] = terms["phase"] + ((out["phase"] - tg["features"][:, t + 1]) / fstd).pow(2).mean() + \
            ((out["frequency"] - tg["frequency"][:, t + 1]) / model.f_std).pow(2).mean()
        if model.trajectory_transform is not None:
            terms["transform"] = terms["transform"] + ((out["desired"] - tg["future"][:, t]) / model.t_std).pow(2).mean()
        s, ph, fr = out["next_state"], out["phase"], out["frequency"]
    terms = {k: v / W for k, v in terms.items()}
    terms["total"] = sum(terms.values())
    return terms


@torch.no_grad()
def validation_errors(model: M.MotionMatching, data: MMData, windows: int = 64) -> Dict[str, float]:
    """Held-out windows: one-step (teacher-forced) and free-rollout (own state and phase fed back) RMS
    of the normalised next state, and the transform's and the raw designer trajectory's RMS error
    against the true future trajectory."""
    model.eval()
    rng = np.random.default_rng(0)
    starts = data.val_starts[np.linspace(0, data.val_starts.size - 1, min(windows, data.val_starts.size)).astype(int)]
    b = data.batch(rng, len(starts), starts)
    one, free = window_loss(model, b, 0.0, None), window_loss(model, b, 1.0, None)
    raw = float(((b["designer"][:, :-1] - b["future"][:, :-1]) / model.t_std).pow(2).mean())
    model.train()
    out = {"val_one_step_rms": float(one["state"]) ** 0.5, "val_rollout_rms": float(free["state"]) ** 0.5,
           "val_phase_rms": float(free["phase"]) ** 0.5, "val_designer_rms": raw ** 0.5}
    out["val_transform_rms"] = float(one["transform"]) ** 0.5 if model.trajectory_transform is not None else raw ** 0.5
    return out


def build_model(data: MMData, cfg: MMConfig) -> M.MotionMatching:
    return M.MotionMatching(data.joints, data.channels, data.stats, experts=cfg.experts, hidden=cfg.hidden,
                            gate_hidden=cfg.gate_hidden, transform=cfg.transform, dt=data.dt)


FIELDS = ["step", "loss", "rollout_prob", "lr", "val_one_step_rms", "val_rollout_rms", "val_phase_rms",
          "val_transform_rms", "val_designer_rms", "wall_s"]


def train(cfg: MMConfig, resume: bool = False, progress: bool = True, command: Optional[List[str]] = None,
          for_steps: Optional[int] = None, allow_incomplete: bool = False) -> Dict[str, Any]:
    """Train (or continue, with ``resume``) the run ``cfg.out``; ``for_steps`` stops early with a checkpoint.
    An incomplete dataset is refused unless ``allow_incomplete`` (recorded in config.json)."""
    from tqdm import tqdm
    cfg.check()
    torch.set_num_threads(1)
    manifest_sha = DS.file_sha256(Path(cfg.dataset) / DS.MANIFEST)
    ds = DS.load_dataset(cfg.dataset, allow_incomplete=allow_incomplete)   # refused: no run folder made
    run = RunFolder(cfg.out, dataclasses.asdict(cfg), FIELDS, resume, manifest_sha)
    data = MMData(ds, load_phase_model(cfg.phase), cfg.window, cfg.validation_frames, cfg.seed, cfg.direction_speed,
                  cfg.path_share, cfg.mirror_share)
    torch.manual_seed(cfg.seed)
    model = build_model(data, cfg)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, cfg.steps, eta_min=cfg.lr * 0.05)
    rng = np.random.default_rng(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    step, wall = run.restore(model, opt, sched, rng, gen)
    meta = {"config": dataclasses.asdict(cfg), "command": command or [], "swimmer": ds.manifest["schema"]["swimmer"],
            "dataset_manifest_sha256": manifest_sha, "dataset_frames": ds.num_frames,
            "allow_incomplete": allow_incomplete}
    atomic_write_bytes(run.out / "config.json", json.dumps(meta, indent=1).encode())
    run.open_logs(step)
    t0 = time.perf_counter() - wall
    acc, n_acc = 0.0, 0
    stop_at = cfg.steps if for_steps is None else min(cfg.steps, step + for_steps)
    for step in tqdm(range(step + 1, stop_at + 1), initial=step, total=cfg.steps, unit="step", desc=f"mm {meta['swimmer']}",
                     disable=not progress, file=sys.stderr):
        prob = cfg.rollout_prob * min(1.0, (step - 1) / max(1, cfg.steps // 2))
        loss = window_loss(model, data.batch(rng, cfg.batch), prob, gen)["total"]
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        sched.step()
        acc, n_acc = acc + float(loss.detach()), n_acc + 1
        if step % cfg.eval_every == 0 or step == stop_at:
            run.log({"step": step, "loss": acc / n_acc, "rollout_prob": prob, "lr": sched.get_last_lr()[0],
                     **validation_errors(model, data), "wall_s": time.perf_counter() - t0})
            acc, n_acc = 0.0, 0
            run.checkpoint(model, opt, sched, rng, gen, step, time.perf_counter() - t0)
    run.close()
    out = run.out
    wall = time.perf_counter() - t0
    if step < cfg.steps:
        return {"run": str(out), "steps": step, "of": cfg.steps, "wall_s": round(wall, 1), "partial": True}
    val = validation_errors(model, data)
    final = {"joints": data.joints, "channels": data.channels, "model_config": model.config(),
             "stats": data.stats.to_dict(), "state_dict": model.state_dict(), "swimmer": meta["swimmer"],
             "nominal_speed": data.nominal_speed, "start_features": data.start_features.tolist(),
             "start_frequency": data.start_frequency.tolist(), "wall_s": wall, **val}
    atomic_torch_save(final, out / "model.pt")
    return {"run": str(out), "steps": step, "wall_s": round(wall, 1), "swimmer": meta["swimmer"], **val}


def load_mm(path: str | Path) -> M.MotionMatching:
    """The trained model of a ``distil-mm`` run folder (its model.pt) or of a model.pt file; its
    ``start_recurrent`` attribute is the phase a new swimmer starts in."""
    path = Path(path)
    if path.is_dir():
        path = path / "model.pt"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no trained motion-matching model (run swimkit distil-mm)")
    d = torch.load(path, map_location="cpu", weights_only=False)
    m = M.MotionMatching(d["joints"], d["channels"], M.MMStats.from_dict(d["stats"]), **d["model_config"])
    m.load_state_dict(d["state_dict"])
    m.start_recurrent = M.recurrent_value(m.recurrent, np.asarray(d["start_features"]), np.asarray(d["start_frequency"]))
    m.nominal_speed = float(d["nominal_speed"])
    return m.eval()
