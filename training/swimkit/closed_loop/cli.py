"""Subcommands of the closed-loop stage: ``closed-loop-dd`` and ``closed-loop-mm`` (DAgger on a finished
``distil-dd`` or ``distil-mm`` run; both take the settings ``OPTIONS`` names).

Takes the command line; hands on one JSON line per iteration and a summary line on stdout; exit 1 with a
message naming the file or option on bad input.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from typing import Any, Callable, Dict

from swimkit.dataset.schema import DatasetError

from . import mm_dagger
from .dagger import ClosedLoopConfig, train

DEFAULTS = ClosedLoopConfig(base="", out="")
# the settings both commands take, with their help (defaults: ``ClosedLoopConfig``'s)
OPTIONS = (
    ("iterations", "rollout, label and fine-tune rounds"),
    ("steps", "optimiser steps per iteration"),
    ("runs", "command-sequence runs per iteration (besides the straight runs)"),
    ("startups", "runs from the start state toward directions between the evaluation's, "
                 "then under commands"),
    ("seconds", "length of each run"),
    ("half_life_s", "the label's offset from the data halves in this time (0: snap onto the data)"),
    ("root_half_life_s", "the same for the root's and the centre of mass's velocities "
                         "(0: the data's for the matched pose and command)"),
    ("neighbours", "recorded frames averaged per label"),
    ("root_match_weight", "weight of the root's and centre of mass's velocities in the nearest-frame search "
                          "(0: pose and command alone)"),
    ("control_weight", "weight of the control in the nearest-frame search"),
    ("replay_s", "the expert searches this often and plays its matches on between (0: every step)"),
    ("visited_weight", "loss weight of the visited windows against the recorded ones"),
    ("teacher_every_s", "a window of the teacher in the fluid starts from the visited state this often in "
                        "every run (0: none)"),
    ("teacher_weight", "loss weight of the teacher's windows against the recorded ones"),
    ("teacher_slow_every_s", "where a run asks less than the pace, the teacher's windows start this often "
                             "instead (0: --teacher-every-s everywhere)"),
    ("tie_weight", "weight of the pose-root tie on free-running visited windows (0: none)"),
    ("lr", "AdamW learning rate (constant)"), ("seed", ""))


def _run(a: argparse.Namespace, name: str, config: Callable[..., Any], train_fn: Callable[..., Dict[str, Any]]) -> None:
    fields = {f.name for f in dataclasses.fields(config)}
    cfg = config(**{k: v for k, v in vars(a).items() if k in fields})
    try:
        result = train_fn(cfg, resume=a.resume, progress=not a.quiet, command=["swimkit"] + sys.argv[1:])
    except (DatasetError, ValueError, FileNotFoundError) as e:
        sys.exit(f"{name}: {e}")
    for row in result.pop("rows"):
        print(json.dumps(row))
    print(json.dumps(result))


def _closed_loop_dd(a: argparse.Namespace) -> None:
    _run(a, "closed-loop-dd", ClosedLoopConfig, train)


def _closed_loop_mm(a: argparse.Namespace) -> None:
    _run(a, "closed-loop-mm", mm_dagger.MMClosedLoopConfig, mm_dagger.train)


def _parser(sub: Any, name: str, kind: str, publish: str) -> Any:
    """The subcommand ``name`` on a finished ``kind`` run, with the settings ``OPTIONS`` names."""
    t = sub.add_parser(name, help=f"closed-loop training (DAgger, the dataset as the expert) of a finished "
                                  f"{kind} run; publish the result with {publish} (resumable)")
    t.add_argument("base", help=f"a finished {kind} run folder")
    t.add_argument("--out", required=True, help="this stage's run folder")
    t.add_argument("--resume", action="store_true")
    for option, help_ in OPTIONS:
        default = getattr(DEFAULTS, option)
        t.add_argument(f"--{option.replace('_', '-')}", type=type(default), default=default,
                       help=f"{help_} (default {default})".strip())
    t.add_argument("--quiet", action="store_true")
    return t


def add_subcommands(sub: Any) -> None:
    t = _parser(sub, "closed-loop-dd", "distil-dd", "publish-dd")
    t.add_argument("--no-mirror", dest="mirror", action="store_false",
                   help="do not reflect half of every batch's windows left-right (the body is symmetric)")
    t.add_argument("--swing-weight", type=float, default=DEFAULTS.swing_weight,
                   help="weight of the limbs' swing on free-running visited windows against the recorded "
                        f"windows' (0: none; default {DEFAULTS.swing_weight})")
    t.set_defaults(func=_closed_loop_dd)
    t = _parser(sub, "closed-loop-mm", "distil-mm", "publish-mm")
    t.add_argument("--mirror", action="store_true",
                   help="also label each rollout reflected left-right (its phase replayed by the network)")
    t.add_argument("--pace-weight", type=float, default=mm_dagger.MMClosedLoopConfig.pace_weight,
                   help="weight of the pace on free-running visited windows: their mean speed held to the speed "
                        f"their command asks (0: none; default {mm_dagger.MMClosedLoopConfig.pace_weight})")
    t.add_argument("--beat-weight", type=float, default=mm_dagger.MMClosedLoopConfig.beat_weight,
                   help="weight of the stroke on the same free runs: their joints' beat held to at least the "
                        f"recorded windows' at the speed asked (0: none; default {mm_dagger.MMClosedLoopConfig.beat_weight})")
    t.set_defaults(func=_closed_loop_mm)

