"""Proximal Policy Optimisation for gait policies (thesis §3.1.1 and Chapter 4).

One file, read top to bottom:

    PPOConfig       every hyperparameter and implementation detail, each named and documented
    ActionMap       policy action (R^k, clipped to [-1, 1]) -> environment action (R^n, its bounds)
    RunningMeanStd  observation / return normaliser (numpy, float64)
    ActorCritic     Gaussian policy with a learned state-independent log sigma + value network
    PPO             rollout collection through a ``Driver`` (see ``drivers.py``), GAE, clipped update,
                    exact save / restore of the whole learner state

The environment side (vectorised env, curriculum, retry, target easing) lives in ``drivers.py``;
PPO only sees ``reset(seed) -> obs`` and ``step(actions) -> StepResult``.
"""
from __future__ import annotations

import random
import time
from collections import deque
from dataclasses import asdict, dataclass, field
from typing import Any, ClassVar

import numpy as np
import torch
import torch.nn as nn

from . import options


# --------------------------------------------------------------------------------------------- config
@dataclass
class PPOConfig:
    """PPO settings. The first block is the thesis (§4); the rest are our documented choices."""

    # --- thesis values ------------------------------------------------------------------------------
    learning_rate: float = 1e-4       # AdamW step size
    weight_decay: float = 5e-5        # AdamW decoupled weight decay
    gamma: float = 0.99               # discount factor
    clip_coef: float = 0.2            # PPO ratio clip range
    num_envs: int = 32                # episodes per batch ("32 episodes ...")
    num_steps: int = 256              # steps per episode per batch ("... with steps size 256")
    minibatch_size: int = 64          # samples per gradient step

    # --- implementation details (not fixed by the thesis) -------------------------------------------
    gae_lambda: float = 0.95          # GAE lambda; 1.0 = Monte-Carlo returns, 0.0 = one-step TD
    update_epochs: int = 4            # passes over the batch per update
    norm_adv: bool = True             # standardise advantages per minibatch
    norm_obs: bool = True             # running mean/std observation normalisation (folded into ONNX)
    obs_clip: float = 10.0            # clip normalised observations to +-obs_clip
    norm_reward: bool = False         # scale rewards by the running std of the discounted return
    reward_clip: float = 10.0         # clip scaled rewards (only with norm_reward)
    clip_vloss: bool = False          # PPO2-style clipped value loss (same clip_coef)
    vf_coef: float = 0.5              # value loss weight
    ent_coef: float = 0.0             # entropy bonus weight
    mirror_coef: float = 0.0          # weight of the mirror loss |pi(s) - M pi(M s)|^2 (gait/symmetry.py;
                                      # the driver's ``mirror()``); 0 = off, the thesis
    max_grad_norm: float = 0.5        # global gradient-norm clip; <= 0 disables
    target_kl: float | None = None    # stop the epoch loop early when approx KL exceeds this
    anneal_lr: bool = False           # linear learning-rate decay to 0 over total_steps
    hidden_sizes: tuple[int, ...] = (128, 128)  # MLP widths, actor and critic (separate nets)
    activation: str = "tanh"          # "tanh" | "relu" | "elu"
    ortho_init: bool = True           # orthogonal init (gain sqrt 2 hidden, 0.01 policy, 1 value)
    log_std_init: float = -1.0        # initial log sigma (policy action units); -1 keeps the
                                      # early energy penalty of random jitter small (probe: -58 vs
                                      # -2240 return at 41 k steps with -0.5)
    bootstrap_truncated: bool = True  # add gamma * V(final_obs) to the reward on time-limit truncation
    episode_aligned: bool = True      # reset every env at the start of each batch (32 episodes x 256
                                      # steps, as in the thesis); makes resume bit-exact
    torch_threads: int = 1            # torch intra-op threads (the simulator batch owns the cores)
    seed: int = 0
    total_steps: int = 1_000_000      # environment steps (all envs together)

    # options every measurement rejected, with the value all runs now behave as (recorded configs
    # that hold exactly that value still load; see options.REMOVED_DOC)
    removed_options: ClassVar[dict[str, Any]] = {"squash": "clip", "noise_correlation": 0.0}

    @property
    def batch_size(self) -> int:
        return self.num_envs * self.num_steps

    def replace(self, **kw: Any) -> "PPOConfig":
        d = asdict(self)
        d.update(kw)
        return PPOConfig.from_dict(d)

    @staticmethod
    def from_dict(d: dict[str, Any], where: str = "PPOConfig") -> "PPOConfig":
        """From a recorded dict (``options.from_dict``: defaults for missing fields, errors name the field)."""
        return options.from_dict(PPOConfig, d, where)


