"""Subcommands of the distillation stage: ``distil-dd`` (train a direct-distillation controller); for
motion matching ``train-phase`` (the periodic autoencoder) and ``distil-mm`` (train). Publishing and
evaluating a controller (``publish-dd``, ``eval-dd``, ``publish-mm``, ``eval-controllers``) is the
evaluation stage's: ``swimkit.evaluate.cli``.

Takes the command line; hands on JSON lines on stdout; exit 1 with a message naming the file or option
on bad input.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from swimkit.dataset.schema import DatasetError


def _train(a: argparse.Namespace) -> None:
    from .train_dd import DDConfig, train
    cfg = DDConfig(dataset=a.dataset, out=a.out or f"runs/dd/{Path(a.dataset).name}", hidden=a.hidden, layers=a.layers,
                   encoder=a.encoder, window=a.window, warmup=a.warmup, tbptt=a.tbptt, batch=a.batch, steps=a.steps,
                   lr=a.lr, weight_decay=a.weight_decay, rollout_prob=a.rollout_prob, root_weight=a.root_weight,
                   speed_weight=a.speed_weight, eval_every=a.eval_every,
                   seed=a.seed)
    try:
        print(json.dumps(train(cfg, resume=a.resume, progress=not a.quiet, command=["swimkit"] + sys.argv[1:],
                               for_steps=a.for_steps, restart_stale=a.restart_stale,
                               allow_incomplete=a.allow_incomplete)))
    except (DatasetError, ValueError) as e:
        sys.exit(f"distil-dd: {e}")


def _train_phase(a: argparse.Namespace) -> None:
    from .phase import PhaseConfig, train_phase
    cfg = PhaseConfig(dataset=a.dataset, out=a.out or f"runs/phase/{Path(a.dataset).name}", channels=a.channels,
                      window=a.window, hidden=a.hidden, kernel=a.kernel, batch=a.batch, steps=a.steps, lr=a.lr,
                      seed=a.seed)
    try:
        print(json.dumps(train_phase(cfg, progress=not a.quiet, command=["swimkit"] + sys.argv[1:],
                                     allow_incomplete=a.allow_incomplete)))
    except (DatasetError, ValueError) as e:
        sys.exit(f"train-phase: {e}")


def _train_mm(a: argparse.Namespace) -> None:
    from .train_mm import MMConfig, train
    name = Path(a.dataset).name
    cfg = MMConfig(dataset=a.dataset, phase=a.phase or f"runs/phase/{name}", out=a.out or f"runs/mm/{name}",
                   experts=a.experts, hidden=a.hidden, gate_hidden=a.gate_hidden, transform=a.transform,
                   window=a.window, batch=a.batch, steps=a.steps, lr=a.lr, weight_decay=a.weight_decay,
                   rollout_prob=a.rollout_prob, direction_speed=a.direction_speed, path_share=a.path_share,
                   mirror_share=a.mirror_share, eval_every=a.eval_every, seed=a.seed)
    try:
        print(json.dumps(train(cfg, resume=a.resume, progress=not a.quiet, command=["swimkit"] + sys.argv[1:],
                               for_steps=a.for_steps, allow_incomplete=a.allow_incomplete)))
    except (DatasetError, ValueError, FileNotFoundError) as e:
        sys.exit(f"distil-mm: {e}")


def _add_allow_incomplete(t: argparse.ArgumentParser) -> None:
    t.add_argument("--allow-incomplete", action="store_true",
                   help="train on a dataset whose make-dataset run has not finished (refused without)")


def _add_run_args(t: argparse.ArgumentParser) -> None:
    """distil-mm's run and schedule options (named and defaulted as distil-dd's)."""
    t.add_argument("--resume", action="store_true")
    _add_allow_incomplete(t)
    t.add_argument("--for-steps", type=int, default=None, help="stop after this many steps (checkpointed; --resume later)")
    t.add_argument("--batch", type=int, default=32)
    t.add_argument("--steps", type=int, default=3000)
    t.add_argument("--lr", type=float, default=1e-3)
    t.add_argument("--weight-decay", type=float, default=1e-4)
    t.add_argument("--rollout-prob", type=float, default=0.5,
                   help="scheduled sampling: final probability of feeding back the own prediction (0: teacher forcing)")
    t.add_argument("--eval-every", type=int, default=250)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--quiet", action="store_true")


def _add_mm_subcommands(sub: Any) -> None:
    f = sub.add_parser("train-phase", help="train the periodic autoencoder (phase features) on a motion dataset")
    f.add_argument("--dataset", required=True)
    f.add_argument("--out", default=None, help="run folder (default runs/phase/<dataset folder name>)")
    f.add_argument("--channels", type=int, default=5)
    f.add_argument("--window", type=int, default=61, help="frames, odd")
    f.add_argument("--hidden", type=int, default=32)
    f.add_argument("--kernel", type=int, default=9)
    f.add_argument("--batch", type=int, default=64)
    f.add_argument("--steps", type=int, default=2000)
    f.add_argument("--lr", type=float, default=1e-3)
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--quiet", action="store_true")
    _add_allow_incomplete(f)
    f.set_defaults(func=_train_phase)

    t = sub.add_parser("distil-mm", help="train a motion-matching controller on a dataset and its phases (resumable)")
    t.add_argument("--dataset", required=True)
    t.add_argument("--phase", default=None, help="train-phase run folder (default runs/phase/<dataset folder name>)")
    t.add_argument("--out", default=None, help="run folder (default runs/mm/<dataset folder name>)")
    t.add_argument("--experts", type=int, default=4)
    t.add_argument("--hidden", type=int, default=64)
    t.add_argument("--gate-hidden", type=int, default=32)
    t.add_argument("--transform", type=int, default=64, help="trajectory transform width (0: no transform)")
    t.add_argument("--window", type=int, default=16)
    t.add_argument("--direction-speed", choices=("episode", "nominal"), default="episode",  # mm.DIRECTION_SPEEDS
                   help="pace of the training's straight-line designer trajectories: each episode's own mean "
                        "speed (default), or the dataset's mean speed everywhere")
    t.add_argument("--path-share", type=float, default=0.75,
                   help="share of training windows given the designer path (the rest: the straight direction)")
    t.add_argument("--mirror-share", type=float, default=0.0,
                   help="share of training windows reflected left-right, phase features negated (default 0)")
    _add_run_args(t)
    t.set_defaults(func=_train_mm)



def add_subcommands(sub: Any) -> None:
    _add_mm_subcommands(sub)
    t = sub.add_parser("distil-dd", help="train a direct-distillation controller on a motion dataset (resumable)")
    t.add_argument("--dataset", required=True)
    t.add_argument("--out", default=None, help="run folder (default runs/dd/<dataset folder name>)")
    t.add_argument("--resume", action="store_true")
    t.add_argument("--for-steps", type=int, default=None, help="stop after this many steps (checkpointed; --resume later)")
    t.add_argument("--restart-stale", action="store_true",
                   help="with --resume: a run made with other settings or dataset is moved aside and started over")
    _add_allow_incomplete(t)
    t.add_argument("--hidden", type=int, default=64)
    t.add_argument("--layers", type=int, default=2)
    t.add_argument("--encoder", type=int, default=64)
    t.add_argument("--window", type=int, default=48)
    t.add_argument("--warmup", type=int, default=8)
    t.add_argument("--tbptt", type=int, default=32)
    t.add_argument("--batch", type=int, default=32)
    t.add_argument("--steps", type=int, default=8000)
    t.add_argument("--lr", type=float, default=1e-3)
    t.add_argument("--weight-decay", type=float, default=1e-4)
    t.add_argument("--rollout-prob", type=float, default=0.5,
                   help="scheduled sampling: final probability of feeding back the own prediction (0: teacher forcing)")
    t.add_argument("--root-weight", type=float, default=5.0,
                   help="loss weight of the root's velocities relative to the other state entries")
    t.add_argument("--speed-weight", type=float, default=0.0,
                   help="weigh each frame by its desired speed ** -W (0: all alike; speed-conditioned datasets)")
    t.add_argument("--eval-every", type=int, default=250)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--quiet", action="store_true")
    t.set_defaults(func=_train)
