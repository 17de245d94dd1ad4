"""gymnasium environments: `swimkit/Swim-v0` (one swimmer) and SwimVecEnv (a C++-threaded batch).

Reset options: heading, target_direction, desired_speed (with TaskSettings.speed_range), position,
joint_angles, velocity (generalized: root local vx, vy, angular, then joints), body_state (from get_body_state; continues a stored state) and
reset_fluid (with body_state; default True).
Action handling: actions outside [0, 1] are clipped; a NaN or Inf action raises ValueError.
A diverging simulation ends the episode (terminated=True) with the reason in info["diverged"];
observations never contain NaN. The observation's layout is ``observation_layout``
(``swimkit.layouts.gait_observation_layout``).
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from swimkit.layouts import ROOT_POSITION, Layout
from swimkit.simulate.task import SwimTask, TaskSettings


def _spaces(task: SwimTask):
    obs = spaces.Box(-np.inf, np.inf, shape=(task.obs_dim,), dtype=np.float32)
    act = spaces.Box(0.0, 1.0, shape=(task.action_dim,), dtype=np.float32)   # joints, or a generator's modulation
    return obs, act


class SwimEnv(gym.Env):
    """One swimmer swimming toward a target direction (thesis §3.1)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, swimmer: str = "five_link", hydro: str = "cfd", grid: int = 80, max_episode_steps: int = 256,
                 render_mode: str | None = None, task_settings: TaskSettings | None = None):
        settings = task_settings or TaskSettings()
        settings.max_episode_steps = int(max_episode_steps)
        self._task = SwimTask(1, swimmer, hydro, grid, threads=1, task=settings)
        self.swimmer_spec = self._task.spec
        self.observation_space, self.action_space = _spaces(self._task)
        self.render_mode = render_mode

    @property
    def simulation(self):
        return self._task.sims[0]

    @property
    def observation_layout(self) -> Layout:
        return self._task.obs_layout

    @property
    def dt(self) -> float:
        return self.simulation.settings.control_dt

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is not None:
            self._task.rng = np.random.default_rng(seed)
        self._task.reset_one(0, options)
        return self._task.observe()[0], self._info_after_reset()

    def _info_after_reset(self):
        t = self._task
        return {"root_position": t.q_layout.get(t.q[0], ROOT_POSITION).copy(), "root_heading": float(t.heading()[0]),
                "com_position": t.com[0].copy(), "aid_velocity": 0.0, "target_direction": t.target[0].copy()}

    def step(self, action):
        obs, rew, term, trunc, info = self._task.step(np.asarray(action, dtype=float)[None, :])
        one = {k: (v[0] if not isinstance(v, list) else v[0]) for k, v in info.items()}
        for k in ("root_heading", "aid_velocity", "forward_speed", "speed_toward_target"):
            one[k] = float(one[k])
        if not one["diverged"]:
            del one["diverged"]
        return obs[0], float(rew[0]), bool(term[0]), bool(trunc[0]), one

    # -- hooks for the gait learner (curriculum, eased targets, retry) ------------------------
    def set_aid_velocity(self, v: float):
        """Velocity (m/s) added along the root's forward axis at the next step only."""
        if not np.isfinite(v):
            raise ValueError("aid velocity must be finite")
        self._task.aid[0] = float(v)

    def set_target_direction(self, direction):
        d = np.asarray(direction, float)
        n = np.linalg.norm(d)
        if d.shape != (2,) or not np.isfinite(n) or n == 0:
            raise ValueError(f"target direction must be a non-zero 2-vector, got {direction}")
        self._task.target[0] = d / n

    def get_body_state(self) -> dict:
        return self._task.body_state(0)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from swimkit.simulate.render import render_frame
        return render_frame(self.simulation, target=self._task.target[0])


class SwimVecEnv(gym.vector.VectorEnv):
    """num_envs swimmers stepped by the C++ batch on `threads` threads. Same-step autoreset: when an
    episode ends, the returned row is the next episode's first observation and
    infos["final_obs"] holds the last one."""

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}

    def __init__(self, num_envs: int, swimmer: str = "five_link", hydro: str = "cfd", grid: int = 80, threads: int = 2,
                 seed: int | None = None, max_episode_steps: int = 256, task_settings: TaskSettings | None = None):
        settings = task_settings or TaskSettings()
        settings.max_episode_steps = int(max_episode_steps)
        self._task = SwimTask(num_envs, swimmer, hydro, grid, threads=threads, seed=seed, task=settings)
        self.swimmer_spec = self._task.spec
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _spaces(self._task)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)

    @property
    def stroke_generator(self):
        """The task's ``StrokeGenerator`` (None: the policy sets joint targets)."""
        return self._task.generator

    @property
    def speed_range(self) -> tuple[float, float] | None:
        """The desired speeds drawn per episode (m/s, TaskSettings.speed_range); None: no speed input."""
        return self._task.task.speed_range

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._task.rng = np.random.default_rng(seed)
        for i in range(self.num_envs):
            self._task.reset_one(i, options)
        return self._task.observe(), {"target_direction": self._task.target.copy()}

    def reset_env(self, i: int, options: dict | None = None) -> np.ndarray:
        self._task.reset_one(i, options)
        return self._task.observe()[i]

    def step(self, actions):
        obs, rew, term, trunc, info = self._task.step(actions)
        done = term | trunc
        if np.any(done):
            info["final_obs"] = obs.copy()
            info["final_body_state"] = [self._task.body_state(i) if done[i] else None for i in range(self.num_envs)]
            for i in np.nonzero(done)[0]:
                self._task.reset_one(i)
            obs = self._task.observe()
        return obs, rew, term, trunc, info

    def set_aid_velocity(self, v):
        v = np.asarray(v, float).reshape(self.num_envs)
        if not np.all(np.isfinite(v)):
            raise ValueError("aid velocities must be finite")
        self._task.aid[:] = v

    def set_target_direction(self, d):
        d = np.asarray(d, float).reshape(self.num_envs, 2)
        n = np.linalg.norm(d, axis=1, keepdims=True)
        if not np.all(np.isfinite(n)) or np.any(n == 0):
            raise ValueError("target directions must be non-zero finite 2-vectors")
        self._task.target[:] = d / n

    def set_desired_speed(self, v):
        """Desired speeds (m/s, one per env) from the next step on (a speed-controlled task only)."""
        v = np.asarray(v, float).reshape(self.num_envs)
        self._task.desired_speed[:] = [self._task.check_speed(x) for x in v]

    def get_body_state(self, i: int) -> dict:
        return self._task.body_state(i)

    def simulation(self, i: int):
        """The i-th swimmer's Simulation (for rendering and inspection)."""
        return self._task.sims[i]

    @property
    def dt(self) -> float:
        return self._task.sims[0].settings.control_dt

    @property
    def observation_layout(self) -> Layout:
        return self._task.obs_layout

    @property
    def target_direction(self) -> np.ndarray:
        return self._task.target.copy()
