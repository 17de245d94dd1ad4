"""`swimkit` command line: one entry point for every stage of the pipeline."""
from __future__ import annotations

import argparse
import json
import sys

import swimkit

swimkit.limit_blas_threads()  # before anything imports numpy


def _demo(args):
    from swimkit.simulate.demo import run_demo
    print(json.dumps(run_demo(args.swimmer, args.out, seconds=args.seconds, hydro=args.hydro, grid=args.grid)))


def _validate(args):
    from swimkit.simulate.validate import run_validation
    table = run_validation(quick=args.quick, out_dir=args.out)
    print(json.dumps(table, indent=None))
    if not all(row["pass"] for row in table["checks"]):
        sys.exit(1)


def _bench(args):
    from swimkit.simulate.bench import run_benchmark
    for row in run_benchmark(grids=args.grids, seconds=args.seconds, threads=args.threads):
        print(json.dumps(row), flush=True)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="swimkit", description="Learned, physically based swimming animation.")
    sub = p.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="simulate a shipped swimmer with a built-in gait; write a PNG and a video")
    d.add_argument("--swimmer", default="five_link")
    d.add_argument("--hydro", default="cfd", choices=["cfd", "simplified"])
    d.add_argument("--grid", type=int, default=80)
    d.add_argument("--seconds", type=float, default=6.0)
    d.add_argument("--out", default="out/demo")
    d.set_defaults(func=_demo)

    v = sub.add_parser("validate-sim", help="print the simulator's validation table as JSON")
    v.add_argument("--quick", action="store_true", help="coarser, shorter runs (used by the test suite)")
    v.add_argument("--out", default="out/validation", help="folder for the validation figures")
    v.set_defaults(func=_validate)

    b = sub.add_parser("bench-sim", help="simulator throughput as JSON lines")
    b.add_argument("--grids", type=int, nargs="+", default=[40, 80, 160])
    b.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per measurement")
    b.add_argument("--threads", type=int, default=2)
    b.set_defaults(func=_bench)

    try:  # later stages register their own subcommands
        from swimkit.gait.cli import add_subcommands as add_gait
    except ImportError:
        add_gait = None
    if add_gait:
        add_gait(sub)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    main()
