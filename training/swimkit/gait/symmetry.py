"""The left-right mirror of a swimmer's gait task, for PPO's mirror loss (``PPOConfig.mirror_coef``).

Takes a ``SwimmerSpec``, the gait observation ``Layout`` and the learner's ``ActionMap``; hands on a
``Mirror``: two affine maps, observation -> the observation of the mirrored swimmer, and policy
action -> the mirrored policy action. Every swimmer we ship is drawn left-right symmetric, and the
fluid is isotropic, so the task is symmetric under the reflection y -> -y of the root frame: a policy
that turns left well can turn right as well. PPO does not know that, and a learned policy can keep a
lopsided habit (four_link turned toward goals on its right but not on its left; see
docs/gait_fluid.md). The mirror loss ||pi(s) - M_a pi(M_s s)||^2 (Yu, Turk and Liu 2018, "Learning
symmetric and low-energy locomotion") pulls the policy toward that symmetry without changing its inputs
or outputs, so the contract's ``gait_policy`` kind is untouched.

What the reflection does, per named observation slice:

    root / COM velocity      (x, y) -> (x, -y)            root angular velocity   w -> -w
    joint angles, velocities q_j -> -q_mirror(j)         last action (in [0, 1])  u_j -> 1 - u_mirror(j)
    target direction         (x, y) -> (x, -y)            desired speed           unchanged
    gait clock (sin, cos)    -> (-sin, -cos)  (a mirrored beat q(t) -> -q(t) is the beat half a period on)

``mirror(j)`` pairs each joint with its reflection: itself on the midline, its partner on the other
side for a limb. A body that is not drawn symmetric (no partner for a joint, limits or links that do
not reflect) is refused by name.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from swimkit import layouts as L

_TOL = 1e-9


@dataclass(frozen=True)
class Mirror:
    """mirrored_obs[i] = obs_shift[i] + obs_scale[i] * obs[obs_index[i]]; mirrored_action =
    act_shift + act_matrix @ action (policy action space, before the clip to [-1, 1])."""

    obs_index: np.ndarray
    obs_scale: np.ndarray
    obs_shift: np.ndarray
    act_matrix: np.ndarray
    act_shift: np.ndarray

    def obs(self, x: np.ndarray) -> np.ndarray:
        return self.obs_shift + self.obs_scale * np.asarray(x)[..., self.obs_index]

    def act(self, a: np.ndarray) -> np.ndarray:
        return self.act_shift + np.asarray(a) @ self.act_matrix.T

    def torch_act(self) -> Any:
        """``act`` as a function of float32 tensors (batch, dim), for the loss."""
        a_mt, a_sh = (torch.as_tensor(v, dtype=torch.float32) for v in (self.act_matrix.T, self.act_shift))
        return lambda a: a_sh + a @ a_mt


def joint_mirror(spec: Any) -> list[int]:
    """Per joint of ``spec``: the index of the joint that is its reflection in the root's x axis.
    ValueError naming the first joint, link or limit that does not reflect."""
    root = spec.links[0]
    links = {link.name: link for link in spec.links}

    def reflects(a: tuple[float, float], b: tuple[float, float]) -> bool:
        return abs(a[0] - b[0]) <= _TOL and abs(a[1] + b[1]) <= _TOL

    if not (reflects(root.a, root.a) and reflects(root.b, root.b)):
        raise ValueError(f"{spec.name}: root link {root.name} is not on its own x axis, so the body has no mirror")
    link_image = {root.name: root.name}
    out: list[int] = []
    for i, j in enumerate(spec.joints):       # parent-first (the schema's rule): the parent's image is known
        parent_image = link_image[j.parent]
        match = [k for k, m in enumerate(spec.joints)
                 if m.parent == parent_image and reflects(j.anchor, m.anchor)
                 and abs(j.rest_angle + m.rest_angle) <= _TOL]
        if not match:
            raise ValueError(f"{spec.name}: joint {j.name} has no mirror image (a joint on {parent_image} at "
                             f"anchor ({j.anchor[0]:g}, {-j.anchor[1]:g}) with rest angle {-j.rest_angle:g})")
        m = spec.joints[match[0]]
        if abs(j.lower + m.upper) > _TOL or abs(j.upper + m.lower) > _TOL:
            raise ValueError(f"{spec.name}: joint {j.name}'s limits [{j.lower:g}, {j.upper:g}] do not mirror "
                             f"{m.name}'s [{m.lower:g}, {m.upper:g}]")
        a, b = links[j.child], links[m.child]
        if not (reflects(a.a, b.a) and reflects(a.b, b.b) and abs(a.radius - b.radius) <= _TOL):
            raise ValueError(f"{spec.name}: link {a.name} is not the mirror image of {b.name}")
        link_image[j.child] = m.child
        out.append(match[0])
    return out


def observation_mirror(spec: Any, obs_layout: L.Layout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(index, scale, shift): the reflection of a vector of ``obs_layout``'s named slices (the gait
    observation, or a controller's state and control): mirrored[i] = shift[i] + scale[i] * x[index[i]]."""
    perm = np.asarray(joint_mirror(spec))
    n = len(perm)
    D = obs_layout.total
    index, scale, shift = np.arange(D), np.ones(D), np.zeros(D)

    def put(name: str, src: np.ndarray, sc: np.ndarray, sh: np.ndarray | None = None) -> None:
        if name not in obs_layout:      # a controller's state has no target, its control no joints
            return
        s = obs_layout[name]
        if s.size != len(src):
            raise ValueError(f"observation slice {name} has {s.size} entries, the mirror expects {len(src)}")
        index[s.start:s.stop] = s.start + src
        scale[s.start:s.stop] = sc
        shift[s.start:s.stop] = 0.0 if sh is None else sh

    xy, flip_y = np.arange(2), np.array([1.0, -1.0])
    handled = {L.ROOT_LINEAR_VELOCITY, L.COM_VELOCITY, L.TARGET_DIRECTION, L.ROOT_ANGULAR_VELOCITY,
               L.JOINT_ANGLES, L.JOINT_VELOCITIES, L.LAST_ACTION, L.DESIRED_SPEED, L.GAIT_CLOCK}
    unknown = [nm for nm in obs_layout.names if nm not in handled]
    if unknown:
        raise ValueError(f"no mirror is defined for observation slices {unknown}")
    for name in (L.ROOT_LINEAR_VELOCITY, L.COM_VELOCITY, L.TARGET_DIRECTION):
        put(name, xy, flip_y)
    put(L.ROOT_ANGULAR_VELOCITY, np.arange(1), -np.ones(1))
    # inverse permutation: mirrored[perm[j]] = -x[j], so mirrored[i] takes x[perm^-1[i]] (perm is an involution)
    inv = np.argsort(perm)
    for name in (L.JOINT_ANGLES, L.JOINT_VELOCITIES):
        put(name, inv, -np.ones(n))
    put(L.LAST_ACTION, inv, -np.ones(n), np.ones(n))
    put(L.GAIT_CLOCK, xy, -np.ones(2))
    return index, scale, shift