# ---------------------------------------------------------------------------------------- action map
class ActionMap:
    """Maps a policy action to the environment's action.

    A sample ``a`` in R^k is clipped to [-1, 1] and moved to u = (a + 1) / 2 in [0, 1]^k. Gait priors
    tie several environment dims to one policy dim (``expand`` M in {-1, 0, 1}^{n x k} with offset
    c in {0, 1}^n: full = c + M u, so a mirrored joint gets 1 - u). Finally full in [0, 1]^n goes
    linearly to the env bounds [low, high].
    """

    def __init__(self, low: np.ndarray, high: np.ndarray, expand: np.ndarray | None = None,
                 offset: np.ndarray | None = None):
        self.low = np.asarray(low, np.float64)
        self.high = np.asarray(high, np.float64)
        n = self.low.shape[0]
        self.expand = np.eye(n) if expand is None else np.asarray(expand, np.float64)
        self.offset = np.zeros(n) if offset is None else np.asarray(offset, np.float64)
        assert self.expand.shape[0] == n
        self.policy_dim = self.expand.shape[1]
        self.env_dim = n

    def __call__(self, a: np.ndarray) -> np.ndarray:
        u = (np.clip(a, -1.0, 1.0) + 1.0) * 0.5
        full = self.offset + u @ self.expand.T
        return (self.low + full * (self.high - self.low)).astype(np.float32)

    def inverse(self, env_actions: np.ndarray) -> np.ndarray:
        """The policy actions in [-1, 1] whose image is nearest ``env_actions`` (least squares through the
        tied joints; exact when the environment actions honour the ties)."""
        full = (np.asarray(env_actions, np.float64) - self.low) / (self.high - self.low)
        u, *_ = np.linalg.lstsq(self.expand, (full - self.offset).T, rcond=None)
        return np.clip(2.0 * u.T - 1.0, -1.0, 1.0)

    def torch_module(self) -> nn.Module:
        return _TorchActionMap(self)

    def state(self) -> dict[str, list]:
        return {k: getattr(self, k).tolist() for k in ("low", "high", "expand", "offset")}


class _TorchActionMap(nn.Module):
    def __init__(self, m: ActionMap):
        super().__init__()
        self.register_buffer("expand_t", torch.tensor(m.expand.T, dtype=torch.float32))
        self.register_buffer("offset", torch.tensor(m.offset, dtype=torch.float32))
        self.register_buffer("low", torch.tensor(m.low, dtype=torch.float32))
        self.register_buffer("span", torch.tensor(m.high - m.low, dtype=torch.float32))

    def forward(self, a: torch.Tensor) -> torch.Tensor:
        u = (torch.clamp(a, -1.0, 1.0) + 1.0) * 0.5
        full = self.offset + torch.matmul(u, self.expand_t)
        return self.low + full * self.span


# ---------------------------------------------------------------------------------------- normaliser
class RunningMeanStd:
    """Streaming mean/variance (parallel Welford / Chan et al.), float64."""

    def __init__(self, shape: tuple[int, ...] = (), epsilon: float = 1e-4):
        self.mean = np.zeros(shape, np.float64)
        self.var = np.ones(shape, np.float64)
        self.count = epsilon

    def update(self, x: np.ndarray) -> None:
        x = np.asarray(x, np.float64)
        bmean, bvar, bcount = x.mean(0), x.var(0), x.shape[0]
        delta = bmean - self.mean
        tot = self.count + bcount
        self.mean = self.mean + delta * bcount / tot
        m2 = self.var * self.count + bvar * bcount + delta ** 2 * self.count * bcount / tot
        self.var = m2 / tot
        self.count = tot

    def state_dict(self) -> dict[str, Any]:
        return {"mean": self.mean.copy(), "var": self.var.copy(), "count": self.count}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        self.mean, self.var, self.count = np.array(d["mean"]), np.array(d["var"]), float(d["count"])


