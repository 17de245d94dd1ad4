"""A prescribed limb stroke as a gait policy, and behaviour cloning of it: the prior a limbed swimmer's
PPO run in the fluid can start from (``swimkit gait-prior``, then ``train-gait --init-from``).

PPO from a policy that strokes at one beat whatever it is asked (four_legged's) does not find a stroke
that follows the gait clock; the reward's velocity term is flat along the way there. A stroke that
already beats at the clock and steers by rowing harder on one side starts the search where the
beat-locking and speed terms are already paid.

``StrokePrior`` takes the swimmer spec and the run's observation layout (``gait_clock``,
``desired_speed`` and ``target_direction`` in it) and hands on environment actions in [0, 1] per
joint, a pure function of the observation:

* every limb (the chain below a joint anchored on the body off its midline) swings its first joint as
  A sin(phi), phi the clock's phase; each joint further out lags by ``lag``, limb pairs further back
  by ``pair_lag``, right limbs mirror left ones, midline joints are held at mid-range;
* the amplitude A follows the desired speed, linearly from ``amp_slow`` at the low end of the speed
  range to ``amp_fast`` at the high end (the clock's rate already rises with it). Not fed back from
  the measured speed: the centre of mass surges within each stroke, and an amplitude that followed
  it would reshape the stroke itself;
* toward a target at heading error e (left +), the limbs on the side to turn toward swing scaled by
  1 - |e| / ``turn_full_deg``, down to ``turn_hold`` (0: held still; the far side's thrust turns the body).
  Scaling the far side instead turned the spined, tailed four_legged away from goals off its heading (it
  faced 5 of 16 in time, and its mean speed toward them was below 0 at every request;
  docs/results/2026-12-18-a-far-side-stroke-and-longer-turn-stages.md);
* midline joints (a spine, a tail) bend by ``midline_bend`` x clip(e / ``turn_full_deg``, -1, 1) of half their
  range, to the side that turns the body toward the target (action below mid-range for a target on the
  left: ``studies/gait/spine_turn.py`` measured that a held bend of -1 turns the spined, tailed four_legged
  left from every start of the stroke, whatever its legs do); 0 holds them straight.

``clone_prior`` trains a fresh PPO learner's actor to act so (DAgger: the learner's own actions drive
the rollouts after the first round, every visited observation is labelled by the prior), fits its
critic to the discounted returns of those rollouts and its observation normaliser to what it saw,
and hands on per-round statistics. The learner's ``state_dict`` is then an ``--init-from`` source.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import torch

from swimkit import layouts as L
from swimkit.simulate.stroke_generator import limb_layout  # noqa: F401  (where the studies take it from)


def stroke_actions(phase: np.ndarray, amp: np.ndarray, lag: np.ndarray, pair_lag: np.ndarray,
                   layout: tuple[np.ndarray, np.ndarray, np.ndarray], left_amp: np.ndarray | None = None,
                   right_amp: np.ndarray | None = None) -> np.ndarray:
    """(envs, joints) actions in [0, 1] of each env's limb stroke at stroke phase ``phase`` (rad, envs).
    ``left_amp`` / ``right_amp`` (envs,) scale each side's swing (default 1: the symmetric stroke, the right
    side mirroring the left; -1 on the right: both sides swing alike, rowing against each other)."""
    depth, pair, side = layout
    ph = phase[:, None] - depth[None, :] * lag[:, None] - pair[None, :] * pair_lag[:, None]
    one = np.ones_like(phase)
    left = one if left_amp is None else left_amp
    right = one if right_amp is None else right_amp
    sides = np.where(side[None, :] < 0, -right[:, None], np.where(side[None, :] > 0, left[:, None], 0.0))
    return 0.5 + 0.5 * amp[:, None] * np.sin(ph) * sides


@dataclass(frozen=True)
class StrokeSettings:
    lag: float = 0.0              # rad, each joint further out along a limb (0: the fastest four_legged stroke)
    pair_lag: float = 0.0         # rad, each limb pair further back (0: pairs in phase)
    amp_slow: float = 0.4         # share of each joint's range swung at the low end of the speed range
    amp_fast: float = 1.0         # and at the high end
    turn_full_deg: float = 60.0   # heading error at which the near side swings least
    turn_hold: float = 0.0        # the near side's scale at that error (0: held at mid-range)
    midline_bend: float = 0.0     # share of half its range a midline joint bends toward the target there

    def out_of_range(self) -> list[str]:
        """The fields whose values are out of range (none: usable)."""
        ok = {"lag": math.isfinite(self.lag), "pair_lag": math.isfinite(self.pair_lag), "amp_slow": 0.0 < self.amp_slow <= 1.0,
              "amp_fast": 0.0 < self.amp_fast <= 1.0,
              "turn_full_deg": 0.0 < self.turn_full_deg <= 180.0, "turn_hold": -1.0 <= self.turn_hold <= 1.0,
              "midline_bend": 0.0 <= self.midline_bend <= 1.0}
        return [k for k, v in ok.items() if not v]

    def check(self) -> None:
        bad = self.out_of_range()
        if bad:
            raise ValueError("stroke prior: out of range: " + ", ".join(f"{k} = {getattr(self, k)!r}" for k in bad))


class StrokePrior:
    """The prescribed stroke as a policy: ``act(obs) -> (N, joints)`` environment actions in [0, 1]."""

    def __init__(self, spec: Any, obs_layout: L.Layout, speed_range: tuple[float, float],
                 settings: StrokeSettings = StrokeSettings()):
        settings.check()
        if L.STROKE_GENERATOR in obs_layout:
            raise ValueError("stroke prior: it prescribes joint targets; a stroke-generator run (--action-space "
                             "stroke_generator) already strokes through its generator")
        for name in (L.GAIT_CLOCK, L.DESIRED_SPEED, L.TARGET_DIRECTION):
            if name not in obs_layout:
                raise ValueError(f"stroke prior: the observation has no {name!r} slice "
                                 "(it needs a gait clock and a speed input: --clock-hz > 0 and --speed-range)")
        self.layout = limb_layout(spec)
        self.midline = self.layout[2] == 0           # the spine and tail joints, bent by midline_bend
        if np.all(self.midline):
            raise ValueError(f"stroke prior: swimmer {spec.name!r} has no limbs off the body's midline")
        self.obs_layout = obs_layout
        self.speed_range = (float(speed_range[0]), float(speed_range[1]))
        self.st = settings

    def act(self, obs: np.ndarray) -> np.ndarray:
        o = np.atleast_2d(np.asarray(obs, np.float64))
        n, st, g = o.shape[0], self.st, self.obs_layout.get
        sin, cos = g(o, L.GAIT_CLOCK).T
        lo, hi = self.speed_range
        share = np.clip((g(o, L.DESIRED_SPEED)[:, 0] - lo) / max(hi - lo, 1e-9), 0.0, 1.0)
        amp = st.amp_slow + (st.amp_fast - st.amp_slow) * share
        td = g(o, L.TARGET_DIRECTION)
        err = np.arctan2(td[:, 1], td[:, 0])
        near = np.clip(1.0 - np.abs(err) / math.radians(st.turn_full_deg), st.turn_hold, 1.0)
        left = np.where(err > 0, near, 1.0)
        right = np.where(err < 0, near, 1.0)
        full = lambda x: np.full(n, x)  # noqa: E731
        out = stroke_actions(np.arctan2(sin, cos), amp, full(st.lag), full(st.pair_lag), self.layout, left, right)
        turn = np.clip(err / math.radians(st.turn_full_deg), -1.0, 1.0)
        out[:, self.midline] = (0.5 - 0.5 * st.midline_bend * turn)[:, None]
        return out


def _returns(rewards: np.ndarray, done: np.ndarray, gamma: float) -> np.ndarray:
    """Discounted returns of a (T, N) rollout, cut at episode ends (the tail of the last one is left
    unbootstrapped: a fit target, not a training signal)."""
    out, g = np.zeros_like(rewards), np.zeros(rewards.shape[1])
    for t in range(rewards.shape[0] - 1, -1, -1):
        g = rewards[t] + gamma * g * (1.0 - done[t])
        out[t] = g
    return out


def clone_prior(learner: Any, prior: StrokePrior, rounds: int = 4, steps: int = 256, epochs: int = 30,
                minibatch: int = 512, lr: float = 1e-3, seed: int = 0,
                progress: Callable[[dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """DAgger into ``learner`` (a fresh ``PPO`` on a swim driver): ``rounds`` rollouts of ``steps`` per env,
    the first driven by the prior, the rest by the learner's mean action; after each, the actor's mean
    is fitted (MSE in policy space) to the prior's labels of every observation so far, the critic to the
    returns. Hands on one dict per round (mse, mean reward, speed toward the target)."""
    drv, cfg = learner.driver, learner.cfg
    opt_a = torch.optim.Adam(learner.model.actor.parameters(), lr=lr)
    opt_v = torch.optim.Adam(learner.model.critic.parameters(), lr=lr)
    gen = torch.Generator().manual_seed(seed)
    obs_all, lab_all, ret_all, stats = [], [], [], []
    for r in range(rounds):
        obs = drv.reset(seed=seed * 7919 + r)
        O = np.zeros((steps, drv.num_envs, drv.obs_dim), np.float32)
        R = np.zeros((steps, drv.num_envs))
        D = np.zeros((steps, drv.num_envs))
        toward = []
        for t in range(steps):
            O[t] = obs
            env_a = prior.act(obs) if r == 0 else learner.act(obs)
            res = drv.step(np.asarray(env_a, np.float32))
            R[t], D[t] = res.reward, (res.terminated | res.truncated)
            toward.append(float(np.mean(res.extras["speed_toward_target"])))
            obs = res.obs
        flat = O.reshape(-1, drv.obs_dim)
        learner.obs_rms.update(flat.astype(np.float64))
        obs_all.append(flat)
        lab_all.append(learner.act_map.inverse(prior.act(flat)).astype(np.float32))
        ret_all.append(_returns(R, D, cfg.gamma).reshape(-1).astype(np.float32))
        X = torch.from_numpy(learner.normalise(np.concatenate(obs_all)))
        Y, G = torch.from_numpy(np.concatenate(lab_all)), torch.from_numpy(np.concatenate(ret_all))
        for _ in range(epochs):
            perm = torch.randperm(X.shape[0], generator=gen)
            for k in range(0, X.shape[0], minibatch):
                idx = perm[k:k + minibatch]
                loss_a = torch.mean((learner.model.actor(X[idx]) - Y[idx]) ** 2)
                opt_a.zero_grad()
                loss_a.backward()
                opt_a.step()
                loss_v = torch.mean((learner.model.value(X[idx]) - G[idx]) ** 2)
                opt_v.zero_grad()
                loss_v.backward()
                opt_v.step()
        with torch.no_grad():
            mse = float(torch.mean((learner.model.actor(X) - Y) ** 2))
        row = {"round": r, "driver": "prior" if r == 0 else "learner", "samples": int(X.shape[0]),
               "action_mse": round(mse, 5), "mean_reward": round(float(R.mean()), 4),
               "speed_toward_target_m_s": round(float(np.mean(toward)), 4)}
        stats.append(row)
        if progress:
            progress(row)
    return stats
