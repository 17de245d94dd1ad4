"""Simulator throughput (`make bench-sim`): one JSON object per line.

Wall-clock rates need an otherwise idle machine; control_steps_per_cpu_s (steps per CPU-second of
this process, all threads) is the per-core rate that stays meaningful when other work shares the
cores. Every measurement runs the five-link swimmer with the built-in travelling-wave gait at the same
settings as `make validate-sim` (SimSettings defaults), after one simulated second of warm-up so a
wake exists. Time is wall-clock around the C++ step calls only.
"""
from __future__ import annotations

import time

import numpy as np

from swimkit.simulate.gaits import traveling_wave
from swimkit.simulate.simulation import SimSettings, Simulation, SimulationBatch


def measure(hydro: str, grid: int, seconds: float, num_sims: int, threads: int, **overrides) -> dict:
    sims = [Simulation("five_link", SimSettings(hydro=hydro, grid=grid, **overrides)) for _ in range(num_sims)]
    for i, s in enumerate(sims):
        s.reset(heading=0.3 * i)
    batch = SimulationBatch(sims, threads)
    spec = sims[0].spec
    warm, steps = 30, max(1, int(round(seconds * 30)))
    iters, substeps, elapsed, cpu = [], [], 0.0, 0.0
    for k in range(warm + steps):
        targets = np.tile(traveling_wave(spec, k / 30.0), (num_sims, 1))
        t0, c0 = time.perf_counter(), time.process_time()
        rep = batch.step(targets)
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        if k >= warm:
            elapsed += dt
            cpu += dc
            iters.append(np.mean(rep["solver_iters_mean"]))
            substeps.append(np.mean(rep["substeps"]))
        if np.any(rep["diverged"]):
            raise RuntimeError(f"benchmark run diverged: {rep['reason']}")
    total = steps * num_sims / elapsed
    settings = sims[0].settings
    return {"bench": "sim", "swimmer": "five_link", "grid": grid if hydro == "cfd" else None, "hydro": hydro,
            "threads": threads, "simulations": num_sims, "control_steps_per_s": round(total, 1),
            "control_steps_per_s_per_core": round(total / threads, 1),
            # CPU seconds of this process (all its threads): robust when other work shares the cores.
            "control_steps_per_cpu_s": round(steps * num_sims / cpu, 1),
            "solver_iters_mean": round(float(np.mean(iters)), 2) if hydro == "cfd" else 0.0,
            "substeps_mean": round(float(np.mean(substeps)), 2), "solver_tol": settings.solver_tol,
            "cfl": settings.cfl, "advection": settings.advection, "measured_steps": steps * num_sims}


def run_benchmark(grids=(40, 80, 160), seconds: float = 3.0, threads: int = 2):
    for grid in grids:
        yield measure("cfd", grid, seconds, 1, 1)
        yield measure("cfd", grid, seconds, 2 * threads, threads)
    yield measure("simplified", 80, 4 * seconds, 1, 1)
    yield measure("simplified", 80, 4 * seconds, 32, 1)  # the per-core rate of a training batch
    yield measure("simplified", 80, 4 * seconds, 32, threads)