# ------------------------------------------------------------------------------------------ networks
_HALF_LOG_2PI = 0.5 * float(np.log(2 * np.pi))
_ACT = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


def _mlp(sizes: list[int], act: str, ortho: bool, out_gain: float) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i in range(len(sizes) - 1):
        lin = nn.Linear(sizes[i], sizes[i + 1])
        last = i == len(sizes) - 2
        if ortho:
            nn.init.orthogonal_(lin.weight, out_gain if last else np.sqrt(2))
            nn.init.zeros_(lin.bias)
        layers.append(lin)
        if not last:
            layers.append(_ACT[act]())
    return nn.Sequential(*layers)


class ActorCritic(nn.Module):
    """Gaussian policy N(mu(s), diag(exp(log_std))^2) and a separate value network V(s)."""

    def __init__(self, obs_dim: int, act_dim: int, cfg: PPOConfig):
        super().__init__()
        h = list(cfg.hidden_sizes)
        self.actor = _mlp([obs_dim, *h, act_dim], cfg.activation, cfg.ortho_init, 0.01)
        self.critic = _mlp([obs_dim, *h, 1], cfg.activation, cfg.ortho_init, 1.0)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(cfg.log_std_init)))

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(obs).squeeze(-1)

    def dist(self, obs: torch.Tensor) -> torch.distributions.Normal:
        mu = self.actor(obs)
        return torch.distributions.Normal(mu, self.log_std.exp().expand_as(mu))


# ------------------------------------------------------------------------------------------- learner
@dataclass
class StepResult:
    """What a driver returns for one vectorised step (same-step autoreset)."""
    obs: np.ndarray            # (N, obs_dim): next obs; first obs of the new episode where done
    reward: np.ndarray         # (N,)
    terminated: np.ndarray     # (N,) bool
    truncated: np.ndarray      # (N,) bool
    final_obs: np.ndarray      # (N, obs_dim): terminal obs where done (undefined elsewhere)
    extras: dict[str, np.ndarray] = field(default_factory=dict)  # per-env scalars to average/log


