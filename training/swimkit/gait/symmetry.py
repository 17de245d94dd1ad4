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
from swimkit.body_mirror import joint_mirror, observation_mirror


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
