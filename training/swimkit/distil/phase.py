"""The periodic autoencoder (DeepPhase, Starke et al. 2022): learned phases of a swimmer's gait.

Takes a motion dataset and hands on a run folder (``swimkit train-phase``):

    config.json         the configuration and the command
    train.csv           step, reconstruction loss (normalised MSE), validation loss, wall time
    model.pt            the trained ``PeriodicAutoencoder`` with its input normalisation
    phase_manifold.png  the learned phase channels over a held-out clip (``plot_manifold``)

Input of one frame (``phase_inputs``, the thesis' phase trajectory, 4n numbers a frame): joint angles,
joint velocities, and the translational velocity of every joint (each child link's frame origin)
relative to the root, in the root frame. A window of ``window`` frames centred on frame t is encoded
by 1D convolutions into C latent curves; per channel the FFT gives frequency f (power-weighted mean
of the non-zero bins), amplitude A (from the power) and offset b (the mean), and a learned linear
layer on the curve gives the phase shift. The decoder reconstructs the window from the sinusoids
``A sin(2π (f τ + ψ)) + b`` (τ: time from the window centre) by 1D convolutions. ψ is the phase at the
window's centre: it advances by f·dt a frame. Phase features: ``A (sin 2πψ, cos 2πψ)`` per channel
(``PhaseLabels``), the motion feature of the motion-matching controller (``swimkit.distil.mm``).
"""
from __future__ import annotations

import csv
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.files import atomic_torch_save, atomic_write_bytes, remove_stale_temporaries

from .run_folder import require_positive

PHASE_INPUT_SLICES = ("joint_angles", "joint_velocities", "joint_translational_velocities")


def phase_input_layout(joints: int) -> L.Layout:
    """One frame of the periodic autoencoder's input (4n numbers)."""
    return L.Layout.of((L.JOINT_ANGLES, joints), (L.JOINT_VELOCITIES, joints),
                       ("joint_translational_velocities", 2 * joints))


def phase_inputs(ds: DS.Dataset) -> np.ndarray:
    """(frames, 4n) phase input of every dataset frame (module docstring). Translational velocities are
    backward differences of the joints' root-frame positions within a chain (forward at a chain start)."""
    n = int(ds.manifest["schema"]["joints"])
    dt = float(ds.manifest["control_dt"])
    S = L.body_state_layout(n)
    st = ds.frames[DS.STATE]
    links = ds.frames[DS.LINKS].astype(np.float64)         # (T, n+1, 3): world x, y, angle
    root = ds.frames[DS.ROOT_POSE].astype(np.float64)
    h = DS.ROOT_POSE_LAYOUT.get(root, "heading")
    c, s = np.cos(h), np.sin(h)
    rel = links[:, 1:, :2] - links[:, :1, :2]             # joint positions relative to the root, world
    local = np.stack([c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1]], -1)
    vel = np.zeros_like(local)
    for idx in ds.chains():
        if idx.size < 2:
            continue
        d = np.diff(local[idx], axis=0) / dt
        vel[idx[1:]] = d
        vel[idx[0]] = d[0]
    return phase_input_layout(n).pack({L.JOINT_ANGLES: S.get(st, L.JOINT_ANGLES).astype(np.float64),
                                       L.JOINT_VELOCITIES: S.get(st, L.JOINT_VELOCITIES).astype(np.float64),
                                       "joint_translational_velocities": vel.reshape(len(st), 2 * n)}).astype(np.float32)


def centred_starts(ds: DS.Dataset, window: int) -> np.ndarray:
    """Frames t whose centred window [t - window//2, t + window//2] lies inside one chain."""
    half = window // 2
    return np.concatenate([c[half: c.size - half] for c in ds.chains() if c.size >= window] or [np.zeros(0, int)])


