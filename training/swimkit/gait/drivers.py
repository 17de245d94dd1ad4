"""Environment drivers: what PPO steps through.

``GymDriver``   any registered gymnasium env with a Box action space, via gymnasium's
                SyncVectorEnv in same-step autoreset mode (no learning aids).
``SwimDriver``  the swimmer simulator's C++ batch (``swimkit.simulate.SwimVecEnv``) with the
                thesis learning aids of ``aids.py`` around it.

Both give PPO the same contract: ``reset(seed) -> obs``, ``step(env_actions) -> StepResult``,
``end_batch(ppo) -> stats``, ``state_dict`` / ``load_state_dict``, ``obs_dim``, ``action_map``.
"""
from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from swimkit import layouts as L

from .aids import AidConfig, Curriculum, RetryBuffer, TargetEasing, gait_prior_map
from .ppo import ActionMap, StepResult

SWIM_ENV_ID = "swimkit/Swim-v0"


def _box_bounds(space: gym.spaces.Space) -> tuple[np.ndarray, np.ndarray]:
    if not isinstance(space, gym.spaces.Box):
        raise ValueError(f"continuous (Box) action space required, got {space}")
    lo, hi = np.asarray(space.low, np.float64), np.asarray(space.high, np.float64)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("action space bounds must be finite")
    return lo, hi


