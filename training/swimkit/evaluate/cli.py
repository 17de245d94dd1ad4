"""Subcommands of the evaluation stage for the ``swimkit`` CLI: ``add_subcommands(subparsers)``.

    swimkit gait-eval         8-target figure, rollout video and stats of a gait run; ``--full``: the
                              fluid evaluation (16 directions x 3 speeds x 2 starts, ``assess``)
    swimkit gait-publish      train and publish models/<swimmer>/gait_policy.{pt,onnx,json}, targets8.png;
                              ``--from-run RUN [--if-better]``: publish a finished run (if it scores higher)
    swimkit gait-card         add per-direction tables to a published policy's gait_eval.md
    swimkit eval-dd           a controller in the runtime beside its gait policy in the fluid (thesis Fig 4.1)
    swimkit publish-dd        export a direct-distillation run, evaluate it, write its card (models/<swimmer>/)
    swimkit eval-controllers  four columns: gait policy (fluid), DD and MM (runtime), search-based MM
    swimkit publish-mm        export a motion-matching run, evaluate it, write its card
    swimkit evaluate          every scene a game uses, judged by the body (``swimkit.evaluate.model``)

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

from . import model as evaluate_model  # noqa: E402
from . import refresh  # noqa: E402
from . import rejudge  # noqa: E402

from swimkit.gait.cli import (RUN_OPTION_DESTS, Judges, add_run_options, config_from_args, reporting,  # noqa: E402
                              stderr_log)
from swimkit.dataset.schema import DatasetError  # noqa: E402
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


# -- controllers -----------------------------------------------------------------------------------------
def _add_evaluation_options(e) -> None:
    """The evaluation's size and the figure, shared by eval-controllers and eval-dd."""
    e.add_argument("--directions", type=int, default=16)
    e.add_argument("--seconds", type=float, default=10.0)
    e.add_argument("--grid", type=int, default=80)
    e.add_argument("--long-frames", type=int, default=10_000)
    e.add_argument("--threads", type=int, default=2)
    e.add_argument("--figure", default=None, help="write the Fig 4.1-style PNG here")


def _eval_dd(a: argparse.Namespace) -> None:
    from .controller import evaluate, figure
    rows, paths = evaluate(a.model, a.policy, directions=a.directions, seconds=a.seconds, grid=a.grid,
                           long_frames=a.long_frames, threads=a.threads)
    for r in rows:
        print(json.dumps(r), flush=True)
    if a.figure:
        figure(rows, paths, a.figure, title=a.model)


def _publish_dd(a: argparse.Namespace) -> None:
    from .publish_dd import publish
    try:
        card = publish(a.run, a.models, evaluate_long=a.long_frames, grid=a.grid, threads=a.threads)
    except (DatasetError, ValueError, FileNotFoundError) as e:
        sys.exit(f"publish-dd: {e}")
    print(json.dumps({k: card[k] for k in ("onnx", "evaluation", "publish")}))


def _publish_mm(a: argparse.Namespace) -> None:
    from .publish_mm import publish_mm
    try:
        card = publish_mm(a.run, a.models, policy_rows=a.policy_rows, grid=a.grid, long_frames=a.long_frames,
                          threads=a.threads)
    except (DatasetError, ValueError, FileNotFoundError) as e:
        sys.exit(f"publish-mm: {e}")
    print(json.dumps({k: card[k] for k in ("onnx", "evaluation", "publish")}))


def _eval_controllers(a: argparse.Namespace) -> None:
    from .compare import evaluate_controllers, figure_controllers
    try:
        rows, paths = evaluate_controllers(a.mm, dd=a.dd, dataset=a.dataset, policy=a.policy,
                                           policy_rows=a.policy_rows, directions=a.directions, seconds=a.seconds,
                                           grid=a.grid, long_frames=a.long_frames, threads=a.threads)
    except (DatasetError, ValueError, FileNotFoundError) as e:
        sys.exit(f"eval-controllers: {e}")
    for r in rows:
        print(json.dumps(r), flush=True)
    if a.figure:
        figure_controllers(rows, paths, a.figure, title=a.mm)


def _add_controller_subcommands(sub: Any) -> None:
    p = sub.add_parser("publish-mm", help="export a trained run to models/<swimmer>/motion_matching.onnx, "
                                          "evaluate it and write its card")
    p.add_argument("run")
    p.add_argument("--models", default="models")
    p.add_argument("--policy-rows", default=None,
                   help="reuse the gait policy's direction rows of this card (a direct_distillation.json) "
                        "instead of simulating it again")
    p.add_argument("--grid", type=int, default=80)
    p.add_argument("--long-frames", type=int, default=10_000)
    p.add_argument("--threads", type=int, default=2)
    p.set_defaults(func=_publish_mm)

    e = sub.add_parser("eval-controllers", help="four columns: gait policy (fluid), DD and MM (runtime), "
                                                "search-based motion matching (JSON lines)")
    e.add_argument("--mm", required=True, help="motion_matching.onnx")
    e.add_argument("--dd", default=None, help="direct_distillation.onnx (column left out if absent)")
    e.add_argument("--dataset", required=True, help="the dataset the search baseline plays")
    e.add_argument("--policy", default=None, help="gait_policy.pt to simulate (or --policy-rows)")
    e.add_argument("--policy-rows", default=None, help="a card whose gait_policy direction rows to reuse")
    _add_evaluation_options(e)
    e.set_defaults(func=_eval_controllers)

    p = sub.add_parser("publish-dd", help="export a trained run to models/<swimmer>/direct_distillation.onnx, "
                                          "evaluate it and write its card")
    p.add_argument("run")
    p.add_argument("--models", default="models")
    p.add_argument("--grid", type=int, default=80)
    p.add_argument("--long-frames", type=int, default=10_000)
    p.add_argument("--threads", type=int, default=2)
    p.set_defaults(func=_publish_dd)

    e = sub.add_parser("eval-dd", help="a controller in the runtime beside its gait policy in the fluid (JSON lines)")
    e.add_argument("--model", required=True)
    e.add_argument("--policy", required=True)
    _add_evaluation_options(e)
    e.set_defaults(func=_eval_dd)


def add_subcommands(subparsers: Any) -> None:
    _add_gait_subcommands(subparsers)
    _add_controller_subcommands(subparsers)
    e = subparsers.add_parser("evaluate", help="judge controllers and gait policies by their bodies in every scene a "
                                                "game uses (JSON lines, cards, film strips; docs/evaluation.md)")
    evaluate_model.add_arguments(e)
    e.set_defaults(func=evaluate_model.main)
    r = subparsers.add_parser("refresh-cards", help="measure the shipped controller cards of models/<swimmer> folders "
                                                     "again under today's definitions (the body's convergence)")
    refresh.add_arguments(r)
    r.set_defaults(func=refresh.main)
    j = subparsers.add_parser("rejudge-cards", help="judge body cards again under today's targets from the metrics "
                                                    "they hold (nothing runs again; JSON lines)")
    rejudge.add_arguments(j)
    j.set_defaults(func=rejudge.main)
    b = subparsers.add_parser("evaluate-best", help="print which of the files scores best by the body cards "
                                                    "beside them (<stem>_evaluation.json; make unity-plugin's default)")
    b.add_argument("models", nargs="+")
    b.set_defaults(func=evaluate_model.best_main)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="swimkit", description="swimkit evaluation and publishing")
    add_subcommands(ap.add_subparsers(dest="command", required=True))
    return ap


def main(argv: list[str] | None = None) -> int:
    a = build_parser().parse_args(argv)
    return int(a.func(a) or 0)


if __name__ == "__main__":
    sys.exit(main())
