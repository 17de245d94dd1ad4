"""Subcommands of the distillation stage: ``distil-dd`` (train), ``publish-dd`` (export + evaluate + card),
``eval-dd`` (the Fig 4.1 evaluation of any controller file beside its gait policy).

JSON lines on stdout; exit 1 with a message naming the file or option on bad input.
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
                   eval_every=a.eval_every,
                   seed=a.seed)
    try:
        print(json.dumps(train(cfg, resume=a.resume, progress=not a.quiet, command=["swimkit"] + sys.argv[1:],
                               for_steps=a.for_steps, restart_stale=a.restart_stale)))
    except (DatasetError, ValueError) as e:
        sys.exit(f"distil-dd: {e}")


def _eval(a: argparse.Namespace) -> None:
    from .evaluate import evaluate, figure
    rows, paths = evaluate(a.model, a.policy, directions=a.directions, seconds=a.seconds, grid=a.grid,
                           long_frames=a.long_frames, threads=a.threads)
    for r in rows:
        print(json.dumps(r), flush=True)
    if a.figure:
        figure(rows, paths, a.figure, title=a.model)


def _publish(a: argparse.Namespace) -> None:
    from .publish import publish
    try:
        card = publish(a.run, a.models, evaluate_long=a.long_frames, grid=a.grid, threads=a.threads)
    except (DatasetError, ValueError, FileNotFoundError) as e:
        sys.exit(f"publish-dd: {e}")
    print(json.dumps({k: card[k] for k in ("onnx", "evaluation")}))


def add_subcommands(sub: Any) -> None:
    t = sub.add_parser("distil-dd", help="train a direct-distillation controller on a motion dataset (resumable)")
    t.add_argument("--dataset", required=True)
    t.add_argument("--out", default=None, help="run folder (default runs/dd/<dataset folder name>)")
    t.add_argument("--resume", action="store_true")
    t.add_argument("--for-steps", type=int, default=None, help="stop after this many steps (checkpointed; --resume later)")
    t.add_argument("--restart-stale", action="store_true",
                   help="with --resume: a run made with other settings or dataset is moved aside and started over")
    t.add_argument("--hidden", type=int, default=64)
    t.add_argument("--layers", type=int, default=2)
    t.add_argument("--encoder", type=int, default=64)
    t.add_argument("--window", type=int, default=48)
    t.add_argument("--warmup", type=int, default=8)
    t.add_argument("--tbptt", type=int, default=32)
    t.add_argument("--batch", type=int, default=32)
    t.add_argument("--steps", type=int, default=3000)
    t.add_argument("--lr", type=float, default=1e-3)
    t.add_argument("--weight-decay", type=float, default=1e-4)
    t.add_argument("--rollout-prob", type=float, default=0.5,
                   help="scheduled sampling: final probability of feeding back the own prediction (0: teacher forcing)")
    t.add_argument("--root-weight", type=float, default=5.0,
                   help="loss weight of the root's velocities relative to the other state entries")
    t.add_argument("--eval-every", type=int, default=250)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--quiet", action="store_true")
    t.set_defaults(func=_train)

    p = sub.add_parser("publish-dd", help="export a trained run to models/<swimmer>/direct_distillation.onnx, "
                                          "evaluate it and write its card")
    p.add_argument("run")
    p.add_argument("--models", default="models")
    p.add_argument("--grid", type=int, default=80)
    p.add_argument("--long-frames", type=int, default=10_000)
    p.add_argument("--threads", type=int, default=2)
    p.set_defaults(func=_publish)

    e = sub.add_parser("eval-dd", help="a controller in the runtime beside its gait policy in the fluid (JSON lines)")
    e.add_argument("--model", required=True)
    e.add_argument("--policy", required=True)
    e.add_argument("--directions", type=int, default=16)
    e.add_argument("--seconds", type=float, default=10.0)
    e.add_argument("--grid", type=int, default=80)
    e.add_argument("--long-frames", type=int, default=10_000)
    e.add_argument("--threads", type=int, default=2)
    e.add_argument("--figure", default=None, help="write the Fig 4.1-style PNG here")
    e.set_defaults(func=_eval)