class GymDriver:
    """A foreign gymnasium env id, ``num_envs`` copies in one process."""

    def __init__(self, env_id: str, num_envs: int, env_kwargs: dict[str, Any] | None = None):
        kw = dict(env_kwargs or {})
        self.env = gym.vector.SyncVectorEnv(
            [lambda: gym.make(env_id, **kw) for _ in range(num_envs)],
            autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
        self.num_envs = num_envs
        self.obs_dim = int(np.prod(self.env.single_observation_space.shape))
        lo, hi = _box_bounds(self.env.single_action_space)
        self.action_map = ActionMap(lo, hi)
        self.info: dict[str, Any] = {"env_id": env_id}

    def reset(self, seed: int | None = None) -> np.ndarray:
        obs, _ = self.env.reset(seed=seed)
        return obs.reshape(self.num_envs, -1)

    def step(self, actions: np.ndarray) -> StepResult:
        obs, rew, term, trunc, info = self.env.step(actions)
        obs = obs.reshape(self.num_envs, -1)
        final = obs.copy()
        if "final_obs" in info:
            for i in np.flatnonzero(info["_final_obs"]):
                final[i] = np.asarray(info["final_obs"][i]).reshape(-1)
        return StepResult(obs, np.asarray(rew, np.float64), np.asarray(term, bool),
                          np.asarray(trunc, bool), final)

    def end_batch(self, ppo: Any) -> dict[str, float]:
        return {}

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        pass

    def close(self) -> None:
        self.env.close()


SLOW_SHARE = 0.25             # AidConfig.slow_speed_prob: slow requests come from this lowest share of the range
BEHIND_SPREAD = math.pi / 8   # AidConfig.behind_goal_prob: goals within +-22.5 deg of straight behind


def rest_start(spec: Any) -> dict[str, np.ndarray]:
    """The "rest" start: reset options with the joints mid-range and the root and joints still, the
    start the fluid evaluation judges from (``swimkit.evaluate.assess.rollouts``) and ``AidConfig.rest_start_prob`` trains on."""
    lower, upper = np.asarray(spec.joint_lower, np.float64), np.asarray(spec.joint_upper, np.float64)
    return {"joint_angles": 0.5 * (lower + upper), "velocity": np.zeros(L.body_v_layout(len(lower)).total)}


def gait_prior_expansion(spec: Any) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The (expand, offset) that ties a swimmer's joints by its config's gait priors (None, None
    when it has none); what ``SwimDriver`` builds its action map from."""
    if not getattr(spec, "gait_priors", None):
        return None, None
    limits = np.stack([np.asarray(spec.joint_lower, np.float64), np.asarray(spec.joint_upper, np.float64)], 1)
    return gait_prior_map(spec.joint_names, spec.gait_priors, limits)


def task_settings_for(run_config: Any):
    """The env's ``TaskSettings`` a run trained with, from a ``RunConfig`` or its dict (older run
    folders lack the fields: thesis defaults)."""
    from swimkit.simulate.task import TaskSettings
    get = run_config.get if isinstance(run_config, dict) else lambda k, d: getattr(run_config, k, d)
    sr = get("speed_range", None)
    d = TaskSettings()
    return TaskSettings(clock_hz=float(get("clock_hz", d.clock_hz)),
                        action_smoothing=float(get("action_smoothing", d.action_smoothing)),
                        speed_range=None if sr is None else (float(sr[0]), float(sr[1])),
                        energy_per_metre=bool(get("energy_per_metre", d.energy_per_metre)),
                        facing_measure=str(get("facing_measure", d.facing_measure)),
                        action_space=str(get("action_space", d.action_space)),
                        heading_measure=str(get("heading_measure", d.heading_measure)),
                        **{k: float(get(k, getattr(d, k))) for k in ("speed_overshoot", "w_exploration", "w_energy",
                                                             "energy_bound_scale", "w_beat", "beat_gate", "clock_base",
                                                             "w_heading", "w_facing", "facing_exponent",
                                                             "generator_max_hz", "generator_coupling")})


class SwimDriver:
    """The simulator's vectorised env plus curriculum, target easing, varied initial states,
    retry and gait priors (each switchable in ``AidConfig``).

    Per episode the driver picks a goal direction (uniform on the circle) and, with
    ``init_variation``, a random heading and a random initial root speed (applied as a one-step
    root velocity kick, since the env's reset options do not carry velocities). Episode starts are
    driven by ``reset_env`` so the driver knows each episode's heading and goal. Retry candidates
    are the env's ``infos["final_body_state"]`` rows (the state the episode ended in).
    """

    def __init__(self, swimmer: str, num_envs: int, aids: AidConfig, hydro: str = "simplified",
                 grid: int = 80, threads: int = 2, seed: int = 0, max_episode_steps: int = 256,
                 vec_env: Any = None, task_settings: Any = None):
        if vec_env is None:
            import swimkit.simulate as sim  # registers the env, builds the C++ batch
            vec_env = sim.SwimVecEnv(num_envs, swimmer=swimmer, hydro=hydro, grid=grid,
                                     threads=threads, seed=seed, max_episode_steps=max_episode_steps,
                                     task_settings=task_settings)
        self.env = vec_env
        self.num_envs = num_envs
        self.aids = aids
        self.max_episode_steps = max_episode_steps
        self.spec = vec_env.swimmer_spec
        self.speed_range = vec_env.speed_range
        if aids.slow_speed_prob > 0.0 and self.speed_range is None:
            raise ValueError("AidConfig.slow_speed_prob draws slow desired speeds: it needs a speed range (--speed-range)")
        self.length = float(self.spec.total_length)
        self.dt = float(vec_env.dt)
        self.obs_dim = int(np.prod(vec_env.single_observation_space.shape))
        lo, hi = _box_bounds(vec_env.single_action_space)
        self.n_joints = lo.shape[0]
        self.obs_layout: L.Layout = vec_env.observation_layout
        self.q_layout = L.body_q_layout(self.n_joints)
        # A stroke generator's modulation is per joint group already (the gait priors tie its groups).
        self.generator = getattr(vec_env, "stroke_generator", None)
        M, c = gait_prior_expansion(self.spec) if aids.gait_priors and self.generator is None else (None, None)
        self.action_map = ActionMap(lo, hi, M, c)
        if aids.stage_steps <= 0:  # direct use without the CLI: a fixed default
            from dataclasses import replace
            aids = replace(aids, stage_steps=200_000)
            self.aids = aids
        self.curriculum = Curriculum(self.length, self.dt, aids)
        self.easing = TargetEasing(num_envs, aids.slerp_alpha, aids.slerp)
        self.retry = RetryBuffer(num_envs, aids.retry_prob, aids.retry, seed)
        self.rng = np.random.default_rng(seed + 1)
        self.fwd = np.asarray(aids.forward_axis, np.float64)
        self._obs = np.zeros((num_envs, self.obs_dim), np.float32)
        self._v_prev = np.zeros(num_envs)
        self._kick = np.zeros(num_envs)
        self._ep_len = np.zeros(num_envs, np.int64)
        self._ep_ret = np.zeros(num_envs)
        self._rest = rest_start(self.spec)  # AidConfig.rest_start_prob
        self._batch_returns: list[float] = []
        self.info = {"swimmer": swimmer, "hydro": hydro, "grid": grid, "length": self.length,
                     "dt": self.dt, "policy_dim": self.action_map.policy_dim, "env_dim": self.n_joints}

    # -- episode starts
    def mirror(self):
        """The left-right reflection of this task (``symmetry.Mirror``) for PPO's mirror loss."""
        from .symmetry import gait_mirror
        if self.generator is not None:
            raise ValueError("mirror_coef > 0: the mirror of a stroke generator's modulation is not defined")
        return gait_mirror(self.spec, self.obs_layout, self.action_map)

    def _episode_options(self, i: int) -> dict[str, Any]:
        a = self.aids
        heading = float(self.rng.uniform(-math.pi, math.pi)) if a.init_variation else 0.0
        if a.goal_spread >= math.pi:  # any direction (drawn on its own: seeded runs stay as they were)
            goal_ang = float(self.rng.uniform(-math.pi, math.pi))
        else:
            goal_ang = heading + float(self.rng.uniform(-a.goal_spread, a.goal_spread))
        # drawn only when asked for, so that seeded runs without it stay as they were
        if a.behind_goal_prob > 0.0 and self.rng.uniform() < a.behind_goal_prob:
            goal_ang = heading + math.pi + float(self.rng.uniform(-BEHIND_SPREAD, BEHIND_SPREAD))
        goal = np.array([math.cos(goal_ang), math.sin(goal_ang)])
        self.easing.reset(i, goal, heading)
        self._kick[i] = float(self.rng.uniform(-1, 1)) * a.init_speed_frac * self.length if a.init_variation else 0.0
        opts: dict[str, Any] = {"heading": heading, "target_direction": self.easing.current[i].copy(),
                                "reset_fluid": True}
        # drawn only when asked for, so that seeded runs without slow requests stay as they were
        if a.slow_speed_prob > 0.0 and self.rng.uniform() < a.slow_speed_prob:
            lo, hi = self.speed_range
            opts["desired_speed"] = float(self.rng.uniform(lo, lo + SLOW_SHARE * (hi - lo)))
        # drawn only when asked for, so that seeded runs without rest starts stay as they were
        if a.rest_start_prob > 0.0 and self.rng.uniform() < a.rest_start_prob:
            opts.update({k: v.copy() for k, v in self._rest.items()})
            self._kick[i] = 0.0
        state = self.retry.take(i)
        if state is not None:
            opts["body_state"] = state
            opts.pop("heading")
            self._kick[i] = 0.0
            q = np.asarray(state.get("q", [])) if isinstance(state, dict) else np.zeros(0)
            if q.size == self.q_layout.total:  # a body state: ease from the retried state's heading
                cos, sin = self.q_layout.get(q, L.ROOT_ROTATION)
                self.easing.reset(i, self.easing.goal[i], math.atan2(sin, cos))
                opts["target_direction"] = self.easing.current[i].copy()
        return opts

    def _start(self, i: int) -> np.ndarray:
        obs = self.env.reset_env(i, self._episode_options(i))
        obs = np.asarray(obs, np.float32).reshape(-1)
        self._obs[i] = obs
        self._v_prev[i] = float(self.obs_layout.get(obs, L.ROOT_LINEAR_VELOCITY) @ self.fwd)
        self._ep_len[i] = 0
        self._ep_ret[i] = 0.0
        return obs

    def reset(self, seed: int | None = None) -> np.ndarray:
        self.env.reset(seed=seed)
        if seed is not None:
            self.rng = np.random.default_rng(seed + 1)
        for i in range(self.num_envs):
            self._start(i)
        return self._obs.copy()

    # -- one control step
    def step(self, actions: np.ndarray) -> StepResult:
        a = self.aids
        v_fwd = self.obs_layout.get(self._obs, L.ROOT_LINEAR_VELOCITY).astype(np.float64) @ self.fwd
        aid = self.curriculum.aid(v_fwd, self._v_prev)
        aid = aid + np.where(self._ep_len == 0, self._kick, 0.0)
        self._v_prev = v_fwd
        self.env.set_aid_velocity(aid.astype(np.float64))
        if a.slerp:
            self.env.set_target_direction(self.easing.step().astype(np.float64))
        obs, rew, term, trunc, infos = self.env.step(actions)
        obs = np.asarray(obs, np.float32)
        term, trunc = np.asarray(term, bool), np.asarray(trunc, bool)
        rew = np.asarray(rew, np.float64)
        final = obs.copy()
        self._ep_ret += rew
        self._ep_len += 1
        done = term | trunc
        self._obs = obs
        if done.any():
            fo, fbs = infos["final_obs"], infos["final_body_state"]
            for i in np.flatnonzero(done):
                final[i] = np.asarray(fo[i], np.float32).reshape(-1)
                # the episode's terminal body state is the retry candidate; terminated = diverged
                # (the env's only termination), never retried from
                self.retry.snapshot(int(i), fbs[i])
                self.retry.episode_end(int(i), float(self._ep_ret[i]), bool(term[i]))
                self._batch_returns.append(float(self._ep_ret[i]))
                self._start(int(i))
            obs = self._obs.copy()
        extras = {"aid_velocity": aid, "v_eps": np.array([self.curriculum.v_eps])}
        for key in ("speed_toward_target", "forward_speed"):
            extras[key] = np.asarray(infos[key], np.float64)
        extras["diverged"] = term.astype(np.float64)
        return StepResult(obs, rew, term, trunc, final, extras)

    def end_batch(self, ppo: Any) -> dict[str, float]:
        self.curriculum.observe(ppo.cfg.batch_size, self._batch_returns)
        self._batch_returns = []
        return {"curriculum_stage": float(self.curriculum.stage), "v_eps": self.curriculum.v_eps,
                "retries": float(self.retry.retries)}

    def state_dict(self) -> dict[str, Any]:
        return {"curriculum": self.curriculum.state_dict(), "retry": self.retry.state_dict(),
                "rng": self.rng.bit_generator.state}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        self.curriculum.load_state_dict(d["curriculum"])
        self.retry.load_state_dict(d["retry"])
        self.rng.bit_generator.state = d["rng"]

    def close(self) -> None:
        self.env.close()
