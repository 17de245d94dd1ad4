"""Subcommands of the evaluation stage for the ``swimkit`` CLI: ``add_subcommands(subparsers)``.

    swimkit gait-eval         8-target figure, rollout video and stats of a gait run; ``--full``: the
                              fluid evaluation (16 directions x 3 speeds x 2 starts, ``assess``)
    swimkit gait-publish      train and publish models/<swimmer>/gait_policy.{pt,onnx,json}, targets8.png;
                              ``--from-run RUN [--if-better]``: publish a finished run (if it scores higher)
    swimkit gait-card         add per-direction tables to a published policy's gait_eval.md

Takes the command line; hands on JSON lines on stdout (exit 1 with a message naming the file or option
on bad input). The gait commands take the gait stage's run options (``swimkit.gait.cli.add_run_options``,
one ``RunConfig`` by ``config_from_args``). Also ``gait_judges()``: the evaluations the gait stage's own
commands run on what they make (``swimkit.gait.cli.Judges``), which ``swimkit.cli`` hands to them.

Standalone: ``python -m swimkit.evaluate.cli <subcommand> ...``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import swimkit

swimkit.limit_blas_threads()  # before anything imports numpy

from swimkit.gait.cli import (RUN_OPTION_DESTS, Judges, add_run_options, config_from_args, reporting,  # noqa: E402
                              stderr_log)
from swimkit.gait.options import ConfigError  # noqa: E402

from . import assess as A  # noqa: E402
from . import gait_rollouts as G  # noqa: E402


def gait_judges() -> Judges:
    """The gait commands' evaluations: train-gait's ``evaluate_run``, gait-prior's ``assess`` at a grid,
    gait-bench's ``mean_speed_toward_targets`` (looked up when called)."""
    return Judges(run=lambda run, video: G.evaluate_run(run, video=video),
                  prior=lambda policy, rc, grid, log: A.assess(policy, rc, A.AssessSettings(grid=grid), progress=log),
                  speed=lambda act, rc: G.mean_speed_toward_targets(act, rc))


# -- gait policies ---------------------------------------------------------------------------------------
def cmd_gait_eval(a: argparse.Namespace) -> int:
    if a.swimmer is not None and not a.full:
        raise ConfigError("--swimmer swims another body in the full evaluation: add --full")
    if not a.full:
        print(json.dumps(G.evaluate_run(a.run, video=not a.no_video, out_dir=a.out), default=str))
        return 0
    st = A.AssessSettings(grid=a.grid, directions=a.directions, seconds=a.seconds, threads=a.threads)
    for line in A.assess_run(a.run, st, out_dir=a.out, video=not a.no_video, log=stderr_log, swimmer=a.swimmer):
        print(json.dumps(line, default=str), flush=True)
    return 0


def cmd_gait_publish(a: argparse.Namespace) -> int:
    from .gait_publish import publish, publish_if_better, train_and_publish

    if a.from_run:
        given = sorted(RUN_OPTION_DESTS & set(vars(a)))
        if given:
            raise ConfigError(f"--from-run publishes that folder's recorded run; drop {given}")
        if a.if_better:
            info = publish_if_better(Path(a.from_run), Path(a.models), A.AssessSettings(grid=a.eval_grid),
                                     video=not a.no_video, log=stderr_log)
        else:
            info = publish(Path(a.from_run), Path(a.models), video=not a.no_video)
    else:
        rc = config_from_args(a)
        rc = rc.replace(out=f"runs/models/{rc.swimmer}_s{rc.ppo.seed}")
        info = train_and_publish(rc, Path(a.models), video=not a.no_video, log=stderr_log)
    print(json.dumps(info, default=str))
    return 0


def cmd_gait_card(a: argparse.Namespace) -> int:
    from .gait_publish import card_tables_add

    try:
        info = card_tables_add(Path(a.models), a.swimmer, Path(a.eval_dir))
    except (FileNotFoundError, ValueError) as e:
        raise ConfigError(str(e)) from None
    print(json.dumps(info))
    return 0


def _add_gait_subcommands(subparsers: Any) -> None:
    p = subparsers.add_parser("gait-eval", help="8-target figure, rollout video and stats of a run; --full: "
                                                "16 directions x 3 speeds x 2 starts in the fluid (JSON lines)")
    p.add_argument("run", help="run folder or checkpoint (gait_policy.pt)")
    p.add_argument("--out", default=None, help="output folder (default: the run folder)")
    p.add_argument("--no-video", action="store_true")
    p.add_argument("--full", action="store_true",
                   help="the full evaluation (swimkit.evaluate.assess): a JSON line per start x speed x direction, "
                        "then one per start x speed and a verdict; targets16.png, targets4.mp4, assess.json")
    p.add_argument("--grid", type=int, default=80, help="--full: fluid grid cells per side (80)")
    p.add_argument("--directions", type=int, default=16, help="--full: target directions (16)")
    p.add_argument("--seconds", type=float, default=10.0, help="--full: seconds per episode (10)")
    p.add_argument("--threads", type=int, default=2, help="--full: simulator threads (2)")
    p.add_argument("--swimmer", default=None, metavar="NAME|YAML",
                   help="--full: swim the policy on this body instead of its recorded one (as many joints); "
                        "write the results elsewhere with --out")
    p.set_defaults(func=reporting(cmd_gait_eval))

    p = subparsers.add_parser("gait-publish", help="train and publish models/<swimmer>/gait_policy.*")
    add_run_options(p)
    p.add_argument("--from-run", default=None, help="publish this run folder instead of training")
    p.add_argument("--if-better", action="store_true",
                   help="with --from-run: publish only if the fluid evaluation (gait-eval --full) rates the run's "
                        "policy above the shipped one, keeping its course and scoring as well on 15 held-out directions "
                        "(docs/gait_fluid.md, 'Evaluation'); adds gait_eval.json, targets16.png, targets4.mp4")
    p.add_argument("--eval-grid", type=int, default=80, help="--if-better: the evaluation's fluid grid (80)")
    p.add_argument("--models", default="models", help="folder of the published models")
    p.add_argument("--no-video", action="store_true", help="skip the rollout video")
    p.set_defaults(func=reporting(cmd_gait_publish))

    p = subparsers.add_parser("gait-card", help="rewrite models/<swimmer>/gait_eval.md with the per-direction tables "
                                                "of an evaluation of its shipped policy")
    p.add_argument("swimmer", help="swimmer whose published card to rewrite")
    p.add_argument("eval_dir", help="folder of gait-eval --full's assess.jsonl for that policy, with the card's settings")
    p.add_argument("--models", default="models", help="folder of the published models")
    p.set_defaults(func=reporting(cmd_gait_card))


def add_subcommands(subparsers: Any) -> None:
    _add_gait_subcommands(subparsers)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="swimkit", description="swimkit evaluation and publishing")
    add_subcommands(ap.add_subparsers(dest="command", required=True))
    return ap


def main(argv: list[str] | None = None) -> int:
    a = build_parser().parse_args(argv)
    return int(a.func(a) or 0)


if __name__ == "__main__":
    sys.exit(main())
