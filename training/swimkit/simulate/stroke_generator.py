"""A stroke generator between a gait policy and the joints: a central pattern generator (Ijspeert et al.
2007) whose amplitude, frequency, phase offset and bias the policy sets every control step, per joint
group (``TaskSettings.action_space = "stroke_generator"``; docs/gait.md, "Stroke generator").

Groups are the swimmer's gait priors (``sync`` groups and ``mirror`` pairs, tied as the direct action map
ties them: ``gait.aids.gait_prior_map``); every joint they leave free is a group of its own. Group g has
an oscillator phase phi_g (rad), 0 at every episode start. From the policy's action m in [0, 1]^(4G)
(``layouts.stroke_modulation_layout``):

    amplitude A = m_A    frequency f = max_hz m_f    phase offset D = pi (2 m_D - 1)    bias b = 2 m_b - 1
    y_g = clip(b + A sin(phi_g + D), -1, 1)          the group's swing, a share of its half range
    u_g = (1 + s_g y_g) / 2                          the group's action in [0, 1]
    a = c + M u                                      the joints' actions (the gait priors' expansion M, c)
    phi_g <- phi_g + (2 pi f + k mean_j sin(phi_j - phi_g)) dt     after the step, wrapped to [-pi, pi)

k (``coupling``, rad/s; 0 by default: independent oscillators) pulls the groups' phases together (Kuramoto
coupling, as Ijspeert et al.'s oscillators are coupled), so that noise on the frequencies does not let their
relative phases drift; the offsets D then set the lags between groups.

s_g is -1 for a group whose first joint is on a right-hand limb (``limb_layout``), +1 otherwise: equal
modulations of a left and a right limb give mirror-image strokes (a left-right symmetric body swims
straight), and a turn is a difference between the sides. The joints' actions then go to the actuators as a direct policy's would (``action_smoothing``, the PD
targets). The state the policy observes is (sin phi_g, cos phi_g) (``layouts.stroke_generator_layout``).
A policy at its initial mean (m = 1/2 everywhere) strokes every group at half its range, max_hz / 2, in
phase, the right limbs mirroring the left: exploration starts from a stroke, never from 30 Hz jitter.
``stroke_modulation`` gives the modulation of a prescribed limb stroke (a beat, a lag along the limbs), where
a run with ``RunConfig.generator_start_hz`` starts its policy's mean instead.

``StrokeGenerator`` is the numpy generator the task steps; ``torch_module()`` the same map as a graph,
``(state, modulation) -> (joint actions, next state)``, with the phase carried as its sine and cosine
(rotated by 2 pi f dt and renormalised), so an exported policy runs it with plain ops (Sin, Cos, Sqrt).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from swimkit import layouts as L
from swimkit.simulate.swimmer_config import rest_link_poses

DEFAULT_MAX_HZ = 2.0    # the top of the frequency range: the shipped gaits beat at 0.4-1.5 Hz
START_AMPLITUDE = 0.9   # a start stroke's swing (stroke_modulation): 1 sits on the clip edge, where half the noise is lost


def limb_layout(spec: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per joint of ``spec``: its place along its limb (0 at the body), the limb pair it belongs to
    (0 the front pair, counted by the anchor's x at rest; -1 for a midline joint) and its side (+1 left,
    -1 right, 0 midline). A limb starts at a joint anchored off the midline of a body link: the root, or a
    link hung on the midline from it (a spine's rear half). Joints along the midline (a spine, a tail)
    are midline joints, numbered along their chain; a limb's joints inherit its first joint's side and pair."""
    n = len(spec.joints)
    by_child = {j.child: i for i, j in enumerate(spec.joints)}
    poses = dict(zip(spec.link_names, rest_link_poses(spec)))
    depth, pair, side, first = np.zeros(n), -np.ones(n, int), np.zeros(n), -np.ones(n, int)
    anchor_x = {}
    for i, j in enumerate(spec.joints):              # depth-first, so a joint's parent link is placed already
        up = by_child.get(j.parent)                  # the joint that attaches the parent link (None: the root)
        if up is not None and first[up] >= 0:       # further along a limb
            first[i], depth[i], side[i] = first[up], depth[up] + 1, side[up]
        elif abs(j.anchor[1]) > 1e-9:               # a limb's first joint, off a body link's midline
            x, _, th = poses[j.parent]
            first[i], side[i] = i, np.sign(j.anchor[1])
            anchor_x[i] = round(x + math.cos(th) * j.anchor[0] - math.sin(th) * j.anchor[1], 6)
        else:                                        # on the midline
            depth[i] = 0 if up is None else depth[up] + 1
    fronts = sorted(set(anchor_x.values()), reverse=True)
    for i in range(n):
        if first[i] >= 0:
            pair[i] = fronts.index(anchor_x[first[i]])
    return depth, pair, side


