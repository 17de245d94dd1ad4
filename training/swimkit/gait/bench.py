"""``make bench-train``: training throughput on this machine and five_link's time to a target speed.

Takes a ``RunConfig`` (its ``out`` is the bench folder, emptied first; its budget is the throughput
part's) and, for part 2, the evaluation that measures a policy's speed (``speed_of``: the evaluation
stage's, ``swimkit.evaluate.gait_rollouts.mean_speed_toward_targets``); hands on one dict of measurements.

Part 1 (throughput): a few full PPO batches (32 x 256 steps, collect + update) of that
configuration; ``env_steps_per_s`` = env steps / wall time of those batches, plus the split into
rollout-only and update time.

In the grid fluid (``hydro="cfd"``) part 1 also measures ``make bench-sim``'s 2-thread batch rate
(``swimkit.simulate.bench.measure``: the same grid, 2 x threads simulations) right before and right
after the batches, in the same process, and reports training's rate as a ratio of their mean: the
host's speed drifts too much between runs for rates measured apart to be compared.

Part 2 (time to speed, skipped with ``max_wall`` <= 0): the same configuration from scratch until a deterministic, unaided
8-direction evaluation reaches ``speed`` m/s toward the target on average (checked after each batch
whose training-time speed is at least 80 % of it), or ``max_wall`` seconds pass.
"""
from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .config import RunConfig
from .export import FrozenPolicy
from .train import build_learner


def _sim_batch_rate(rc: RunConfig) -> float:
    """``make bench-sim``'s batch row for this grid and thread count: control steps/s."""
    from swimkit.simulate.bench import measure
    return float(measure("cfd", rc.grid, 3.0, 2 * rc.sim_threads, rc.sim_threads)["control_steps_per_s"])


def run_bench(config: RunConfig, speed: float | None = None, max_wall: float = 900.0,
              speed_of: Callable[[Callable[[np.ndarray], np.ndarray], dict[str, Any]], float] | None = None
              ) -> dict[str, Any]:
    """Part 1, then part 2 unless ``max_wall`` <= 0 (or not a swimmer); ``speed_of(act, run config)``: the
    8-direction evaluation's mean speed toward the target, which part 2 needs."""
    if config.is_swim and max_wall > 0 and speed_of is None:
        raise ValueError("run_bench: the time to speed needs speed_of (the 8-direction evaluation)")
    out = Path(config.out)
    shutil.rmtree(out, ignore_errors=True)
    rc = config.replace(out=str(out / "throughput"))
    lr = build_learner(rc)
    lr.train_batch()  # warm-up (first-touch allocations)
    sim_rates = [_sim_batch_rate(rc)] if rc.is_swim and rc.hydro == "cfd" else []
    t0 = time.perf_counter()
    st = None
    col = upd = 0.0
    n = max(1, rc.ppo.total_steps // rc.ppo.batch_size)
    for _ in range(n):
        st = lr.train_batch()
        upd += st["update_s"]
    wall = time.perf_counter() - t0
    col = wall - upd
    if sim_rates:
        sim_rates.append(_sim_batch_rate(rc))
    res: dict[str, Any] = {
        "env_steps_per_s": round(n * rc.ppo.batch_size / wall, 1),
        "rollout_steps_per_s": round(n * rc.ppo.batch_size / max(col, 1e-9), 1),
        "update_s_per_batch": round(upd / n, 3),
        "swimmer": rc.swimmer, "hydro": rc.hydro, "batch": rc.ppo.batch_size, "batches": n,
        "torch_threads": rc.ppo.torch_threads, "sim_threads": rc.sim_threads,
        "hours_per_5M_steps": round(5e6 / (n * rc.ppo.batch_size / wall) / 3600, 2),
    }
    if sim_rates:
        sim = float(np.mean(sim_rates))
        res.update({"grid": rc.grid, "sim_batch_steps_per_s": [round(x, 1) for x in sim_rates],
                    "ratio_to_sim_batch": round(res["env_steps_per_s"] / sim, 3)})
    if not rc.is_swim or max_wall <= 0:
        return res

    # -- time to speed
    rc2 = config.replace(out=str(out / "to_speed"), ppo=config.ppo.replace(total_steps=10 ** 9))
    lr2 = build_learner(rc2)
    target = speed if speed is not None else 0.1 * lr2.driver.length
    t0 = time.perf_counter()
    reached, best, evals = None, -np.inf, 0
    while time.perf_counter() - t0 < max_wall:
        st = lr2.train_batch()
        if st.get("speed_toward_target", -np.inf) >= 0.8 * target:
            pol = FrozenPolicy.from_learner(lr2)
            sp = speed_of(pol.act, rc2.to_dict())
            evals += 1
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
