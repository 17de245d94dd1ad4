"""Dataset-generation throughput against the simulator's own (``swimkit bench-dataset``).

Takes a swimmer, its gait policy and a grid; alternates, ``rounds`` times, ``make-dataset`` into a scratch
folder with ``bench-sim``'s 2-thread batch (4 simulations, 2 threads) at the same grid, and yields one
JSON-able dict per measurement and a summary with the ratio of the generator's simulated control steps
per second (kept and discarded frames) to the batch's. Alternating keeps the comparison fair on a host
whose speed drifts.
"""
from __future__ import annotations

import tempfile
import time
from typing import Any, Dict, Iterator

from .generate import DatasetSettings, generate


def run_bench(swimmer: str, policy: str, grid: int = 80, frames: int = 1200, rounds: int = 2,
              threads: int = 2, sims: int = DatasetSettings.sims, seconds: float = 3.0) -> Iterator[Dict[str, Any]]:
    from swimkit.simulate.bench import measure
    gen, ref = [], []
    for r in range(rounds):
        row = measure("cfd", grid, seconds, 2 * threads, threads)
        ref.append(row["control_steps_per_s"])
        yield {**row, "round": r}
        with tempfile.TemporaryDirectory() as tmp:
            s = DatasetSettings(swimmer, policy, grid=grid, frames=frames, shard_frames=frames, sims=sims, seed=r)
            t0 = time.perf_counter()
            m = generate(s, tmp, threads=threads, progress=False)
            wall = time.perf_counter() - t0
        simulated = m["summary"]["frames_kept"] + m["summary"]["frames_discarded"]
        gen.append(simulated / wall)
        yield {"bench": "dataset", "round": r, "swimmer": swimmer, "grid": grid, "threads": threads, "simulations": sims,
               "wall_s": round(wall, 2), "frames_kept": m["summary"]["frames_kept"], "frames_simulated": simulated,
               "simulated_steps_per_s": round(simulated / wall, 1), "kept_frames_per_s": round(m["summary"]["frames_kept"] / wall, 1)}
    yield {"bench": "dataset_vs_sim", "swimmer": swimmer, "grid": grid, "rounds": rounds,
           "dataset_steps_per_s": round(sum(gen) / len(gen), 1), "bench_sim_steps_per_s": round(sum(ref) / len(ref), 1),
           "ratio": round(sum(gen) / sum(ref), 3), "target": 0.8}
