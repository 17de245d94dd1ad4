"""Gait subcommands for the ``swimkit`` CLI: ``add_subcommands(subparsers)``.

    swimkit train-gait       train one gait policy (any continuous gymnasium env with --env)
    swimkit gait-eval        8-target trajectory figure + rollout video + stats for a run
    swimkit gait-experiment  thesis Fig 4.4 / Table 4.1: curriculum vs plain PPO over seeds
    swimkit gait-bench       training throughput and time-to-speed (one JSON line)
    swimkit gait-compare     side by side with stable-baselines3 PPO at equal budget
    swimkit gait-publish     train + publish models/<swimmer>/gait_policy.{pt,onnx,json}, targets8.png

Standalone: ``python -m swimkit.gait.cli <subcommand> ...``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import swimkit

swimkit.limit_blas_threads()  # before anything imports numpy


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--swimmer", default="five_link", help="swimmer config name")
    p.add_argument("--hydro", choices=["cfd", "simplified"], default="simplified",
                   help="hydrodynamics model (simplified is far cheaper)")
    p.add_argument("--grid", type=int, default=80, help="fluid grid cells per side (cfd)")
    p.add_argument("--env", default=None, metavar="ID",
                   help="train on another registered gymnasium env with a Box action space")
    p.add_argument("--num-envs", type=int, default=None, help="parallel episodes per batch (32)")
    p.add_argument("--num-steps", type=int, default=None, help="steps per episode per batch (256)")
    p.add_argument("--sim-threads", type=int, default=2, help="threads of the simulator batch")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override any PPOConfig field, e.g. --set gae_lambda=0.9 (repeatable)")
    p.add_argument("--aid", action="append", default=[], metavar="NAME=VALUE",
                   help="override any AidConfig field, e.g. --aid stage_steps=100000")
    p.add_argument("--no-curriculum", action="store_true", help="plain PPO: no aid velocity")
    p.add_argument("--no-slerp", action="store_true", help="feed the goal direction directly")
    p.add_argument("--no-retry", action="store_true", help="no retry from earlier states")
    p.add_argument("--no-init-variation", action="store_true", help="fixed heading, no initial speed")
    p.add_argument("--no-gait-priors", action="store_true", help="do not tie mirrored/synced joints")
    p.add_argument("--clock-hz", type=float, default=0.0, metavar="HZ",
                   help="observe a gait clock (sin, cos) of this frequency (0: thesis observation)")
    p.add_argument("--action-smoothing", type=float, default=1.0, metavar="B",
                   help="actuator control follows the action by u += B (a - u) per step (1: thesis)")


def _aid_override(aids: Any, item: str) -> Any:
    from dataclasses import fields, replace
    name, _, raw = item.partition("=")
    types = {f.name: f for f in fields(aids)}
    if name not in types:
        raise SystemExit(f"unknown aid option {name!r}; options: {sorted(types)}")
    cur = getattr(aids, name)
    if isinstance(cur, bool):
        val: Any = raw.lower() in ("1", "true", "yes", "on")
    elif isinstance(cur, int):
        val = int(float(raw))
    elif isinstance(cur, float):
        val = float(raw)
    elif isinstance(cur, tuple):
        val = tuple(float(x) for x in raw.split(","))
    else:
        val = raw
    try:
        return replace(aids, **{name: val})
    except ValueError as e:  # AidConfig's own checks (aid_mode, goal_spread)
        raise SystemExit(f"--aid {item}: {e}") from None


def run_config_from_args(a: argparse.Namespace, steps: int, seed: int, out: str):
    from .aids import AidConfig
    from .drivers import SWIM_ENV_ID
    from .ppo import PPOConfig, parse_override
    from .train import RunConfig

    ppo = PPOConfig(total_steps=int(steps), seed=int(seed))
    if a.num_envs:
        ppo = ppo.replace(num_envs=a.num_envs)
    if a.num_steps:
        ppo = ppo.replace(num_steps=a.num_steps)
    for item in a.set:
        ppo = parse_override(ppo, item)
    aids = AidConfig(curriculum=not a.no_curriculum, slerp=not a.no_slerp, retry=not a.no_retry,
                     init_variation=not a.no_init_variation, gait_priors=not a.no_gait_priors)
    for item in a.aid:
        aids = _aid_override(aids, item)
    if aids.stage_steps <= 0:
        from dataclasses import replace
        from .aids import auto_stage_steps
        aids = replace(aids, stage_steps=auto_stage_steps(steps, ppo.batch_size))
    return RunConfig(env_id=a.env or SWIM_ENV_ID, swimmer=a.swimmer, hydro=a.hydro, grid=a.grid,
                     sim_threads=a.sim_threads, clock_hz=a.clock_hz, action_smoothing=a.action_smoothing, out=out, ppo=ppo, aids=aids,
                     max_episode_steps=ppo.num_steps if a.env is None else 256)


def cmd_train(a: argparse.Namespace) -> int:
    from .train import train

    name = a.env.replace("/", "_") if a.env else a.swimmer
    out = a.out or f"runs/gait/{name}_s{a.seed}"
    rc = run_config_from_args(a, a.steps, a.seed, out)
    rc.checkpoint_every = a.checkpoint_every
    summary = train(rc, resume=a.resume, progress=not a.no_progress, plot=True,
                    log=lambda m: print(m, file=sys.stderr))
    if rc.is_swim and not a.no_eval:
        from .evaluate import evaluate_run
        summary["eval"] = evaluate_run(out, video=not a.no_video)
    print(json.dumps(summary, default=str))
    return 0


def cmd_eval(a: argparse.Namespace) -> int:
    from .evaluate import evaluate_run
    print(json.dumps(evaluate_run(a.run, video=not a.no_video, out_dir=a.out), default=str))
    return 0


def cmd_experiment(a: argparse.Namespace) -> int:
    from .experiment import run_experiment
    res = run_experiment(swimmers=a.swimmers, seeds=list(range(a.seeds)), steps=a.steps, hydro=a.hydro,
                         out=a.out, args=a)
    print(json.dumps(res, default=str))
    return 0


def cmd_bench(a: argparse.Namespace) -> int:
    from .bench import run_bench
    print(json.dumps(run_bench(a), default=str))
    return 0


def cmd_compare(a: argparse.Namespace) -> int:
    from .compare import run_compare
    line = json.dumps(run_compare(a), default=str)
    print(line)
    # Kept with the runs too, so gait-compare-summary can read every seed without a saved log.
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "results.jsonl", "a") as f:
        f.write(line + "\n")
    return 0


def cmd_compare_summary(a: argparse.Namespace) -> int:
    from .compare_stats import paired_summary, read_results
    try:
        summary = paired_summary(read_results(a.files), metric=a.metric, margin=a.margin)
    except (OSError, ValueError) as e:
        raise SystemExit(f"gait-compare-summary: {e}")
    print(json.dumps(summary))
    return 0


def cmd_publish(a: argparse.Namespace) -> int:
    from .publish import main as publish_main
    argv = ["--swimmer", a.swimmer, "--steps", str(a.steps), "--seed", str(a.seed), "--hydro", a.hydro]
    if a.from_run:
        argv += ["--from-run", a.from_run]
    return publish_main(argv)


def add_subcommands(subparsers: Any) -> None:
    p = subparsers.add_parser("train-gait", help="learn a swimmer's gait policy with PPO")
    _add_common(p)
    p.add_argument("--steps", type=int, default=1_000_000, help="env steps (all envs together)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None, help="run folder (default runs/gait/<swimmer>_s<seed>)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint")
    p.add_argument("--checkpoint-every", type=int, default=5, help="PPO updates between checkpoints")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-eval", action="store_true", help="skip the 8-target evaluation and video")
    p.add_argument("--no-video", action="store_true", help="skip the rollout video")
    p.set_defaults(func=cmd_train)

    p = subparsers.add_parser("gait-eval", help="8-target figure, rollout video and stats of a run")
    p.add_argument("run", help="run folder or checkpoint")
    p.add_argument("--out", default=None, help="output folder (default: the run folder)")
    p.add_argument("--no-video", action="store_true")
    p.set_defaults(func=cmd_eval)

    p = subparsers.add_parser("gait-experiment", help="curriculum vs plain PPO (thesis Fig 4.4 / Table 4.1)")
    _add_common(p)
    p.add_argument("--swimmers", nargs="+", default=["four_link", "four_legged"])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--out", default="runs/experiment_curriculum")
    p.add_argument("--jobs", type=int, default=1, help="runs in parallel (each with --sim-threads)")
    p.add_argument("--eval-episodes", type=int, default=16, help="unaided evaluation episodes per run")
    p.add_argument("--eval-only", action="store_true", help="only evaluate the runs already in --out")
    p.set_defaults(func=cmd_experiment)

    p = subparsers.add_parser("gait-bench", help="training throughput + time to a target speed")
    _add_common(p)
    p.add_argument("--steps", type=int, default=3 * 8192, help="steps for the throughput part")
    p.add_argument("--speed", type=float, default=None,
                   help="speed toward target (m/s) five_link must reach; default 0.1 * length")
    p.add_argument("--max-wall", type=float, default=900.0, help="give up time-to-speed after this (s)")
    p.add_argument("--out", default="runs/bench")
    p.set_defaults(func=cmd_bench)

    p = subparsers.add_parser("gait-publish", help="train and publish models/<swimmer>/gait_policy.*")
    p.add_argument("--swimmer", required=True)
    p.add_argument("--steps", type=int, default=1_000_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--hydro", choices=["cfd", "simplified"], default="simplified")
    p.add_argument("--from-run", default=None, help="publish this run folder instead of training")
    p.set_defaults(func=cmd_publish)

    p = subparsers.add_parser("gait-compare", help="side by side with stable-baselines3 PPO")
    _add_common(p)
    p.add_argument("--steps", type=int, default=200_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/compare_sb3")
    p.add_argument("--side", choices=["both", "ours", "sb3"], default="both",
                   help="run one trainer only (e.g. ours with a --set override against SB3 runs already made)")
    p.set_defaults(func=cmd_compare)

    p = subparsers.add_parser("gait-compare-summary",
                              help="paired statistics and non-inferiority over gait-compare's JSON lines")
    p.add_argument("files", nargs="+", help="logs or .jsonl files holding gait-compare's lines")
    p.add_argument("--metric", default="eval_return_mean", help="per-learner field to compare")
    p.add_argument("--margin", type=float, default=0.05,
                   help="non-inferiority margin as a fraction of SB3's mean (0.05: within 5 %%)")
    p.set_defaults(func=cmd_compare_summary)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="swimkit", description="swimkit gait policy learning")
    add_subcommands(ap.add_subparsers(dest="command", required=True))
    return ap


def main(argv: list[str] | None = None) -> int:
    a = build_parser().parse_args(argv)
    return int(a.func(a) or 0)


if __name__ == "__main__":
    sys.exit(main())
