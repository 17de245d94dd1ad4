"""Reference controllers: small contract-conformant models with known behaviour, built in torch.

Until the distillation pipeline produces real controllers, the runtime's tests, benchmarks and
pictures use these. Each one is a hand-set swimming dynamics (turn toward the target, swim at the
requested speed, a travelling wave along the joints) plus a learned-shape residual — an LSTM cell
for direct distillation, a gating network blending expert layers for motion matching — so the
graphs have the operators and the cost of real controllers. `drift` adds positive feedback on the
state, which is how autoregressive controllers fail: it makes the feasible-domain projection matter.
"""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np
import torch
from torch import nn

from swimkit import layouts as L
from swimkit.layouts import Layout

from . import contract as C
from .domain import Domain, build_domain
from .writer import export_controller

DT = 1.0 / 30.0
GAIT_HZ = 1.6
PAST_TIMES = tuple(-k / 6.0 for k in range(6, 0, -1))
FUTURE_TIMES = tuple(k / 6.0 for k in range(1, 7))
PHASE, LSTM_H, LSTM_C = "phase", "lstm_h0", "lstm_c0"   # the reference controllers' recurrent slices


def reference_geometry(joint_count: int = 4) -> C.Geometry:
    lengths = [0.22] + [0.16 - 0.02 * i for i in range(joint_count)]
    return C.chain_geometry(f"eel{joint_count + 1}", lengths, radius=0.05, limit=0.9)


class SwimDynamics(nn.Module):
    """Next state from (state, local target direction, desired speed, gait phase)."""

    def __init__(self, joints: int, drift: float = 0.0):
        super().__init__()
        self.n = joints
        self.layout = L.body_state_layout(joints)
        a = math.tau * GAIT_HZ * DT
        self.register_buffer("rot", torch.tensor([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]]))
        lag = 0.9
        amp = [0.18 + 0.08 * i for i in range(joints)]
        # joint_i = amp_i * sin(theta - i*lag), linear in the phase (cos theta, sin theta).
        self.register_buffer("wave", torch.tensor([[-amp[i] * math.sin(i * lag) for i in range(joints)],
                                                   [amp[i] * math.cos(i * lag) for i in range(joints)]]))
        self.register_buffer("bend", torch.tensor([[0.25 * (i + 1) / joints for i in range(joints)]]))
        self.drift = float(drift)

    def forward(self, state, target, speed, phase):
        S = self.layout
        t = target / (torch.sqrt((target * target).sum(1, keepdim=True)) + 1e-6)
        tx, ty = t[:, 0:1], t[:, 1:2]
        behind = torch.relu(-tx)
        turn = torch.clamp(ty * (1.0 + 2.0 * behind) + 0.15 * behind, -1.0, 1.0)
        w = 0.85 * S.get(state, L.ROOT_ANGULAR_VELOCITY) + 0.15 * 2.5 * turn
        fwd = speed * (0.55 + 0.45 * torch.relu(tx))
        lin = S.get(state, L.ROOT_LINEAR_VELOCITY)
        vx = 0.9 * lin[:, 0:1] + 0.1 * fwd
        vy = 0.7 * lin[:, 1:2]
        ph = phase @ self.rot
        ph = ph / (torch.sqrt((ph * ph).sum(1, keepdim=True)) + 1e-6)
        ja = ph @ self.wave + w @ self.bend
        jv = (ja - S.get(state, L.JOINT_ANGLES)) / DT
        nxt = S.pack({L.ROOT_LINEAR_VELOCITY: torch.cat([vx, vy], 1), L.ROOT_ANGULAR_VELOCITY: w,
                      L.COM_VELOCITY: torch.cat([vx, vy + 0.02 * ph[:, 1:2]], 1), L.JOINT_ANGLES: ja,
                      L.JOINT_VELOCITIES: jv})
        if self.drift:
            nxt = nxt + self.drift * state
        return nxt, ph


class InputNorm(nn.Module):
    """(x - mean) / std with constants: normalisation folded into the graph, as the contract asks."""

    def __init__(self, mean: torch.Tensor, std: torch.Tensor):
        super().__init__()
        self.register_buffer("mean", mean)
        self.register_buffer("inv", 1.0 / std)

    def forward(self, x):
        return (x - self.mean) * self.inv


