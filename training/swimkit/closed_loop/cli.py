"""Subcommand of the closed-loop stage: ``closed-loop-dd`` (DAgger on a finished ``distil-dd`` run).

Takes the command line; hands on one JSON line per iteration and a summary line on stdout; exit 1 with a
message naming the file or option on bad input.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from typing import Any

from swimkit.dataset.schema import DatasetError

from .dagger import ClosedLoopConfig, train

DEFAULTS = ClosedLoopConfig(base="", out="")


def _closed_loop_dd(a: argparse.Namespace) -> None:
    fields = {f.name for f in dataclasses.fields(ClosedLoopConfig)}
    cfg = ClosedLoopConfig(**{k: v for k, v in vars(a).items() if k in fields})
    try:
        result = train(cfg, resume=a.resume, progress=not a.quiet, command=["swimkit"] + sys.argv[1:])
    except (DatasetError, ValueError, FileNotFoundError) as e:
        sys.exit(f"closed-loop-dd: {e}")
    for row in result.pop("rows"):
        print(json.dumps(row))
    print(json.dumps(result))


def add_subcommands(sub: Any) -> None:
    t = sub.add_parser("closed-loop-dd", help="closed-loop training (DAgger, the dataset as the expert) of a finished "
                                              "distil-dd run; publish the result with publish-dd (resumable)")
    t.add_argument("base", help="a finished distil-dd run folder")
    t.add_argument("--out", required=True, help="this stage's run folder")
    t.add_argument("--resume", action="store_true")
    for name, help_ in (("iterations", "rollout, label and fine-tune rounds"),
                        ("steps", "optimiser steps per iteration"),
                        ("runs", "command-sequence runs per iteration (besides the straight runs)"),
                        ("startups", "runs from the start state toward directions between the evaluation's, "
                                     "then under commands"),
                        ("seconds", "length of each run"),
                        ("half_life_s", "the label's offset from the data halves in this time (0: snap onto the data)"),
                        ("root_half_life_s", "the same for the root's and the centre of mass's velocities "
                                             "(0: the data's for the matched pose and command)"),
                        ("neighbours", "recorded frames averaged per label"),
                        ("control_weight", "weight of the control in the nearest-frame search"),
                        ("visited_weight", "loss weight of the visited windows against the recorded ones"),
                        ("lr", "AdamW learning rate (constant)"), ("seed", "")):
        default = getattr(DEFAULTS, name)
        t.add_argument(f"--{name.replace('_', '-')}", type=type(default), default=default,
                       help=f"{help_} (default {default})".strip())
    t.add_argument("--no-mirror", dest="mirror", action="store_false",
                   help="do not reflect half of every batch's windows left-right (the body is symmetric)")
    t.add_argument("--quiet", action="store_true")
    t.set_defaults(func=_closed_loop_dd)
