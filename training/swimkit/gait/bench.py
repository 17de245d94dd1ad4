"""``make bench-train``: training throughput on this machine and five_link's time to a target speed.

Part 1 (throughput): a few full PPO batches (32 x 256 steps, collect + update) with the default
configuration; ``env_steps_per_s`` = env steps / wall time of those batches, plus the split into
rollout-only and update time.

Part 2 (time to speed): five_link from scratch with the default aids until a deterministic,
unaided 8-direction evaluation reaches ``--speed`` m/s toward the target on average (checked after
each batch whose training-time speed is at least 80 % of it), or ``--max-wall`` seconds pass.
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np


def run_bench(a: Any) -> dict[str, Any]:
    from .cli import run_config_from_args
    from .evaluate import target_rollouts
    from .export import FrozenPolicy
    from .train import build_learner

    out = Path(a.out)
    shutil.rmtree(out, ignore_errors=True)
    rc = run_config_from_args(a, a.steps, 0, str(out / "throughput"))
    lr = build_learner(rc)
    lr.train_batch()  # warm-up (first-touch allocations)
    t0 = time.perf_counter()
    st = None
    col = upd = 0.0
    n = max(1, a.steps // rc.ppo.batch_size)
    for _ in range(n):
        st = lr.train_batch()
        upd += st["update_s"]
    wall = time.perf_counter() - t0
    col = wall - upd
    res: dict[str, Any] = {
        "env_steps_per_s": round(n * rc.ppo.batch_size / wall, 1),
        "rollout_steps_per_s": round(n * rc.ppo.batch_size / max(col, 1e-9), 1),
        "update_s_per_batch": round(upd / n, 3),
        "swimmer": rc.swimmer, "hydro": rc.hydro, "batch": rc.ppo.batch_size, "batches": n,
        "torch_threads": rc.ppo.torch_threads, "sim_threads": rc.sim_threads,
        "hours_per_5M_steps": round(5e6 / (n * rc.ppo.batch_size / wall) / 3600, 2),
    }
    if not rc.is_swim:
        return res

    # -- time to speed
    rc2 = run_config_from_args(a, 10 ** 9, 0, str(out / "to_speed"))
    lr2 = build_learner(rc2)
    target = a.speed if a.speed is not None else 0.1 * lr2.driver.length
    t0 = time.perf_counter()
    reached, best, evals = None, -np.inf, 0
    while time.perf_counter() - t0 < a.max_wall:
        st = lr2.train_batch()
        if st.get("speed_toward_target", -np.inf) - st.get("aid_velocity", 0.0) * 0 >= 0.8 * target:
            pol = FrozenPolicy.from_learner(lr2)
            ro = target_rollouts(pol.act, rc2.to_dict(), steps=128)
            evals += 1
            sp = float(np.mean(ro["speed_toward_target"]))
            best = max(best, sp)
            if sp >= target:
                reached = time.perf_counter() - t0
                break
    res.update({
        "target_speed_m_s": round(float(target), 4),
        "time_to_speed_s": None if reached is None else round(reached, 1),
        "time_to_speed_env_steps": lr2.global_step,
        "best_eval_speed_m_s": None if not np.isfinite(best) else round(best, 4),
        "time_to_speed_evals": evals,
    })
    return res