def gait_mirror(spec: Any, obs_layout: L.Layout, action_map: Any) -> Mirror:
    """The reflection of the gait task's observation (``obs_layout``, by slice name) and of the policy
    action behind ``action_map`` (gait priors' tied joints included; the environment's actions must be
    the [0, 1] joint targets)."""
    index, scale, shift = observation_mirror(spec, obs_layout)
    perm = np.asarray(joint_mirror(spec))
    n = len(perm)
    if not (np.allclose(action_map.low, 0.0) and np.allclose(action_map.high, 1.0)):
        raise ValueError("the mirror needs the environment's actions to be the [0, 1] joint targets")
    # full = c + M u (u = (a + 1) / 2); the mirror of full is 1 - P full (P moves joint j to perm[j]).
    M, c = action_map.expand, action_map.offset
    P = np.zeros((n, n))
    P[perm, np.arange(n)] = 1.0
    pinv = np.linalg.pinv(M)
    d = 1.0 - c - P @ c
    if not (np.allclose(M @ pinv @ d, d) and np.allclose(M @ pinv @ P @ M, P @ M)):
        raise ValueError(f"{spec.name}: the gait priors' tied joints do not mirror onto each other")
    A = -pinv @ P @ M
    shift_a = 2.0 * pinv @ d - pinv @ P @ M @ np.ones(M.shape[1]) - 1.0
    return Mirror(index, scale, shift, A, shift_a)
