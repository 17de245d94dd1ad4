"""Small, fast stand-ins for the tests: a 1-D reach task (gymnasium) and a toy swimmer batch that
speaks the ``SwimVecEnv`` interface (pure numpy; the real simulator is exercised elsewhere)."""
from __future__ import annotations

import math
from types import SimpleNamespace

import gymnasium as gym
import numpy as np

from swimkit import layouts as L

REACH_ID = "GaitTest/Reach-v0"


class Reach(gym.Env):
    """Move a point on a line to a random target; reward = -distance. Learnable in a few updates."""

    def __init__(self):
        self.observation_space = gym.spaces.Box(-5, 5, (2,), np.float32)
        self.action_space = gym.spaces.Box(-1, 1, (1,), np.float32)
        self.t = 0

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.g, self.t = 0.0, float(self.np_random.uniform(-1, 1)), 0
        return np.array([self.x, self.g], np.float32), {}

    def step(self, a):
        self.x = float(np.clip(self.x + 0.2 * float(np.clip(a[0], -1, 1)), -5, 5))
        self.t += 1
        return np.array([self.x, self.g], np.float32), -abs(self.x - self.g), False, self.t >= 32, {}


if REACH_ID not in gym.registry:
    gym.register(REACH_ID, entry_point=Reach)


class ToySwimVecEnv:
    """N planar 'swimmers' with n joints: forward thrust from joint motion, turning from the mean
    joint angle. Same-step autoreset; records the calls the driver makes."""

    def __init__(self, num_envs=4, n_joints=3, max_episode_steps=16, priors=None, seed=0, speed_range=None):
        self.num_envs, self.n = num_envs, n_joints
        self.speed_range = speed_range  # recorded only: the toy has no speed input
        self.max_episode_steps = max_episode_steps
        self.observation_layout = L.gait_observation_layout(n_joints)
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (self.observation_layout.total,), np.float32)
        self.single_action_space = gym.spaces.Box(0, 1, (n_joints,), np.float32)
        self.swimmer_spec = SimpleNamespace(total_length=1.0, joint_names=[f"j{i}" for i in range(n_joints)],
                                            joint_lower=[-0.6] * n_joints, joint_upper=[0.6] * n_joints,
                                            gait_priors=priors or {})
        self.dt = 1.0 / 30.0
        self.rng = np.random.default_rng(seed)
        self.aid_calls, self.target_calls, self.reset_calls = [], [], []
        self._aid = np.zeros(num_envs)
        self.pos = np.zeros((num_envs, 2))
        self.head = np.zeros(num_envs)
        self.vel = np.zeros(num_envs)
        self.q = np.zeros((num_envs, n_joints))
        self.dq = np.zeros((num_envs, n_joints))
        self.last = np.zeros((num_envs, n_joints))
        self.target = np.tile([1.0, 0.0], (num_envs, 1))
        self.t = np.zeros(num_envs, int)

    def _obs(self, i):
        c, s = math.cos(self.head[i]), math.sin(self.head[i])
        tl = np.array([c * self.target[i, 0] + s * self.target[i, 1], -s * self.target[i, 0] + c * self.target[i, 1]])
        v = np.array([self.vel[i], 0.0])
        return self.observation_layout.pack({
            L.ROOT_LINEAR_VELOCITY: v, L.ROOT_ANGULAR_VELOCITY: np.zeros(1), L.COM_VELOCITY: v,
            L.JOINT_ANGLES: self.q[i], L.JOINT_VELOCITIES: self.dq[i], L.LAST_ACTION: self.last[i],
            L.TARGET_DIRECTION: tl}).astype(np.float32)

    def reset(self, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        for i in range(self.num_envs):
            self._reset_one(i, options or {})
        return np.stack([self._obs(i) for i in range(self.num_envs)]), {}

    def _reset_one(self, i, opts):
        self.reset_calls.append((i, dict(opts)))
        if "body_state" in opts:
            st = opts["body_state"]
            self.pos[i], self.head[i], self.vel[i], self.q[i] = st["pos"], st["head"], st["vel"], st["q"]
        else:
            self.pos[i], self.head[i], self.vel[i], self.q[i] = 0.0, opts.get("heading", 0.0), 0.0, 0.0
        self.dq[i] = 0.0
        self.last[i] = 0.5
        if "target_direction" in opts:
            self.target[i] = opts["target_direction"]
        self.t[i] = 0

    def reset_env(self, i, options=None):
        self._reset_one(i, options or {})
        return self._obs(i)

    def close(self):
        pass

    def set_aid_velocity(self, v):
        self._aid = np.asarray(v, float).copy()
        self.aid_calls.append(self._aid.copy())

    def set_target_direction(self, d):
        self.target = np.asarray(d, float).copy()
        self.target_calls.append(self.target.copy())

    def get_body_state(self, i):
        return {"pos": self.pos[i].copy(), "head": float(self.head[i]), "vel": float(self.vel[i]), "q": self.q[i].copy()}

    def step(self, actions):
        a = np.asarray(actions, float)
        if np.isnan(a).any():
            raise ValueError("NaN action")
        a = np.clip(a, 0, 1)
        qn = (a - 0.5) * 1.2
        self.dq = (qn - self.q) / self.dt
        thrust = np.abs(qn - self.q).mean(1)
        self.q, self.last = qn, a
        self.vel = 0.8 * self.vel + 2.0 * thrust + self._aid
        self._aid = np.zeros(self.num_envs)
        self.head += 0.3 * self.q.mean(1) * self.dt * 10
        fwd = np.stack([np.cos(self.head), np.sin(self.head)], 1)
        self.pos += fwd * self.vel[:, None] * self.dt
        toward = self.vel * (fwd * self.target).sum(1)
        rew = toward * (((fwd * self.target).sum(1) + 1) / 2) ** 2
        self.t += 1
        trunc = self.t >= self.max_episode_steps
        term = np.zeros(self.num_envs, bool)
        obs = np.stack([self._obs(i) for i in range(self.num_envs)])
        info = {"root_position": self.pos.copy(), "com_position": self.pos.copy(), "root_heading": self.head.copy(),
                "speed_toward_target": toward, "forward_speed": self.vel.copy(), "final_obs": obs.copy(),
                "final_body_state": [self.get_body_state(i) if trunc[i] else None for i in range(self.num_envs)]}
        for i in np.flatnonzero(trunc):
            self._reset_one(i, {})
            obs[i] = self._obs(i)
        return obs, rew, term, trunc, info
