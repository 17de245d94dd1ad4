"""Learning aids of thesis §3.1.3, each a small, separately testable piece.

    AidConfig      switches and constants of all aids
    Curriculum     aid velocity on the root (PD law, eq. 3.9) and the v_eps stage schedule
    TargetEasing   the target direction fed to the swimmer, eased toward the goal by slerp
    gait_prior_map tie action dims of mirrored / synchronised joints (one policy dim per group)
    RetryBuffer    continue from an earlier terminated state (fluid reset) when the episode
                   reward was below average

The driver (``drivers.SwimDriver``) wires them around the vectorised simulator.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, ClassVar, Sequence

import numpy as np

from . import options


@dataclass
class AidConfig:
    """Switches and constants of every aid (``--no-<aid>``, ``--aid NAME=VALUE``)."""

    # curriculum (eq. 3.9 and the stage schedule)
    curriculum: bool = True
    kp: float = 1.0                 # proportional gain of the aid PD law
    kd: float = 0.1                 # derivative gain of the aid PD law
    v_eps_frac: float = 0.2         # v_eps starts at h / 5 (h = swimmer length head to tail)
    stage_steps: int = 0            # env steps a stage runs before its average reward is checked;
                                    # 0 = auto: a tenth of the run's budget (at least one batch), so
                                    # that the aid can reach 0 by mid-run if every check passes
    advance_ratio: float = 0.6      # advance when avg >= 60 % of the previous stage's average
    zero_after: int = 5             # after this many halvings v_eps snaps to 0 (the unaided stage)
    window_episodes: int = 64       # "average reward" = mean return of the stage's last episodes
    aid_clip: bool = False          # clip v_ext to [0, v_eps - v_fwd] (not in the thesis). Off = eq. 3.9
                                    # as written, whose k_d term, applied only below v_eps, acts as a
                                    # ratchet on an oscillating root: a swimmer can learn to wiggle
                                    # for aid even when v_eps is small (seen on five_link)
    forward_axis: tuple[float, float] = (1.0, 0.0)  # root forward axis in the root's local frame
    # target direction easing
    slerp: bool = True
    slerp_alpha: float = 0.05       # fraction of the remaining angle covered per control step
    # varied initial states
    init_variation: bool = True     # random heading + random initial root speed per episode
    init_speed_frac: float = 0.1    # initial forward speed ~ U(-f, f) * h per second
    rest_start_prob: float = 0.0    # chance an episode starts straight and still (joints mid-range, no
                                    # velocity, no kick): the evaluation's "from rest" start, which the
                                    # random joint angles and speeds above almost never draw; a swimmer
                                    # that has only met bent, moving starts may not break the straight
                                    # body's symmetry to turn round (four_link toward 180 deg)
    # goal directions
    goal_spread: float = math.pi    # goal angle: heading + U(-spread, spread) radians; pi (default) =
                                    # any direction, 0 = straight ahead (the aid's forward axis)
    behind_goal_prob: float = 0.0   # chance the goal is instead drawn within +-22.5 deg of straight behind
                                    # the start heading: the hardest turn, which a uniform goal gives one
                                    # episode in eight
    slow_speed_prob: float = 0.0    # chance the desired speed is drawn from the lowest quarter of the speed
                                    # range instead of all of it: the slow request, whose turns round run
                                    # late (alien), is then met more often than one episode in four
    # retry
    retry: bool = True
    retry_prob: float = 0.5         # chance to retry an episode whose return is below average
    # gait priors
    gait_priors: bool = True

    # options every measurement rejected, with the value all runs now behave as (see options.REMOVED_DOC)
    removed_options: ClassVar[dict[str, Any]] = {"aid_mode": "servo", "goal_switch_prob": 0.0}

    def __post_init__(self) -> None:
        if not self.goal_spread >= 0.0:
            raise ValueError(f"goal_spread must be >= 0 radians, got {self.goal_spread}")
        for name in ("rest_start_prob", "behind_goal_prob", "slow_speed_prob"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")

    @staticmethod
    def from_dict(d: dict[str, Any], where: str = "AidConfig") -> "AidConfig":
        """From a recorded dict (``options.from_dict``: defaults for missing fields, errors name the field)."""
        return options.from_dict(AidConfig, d, where)


def auto_stage_steps(steps: int, batch_size: int) -> int:
    """What stage_steps = 0 resolves to: a tenth of the budget in whole batches (at least one)."""
    return max(batch_size, (int(steps) // 10) // batch_size * batch_size)


# -------------------------------------------------------------------------------------- curriculum
class Curriculum:
    """Aid velocity along the root's forward axis toward v_eps, and its schedule.

    eq. 3.9:  v_ext = 0                                               if v_eps <= v_fwd
              v_ext = -kp (v_fwd - v_eps) dt - kd (v_fwd - v_fwd_prev)  otherwise

    Schedule: every ``stage_steps`` env steps the stage's average episode reward is compared with
    the previous stage's. If it reaches ``advance_ratio`` of it (for a negative reference: it is no
    more than (1 - ratio) |ref| below it), v_eps halves (after ``zero_after`` halvings it becomes 0
    and the curriculum is over); otherwise the stage continues for another ``stage_steps``. The first
    stage has no predecessor and advances after its first ``stage_steps``.
    """

    def __init__(self, length: float, dt: float, cfg: AidConfig):
        self.cfg, self.dt = cfg, float(dt)
        self.v_eps_max = cfg.v_eps_frac * float(length)
        self.v_eps = self.v_eps_max if cfg.curriculum else 0.0
        self.stage = 0
        self.steps_in_stage = 0
        self.prev_avg: float | None = None
        self.returns: deque[float] = deque(maxlen=cfg.window_episodes)
        self.history: list[dict[str, float]] = []

    @property
    def active(self) -> bool:
        return self.cfg.curriculum and self.v_eps > 0.0

    def aid(self, v_fwd: np.ndarray, v_fwd_prev: np.ndarray) -> np.ndarray:
        """eq. 3.9, vectorised over envs."""
        v_fwd = np.asarray(v_fwd, np.float64)
        if not self.active:
            return np.zeros_like(v_fwd)
        v = -self.cfg.kp * (v_fwd - self.v_eps) * self.dt - self.cfg.kd * (v_fwd - np.asarray(v_fwd_prev))
        if self.cfg.aid_clip:
            v = np.clip(v, 0.0, np.maximum(self.v_eps - v_fwd, 0.0))
        return np.where(self.v_eps <= v_fwd, 0.0, v)

    @staticmethod
    def passes(avg: float, ref: float, ratio: float) -> bool:
        return avg >= ref - (1.0 - ratio) * abs(ref)

    def observe(self, env_steps: int, episode_returns: Sequence[float]) -> bool:
        """Feed one batch; returns True when the stage advanced."""
        if not self.active:
            return False
        self.returns.extend(float(r) for r in episode_returns)
        self.steps_in_stage += int(env_steps)
        if self.steps_in_stage < self.cfg.stage_steps or not self.returns:
            return False
        avg = float(np.mean(self.returns))
        ok = self.prev_avg is None or self.passes(avg, self.prev_avg, self.cfg.advance_ratio)
        self.history.append({"stage": self.stage, "v_eps": self.v_eps, "avg": avg, "advanced": float(ok)})
        self.steps_in_stage = 0
        if not ok:
            return False
        self.prev_avg = avg
        self.stage += 1
        self.v_eps = 0.0 if self.stage >= self.cfg.zero_after else self.v_eps * 0.5
        self.returns.clear()
        return True

    def state_dict(self) -> dict[str, Any]:
        return {"v_eps": self.v_eps, "stage": self.stage, "steps_in_stage": self.steps_in_stage,
                "prev_avg": self.prev_avg, "returns": list(self.returns), "history": list(self.history)}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        self.v_eps, self.stage = float(d["v_eps"]), int(d["stage"])
        self.steps_in_stage, self.prev_avg = int(d["steps_in_stage"]), d["prev_avg"]
        self.returns = deque(d["returns"], maxlen=self.cfg.window_episodes)
        self.history = list(d["history"])


# ------------------------------------------------------------------------------------ target easing
def unit(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, np.float64)
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def slerp2(a: np.ndarray, b: np.ndarray, t: float | np.ndarray) -> np.ndarray:
    """Spherical linear interpolation of 2D unit vectors (rows), from a (t=0) to b (t=1)."""
    a, b = unit(a), unit(b)
    ang = np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], (a * b).sum(-1))
    phi = np.arctan2(a[..., 1], a[..., 0]) + np.asarray(t) * ang
    return np.stack([np.cos(phi), np.sin(phi)], -1)


class TargetEasing:
    """Per-env eased target: starts at the swimmer's heading, moves toward the goal by slerp."""

    def __init__(self, n: int, alpha: float, enabled: bool):
        self.alpha, self.enabled = float(alpha), enabled
        self.goal = np.tile([1.0, 0.0], (n, 1))
        self.current = self.goal.copy()

    def reset(self, i: int | np.ndarray, goal: np.ndarray, heading: np.ndarray | float) -> None:
        self.goal[i] = unit(goal)
        h = np.asarray(heading, np.float64)
        start = np.stack([np.cos(h), np.sin(h)], -1)
        self.current[i] = start if self.enabled else self.goal[i]

    def step(self) -> np.ndarray:
        if self.enabled:
            self.current = slerp2(self.current, self.goal, self.alpha)
        return self.current