def joint_groups(spec: Any) -> tuple[np.ndarray, np.ndarray]:
    """(M (n, G), c (n,)) of the swimmer's gait priors: joint actions = c + M u for group actions u; the
    identity without priors (a group per joint)."""
    from swimkit.gait.aids import gait_prior_map   # the one definition of the ties (numpy only)

    n = spec.num_joints
    if not getattr(spec, "gait_priors", None):
        return np.eye(n), np.zeros(n)
    limits = np.stack([np.asarray(spec.joint_lower, np.float64), np.asarray(spec.joint_upper, np.float64)], 1)
    return gait_prior_map(spec.joint_names, spec.gait_priors, limits)


class StrokeGenerator:
    """The generator of one swimmer (numpy; batched over a leading axis)."""

    def __init__(self, spec: Any, max_hz: float = DEFAULT_MAX_HZ, dt: float = 1.0 / 30.0, coupling: float = 0.0):
        if not (math.isfinite(max_hz) and max_hz > 0):
            raise ValueError(f"stroke generator: max_hz must be a frequency > 0, got {max_hz}")
        if not (math.isfinite(coupling) and coupling >= 0):
            raise ValueError(f"stroke generator: coupling must be a rate >= 0 (rad/s), got {coupling}")
        self.coupling = float(coupling)
        self.spec = spec
        self.expand, self.offset = joint_groups(spec)
        self.groups = int(self.expand.shape[1])
        self.joints = int(self.expand.shape[0])
        side = limb_layout(spec)[2]
        self.leaders = [int(np.flatnonzero(self.expand[:, g])[0]) for g in range(self.groups)]   # each group's first joint
        self.sign = np.where(side[self.leaders] < 0, -1.0, 1.0)   # s_g: right-hand limbs mirror the left
        self.max_hz, self.dt = float(max_hz), float(dt)
        self.state_layout = L.stroke_generator_layout(self.groups)
        self.modulation_layout = L.stroke_modulation_layout(self.groups)
        self.action_dim = self.modulation_layout.total

    def parameters(self, modulation: np.ndarray) -> tuple[np.ndarray, ...]:
        """(A, f Hz, phase offset rad, bias) per group of a modulation (..., 4G) in [0, 1]."""
        m = np.clip(np.asarray(modulation, np.float64), 0.0, 1.0)
        g = self.modulation_layout.get
        return (g(m, L.STROKE_AMPLITUDE), self.max_hz * g(m, L.STROKE_FREQUENCY),
                np.pi * (2.0 * g(m, L.STROKE_PHASE_OFFSET) - 1.0), 2.0 * g(m, L.STROKE_BIAS) - 1.0)

    def joint_actions(self, phase: np.ndarray, modulation: np.ndarray) -> np.ndarray:
        """The joints' actions in [0, 1] (..., n) at oscillator phases ``phase`` (..., G)."""
        amp, _, shift, bias = self.parameters(modulation)
        u = 0.5 * (1.0 + self.sign * np.clip(bias + amp * np.sin(phase + shift), -1.0, 1.0))
        return np.clip(self.offset + u @ self.expand.T, 0.0, 1.0)

    def advance(self, phase: np.ndarray, modulation: np.ndarray) -> np.ndarray:
        """The phases one control step on."""
        _, hz, _, _ = self.parameters(modulation)
        rate = 2.0 * np.pi * hz
        if self.coupling > 0:   # mean_j sin(phi_j - phi_g) = (S cos phi_g - C sin phi_g) / G
            s, c = np.sin(phase), np.cos(phase)
            S, C = s.sum(-1, keepdims=True), c.sum(-1, keepdims=True)
            rate = rate + self.coupling * (S * c - C * s) / self.groups
        return np.mod(phase + rate * self.dt + np.pi, 2.0 * np.pi) - np.pi

    def stroke_modulation(self, hz: float, lag: float = 0.0, amplitude: float = START_AMPLITUDE) -> np.ndarray:
        """The modulation (4G,) that strokes the prescribed mirrored limb stroke (``gait.stroke_prior``'s
        ``stroke_actions`` with the limb pairs in phase): every limb group swings ``amplitude`` of its range at
        ``hz``, a joint d steps out along its limb ``lag`` rad behind its limb's first one; midline groups (a
        spine, a tail) are held at mid-range (amplitude 0); no bias. A run started there
        (``RunConfig.generator_start_hz``) explores from a stroke that swims."""
        if not 0.0 < hz <= self.max_hz:
            raise ValueError(f"stroke generator: a start stroke's beat must be in (0, {self.max_hz}] Hz, got {hz}")
        if not 0.0 <= amplitude <= 1.0:
            raise ValueError(f"stroke generator: a start stroke's amplitude must be in [0, 1], got {amplitude}")
        depth, _, side = limb_layout(self.spec)
        limb = side[self.leaders] != 0
        shift = np.mod(-depth[self.leaders] * lag + np.pi, 2.0 * np.pi) - np.pi        # D: sin(phi + D) lags by depth x lag
        return self.modulation_layout.pack({
            L.STROKE_AMPLITUDE: np.where(limb, amplitude, 0.0),
            L.STROKE_FREQUENCY: np.full(self.groups, hz / self.max_hz),
            L.STROKE_PHASE_OFFSET: 0.5 + shift / (2.0 * np.pi),
            L.STROKE_BIAS: np.full(self.groups, 0.5)})

    def state(self, phase: np.ndarray) -> np.ndarray:
        """What the policy observes of the phases (..., 2G)."""
        return self.state_layout.pack({L.STROKE_SIN: np.sin(phase), L.STROKE_COS: np.cos(phase)})

    def torch_module(self):
        return _TorchStrokeGenerator(self)


