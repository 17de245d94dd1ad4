"""The AVX2 advection kernel against the scalar one, in one build, alternated (`SimSettings.simd`).

    .venv/bin/python scripts/simulate/compare_simd.py GRID ROUNDS

Five-link swimmer, travelling wave, one simulated second of warm-up, then 90 control steps per
measurement; prints one JSON line with the median CFL sub-steps per CPU-second of each and their
ratio (both kernels give identical numbers: tests/simulate/test_simulation.py checks it).
"""
import swimkit; swimkit.limit_blas_threads()
import sys, time, statistics, json
import numpy as np
from swimkit.simulate.simulation import SimSettings, Simulation
from swimkit.simulate.gaits import traveling_wave
grid = int(sys.argv[1]); rounds = int(sys.argv[2])
rates = {True: [], False: []}
for r in range(rounds):
    for simd in (True, False):
        s = Simulation("five_link", SimSettings(grid=grid, simd=simd)); s.reset()
        for k in range(30): s.step(traveling_wave(s.spec, k / 30.0))
        sub, c0 = 0, time.process_time()
        for k in range(30, 120): sub += s.step(traveling_wave(s.spec, k / 30.0))["substeps"]
        rates[simd].append(sub / (time.process_time() - c0))
print(json.dumps({"grid": grid, "rounds": rounds, "substeps_per_cpu_s_simd": round(statistics.median(rates[True]), 1),
                  "substeps_per_cpu_s_scalar": round(statistics.median(rates[False]), 1),
                  "ratio": round(statistics.median(rates[True]) / statistics.median(rates[False]), 3)}))
