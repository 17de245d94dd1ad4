"""Side-by-side check against stable-baselines3's PPO (a dev dependency) at equal budget (`make compare-sb3`).

    .venv/bin/python studies/gait/compare.py --swimmer five_link --steps 327680 --seed 0 --sim-threads 1 \
        --set learning_rate=3e-4 --clock-hz 1.0 --action-smoothing 0.2 --out runs/compare_sb3

Takes the gait run options (``swimkit.gait.cli.add_run_options``, one ``RunConfig``) and ``--side``;
hands on one JSON line, printed and appended to ``<out>/results.jsonl`` for ``compare_stats.py``.

Both learners see the *same* driver (same env batch, same episode starts, same action mapping:
SB3 gets the policy space Box(-1, 1)), the same thesis hyperparameters and the same documented
implementation choices (GAE 0.95, 4 epochs, advantage normalisation, grad-norm clip 0.5,
tanh 128x128 separate nets, log sigma init -0.5, observation normalisation: ours built in, SB3's
via VecNormalize), one torch thread each. The curriculum and retry are off for both (SB3 has no
hook for them): this compares the PPO implementations, not the aids.

The line holds per learner env_steps, wall_s, env_steps_per_s, mean_episode_return (last 10
training episodes) and an unaided deterministic evaluation.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import deque
from dataclasses import replace
from pathlib import Path
from typing import Any

import swimkit

swimkit.limit_blas_threads()  # before anything imports numpy

import numpy as np  # noqa: E402
import torch  # noqa: E402

from swimkit.gait.cli import add_run_options, config_from_args  # noqa: E402
from swimkit.gait.config import RunConfig  # noqa: E402
from swimkit.gait.drivers import SWIM_ENV_ID  # noqa: E402
from swimkit.evaluate.gait_rollouts import eval_returns  # noqa: E402
from swimkit.gait.export import FrozenPolicy  # noqa: E402
from swimkit.gait.options import ConfigError  # noqa: E402
from swimkit.gait.train import build_driver, train  # noqa: E402


def _sb3_vecenv(driver: Any, seed: int):
    import gymnasium as gym
    from stable_baselines3.common.vec_env import VecEnv

    class DriverVecEnv(VecEnv):
        def __init__(self):
            obs_space = gym.spaces.Box(-np.inf, np.inf, (driver.obs_dim,), np.float32)
            act_space = gym.spaces.Box(-1.0, 1.0, (driver.action_map.policy_dim,), np.float32)
            super().__init__(driver.num_envs, obs_space, act_space)
            self._seed = seed
            self._ret = np.zeros(driver.num_envs)
            self._len = np.zeros(driver.num_envs, int)
            self.returns: deque[float] = deque(maxlen=100)

        def reset(self):
            self._ret[:] = 0
            self._len[:] = 0
            return driver.reset(seed=self._seed)

        def step_async(self, actions):
            self._a = np.asarray(actions)

        def step_wait(self):
            res = driver.step(driver.action_map(self._a))
            done = res.terminated | res.truncated
            self._ret += res.reward
            self._len += 1
            infos: list[dict] = [{} for _ in range(self.num_envs)]
            for i in np.flatnonzero(done):
                infos[i]["terminal_observation"] = res.final_obs[i]
                infos[i]["TimeLimit.truncated"] = bool(res.truncated[i] and not res.terminated[i])
                infos[i]["episode"] = {"r": float(self._ret[i]), "l": int(self._len[i]), "t": 0.0}
                self.returns.append(float(self._ret[i]))
                self._ret[i] = 0
                self._len[i] = 0
            return res.obs, res.reward.astype(np.float32), done, infos

        def close(self):
            pass

        def get_attr(self, name, indices=None):
            return [getattr(self, name, None)] * self.num_envs

        def set_attr(self, name, value, indices=None):
            pass

        def env_method(self, name, *args, indices=None, **kw):
            return [None] * self.num_envs

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * self.num_envs

        def seed(self, seed=None):
            self._seed = seed
            return [seed] * self.num_envs

    return DriverVecEnv()


def run_sb3(rc: RunConfig) -> dict[str, Any]:
    from stable_baselines3 import PPO as SB3PPO
    from stable_baselines3.common.vec_env import VecNormalize

    c = rc.ppo
    torch.set_num_threads(c.torch_threads)
    driver = build_driver(rc)
    venv = _sb3_vecenv(driver, c.seed)
    env = VecNormalize(venv, norm_obs=c.norm_obs, norm_reward=c.norm_reward, clip_obs=c.obs_clip, gamma=c.gamma)
    act = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU}[c.activation]
    model = SB3PPO(
        "MlpPolicy", env, learning_rate=c.learning_rate, n_steps=c.num_steps, batch_size=c.minibatch_size,
        n_epochs=c.update_epochs, gamma=c.gamma, gae_lambda=c.gae_lambda, clip_range=c.clip_coef,
        normalize_advantage=c.norm_adv, ent_coef=c.ent_coef, vf_coef=c.vf_coef,
        max_grad_norm=c.max_grad_norm, target_kl=c.target_kl, seed=c.seed, device="cpu", verbose=0,
        policy_kwargs=dict(net_arch=dict(pi=list(c.hidden_sizes), vf=list(c.hidden_sizes)), activation_fn=act,
                           log_std_init=c.log_std_init, ortho_init=c.ortho_init,
                           optimizer_class=torch.optim.AdamW,
                           optimizer_kwargs=dict(weight_decay=c.weight_decay, eps=1e-5)))
    t0 = time.perf_counter()
    model.learn(total_timesteps=c.total_steps, progress_bar=False)
    wall = time.perf_counter() - t0
    steps = int(model.num_timesteps)
    env.training = False

    def policy(obs: np.ndarray) -> np.ndarray:
        a, _ = model.predict(env.normalize_obs(obs), deterministic=True)
        return driver.action_map(a)

    r = list(venv.returns)[-10:]
    out = {"env_steps": steps, "wall_s": round(wall, 2), "env_steps_per_s": round(steps / wall, 1),
           "mean_episode_return": float(np.mean(r)) if r else float("nan")}
    out.update(_evaluate(policy, rc))
    return out


def run_ours(rc: RunConfig) -> dict[str, Any]:
    s = train(rc, progress=False, export=False, plot=False, log=lambda m: None)
    pol = FrozenPolicy.load(rc.out)
    out = {k: s[k] for k in ("env_steps", "wall_s", "env_steps_per_s", "mean_episode_return")}
    out.update(_evaluate(pol.act, rc))
    return out


def _evaluate(act: Any, rc: RunConfig) -> dict[str, float]:
    if rc.is_swim:
        return eval_returns(act, rc.to_dict(), episodes=16)
    import gymnasium as gym
    rets = []
    for ep in range(10):
        env = gym.make(rc.env_id)
        obs, _ = env.reset(seed=10_000 + ep)
        done, R = False, 0.0
        while not done:
            obs, r, te, tr, _ = env.step(act(obs[None])[0])
            R += float(r)
            done = te or tr
        rets.append(R)
    return {"eval_return_mean": float(np.mean(rets))}


def run_compare(rc: RunConfig, side: str = "both", overrides: list[str] | None = None) -> dict[str, Any]:
    """Train ``rc`` with both learners (or one: ``side``), curriculum and retry off for both."""
    rc = rc.replace(aids=replace(rc.aids, curriculum=False, retry=False), checkpoint_every=10 ** 9)
    res: dict[str, Any] = {"env": rc.env_id if rc.env_id != SWIM_ENV_ID else f"{SWIM_ENV_ID}:{rc.swimmer}:{rc.hydro}",
                           "steps": rc.ppo.total_steps, "seed": rc.ppo.seed, "overrides": list(overrides or [])}
    if side in ("both", "ours"):
        res["ours"] = run_ours(rc)
    if side in ("both", "sb3"):
        res["sb3"] = run_sb3(rc)
    if side == "both":
        ours, sb3 = res["ours"], res["sb3"]
        res["ours_learns_at_least_as_well"] = bool(ours["eval_return_mean"] >= sb3["eval_return_mean"])
        res["ours_at_least_as_fast"] = bool(ours["env_steps_per_s"] >= sb3["env_steps_per_s"])
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_options(ap)
    ap.set_defaults(steps=200_000)
    ap.add_argument("--out", dest="root", default="runs/compare_sb3",
                    help="folder of the runs and of results.jsonl")
    ap.add_argument("--side", choices=["both", "ours", "sb3"], default="both",
                    help="run one trainer only (e.g. ours with a --set override against SB3 runs already made)")
    a = ap.parse_args(argv)
    try:
        rc = config_from_args(a)
    except ConfigError as e:
        raise SystemExit(f"compare: {e}") from None
    root = Path(a.root)
    rc = rc.replace(out=str(root / f"{rc.name}_ours_s{rc.ppo.seed}"))
    line = json.dumps(run_compare(rc, a.side, overrides=getattr(a, "set", [])), default=str)
    print(line)
    # Kept with the runs too, so compare_stats.py can read every seed without a saved log.
    root.mkdir(parents=True, exist_ok=True)
    with open(root / "results.jsonl", "a") as f:
        f.write(line + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
