"""The motion-matching controller (thesis §3.2.3, Fig 3.2; Zhang et al. 2018 with DeepPhase features).

Takes a motion dataset, its periodic-autoencoder labels (``swimkit.distil.phase``) and hands on:

``trajectory_features``  per frame: the past trajectory, the true future trajectory, and the two
                         *designer* trajectories a runtime would ask for there (``designer_direction``:
                         the straight line of the goal direction at the nominal speed, what
                         ``set_direction`` gives; ``designer_path``: the future root path resampled at
                         its own constant speed, what ``set_path`` along that path gives); all samples
                         ``TRAJECTORY_SAMPLE`` (x, y, vx, vy) in the frame's root frame.
``MotionMatching``       the network, contract kind ``motion_matching``:

    desired*  = desired + transform(desired, phase)          trajectory transform (optional, FC)
    alpha     = softmax(gate(phase features))                K blend weights
    h         = ELU(Σ_k alpha_k (W1_k x + b1_k)), ...        expert layers, outputs blended
    outputs   = next state (as a normalised change), future trajectory, next phase features and
                frequency; x = normalised (state, past trajectory, desired*, phase features)

The phase state (``layouts.phase_recurrent_layout``: A sin 2πψ, A cos 2πψ, frequency per channel)
travels in ``recurrent_in``/``recurrent_out``: the graph advances it by rotating the current features
by 2π f dt with the predicted frequency and averaging with its own prediction of the next features
(DeepPhase's update), so the runtime never re-runs the encoder. Normalisation is folded in.
``export_mm`` writes the contract file with its feasible-domain sidecar from the dataset's states.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Sequence, Tuple

import numpy as np
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.layouts import Layout

PAST_TIMES = tuple(-k / 6.0 for k in range(6, 0, -1))   # s, oldest first
FUTURE_TIMES = tuple(k / 6.0 for k in range(1, 7))       # s
PHASE_BLEND = 0.5   # weight of the integrated (rotated) phase against the predicted one
OUT_STATE, OUT_TRAJECTORY = "state", "trajectory"   # the output layout's slices before the phase


def _frames(times: Sequence[float], dt: float) -> np.ndarray:
    return np.array([int(round(t / dt)) for t in times])


DIRECTION_SPEEDS = ("episode", "nominal")  # the first is the default: docs/motion_matching.md


def trajectory_features(ds: DS.Dataset, past_times: Sequence[float] = PAST_TIMES,
                        future_times: Sequence[float] = FUTURE_TIMES, nominal_speed: float = 0.3,
                        direction_speed: str = DIRECTION_SPEEDS[0]) -> Dict[str, np.ndarray]:
    """Per frame (module docstring): ``past``, ``future``, ``designer_direction``, ``designer_path``
    (frames, 4 × samples each) and ``valid`` (every sample lies in the frame's chain).
    ``direction_speed``: the speed of ``designer_direction``, ``nominal_speed`` everywhere or, with
    "episode", the mean root speed the swimmer swam over the frame's episode (so a dataset of several
    paces pairs a faster straight line with a faster episode)."""
    if direction_speed not in DIRECTION_SPEEDS:
        raise ValueError(f"direction_speed: one of {DIRECTION_SPEEDS}, got {direction_speed!r}")
    dt = float(ds.manifest["control_dt"])
    n = int(ds.manifest["schema"]["joints"])
    S, P = L.body_state_layout(n), DS.ROOT_POSE_LAYOUT
    pose = ds.frames[DS.ROOT_POSE].astype(np.float64)
    xy = np.concatenate([P.get(pose, "x"), P.get(pose, "y")], 1)
    h = P.get(pose, "heading")[:, 0]
    v = S.get(ds.frames[DS.STATE], L.ROOT_LINEAR_VELOCITY).astype(np.float64)
    c, s = np.cos(h), np.sin(h)
    vw = np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], 1)   # world velocity
    T = xy.shape[0]
    chain = ds.frames[DS.CHAIN]
    pk, fk = _frames(past_times, dt), _frames(future_times, dt)
    reach = int(max(fk.max(), 1))
    lo, hi = int(min(pk.min(), 0)), reach
    t = np.arange(T)
    valid = np.ones(T, bool)
    for k in (lo, hi):
        j = np.clip(t + k, 0, T - 1)
        valid &= (t + k >= 0) & (t + k < T) & (chain[j] == chain)

    def local(offsets: np.ndarray) -> np.ndarray:   # (T, len, 4) samples at t + offsets, root frame of t
        j = np.clip(t[:, None] + offsets[None], 0, T - 1)
        d = xy[j] - xy[:, None]
        w = vw[j]
        rot = lambda a: np.stack([c[:, None] * a[..., 0] + s[:, None] * a[..., 1],          # noqa: E731
                                  -s[:, None] * a[..., 0] + c[:, None] * a[..., 1]], -1)
        return np.concatenate([rot(d), rot(w)], -1)

    past, future = local(pk), local(fk)
    tau = np.asarray(future_times)
    goal = ds.frames[DS.TARGET].astype(np.float64)
    pace = np.full(T, nominal_speed)
    if direction_speed == "episode":
        _, ep = np.unique(ds.frames[DS.EPISODE], return_inverse=True)
        pace = (np.bincount(ep, np.linalg.norm(vw, axis=1)) / np.bincount(ep))[ep]
    direction = np.concatenate([pace[:, None, None] * tau[None, :, None] * goal[:, None],
                                np.repeat(pace[:, None, None] * goal[:, None], len(tau), 1)], -1)
    # designer path: the dense future path, resampled at its mean speed over the horizon
    dense = local(np.arange(1, reach + 1))[..., :2]
    poly = np.concatenate([np.zeros((T, 1, 2)), dense], 1)                  # (T, reach+1, 2)
    seg = np.linalg.norm(np.diff(poly, axis=1), axis=2)
    arc = np.concatenate([np.zeros((T, 1)), np.cumsum(seg, 1)], 1)
    speed = arc[:, -1] / (reach * dt)
    path = np.zeros_like(future)
    for k, tk in enumerate(tau):
        target = speed * tk
        idx = np.clip((arc < target[:, None]).sum(1), 1, reach)          # segment end index
        a0, a1 = arc[t, idx - 1], arc[t, idx]
        u = np.clip((target - a0) / np.maximum(a1 - a0, 1e-9), 0, 1)[:, None]
        p0, p1 = poly[t, idx - 1], poly[t, idx]
        tangent = (p1 - p0) / np.maximum(np.linalg.norm(p1 - p0, axis=1, keepdims=True), 1e-9)
        path[:, k, :2] = p0 + u * (p1 - p0)
        path[:, k, 2:] = tangent * speed[:, None]
    flat = lambda a: a.reshape(T, -1).astype(np.float32)  # noqa: E731
    return {"past": flat(past), "future": flat(future), "designer_direction": flat(direction),
            "designer_path": flat(path), "valid": valid}


@dataclass
class MMStats:
    """Means and standard deviations (floored) the network normalises with: the inputs (state, past
    trajectory, desired trajectory, phase features), the state's one-step change, the future
    trajectory and the frequencies."""
    x_mean: np.ndarray
    x_std: np.ndarray
    delta_mean: np.ndarray
    delta_std: np.ndarray
    traj_mean: np.ndarray
    traj_std: np.ndarray
    freq_mean: np.ndarray
    freq_std: np.ndarray

    @staticmethod
    def floor(std: np.ndarray) -> np.ndarray:
        return np.maximum(std, 0.05 * float(std.mean()) + 1e-6)

    @staticmethod
    def from_arrays(x: np.ndarray, delta: np.ndarray, traj: np.ndarray, freq: np.ndarray) -> "MMStats":
        f = MMStats.floor
        a = [np.asarray(v, np.float64) for v in (x, delta, traj, freq)]
        return MMStats(a[0].mean(0), f(a[0].std(0)), a[1].mean(0), f(a[1].std(0)), a[2].mean(0), f(a[2].std(0)),
                       a[3].mean(0), f(a[3].std(0)))

    def to_dict(self) -> Dict[str, list]:
        return {k: np.asarray(v).tolist() for k, v in self.__dict__.items()}

    @staticmethod
    def from_dict(d: Dict[str, list]) -> "MMStats":
        return MMStats(**{k: np.asarray(v, np.float64) for k, v in d.items()})


class MotionMatching(nn.Module):
    """(state, control, recurrent) -> (next_state, recurrent, future_trajectory); module docstring."""

    def __init__(self, joints: int, channels: int, stats: MMStats, past: int = len(PAST_TIMES),
                 future: int = len(FUTURE_TIMES), experts: int = 4, hidden: int = 64, gate_hidden: int = 32,
                 transform: int = 64, dt: float = 1.0 / 30.0):
        super().__init__()
        self.state_layout = L.controller_state_layout(L.KIND_MOTION_MATCHING, joints)
        self.control_layout = L.controller_control_layout(L.KIND_MOTION_MATCHING, past_samples=past,
                                                          future_samples=future)
        self.recurrent = L.phase_recurrent_layout(channels)
        self.output = Layout.of((OUT_STATE, self.state_layout.total), (OUT_TRAJECTORY, L.TRAJECTORY_SAMPLE.total * future),
                                (L.PHASE_SIN, channels), (L.PHASE_COS, channels), (L.PHASE_FREQUENCY, channels))
        self.joints, self.channels, self.past, self.future = joints, channels, past, future
        self.experts, self.hidden, self.gate_hidden, self.transform_width, self.dt = experts, hidden, gate_hidden, transform, dt
        tw = self.control_layout.size(L.DESIRED_TRAJECTORY)
        din = self.state_layout.total + self.control_layout.total + 2 * channels
        f32 = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32)  # noqa: E731
        self.register_buffer("x_mean", f32(stats.x_mean))
        self.register_buffer("x_inv", 1.0 / f32(stats.x_std))
        self.register_buffer("d_mean", f32(stats.delta_mean))
        self.register_buffer("d_std", f32(stats.delta_std))
        self.register_buffer("t_mean", f32(stats.traj_mean))
        self.register_buffer("t_std", f32(stats.traj_std))
        self.register_buffer("f_mean", f32(stats.freq_mean))
        self.register_buffer("f_std", f32(stats.freq_std))
        self.register_buffer("p_std", f32(stats.x_std[-2 * channels:]))   # phase features' spread (loss)
        self.gate = nn.Sequential(nn.Linear(2 * channels, gate_hidden), nn.ELU(), nn.Linear(gate_hidden, experts))
        self.l1 = nn.Linear(din, experts * hidden)
        self.l2 = nn.Linear(hidden, experts * hidden)
        self.l3 = nn.Linear(hidden, experts * self.output.total)
        self.trajectory_transform = (nn.Sequential(nn.Linear(tw + 2 * channels, transform), nn.ELU(),
                                                   nn.Linear(transform, transform), nn.ELU(), nn.Linear(transform, tw))
                                     if transform > 0 else None)
        with torch.no_grad():   # start as "state unchanged + mean change", "desired passes through"
            self.l3.weight.mul_(0.1)
            self.l3.bias.zero_()
            if self.trajectory_transform is not None:
                self.trajectory_transform[-1].weight.mul_(0.1)
                self.trajectory_transform[-1].bias.zero_()

    def _blend(self, y: torch.Tensor, alpha: torch.Tensor, width: int) -> torch.Tensor:
        """Σ_k alpha_k y_k of a layer's K stacked outputs: equal to blending the experts' weights."""
        return (y.reshape(-1, self.experts, width) * alpha.unsqueeze(2)).sum(1)

    def transformed(self, desired: torch.Tensor, phase: torch.Tensor) -> torch.Tensor:
        """The trajectory transform: the designer trajectory moved toward one the data supports."""
        if self.trajectory_transform is None:
            return desired
        z = (desired - self.t_mean) / self.t_std
        return desired + self.t_std * self.trajectory_transform(torch.cat([z, phase], 1))

    def step(self, state, past, desired, phase, freq) -> Dict[str, torch.Tensor]:
        """One control step on raw tensors; phase = (A sin, A cos) features (B, 2C), freq (B, C)."""
        R, O = self.recurrent, self.output
        desired = self.transformed(desired, phase)
        x = (torch.cat([state, past, desired, phase], 1) - self.x_mean) * self.x_inv
        alpha = torch.softmax(self.gate(phase), dim=1)
        h = nn.functional.elu(self._blend(self.l1(x), alpha, self.hidden))
        h = nn.functional.elu(self._blend(self.l2(h), alpha, self.hidden))
        y = self._blend(self.l3(h), alpha, O.total)
        C = self.channels
        nxt = state + self.d_mean + self.d_std * O.get(y, OUT_STATE)
        traj = self.t_mean + self.t_std * O.get(y, OUT_TRAJECTORY)
        f = self.f_mean + self.f_std * O.get(y, L.PHASE_FREQUENCY)
        sin, cos = phase[:, :C], phase[:, C:]
        a = 2 * math.pi * self.dt * f
        ca, sa = torch.cos(a), torch.sin(a)
        w = PHASE_BLEND
        new_sin = w * (sin * ca + cos * sa) + (1 - w) * O.get(y, L.PHASE_SIN)
        new_cos = w * (cos * ca - sin * sa) + (1 - w) * O.get(y, L.PHASE_COS)
        return {"next_state": nxt, "trajectory": traj, "phase": torch.cat([new_sin, new_cos], 1), "frequency": f,
                "desired": desired, "alpha": alpha}

    def forward(self, state, control, recurrent):
        R, Cl = self.recurrent, self.control_layout
        phase = torch.cat([R.get(recurrent, L.PHASE_SIN), R.get(recurrent, L.PHASE_COS)], 1)
        out = self.step(state, Cl.get(control, L.PAST_TRAJECTORY), Cl.get(control, L.DESIRED_TRAJECTORY), phase,
                        R.get(recurrent, L.PHASE_FREQUENCY))
        C = self.channels
        rec = R.pack({L.PHASE_SIN: out["phase"][:, :C], L.PHASE_COS: out["phase"][:, C:],
                      L.PHASE_FREQUENCY: out["frequency"]})
        return out["next_state"], rec, out["trajectory"]

    def config(self) -> Dict[str, Any]:
        return {"past": self.past, "future": self.future, "experts": self.experts, "hidden": self.hidden,
                "gate_hidden": self.gate_hidden, "transform": self.transform_width, "dt": self.dt}


def recurrent_value(layout: Layout, features: np.ndarray, frequency: np.ndarray) -> np.ndarray:
    """The recurrent vector of phase features (2C: sines then cosines) and frequencies (C)."""
    C = frequency.shape[-1]
    return layout.pack({L.PHASE_SIN: features[..., :C], L.PHASE_COS: features[..., C:], L.PHASE_FREQUENCY: frequency})


def export_mm(model: MotionMatching, spec: Any, states: np.ndarray, recurrent_init: np.ndarray, path: str,
              nominal_speed: float, control_rate_hz: float, past_times: Sequence[float] = PAST_TIMES,
              future_times: Sequence[float] = FUTURE_TIMES, profile: str = "barracuda", seed: int = 0) -> str:
    """Write ``model`` for swimmer ``spec`` as a contract ``motion_matching`` controller at ``path``, with
    a feasible-domain sidecar from ``states`` and ``recurrent_init`` as the phase a new swimmer starts in."""
    from swimkit.export import contract as C
    from swimkit.export.writer import export_controller
    meta = C.metadata_for(C.KIND_MOTION_MATCHING, C.geometry_from_spec(spec), model.state_layout,
                          model.control_layout, model.recurrent, control_rate_hz=control_rate_hz,
                          past_times=past_times, future_times=future_times, nominal_speed=nominal_speed,
                          recurrent_init=np.asarray(recurrent_init, np.float64))
    return export_controller(model, path, meta, mm_domain(states, seed), profile=profile)


def mm_domain(states: np.ndarray, seed: int = 0):
    """The feasible domain a motion-matching export ships (2,048 points, as direct distillation's)."""
    from swimkit.export.domain import build_domain
    return build_domain(states, pca_dim=min(8, states.shape[1]), seed=seed)


def start_phase(states: np.ndarray, labels_features: np.ndarray, labels_frequency: np.ndarray,
                valid: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The phase a new swimmer starts in: that of the labelled frame nearest the mean state (where the
    runtime starts it), in normalised state distance."""
    st = states[valid].astype(np.float64)
    z = (st - st.mean(0)) / (st.std(0) + 1e-9)
    k = int(np.argmin((z * z).sum(1)))
    return labels_features[valid][k], labels_frequency[valid][k]