class PPO:
    """The learner. ``driver`` must provide ``num_envs``, ``obs_dim``, ``action_map``,
    ``reset(seed) -> obs``, ``step(env_actions) -> StepResult``, ``end_batch(stats) -> dict``,
    ``state_dict()`` / ``load_state_dict()``."""

    def __init__(self, cfg: PPOConfig, driver: Any):
        self.cfg = cfg
        self.driver = driver
        torch.set_num_threads(cfg.torch_threads)
        random.seed(cfg.seed)
        torch.manual_seed(cfg.seed)
        self.rng = np.random.default_rng(cfg.seed)
        self.obs_dim = driver.obs_dim
        self.act_map: ActionMap = driver.action_map
        self.act_dim = self.act_map.policy_dim
        self.model = ActorCritic(self.obs_dim, self.act_dim, cfg)
        self.opt = torch.optim.AdamW(self.model.parameters(), lr=cfg.learning_rate,
                                     weight_decay=cfg.weight_decay, eps=1e-5, fused=True)
        self.obs_rms = RunningMeanStd((self.obs_dim,))
        self.mirror = None
        if cfg.mirror_coef > 0:
            if not hasattr(driver, "mirror"):
                raise ValueError("mirror_coef > 0 needs a swimmer env (its left-right mirror); this env has none")
            self.mirror = driver.mirror()
            self._mirror_act = self.mirror.torch_act()
        self.ret_rms = RunningMeanStd(())
        self.global_step = 0
        self.update_idx = 0
        self.wall_s = 0.0
        self.episode_returns: deque[float] = deque(maxlen=100)
        self.episode_lengths: deque[int] = deque(maxlen=100)
        self.total_episodes = 0
        # Between batches when not episode-aligned (continuing rollouts).
        self._obs: np.ndarray | None = None
        self._ep_ret = np.zeros(cfg.num_envs)
        self._ep_len = np.zeros(cfg.num_envs, np.int64)
        self._disc_ret = np.zeros(cfg.num_envs)

    # -- helpers
    def start_mean(self, action: np.ndarray) -> None:
        """Start the policy's mean at ``action`` (policy units) wherever it is: the actor's output bias. Its
        last layer's weights start near 0 (``ortho_init``'s gain 0.01), so the mean barely depends on the
        observation until learning moves them."""
        last = self.model.actor[-1]
        a = np.asarray(action, np.float32)
        if a.shape != (self.act_dim,):
            raise ValueError(f"start_mean: expected {self.act_dim} policy actions, got shape {a.shape}")
        with torch.no_grad():
            last.bias.copy_(torch.from_numpy(a))

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        if not self.cfg.norm_obs:
            return obs.astype(np.float32)
        z = (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + 1e-8)
        return np.clip(z, -self.cfg.obs_clip, self.cfg.obs_clip).astype(np.float32)

    def batch_seed(self) -> int:
        """Env reset seed of the current batch: a pure function of (seed, update index)."""
        return int((self.cfg.seed * 1_000_003 + self.update_idx * 7919) % (2 ** 31 - 1))

    @torch.no_grad()
    def act(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """Env action for raw observations (evaluation helper)."""
        o = torch.from_numpy(self.normalise(np.atleast_2d(obs)))
        d = self.model.dist(o)
        a = d.mean if deterministic else d.sample()
        return self.act_map(a.numpy())

    # -- one batch of experience
    def collect(self) -> dict[str, float]:
        cfg, n, T = self.cfg, self.cfg.num_envs, self.cfg.num_steps
        obs_buf = np.zeros((T, n, self.obs_dim), np.float32)
        mirror_buf = np.zeros((T, n, self.obs_dim), np.float32) if self.mirror is not None else None
        act_buf = np.zeros((T, n, self.act_dim), np.float32)
        logp_buf = np.zeros((T, n), np.float32)
        val_buf = np.zeros((T, n), np.float32)
        rew_buf = np.zeros((T, n), np.float32)
        done_buf = np.zeros((T, n), np.float32)  # 1 where the episode ended at this step
        extras_sum: dict[str, float] = {}
        extras_cnt = 0

        if cfg.episode_aligned or self._obs is None:
            obs = self.driver.reset(seed=self.batch_seed())
            self._ep_ret[:] = 0.0
            self._ep_len[:] = 0
            self._disc_ret[:] = 0.0
        else:
            obs = self._obs
        for t in range(T):
            if cfg.norm_obs:
                self.obs_rms.update(obs)
            o = self.normalise(obs)
            with torch.no_grad():
                ot = torch.from_numpy(o)
                d = self.model.dist(ot)
                a = d.sample()
                logp = d.log_prob(a).sum(-1)
                v = self.model.value(ot)
            a_np = a.numpy()
            res = self.driver.step(self.act_map(a_np))
            r = res.reward.astype(np.float64)
            done = res.terminated | res.truncated
            self._ep_ret += r
            self._ep_len += 1
            for i in np.flatnonzero(done):
                self.episode_returns.append(float(self._ep_ret[i]))
                self.episode_lengths.append(int(self._ep_len[i]))
                self.total_episodes += 1
            self._ep_ret[done] = 0.0
            self._ep_len[done] = 0
            if cfg.norm_reward:
                self._disc_ret = self._disc_ret * cfg.gamma + r
                self.ret_rms.update(self._disc_ret)
                self._disc_ret[done] = 0.0
                r = np.clip(r / np.sqrt(self.ret_rms.var + 1e-8), -cfg.reward_clip, cfg.reward_clip)
            if cfg.bootstrap_truncated:
                tr = np.flatnonzero(res.truncated & ~res.terminated)
                if tr.size:
                    with torch.no_grad():
                        vf = self.model.value(torch.from_numpy(self.normalise(res.final_obs[tr])))
                    r[tr] += cfg.gamma * vf.numpy()
            obs_buf[t], act_buf[t], logp_buf[t], val_buf[t] = o, a_np, logp.numpy(), v.numpy()
            if mirror_buf is not None:
                mirror_buf[t] = self.normalise(self.mirror.obs(obs))
            rew_buf[t], done_buf[t] = r, done
            for k, x in res.extras.items():
                extras_sum[k] = extras_sum.get(k, 0.0) + float(np.mean(x))
            extras_cnt += 1
            obs = res.obs
        self._obs = obs
        with torch.no_grad():
            last_v = self.model.value(torch.from_numpy(self.normalise(obs))).numpy()

        # GAE(lambda); done_buf[t] = 1 cuts the bootstrap from step t to t + 1.
        adv = np.zeros((T, n), np.float32)
        gae = np.zeros(n, np.float32)
        for t in reversed(range(T)):
            nv = last_v if t == T - 1 else val_buf[t + 1]
            nonterm = 1.0 - done_buf[t]
            delta = rew_buf[t] + cfg.gamma * nv * nonterm - val_buf[t]
            gae = delta + cfg.gamma * cfg.gae_lambda * nonterm * gae
            adv[t] = gae
        self._batch = {
            "obs": obs_buf.reshape(T * n, -1), "act": act_buf.reshape(T * n, -1),
            "logp": logp_buf.reshape(-1), "val": val_buf.reshape(-1),
            "adv": adv.reshape(-1), "ret": (adv + val_buf).reshape(-1),
        }
        if mirror_buf is not None:
            self._batch["mirror_obs"] = mirror_buf.reshape(T * n, -1)
        self.global_step += T * n
        stats = {k: v / max(extras_cnt, 1) for k, v in extras_sum.items()}
        stats["batch_reward_mean"] = float(rew_buf.mean())
        return stats

    # -- clipped-objective update
    def update(self) -> dict[str, float]:
        cfg, b = self.cfg, self._batch
        if cfg.anneal_lr:
            frac = max(0.0, 1.0 - self.global_step / max(cfg.total_steps, 1))
            for g in self.opt.param_groups:
                g["lr"] = cfg.learning_rate * frac
        t = {k: torch.from_numpy(v) for k, v in b.items()}
        nb = t["obs"].shape[0]
        clipfracs, kls = [], []
        pg_l = v_l = ent = mirror_l = torch.tensor(0.0)
        stop = False
        for _ in range(cfg.update_epochs):
            # Shuffle once per epoch, then take contiguous slices (views, no per-minibatch gathers).
            perm = torch.from_numpy(self.rng.permutation(nb))
            sh = {k: v[perm] for k, v in t.items()}
            for s in range(0, nb, cfg.minibatch_size):
                mb = {k: v[s:s + cfg.minibatch_size] for k, v in sh.items()}
                mu = self.model.actor(mb["obs"])
                log_std = self.model.log_std
                logp = (-0.5 * ((mb["act"] - mu) * torch.exp(-log_std)) ** 2 - log_std).sum(-1) - _HALF_LOG_2PI * self.act_dim
                log_ratio = logp - mb["logp"]
                ratio = log_ratio.exp()
                with torch.no_grad():
                    kls.append(float(((ratio - 1) - log_ratio).mean()))
                    clipfracs.append(float(((ratio - 1).abs() > cfg.clip_coef).float().mean()))
                a = mb["adv"]
                if cfg.norm_adv and a.numel() > 1:
                    a = (a - a.mean()) / (a.std() + 1e-8)
                pg_l = torch.max(-a * ratio,
                                 -a * torch.clamp(ratio, 1 - cfg.clip_coef, 1 + cfg.clip_coef)).mean()
                v = self.model.value(mb["obs"])
                if cfg.clip_vloss:
                    v_clip = mb["val"] + torch.clamp(v - mb["val"], -cfg.clip_coef, cfg.clip_coef)
                    v_l = 0.5 * torch.max((v - mb["ret"]) ** 2, (v_clip - mb["ret"]) ** 2).mean()
                else:
                    v_l = 0.5 * ((v - mb["ret"]) ** 2).mean()
                # entropy of a diagonal Gaussian depends on log sigma only
                ent = (log_std + 0.5 + _HALF_LOG_2PI).sum()
                loss = pg_l + cfg.vf_coef * v_l - cfg.ent_coef * ent
                if self.mirror is not None:
                    mirror_l = ((mu - self._mirror_act(self.model.actor(mb["mirror_obs"]))) ** 2).mean()
                    loss = loss + cfg.mirror_coef * mirror_l
                self.opt.zero_grad(set_to_none=True)
                loss.backward()
                if cfg.max_grad_norm > 0:
                    nn.utils.clip_grad_norm_(self.model.parameters(), cfg.max_grad_norm)
                self.opt.step()
            if cfg.target_kl is not None and np.mean(kls[-(nb // cfg.minibatch_size):]) > cfg.target_kl:
                stop = True
                break
        y, yhat = b["ret"], b["val"]
        var_y = float(np.var(y))
        self.update_idx += 1
        return {
            "policy_loss": float(pg_l.detach()), "value_loss": float(v_l.detach()), "entropy": float(ent.detach()),
            "approx_kl": float(np.mean(kls)), "clipfrac": float(np.mean(clipfracs)),
            "explained_variance": float("nan") if var_y == 0 else 1 - float(np.var(y - yhat)) / var_y,
            "action_std": float(self.model.log_std.detach().exp().mean()), "kl_early_stop": float(stop),
            "lr": float(self.opt.param_groups[0]["lr"]),
            **({"mirror_loss": float(mirror_l.detach())} if self.mirror is not None else {}),
        }

    def train_batch(self) -> dict[str, float]:
        """One batch: collect, update, let the driver react (curriculum). Returns log stats."""
        t0 = time.perf_counter()
        stats = self.collect()
        t1 = time.perf_counter()
        stats.update(self.update())
        t2 = time.perf_counter()
        stats.update(self.driver.end_batch(self))
        self.wall_s += time.perf_counter() - t0
        stats.update({
            "global_step": self.global_step, "update": self.update_idx,
            "episodes": self.total_episodes,
            "mean_episode_return": self.mean_return(10),
            "mean_episode_length": float(np.mean(list(self.episode_lengths)[-10:])) if self.episode_lengths else float("nan"),
            "collect_steps_per_s": self.cfg.batch_size / max(t1 - t0, 1e-9),
            "steps_per_s": self.cfg.batch_size / max(time.perf_counter() - t0, 1e-9),
            "update_s": t2 - t1, "wall_s": self.wall_s,
        })
        return stats

    def mean_return(self, last: int = 10) -> float:
        r = list(self.episode_returns)[-last:]
        return float(np.mean(r)) if r else float("nan")

    # -- exact state
    def state_dict(self) -> dict[str, Any]:
        return {
            "config": asdict(self.cfg),
            "model": self.model.state_dict(), "optimizer": self.opt.state_dict(),
            "obs_rms": self.obs_rms.state_dict(), "ret_rms": self.ret_rms.state_dict(),
            "global_step": self.global_step, "update_idx": self.update_idx, "wall_s": self.wall_s,
            "episode_returns": list(self.episode_returns), "episode_lengths": list(self.episode_lengths),
            "total_episodes": self.total_episodes,
            "rng": {"torch": torch.get_rng_state(), "numpy": self.rng.bit_generator.state,
                    "python": random.getstate()},
            "driver": self.driver.state_dict(),
            "action_map": self.act_map.state(),
        }

    def load_state_dict(self, s: dict[str, Any]) -> None:
        self.model.load_state_dict(s["model"])
        self.opt.load_state_dict(s["optimizer"])
        self.obs_rms.load_state_dict(s["obs_rms"])
        self.ret_rms.load_state_dict(s["ret_rms"])
        self.global_step, self.update_idx = int(s["global_step"]), int(s["update_idx"])
        self.wall_s = float(s["wall_s"])
        self.episode_returns = deque(s["episode_returns"], maxlen=100)
        self.episode_lengths = deque(s["episode_lengths"], maxlen=100)
        self.total_episodes = int(s["total_episodes"])
        # The environments are rebuilt on resume, so the next batch starts from fresh resets
        # (with episode_aligned=True, the default, that is exactly what an unbroken run does).
        self._obs = None
        self._ep_ret[:] = 0.0
        self._ep_len[:] = 0
        self._disc_ret[:] = 0.0
        torch.set_rng_state(s["rng"]["torch"])
        self.rng.bit_generator.state = s["rng"]["numpy"]
        random.setstate(s["rng"]["python"])
        self.driver.load_state_dict(s["driver"])