# ------------------------------------------------------------------------------------- gait priors
def gait_prior_map(joint_names: Sequence[str], priors: dict[str, list[list[str]]] | None,
                   limits: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Expansion (M, c) with full01 = c + M u (see ppo.ActionMap) tying joint actions.

    ``sync`` groups move with equal angles, ``mirror`` pairs with opposite angles. With joint angle
    limits (n, 2) the tie is exact in angle space; without them limits are assumed mirror-symmetric
    (mirror: a_B = 1 - a_A). Returns M (n, k) and c (n,), k = number of independent groups.
    """
    names = list(joint_names)
    n = len(names)
    idx = {nm: i for i, nm in enumerate(names)}
    adj: list[list[tuple[int, int]]] = [[] for _ in range(n)]
    for kind, sign in (("sync", 1), ("mirror", -1)):
        for group in (priors or {}).get(kind, []) or []:
            ids = [idx[g] for g in group]
            for j in ids[1:]:
                adj[ids[0]].append((j, sign))
                adj[j].append((ids[0], sign))
    rep = [-1] * n
    sgn = [0] * n
    k = 0
    for s in range(n):
        if rep[s] >= 0:
            continue
        rep[s], sgn[s] = k, 1
        stack = [s]
        while stack:
            u = stack.pop()
            for v, sg in adj[u]:
                if rep[v] < 0:
                    rep[v], sgn[v] = k, sgn[u] * sg
                    stack.append(v)
                elif sgn[v] != sgn[u] * sg:
                    raise ValueError(f"inconsistent gait priors around joint {names[v]!r}")
        k += 1
    leader = {}
    for j in range(n):
        leader.setdefault(rep[j], j)
    M = np.zeros((n, k))
    c = np.zeros(n)
    lim = None if limits is None else np.asarray(limits, np.float64)
    for j in range(n):
        g, L = rep[j], leader[rep[j]]
        if lim is None:
            M[j, g] = sgn[j]
            c[j] = 0.0 if sgn[j] > 0 else 1.0
        else:
            loL, spL = lim[L, 0], lim[L, 1] - lim[L, 0]
            loj, spj = lim[j, 0], lim[j, 1] - lim[j, 0]
            # angle_j = sgn * angle_L, angle = lo + a * span
            M[j, g] = sgn[j] * spL / spj
            c[j] = (sgn[j] * loL - loj) / spj
    return M, c


# ------------------------------------------------------------------------------------------- retry
class RetryBuffer:
    """Remembers, per env slot, a body state near the end of an episode whose return was below the
    running average; the next episode of that slot continues from it (with a fresh fluid) with
    probability ``prob``."""

    def __init__(self, n: int, prob: float, enabled: bool, seed: int):
        self.enabled, self.prob = enabled, float(prob)
        self.snap: list[Any] = [None] * n
        self.pending: list[Any] = [None] * n
        self.recent: deque[float] = deque(maxlen=100)
        self.rng = np.random.default_rng(seed + 17)
        self.retries = 0

    def snapshot(self, i: int, state: Any) -> None:
        self.snap[i] = state

    def episode_end(self, i: int, ret: float, diverged: bool) -> None:
        avg = float(np.mean(self.recent)) if self.recent else None
        self.recent.append(float(ret))
        cand = self.snap[i]
        self.snap[i] = None
        self.pending[i] = None
        if (self.enabled and not diverged and cand is not None and avg is not None and ret < avg
                and self.rng.random() < self.prob):
            self.pending[i] = cand

    def take(self, i: int) -> Any:
        s, self.pending[i] = self.pending[i], None
        if s is not None:
            self.retries += 1
        return s

    def state_dict(self) -> dict[str, Any]:
        # Body states are opaque simulator objects; they are not checkpointed (a resumed run starts
        # its next batch without pending retries).
        return {"recent": list(self.recent), "rng": self.rng.bit_generator.state, "retries": self.retries}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        self.recent = deque(d["recent"], maxlen=100)
        self.rng.bit_generator.state = d["rng"]
        self.retries = int(d["retries"])
