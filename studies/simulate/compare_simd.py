"""The AVX2 advection kernel against the scalar one, in one build, alternated (`SimSettings.simd`).

    .venv/bin/python studies/simulate/compare_simd.py GRID ROUNDS

Each round runs the benchmark's own measurement (`swimkit.simulate.bench`, same settings as
`make bench-sim`, 3 simulated seconds) with each kernel; prints one JSON line with the median CFL
sub-steps per CPU-second of each and their ratio. Both kernels give identical numbers
(tests/simulate/test_simulation.py checks it), so the two runs see the same flow.
"""
import json
import statistics
import sys

import swimkit

swimkit.limit_blas_threads()
from swimkit.simulate.bench import measure  # noqa: E402

grid, rounds = int(sys.argv[1]), int(sys.argv[2])
rates: dict[bool, list[float]] = {True: [], False: []}
for _ in range(rounds):
    for simd in (True, False):
        m = measure("cfd", grid, 3.0, 1, 1, simd=simd)
        rates[simd].append(m["control_steps_per_cpu_s"] * m["substeps_mean"])
fast, slow = statistics.median(rates[True]), statistics.median(rates[False])
print(json.dumps({"grid": grid, "rounds": rounds, "substeps_per_cpu_s_simd": round(fast, 1),
                  "substeps_per_cpu_s_scalar": round(slow, 1), "ratio": round(fast / slow, 3)}))