class DirectDistillation(nn.Module):
    """state + local target direction (+ desired speed) -> next state; recurrent = [phase(2), h, c] of one
    LSTM cell. Without a speed input it swims at ``speed``; with one (``speed_input``) at the desired speed."""

    def __init__(self, joints: int = 4, hidden: int = 32, speed: float = 0.5, drift: float = 0.0,
                 speed_input: bool = False):
        super().__init__()
        self.state = L.controller_state_layout(L.KIND_DIRECT_DISTILLATION, joints)
        self.control = L.controller_control_layout(L.KIND_DIRECT_DISTILLATION, speed=speed_input)
        self.speed_input = speed_input
        self.recurrent = Layout.of((PHASE, 2), (LSTM_H, hidden), (LSTM_C, hidden))
        s, din = self.state.total, self.state.total + self.control.total
        self.h, self.speed = hidden, speed
        self.dyn = SwimDynamics(joints, drift)
        self.norm = InputNorm(torch.zeros(din), torch.ones(din))
        self.enc = nn.Linear(din, hidden)
        self.cell = nn.LSTMCell(hidden, hidden)
        self.dec = nn.Linear(hidden, s)

    def forward(self, state, control, recurrent):
        R = self.recurrent
        x = torch.relu(self.enc(self.norm(torch.cat([state, control], 1))))
        h, c = self.cell(x, (R.get(recurrent, LSTM_H), R.get(recurrent, LSTM_C)))
        target = self.control.get(control, L.TARGET_DIRECTION)
        speed = (self.control.get(control, L.DESIRED_SPEED) if self.speed_input
                 else target[:, 0:1] * 0.0 + self.speed)
        nxt, ph = self.dyn(state, target, speed, R.get(recurrent, PHASE))
        nxt = nxt + 0.01 * torch.tanh(self.dec(h))
        return nxt, R.pack({PHASE: ph, LSTM_H: h, LSTM_C: c})

    def layouts(self):
        return self.state, self.control, self.recurrent


class MotionMatching(nn.Module):
    """Mode-adaptive network: a gating net blends expert layers (blending each layer's outputs equals
    blending its weights, and stays rank <= 3 in the graph)."""

    def __init__(self, joints: int = 4, experts: int = 4, hidden: int = 128, gate_hidden: int = 64,
                 drift: float = 0.0):
        super().__init__()
        p, f = len(PAST_TIMES), len(FUTURE_TIMES)
        self.state = L.controller_state_layout(L.KIND_MOTION_MATCHING, joints)
        self.control = L.controller_control_layout(L.KIND_MOTION_MATCHING, past_samples=p, future_samples=f)
        self.recurrent = Layout.of((PHASE, 2))
        # the residual the experts add to the next state and the predicted trajectory
        self.output = Layout.of((C.OUTPUT_STATE, self.state.total),
                                (C.OUTPUT_TRAJECTORY, C.TRAJECTORY_SAMPLE_WIDTH * f))
        self.k, self.hid = experts, hidden
        din = self.state.total + self.control.total + self.recurrent.total
        dout = self.output.total
        self.dyn = SwimDynamics(joints, drift)
        self.norm = InputNorm(torch.zeros(din), torch.ones(din))
        self.gate = nn.Sequential(nn.Linear(din, gate_hidden), nn.ELU(), nn.Linear(gate_hidden, gate_hidden),
                                  nn.ELU(), nn.Linear(gate_hidden, experts))
        self.l1 = nn.Linear(din, experts * hidden)
        self.l2 = nn.Linear(hidden, experts * hidden)
        self.l3 = nn.Linear(hidden, experts * dout)
        self.dout = dout
        self.register_buffer("times", torch.tensor([list(FUTURE_TIMES)]))

    def _blend(self, y, alpha, width):
        return (y.reshape(-1, self.k, width) * alpha.unsqueeze(2)).sum(1)

    def forward(self, state, control, recurrent):
        x = self.norm(torch.cat([state, control, recurrent], 1))
        alpha = torch.softmax(self.gate(x), dim=1)
        h = nn.functional.elu(self._blend(self.l1(x), alpha, self.hid))
        h = nn.functional.elu(self._blend(self.l2(h), alpha, self.hid))
        res = torch.tanh(self._blend(self.l3(h), alpha, self.dout))
        # The first desired sample's velocity (local frame) carries direction and speed: the sample
        # layout read on the trajectory's leading entries is its first sample.
        desired = self.control.get(control, L.DESIRED_TRAJECTORY)
        v = L.TRAJECTORY_SAMPLE.get(desired, L.SAMPLE_VELOCITY)
        speed = torch.sqrt((v * v).sum(1, keepdim=True))
        nxt, ph = self.dyn(state, v, speed, self.recurrent.get(recurrent, PHASE))
        nxt = nxt + 0.01 * self.output.get(res, C.OUTPUT_STATE)
        vel = self.state.get(nxt, L.ROOT_LINEAR_VELOCITY)
        pred = torch.cat([L.TRAJECTORY_SAMPLE.pack({L.SAMPLE_POSITION: vel * t, L.SAMPLE_VELOCITY: vel})
                          for t in FUTURE_TIMES], 1)
        traj = 0.5 * (pred + desired) + 0.01 * self.output.get(res, C.OUTPUT_TRAJECTORY)
        return nxt, ph, traj

    def layouts(self):
        return self.state, self.control, self.recurrent