class PeriodicAutoencoder(nn.Module):
    """(B, D, W) windows -> reconstruction and per-channel (frequency, amplitude, offset, phase)."""

    def __init__(self, inputs: int, channels: int = 5, window: int = 61, hidden: int = 32, kernel: int = 9,
                 dt: float = 1.0 / 30.0, mean: Optional[np.ndarray] = None, std: Optional[np.ndarray] = None):
        super().__init__()
        if window % 2 == 0 or window < 5:
            raise ValueError(f"--window: must be odd and at least 5, got {window}")
        self.inputs, self.channels, self.window, self.hidden, self.kernel, self.dt = inputs, channels, window, hidden, kernel, dt
        pad = kernel // 2
        self.encoder = nn.Sequential(nn.Conv1d(inputs, hidden, kernel, padding=pad), nn.ELU(),
                                     nn.Conv1d(hidden, channels, kernel, padding=pad))
        self.phase_fc = nn.Parameter(torch.randn(channels, window, 2) / math.sqrt(window))
        self.phase_bias = nn.Parameter(torch.zeros(channels, 2))
        self.decoder = nn.Sequential(nn.Conv1d(channels, hidden, kernel, padding=pad), nn.ELU(),
                                     nn.Conv1d(hidden, inputs, kernel, padding=pad))
        f32 = lambda a, d: torch.as_tensor(np.asarray(a) if a is not None else d, dtype=torch.float32)  # noqa: E731
        self.register_buffer("mean", f32(mean, np.zeros(inputs)))
        self.register_buffer("std", f32(std, np.ones(inputs)))
        self.register_buffer("freqs", torch.fft.rfftfreq(window, dt)[1:].float())
        self.register_buffer("tau", (torch.arange(window) - window // 2).float() * dt)

    def normalise(self, x: torch.Tensor) -> torch.Tensor:
        """(B, W, D) raw -> (B, D, W) normalised."""
        return ((x - self.mean) / self.std).transpose(1, 2)

    def parameters_of(self, latent: torch.Tensor) -> Dict[str, torch.Tensor]:
        """Frequency (Hz), amplitude, offset and centre phase ψ (cycles, in (-0.5, 0.5]) per channel."""
        spec = torch.fft.rfft(latent, dim=2)
        power = spec[..., 1:].abs().pow(2)
        total = power.sum(2) + 1e-8
        freq = (power * self.freqs).sum(2) / total
        amp = 2.0 * torch.sqrt(total) / self.window
        offset = spec[..., 0].real / self.window
        xy = torch.einsum("bcw,cwk->bck", latent, self.phase_fc) + self.phase_bias
        psi = torch.atan2(xy[..., 1], xy[..., 0]) / (2 * math.pi)
        return {"frequency": freq, "amplitude": amp, "offset": offset, "phase": psi}

    def forward(self, x: torch.Tensor):
        """x: (B, W, D) raw windows -> (reconstruction (B, D, W) normalised, target, parameters)."""
        target = self.normalise(x)
        latent = self.encoder(target)
        p = self.parameters_of(latent)
        arg = 2 * math.pi * (p["frequency"].unsqueeze(2) * self.tau + p["phase"].unsqueeze(2))
        curves = p["amplitude"].unsqueeze(2) * torch.sin(arg) + p["offset"].unsqueeze(2)
        return self.decoder(curves), target, {**p, "latent": latent, "curves": curves}

    def config(self) -> Dict[str, Any]:
        return {"inputs": self.inputs, "channels": self.channels, "window": self.window, "hidden": self.hidden,
                "kernel": self.kernel, "dt": self.dt}


def phase_features(amplitude: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """A (sin 2πψ, cos 2πψ): (..., C) amplitude and phase -> (..., 2C), all sines then all cosines."""
    return np.concatenate([amplitude * np.sin(2 * np.pi * phase), amplitude * np.cos(2 * np.pi * phase)], -1)


@dataclass
class PhaseLabels:
    """Per dataset frame: phase (cycles), frequency (Hz), amplitude per channel, and ``valid`` (its centred
    window lies in one chain); other frames are zero."""
    phase: np.ndarray
    frequency: np.ndarray
    amplitude: np.ndarray
    valid: np.ndarray

    @property
    def features(self) -> np.ndarray:
        return phase_features(self.amplitude, self.phase).astype(np.float32)


@torch.no_grad()
def label_dataset(model: PeriodicAutoencoder, ds: DS.Dataset, inputs: Optional[np.ndarray] = None,
                  batch: int = 2048) -> PhaseLabels:
    """The encoder's phase parameters of every frame with a full centred window (batched)."""
    model.eval()
    x = torch.as_tensor(phase_inputs(ds) if inputs is None else inputs)
    frames, C, half = x.shape[0], model.channels, model.window // 2
    out = {k: np.zeros((frames, C), np.float32) for k in ("phase", "frequency", "amplitude")}
    starts = centred_starts(ds, model.window)
    offsets = torch.arange(-half, half + 1)
    for k in range(0, starts.size, batch):
        t = torch.as_tensor(starts[k: k + batch])
        p = model.parameters_of(model.encoder(model.normalise(x[t[:, None] + offsets])))
        for name in out:
            out[name][starts[k: k + batch]] = p[name].numpy()
    valid = np.zeros(frames, bool)
    valid[starts] = True
    return PhaseLabels(out["phase"], out["frequency"], out["amplitude"], valid)


@dataclass
class PhaseConfig:
    dataset: str
    out: str
    channels: int = 5
    window: int = 61
    hidden: int = 32
    kernel: int = 9
    batch: int = 64
    steps: int = 2000
    lr: float = 1e-3
    weight_decay: float = 1e-4
    eval_every: int = 250
    seed: int = 0

    def check(self) -> None:
        require_positive(self, ("channels", "hidden", "kernel", "batch", "steps", "eval_every"))


def train_phase(cfg: PhaseConfig, progress: bool = True, command: Optional[List[str]] = None,
                allow_incomplete: bool = False) -> Dict[str, Any]:
    """Train the periodic autoencoder on ``cfg.dataset``; writes the run folder (module docstring),
    starting over, and removes the temporary files killed writes of its model.pt and config.json left
    there. An incomplete dataset is refused unless ``allow_incomplete`` (recorded in config.json)."""
    from tqdm import tqdm
    cfg.check()
    torch.set_num_threads(1)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(out, ("model.pt", "config.json").__contains__)
    ds = DS.load_dataset(cfg.dataset, allow_incomplete=allow_incomplete)
    x = phase_inputs(ds)
    starts = centred_starts(ds, cfg.window)
    if starts.size < 2:
        raise DS.DatasetError(f"{cfg.dataset}: no chain of at least {cfg.window} frames (the --window)")
    rng = np.random.default_rng(cfg.seed)
    rng.shuffle(starts)
    n_val = max(1, starts.size // 20)
    val, tr = np.sort(starts[:n_val]), starts[n_val:]
    std = x.std(0)
    std = np.maximum(std, 0.05 * float(std.mean()) + 1e-6)
    torch.manual_seed(cfg.seed)
    model = PeriodicAutoencoder(x.shape[1], cfg.channels, cfg.window, cfg.hidden, cfg.kernel,
                                float(ds.manifest["control_dt"]), x.mean(0), std)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, cfg.steps, eta_min=cfg.lr * 0.05)
    xt = torch.as_tensor(x)
    half = cfg.window // 2
    offsets = torch.arange(-half, half + 1)
    val_idx = torch.as_tensor(val[np.linspace(0, val.size - 1, min(val.size, 512)).astype(int)])
    meta = {"config": dataclasses.asdict(cfg), "command": command or [], "swimmer": ds.manifest["schema"]["swimmer"],
            "dataset_manifest_sha256": DS.file_sha256(Path(cfg.dataset) / DS.MANIFEST),
            "allow_incomplete": allow_incomplete}
    atomic_write_bytes(out / "config.json", json.dumps(meta, indent=1).encode())
    fields = ["step", "loss", "val_loss", "wall_s"]
    (out / "train.csv").write_text(",".join(fields) + "\n")
    t0, acc, n_acc = time.perf_counter(), 0.0, 0
    for step in tqdm(range(1, cfg.steps + 1), desc=f"phase {meta['swimmer']}", disable=not progress, file=sys.stderr):
        t = torch.as_tensor(rng.choice(tr, cfg.batch))
        rec, target, _ = model(xt[t[:, None] + offsets])
        loss = (rec - target).pow(2).mean()
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        sched.step()
        acc, n_acc = acc + float(loss.detach()), n_acc + 1
        if step % cfg.eval_every == 0 or step == cfg.steps:
            with torch.no_grad():
                rec, target, _ = model(xt[val_idx[:, None] + offsets])
                v = float((rec - target).pow(2).mean())
            with (out / "train.csv").open("a") as f:
                csv.writer(f).writerow([step, f"{acc / n_acc:.6g}", f"{v:.6g}", f"{time.perf_counter() - t0:.1f}"])
            acc, n_acc = 0.0, 0
    wall = time.perf_counter() - t0
    atomic_torch_save({"model_config": model.config(), "state_dict": model.state_dict(), "swimmer": meta["swimmer"],
                       "val_loss": v, "wall_s": wall}, out / "model.pt")
    clip = next((c for c in ds.chains() if c.size >= 10 * 30 + cfg.window), max(ds.chains(), key=len))
    plot_manifold(model, ds, clip[: 10 * 30 + cfg.window], str(out / "phase_manifold.png"), x)
    return {"run": str(out), "steps": cfg.steps, "val_loss": v, "wall_s": round(wall, 1), "swimmer": meta["swimmer"]}


def load_phase_model(path: str | Path) -> PeriodicAutoencoder:
    """The trained autoencoder of a ``train-phase`` run folder (its model.pt) or of a model.pt file."""
    path = Path(path)
    if path.is_dir():
        path = path / "model.pt"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no trained periodic autoencoder (run swimkit train-phase)")
    d = torch.load(path, map_location="cpu", weights_only=False)
    m = PeriodicAutoencoder(**d["model_config"])
    m.load_state_dict(d["state_dict"])
    return m.eval()


@torch.no_grad()
def plot_manifold(model: PeriodicAutoencoder, ds: DS.Dataset, clip: np.ndarray, png: str,
                  inputs: Optional[np.ndarray] = None) -> None:
    """Per channel over one clip (consecutive frames of a chain): the latent curve at each window's
    centre beside its fitted sinusoid, the phase ψ (sawtooth, shaded by amplitude), and the manifold
    A (sin 2πψ, cos 2πψ)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    x = torch.as_tensor(phase_inputs(ds) if inputs is None else inputs)
    half = model.window // 2
    t = torch.as_tensor(clip[half: clip.size - half])
    _, _, p = model(x[t[:, None] + torch.arange(-half, half + 1)])
    secs = np.arange(t.numel()) * model.dt
    C = model.channels
    fig, axes = plt.subplots(C, 3, figsize=(13, 1.9 * C + 0.6), squeeze=False,
                             gridspec_kw={"width_ratios": [3, 3, 1.2]})
    for c in range(C):
        amp, psi = p["amplitude"][:, c].numpy(), p["phase"][:, c].numpy()
        axes[c, 0].plot(secs, p["latent"][:, c, half].numpy(), lw=1.0, label="latent")
        axes[c, 0].plot(secs, p["curves"][:, c, half].numpy(), lw=1.0, ls="--", label="sinusoid")
        axes[c, 0].set_ylabel(f"ch {c}\n{np.median(p['frequency'][:, c].numpy()):.2f} Hz", fontsize=8)
        axes[c, 1].scatter(secs, np.mod(psi, 1.0), c=amp, s=3, cmap="viridis", vmin=0)
        axes[c, 1].set_ylim(0, 1)
        f = phase_features(amp[:, None], psi[:, None])
        axes[c, 2].plot(f[:, 0], f[:, 1], lw=0.6)
        axes[c, 2].set_aspect("equal")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[0, 0].set_title("latent curve at the window centre", fontsize=9)
    axes[0, 1].set_title("phase ψ (cycles), colour = amplitude", fontsize=9)
    axes[0, 2].set_title("A (sin 2πψ, cos 2πψ)", fontsize=9)
    axes[-1, 0].set_xlabel("s")
    axes[-1, 1].set_xlabel("s")
    fig.suptitle(f"{ds.manifest['schema']['swimmer']}: periodic autoencoder phase manifold", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)
