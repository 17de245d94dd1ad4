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


def _gait_policy(swimmer: str, models: str):
    """The shipped gait policy of ``swimmer`` as (act, TaskSettings), or (None, None) if there is none."""
    from pathlib import Path
    path = Path(models) / swimmer / "gait_policy.pt"
    if not path.is_file():
        return None, None
    from swimkit.gait.drivers import task_settings_for
    from swimkit.gait.teacher import Teacher
    teacher = Teacher.load(path)
    return teacher.act, task_settings_for(teacher.run_config)


def _stability(args):
    from pathlib import Path
    from swimkit.simulate import stability
    from tqdm import tqdm
    out = Path(args.out) if args.out else None
    if out:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("")  # one run per file: replay indices count from this run's first divergence
    jobs = [(s, g, c) for s in args.swimmers for g in args.grids for c in args.checks]
    bad = 0
    with tqdm(jobs, desc="stability", unit="run", disable=args.quiet) as bar:
        for swimmer, grid, check in bar:
            bar.set_postfix_str(f"{swimmer} {grid}^2 {check}")
            if check == "policy":
                act, task = _gait_policy(swimmer, args.models)
                if act is None:
                    row = {"check": "policy", "swimmer": swimmer, "grid": grid, "skipped": "no gait_policy.pt"}
                else:
                    row = stability.policy_rollouts(swimmer, grid, act, task, directions=args.directions,
                                                    seconds=args.seconds, threads=args.threads)
            elif check == "random":
                row = stability.random_actuation(swimmer, grid, sims=args.sims, steps=args.episode_steps,
                                                 episodes=args.episodes, seed=args.seed, threads=args.threads)
            else:
                row = stability.passive_energy(swimmer, grid, seconds=args.passive_seconds, seed=args.seed)
            bad += int(row.get("divergences", 0) > 0 or row.get("passed") is False)
            line = json.dumps(row)
            print(json.dumps({k: v for k, v in row.items() if k != "failures"}), flush=True)
            if out:
                with out.open("a") as f:
                    f.write(line + "\n")
    summary = {"summary": True, "runs": len(jobs), "failed_runs": bad}
    print(json.dumps(summary), flush=True)
    if bad:
        sys.exit(1)


def _stability_replay(args):
    from pathlib import Path
    from swimkit.simulate import stability
    lines = [json.loads(x) for x in Path(args.results).read_text().splitlines() if x.strip()]
    records = [f for row in lines for f in row.get("failures", [])]
    if not records:
        sys.exit(f"{args.results}: no diverged run recorded")
    if not 0 <= args.index < len(records):
        sys.exit(f"--index {args.index}: {args.results} records {len(records)} diverged runs (0..{len(records) - 1})")
    rec = records[args.index]
    act, task = _gait_policy(rec["swimmer"], args.models) if rec["check"] == "policy" else (None, None)
    for row in stability.replay(rec, act, task):
        print(json.dumps(row), flush=True)


def _check_controller(args):
    from swimkit.export.checker import run
    sys.exit(run(args))


def _fuzz_configs(args):
    from pathlib import Path
    from swimkit.simulate.config_fuzz import fuzz

    class Lines:  # every case line to stdout and, with --out, to the file
        def __init__(self, path):
            self.file = None
            if path:
                Path(path).parent.mkdir(parents=True, exist_ok=True)
                self.file = open(path, "w")

        def write(self, line):
            sys.stdout.write(line)
            if self.file:
                self.file.write(line)

        def flush(self):
            sys.stdout.flush()
            if self.file:
                self.file.flush()

    out = Lines(args.out)
    summary = fuzz(args.cases, seed=args.seed, out=out)
    out.write(json.dumps(summary) + "\n")
    out.flush()
    if summary["failures"]:
        sys.exit(1)