def sample_states(joints: int = 4, swimmers: int = 256, steps: int = 240, seed: int = 0) -> np.ndarray:
    """States visited by the drift-free dynamics under random, slowly changing targets: the stand-in
    for the distillation dataset that the feasible domain is built from."""
    g = torch.Generator().manual_seed(seed)
    dyn = SwimDynamics(joints)
    state = torch.zeros(swimmers, dyn.layout.total)
    ang = torch.rand(swimmers, 1, generator=g) * math.tau
    phase = torch.cat([torch.cos(ang), torch.sin(ang)], 1)
    heading = torch.zeros(swimmers, 1)
    target = torch.rand(swimmers, 1, generator=g) * math.tau
    speed = 0.2 + 0.6 * torch.rand(swimmers, 1, generator=g)
    out = []
    with torch.no_grad():
        for k in range(steps):
            if k % 45 == 0:
                target = target + (torch.rand(swimmers, 1, generator=g) - 0.5) * 3.0
                speed = 0.2 + 0.6 * torch.rand(swimmers, 1, generator=g)
            rel = target - heading
            local = torch.cat([torch.cos(rel), torch.sin(rel)], 1)
            state, phase = dyn(state, local, speed, phase)
            heading = heading + dyn.layout.get(state, L.ROOT_ANGULAR_VELOCITY) * DT
            if k >= 30:
                out.append(state.numpy().copy())
    return np.concatenate(out, 0)


def reference_domain(joints: int = 4, seed: int = 0) -> Domain:
    return build_domain(sample_states(joints, seed=seed), pca_dim=8, max_points=2048, seed=seed)


def write_direct_distillation(path: str, joints: int = 4, drift: float = 0.0, seed: int = 0,
                              with_domain: bool = True, speed_range: Tuple[float, float] | None = None) -> str:
    """The reference direct-distillation controller; with ``speed_range`` it takes a desired speed."""
    torch.manual_seed(seed)
    model = DirectDistillation(joints, drift=drift, speed_input=speed_range is not None)
    state, control, rec = model.layouts()
    meta = C.metadata_for(C.KIND_DIRECT_DISTILLATION, reference_geometry(joints), state, control, rec,
                          control_rate_hz=1.0 / DT, nominal_speed=model.speed, speed_range=speed_range,
                          recurrent_init=rec.pack({PHASE: np.array([1.0, 0.0]), LSTM_H: np.zeros(model.h),
                                                   LSTM_C: np.zeros(model.h)}))
    return export_controller(model, path, meta, reference_domain(joints) if with_domain else None)


def write_motion_matching(path: str, joints: int = 4, experts: int = 4, hidden: int = 128,
                          drift: float = 0.0, seed: int = 0, with_domain: bool = True) -> str:
    torch.manual_seed(seed)
    model = MotionMatching(joints, experts, hidden, drift=drift)
    state, control, rec = model.layouts()
    meta = C.metadata_for(C.KIND_MOTION_MATCHING, reference_geometry(joints), state, control, rec,
                          control_rate_hz=1.0 / DT, past_times=PAST_TIMES, future_times=FUTURE_TIMES,
                          nominal_speed=0.5, recurrent_init=rec.pack({PHASE: np.array([1.0, 0.0])}))
    return export_controller(model, path, meta, reference_domain(joints) if with_domain else None)


def main() -> Tuple[str, ...]:
    import argparse
    import os
    ap = argparse.ArgumentParser(description="write the reference controllers")
    ap.add_argument("out_dir")
    args = ap.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    paths = (write_direct_distillation(os.path.join(args.out_dir, "dd.onnx")),
             write_motion_matching(os.path.join(args.out_dir, "mm.onnx")),
             write_motion_matching(os.path.join(args.out_dir, "mm_drift.onnx"), drift=0.15),
             write_direct_distillation(os.path.join(args.out_dir, "dd_drift.onnx"), drift=0.15))
    for p in paths:
        print(p)
    return paths


if __name__ == "__main__":
    main()