def _torch_generator_class():
    import torch
    import torch.nn as nn

    class TorchStrokeGenerator(nn.Module):
        """``forward(state (B, 2G), modulation (B, 4G)) -> (joint actions (B, n), next state (B, 2G))``."""

        def __init__(self, gen: StrokeGenerator):
            super().__init__()
            self.register_buffer("expand_t", torch.tensor(gen.expand.T, dtype=torch.float32))
            self.register_buffer("offset", torch.tensor(gen.offset, dtype=torch.float32))
            self.register_buffer("sign", torch.tensor(gen.sign, dtype=torch.float32))
            self.state_layout, self.mod_layout = gen.state_layout, gen.modulation_layout
            self.omega_dt = 2.0 * math.pi * gen.max_hz * gen.dt
            self.coupling_dt = gen.coupling * gen.dt / gen.groups

        def forward(self, state, modulation):
            m = torch.clamp(modulation, 0.0, 1.0)
            g = self.mod_layout.get
            amp, shift = g(m, L.STROKE_AMPLITUDE), math.pi * (2.0 * g(m, L.STROKE_PHASE_OFFSET) - 1.0)
            bias = 2.0 * g(m, L.STROKE_BIAS) - 1.0
            s, c = self.state_layout.get(state, L.STROKE_SIN), self.state_layout.get(state, L.STROKE_COS)
            swing = s * torch.cos(shift) + c * torch.sin(shift)          # sin(phi + D)
            u = 0.5 * (1.0 + self.sign * torch.clamp(bias + amp * swing, -1.0, 1.0))
            joints = torch.clamp(self.offset + torch.matmul(u, self.expand_t), 0.0, 1.0)
            w = self.omega_dt * g(m, L.STROKE_FREQUENCY)
            if self.coupling_dt > 0:
                S, C = torch.sum(s, -1, keepdim=True), torch.sum(c, -1, keepdim=True)
                w = w + self.coupling_dt * (S * c - C * s)
            s2, c2 = s * torch.cos(w) + c * torch.sin(w), c * torch.cos(w) - s * torch.sin(w)
            norm = torch.sqrt(s2 * s2 + c2 * c2)
            return joints, torch.cat([s2 / norm, c2 / norm], -1)

    return TorchStrokeGenerator


def _TorchStrokeGenerator(gen: StrokeGenerator):
    return _torch_generator_class()(gen)