def _render_school(args):
    from swimkit.evaluate.school import default_model, render_demo
    for line in render_demo(args.model or default_model(), args.out, members=args.members, seconds=args.seconds,
                            crowd=args.crowd, crowd_seconds=args.crowd_seconds, frames=args.frames, fps=args.fps):
        print(json.dumps(line), flush=True)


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

    st = sub.add_parser("stability", help="stability suite of the coupled solve (JSON lines; exit 1 on any failure)")
    st.add_argument("--swimmers", nargs="+", default=["five_link", "four_link", "goldfish", "alien", "four_legged"])
    st.add_argument("--grids", type=int, nargs="+", default=[40, 80, 160])
    st.add_argument("--checks", nargs="+", default=["policy", "random", "passive"], choices=["policy", "random", "passive"])
    st.add_argument("--directions", type=int, default=16, help="policy: target directions")
    st.add_argument("--seconds", type=float, default=10.0, help="policy: seconds per rollout")
    st.add_argument("--sims", type=int, default=16, help="random: simulations per episode round")
    st.add_argument("--episode-steps", type=int, default=300, help="random: control steps per episode")
    st.add_argument("--episodes", type=int, default=5, help="random: episode rounds (16 x 300 x 5 = 24,000 steps)")
    st.add_argument("--passive-seconds", type=float, default=3.0)
    st.add_argument("--seed", type=int, default=0)
    st.add_argument("--threads", type=int, default=2)
    st.add_argument("--models", default="models", help="folder with <swimmer>/gait_policy.pt")
    st.add_argument("--out", default="out/stability/results.jsonl", help="full rows incl. replay records (rewritten, one line per run as it finishes)")
    st.add_argument("--quiet", action="store_true", help="no progress bar")
    st.set_defaults(func=_stability)

    rp = sub.add_parser("stability-replay", help="replay one diverged run of a stability results file with sub-step traces")
    rp.add_argument("results", help="a results.jsonl written by `swimkit stability`")
    rp.add_argument("--index", type=int, default=0, help="which recorded divergence (in file order)")
    rp.add_argument("--models", default="models")
    rp.set_defaults(func=_stability_replay)

    c = sub.add_parser("check-controller", help="check ONNX controllers against the controller contract "
                                                "(docs/controller_contract.md)")
    try:
        from swimkit.export.checker import add_arguments as add_check
    except ImportError:  # the export stage needs the [learn] extras (onnx)
        c.add_argument("args", nargs=argparse.REMAINDER)
        c.set_defaults(func=lambda a: sys.exit("check-controller needs onnx: pip install -e '.[learn]'"))
    else:
        add_check(c)
        c.set_defaults(func=_check_controller)

    fz = sub.add_parser("fuzz-configs", help="mutated swimmer configs: rejected with a named field or simulated safely "
                                             "(JSON line per case, summary last; exit 1 on any failure)")
    fz.add_argument("--cases", type=int, default=10000)
    fz.add_argument("--seed", type=int, default=0)
    fz.add_argument("--out", default=None, help="also write the lines to this file")
    fz.set_defaults(func=_fuzz_configs)

    rs = sub.add_parser("render-school", help="the demo's school (one loop of its path around obstacles) beside a "
                                              "1,000-member one, run by the runtime library: a GIF and quality JSON lines")
    rs.add_argument("--model", default=None, help="controller ONNX file with its .domain sidecar (default: the one "
                                                  "the Unity package leads with)")
    rs.add_argument("--out", default="out/demo/school.gif")
    rs.add_argument("--members", type=int, default=16)
    rs.add_argument("--seconds", type=float, default=0.0, help="seconds of the school (0: one whole loop)")
    rs.add_argument("--crowd", type=int, default=1000, help="members of the second panel's dense school (0: none)")
    rs.add_argument("--crowd-seconds", type=float, default=90.0)
    rs.add_argument("--frames", type=int, default=90, help="frames of the time-lapse")
    rs.add_argument("--fps", type=int, default=10)
    rs.set_defaults(func=_render_school)

    try:  # later stages register their own subcommands
        from swimkit.gait.cli import add_subcommands as add_gait
    except ImportError:
        add_gait = None
    try:  # the evaluation stage, which also judges what the gait commands make (swimkit.gait.cli.Judges)
        from swimkit.evaluate.cli import add_subcommands as add_evaluate, gait_judges
    except ImportError:
        add_evaluate = gait_judges = None
    if add_gait:
        add_gait(sub, gait_judges() if gait_judges else None)
    try:
        from swimkit.dataset.cli import add_subcommands as add_dataset
    except ImportError:
        add_dataset = None
    if add_dataset:
        add_dataset(sub)
    try:
        from swimkit.distil.cli import add_subcommands as add_distil
    except ImportError:
        add_distil = None
    if add_distil:
        add_distil(sub)
    if add_evaluate:
        add_evaluate(sub)
    try:
        from swimkit.closed_loop.cli import add_subcommands as add_closed_loop
    except ImportError:
        add_closed_loop = None
    if add_closed_loop:
        add_closed_loop(sub)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    main()
