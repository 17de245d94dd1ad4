"""Two builds of the simulator core, timed in alternation on the same machine.

This host's speed drifts by tens of percent over minutes, so a speed-up is only believable as a
ratio measured in one run with both builds interleaved. Copy each build's extension module (after
`import swimkit._sim` has rebuilt it: build/<tag>/training/simulate_cpp/_sim*.so) somewhere, then:

    .venv/bin/python studies/simulate/compare_builds.py before.so after.so --grid 80 --rounds 5

Each measurement runs in a fresh process that loads the given module in place of swimkit._sim and
calls the benchmark's own measurement (`swimkit.simulate.bench`, same settings as `make bench-sim`).
With --concurrent both builds run at the same time, each pinned to its own core (the cores swap every
round): the host's drift then hits both alike, and the per-round ratio is what the summary's
median_round_ratio reports. Needs two idle cores; use it for single-threaded measurements.
Prints one JSON line per measurement and a summary line with the medians and their ratios. The
builds may round differently, and the wake is chaotic, so after the warm-up the two can be in flows
that need different numbers of CFL sub-steps: the cost per sub-step (`substeps_per_cpu_s`) is the
like-for-like figure, control steps per CPU-second what a user gets on this particular run.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

_CHILD = """
import importlib.util, json, sys
spec = importlib.util.spec_from_file_location("swimkit._sim", sys.argv[1])
mod = importlib.util.module_from_spec(spec)
sys.modules["swimkit._sim"] = mod
spec.loader.exec_module(mod)
import swimkit
swimkit._sim = mod
swimkit.limit_blas_threads()
# An older build lacks settings added since: pass it only the fields it has.
import dataclasses
import swimkit.simulate.simulation as S
_core_fields = set(dir(mod.SimSettings()))
S.asdict = lambda o: {k: v for k, v in dataclasses.asdict(o).items() if k in _core_fields or k in ("hydro", "advection", "extent")}
from swimkit.simulate.bench import measure
print(json.dumps(measure(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6]))))
"""


def _start(build: Path, args: list[str], core: int | None) -> subprocess.Popen:
    pin = (lambda: os.sched_setaffinity(0, {core})) if core is not None else None
    return subprocess.Popen([sys.executable, "-c", _CHILD, str(build.resolve()), *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=pin)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("builds", nargs=2, type=Path, help="two _sim extension modules (before, after)")
    ap.add_argument("--hydro", choices=["cfd", "simplified"], default="cfd")
    ap.add_argument("--grid", type=int, default=80)
    ap.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per measurement")
    ap.add_argument("--simulations", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--concurrent", action="store_true", help="run both builds at once, one per core")
    a = ap.parse_args()
    if a.concurrent and (a.threads != 1 or len(os.sched_getaffinity(0)) < 2):
        ap.error("--concurrent needs --threads 1 and two usable cores")
    for b in a.builds:
        if not b.is_file():
            ap.error(f"{b}: no such module file")
    rates: dict[str, list[float]] = {str(b): [] for b in a.builds}
    sub_rates: dict[str, list[float]] = {str(b): [] for b in a.builds}
    round_ratios: list[float] = []
    for r in range(a.rounds):
        args = [a.hydro, str(a.grid), str(a.seconds), str(a.simulations), str(a.threads)]
        if a.concurrent:
            cores = sorted(os.sched_getaffinity(0))[:2]
            if r % 2:
                cores.reverse()
            procs = [_start(b, args, core) for b, core in zip(a.builds, cores)]
        else:
            procs = []
        results = []
        for i, b in enumerate(a.builds):
            out = procs[i] if procs else _start(b, args, None)
            stdout, stderr = out.communicate()
            if out.returncode != 0:
                print(stderr, file=sys.stderr)
                return out.returncode
            m = json.loads(stdout.strip().splitlines()[-1])
            m.update(build=str(b), round=r)
            if a.concurrent:
                m["core"] = cores[i]
            rates[str(b)].append(m["control_steps_per_cpu_s"])
            m["substeps_per_cpu_s"] = round(m["control_steps_per_cpu_s"] * m["substeps_mean"], 1)
            sub_rates[str(b)].append(m["substeps_per_cpu_s"])
            results.append(m)
            print(json.dumps(m), flush=True)
        round_ratios.append(results[1]["substeps_per_cpu_s"] / results[0]["substeps_per_cpu_s"])
    before, after = (statistics.median(rates[str(b)]) for b in a.builds)
    sub_before, sub_after = (statistics.median(sub_rates[str(b)]) for b in a.builds)
    print(json.dumps({"summary": "medians", "hydro": a.hydro, "grid": a.grid, "rounds": a.rounds,
                      "control_steps_per_cpu_s": [before, after], "ratio": round(after / before, 3),
                      "substeps_per_cpu_s": [sub_before, sub_after], "substep_ratio": round(sub_after / sub_before, 3),
                      "median_round_ratio": round(statistics.median(round_ratios), 3),
                      "round_ratios": [round(x, 3) for x in round_ratios], "concurrent": a.concurrent}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
