"""The direct-distillation controller (thesis §3.2.2, after Lee et al. 2021) and its export.

Takes a motion dataset's normalisation statistics (``NormStats.from_arrays``) and hands on
``DirectDistillation``: encoder (Linear + ELU) -> stacked ``nn.LSTMCell``s -> decoder (Linear + ELU +
Linear), predicting the normalised change of the contract state over one control step:

    next_state = state + delta_mean + delta_std * decoder(h_top)

Inputs are the contract state and the control: the goal direction in the root frame and, for a dataset
of a speed-conditioned gait policy, the desired speed (``dataset_controls`` packs them from the dataset
by the control layout's names), normalised by constants inside the graph; each layer's h and c travel
in ``recurrent_in`` / ``recurrent_out`` as the named slices of ``recurrent_layout`` (contract: explicit recurrent state, no ONNX LSTM op). ``export_dd`` writes the
ONNX file (with the dataset's ``swimkit.speed_range`` when speed-conditioned), its feasible-domain
sidecar (from the dataset's states) and checks it against the contract.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.layouts import Layout


def control_layout(speed: bool) -> Layout:
    """The controller's control: target direction, then the desired speed when ``speed``."""
    return L.controller_control_layout(L.KIND_DIRECT_DISTILLATION, speed=speed)


def dataset_controls(ds: Any) -> np.ndarray:
    """(frames, control width) float32: every frame's control, packed from the dataset's columns of the
    same names (``swimkit.dataset.schema``: ``target_direction``, ``desired_speed``)."""
    lay = control_layout(ds.speed_range is not None)
    n = ds.num_frames
    return lay.pack({name: ds.frames[name].reshape(n, -1) for name in lay.names}).astype(np.float32)


def recurrent_layout(hidden: int, layers: int) -> Layout:
    """h and c of every LSTM layer, by name: lstm_h0, lstm_c0, lstm_h1, ..."""
    return Layout.of(*[(f"lstm_{x}{k}", hidden) for k in range(layers) for x in ("h", "c")])


@dataclass
class NormStats:
    """Means and standard deviations (floored) of the inputs and of the one-step state change."""
    in_mean: np.ndarray
    in_std: np.ndarray
    delta_mean: np.ndarray
    delta_std: np.ndarray

    @staticmethod
    def from_arrays(states: np.ndarray, controls: np.ndarray, next_states: np.ndarray) -> "NormStats":
        x = np.concatenate([states, controls], axis=1).astype(np.float64)
        d = (next_states - states).astype(np.float64)

        def floor(std: np.ndarray) -> np.ndarray:  # a constant feature must not blow up its inverse
            return np.maximum(std, 0.05 * float(std.mean()) + 1e-6)
        return NormStats(x.mean(0), floor(x.std(0)), d.mean(0), floor(d.std(0)))

    def to_dict(self) -> Dict[str, list]:
        return {k: np.asarray(v).tolist() for k, v in self.__dict__.items()}

    @staticmethod
    def from_dict(d: Dict[str, list]) -> "NormStats":
        return NormStats(**{k: np.asarray(v, np.float64) for k, v in d.items()})


class DirectDistillation(nn.Module):
    """(state, control, recurrent) -> (next_state, recurrent); see the module docstring."""

    def __init__(self, joints: int, stats: NormStats, hidden: int = 64, layers: int = 2, encoder: int = 64,
                 speed: bool = False):
        super().__init__()
        self.state_layout = L.controller_state_layout(L.KIND_DIRECT_DISTILLATION, joints)
        self.control_layout = control_layout(speed)
        self.recurrent = recurrent_layout(hidden, layers)
        self.hidden, self.layers = hidden, layers
        s, c = self.state_layout.total, self.control_layout.total
        f32 = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32)  # noqa: E731
        self.register_buffer("in_mean", f32(stats.in_mean))
        self.register_buffer("in_inv", 1.0 / f32(stats.in_std))
        self.register_buffer("d_mean", f32(stats.delta_mean))
        self.register_buffer("d_std", f32(stats.delta_std))
        self.encoder = nn.Sequential(nn.Linear(s + c, encoder), nn.ELU())
        self.cells = nn.ModuleList([nn.LSTMCell(encoder if k == 0 else hidden, hidden) for k in range(layers)])
        self.decoder = nn.Sequential(nn.Linear(hidden, hidden), nn.ELU(), nn.Linear(hidden, s))
        with torch.no_grad():  # start as "the state stays as it is" plus the mean change
            self.decoder[-1].weight.mul_(0.1)
            self.decoder[-1].bias.zero_()

    def zero_memory(self, batch: int) -> List[Tuple[torch.Tensor, torch.Tensor]]:
        z = torch.zeros(batch, self.hidden)
        return [(z, z) for _ in range(self.layers)]

    def step(self, state: torch.Tensor, control: torch.Tensor, memory: List[Tuple[torch.Tensor, torch.Tensor]]):
        """One control step: (next_state, new memory) with memory a list of (h, c) per layer."""
        x = self.encoder((torch.cat([state, control], 1) - self.in_mean) * self.in_inv)
        out = []
        for cell, hc in zip(self.cells, memory):
            h, c = cell(x, hc)
            out.append((h, c))
            x = h
        return state + self.d_mean + self.d_std * self.decoder(x), out

    def forward(self, state, control, recurrent):
        R = self.recurrent
        memory = [(R.get(recurrent, f"lstm_h{k}"), R.get(recurrent, f"lstm_c{k}")) for k in range(self.layers)]
        nxt, out = self.step(state, control, memory)
        parts = {}
        for k, (h, c) in enumerate(out):
            parts[f"lstm_h{k}"], parts[f"lstm_c{k}"] = h, c
        return nxt, R.pack(parts)

    def config(self) -> Dict[str, int]:
        return {"hidden": self.hidden, "layers": self.layers, "encoder": self.encoder[0].out_features,
                "speed": L.DESIRED_SPEED in self.control_layout}


def export_dd(model: DirectDistillation, spec: Any, states: np.ndarray, path: str, nominal_speed: float,
              control_rate_hz: float, profile: str = "barracuda", seed: int = 0,
              speed_range: Optional[Tuple[float, float]] = None) -> str:
    """Write ``model`` for swimmer ``spec`` as a contract ``direct_distillation`` controller at ``path``,
    with a feasible-domain sidecar built from ``states`` (the dataset's kept states); ``speed_range``
    (the dataset's, ``Dataset.speed_range``) is required exactly when the model has a desired-speed input."""
    if (speed_range is not None) != (L.DESIRED_SPEED in model.control_layout):
        raise ValueError(f"{path}: a speed_range (the dataset's) is given exactly when the model has a "
                         f"'{L.DESIRED_SPEED}' input (this one has {model.control_layout.names})")
    from swimkit.export import contract as C
    from swimkit.export.domain import build_domain
    from swimkit.export.writer import export_controller
    meta = C.metadata_for(C.KIND_DIRECT_DISTILLATION, C.geometry_from_spec(spec), model.state_layout,
                          model.control_layout, model.recurrent, control_rate_hz=control_rate_hz,
                          nominal_speed=nominal_speed, recurrent_init=np.zeros(model.recurrent.total),
                          speed_range=speed_range)
    # 2,048 points: the runtime searches them for every swimmer each tick (its cost grows with the count)
    domain = build_domain(states, pca_dim=min(8, states.shape[1]), max_points=2048, seed=seed)
    return export_controller(model, path, meta, domain, profile=profile)
