"""Subcommands of the dataset stage: ``make-dataset``, ``dataset-report``, ``bench-dataset``.

Each prints JSON (one line per result) and exits 1 with a message naming the file or option on bad input.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .schema import DatasetError


def _settings(a: argparse.Namespace):
    from .generate import DatasetSettings, resumed_settings
    policy = a.policy or f"models/{a.swimmer}/gait_policy.pt"
    resumed = resumed_settings(a.out or f"datasets/{a.swimmer}")
    sims = a.sims if a.sims is not None else resumed["sims"]
    return DatasetSettings(swimmer=a.swimmer, policy=policy, hydro=a.hydro, grid=a.grid, frames=a.frames,
                           shard_frames=a.shard_frames, sims=sims, seed=a.seed, min_episode_s=a.min_episode_s,
                           max_episode_s=a.max_episode_s, target_range_deg=a.target_range_deg,
                           action_noise=a.action_noise, judge_per_requested_speed=resumed["judge_per_requested_speed"],
                           **{k: getattr(a, k) for k in KIND_OPTIONS if getattr(a, k) is not None})


KIND_OPTIONS = ("episode_mix", "min_command_s", "max_command_s", "school_turn_deg_s", "school_tau_s")


def _make(a: argparse.Namespace) -> None:
    from swimkit.cluster import ClusterError

    from .generate import generate
    try:
        s = _settings(a)
        m = generate(s, a.out or f"datasets/{a.swimmer}", threads=a.threads, ray_address=a.ray,
                     command=["swimkit"] + sys.argv[1:], progress=not a.quiet)
    except (DatasetError, ValueError, ClusterError) as e:
        sys.exit(f"make-dataset: {e}")
    print(json.dumps({"dataset": a.out or f"datasets/{a.swimmer}", "complete": m["complete"], "wall_s": m["wall_s"],
                      "new_frames": m["new_frames"], **{k: m["summary"][k] for k in
                      ("frames_kept", "frames_discarded", "episodes", "episodes_kept", "episodes_by_reason",
                       "episodes_by_kind") if k in m["summary"]}}))


def _report(a: argparse.Namespace) -> None:
    from .report import write_report
    try:
        print(json.dumps(write_report(a.dataset, a.out, allow_incomplete=a.allow_incomplete)))
    except DatasetError as e:
        sys.exit(f"dataset-report: {e}")


def _bench(a: argparse.Namespace) -> None:
    from .bench import run_bench
    for row in run_bench(a.swimmer, a.policy or f"models/{a.swimmer}/gait_policy.pt", grid=a.grid,
                         frames=a.frames, rounds=a.rounds, threads=a.threads, sims=a.sims):
        print(json.dumps(row), flush=True)


def add_subcommands(sub: Any) -> None:
    m = sub.add_parser("make-dataset", help="roll a gait policy out in the fluid into a motion dataset (resumable)")
    m.add_argument("--swimmer", required=True)
    m.add_argument("--policy", default=None, help="gait-policy checkpoint (default models/<swimmer>/gait_policy.pt)")
    m.add_argument("--hydro", default="cfd", choices=["cfd", "simplified"])
    m.add_argument("--grid", type=int, default=80)
    m.add_argument("--frames", type=int, default=300_000, help="kept frames in all")
    m.add_argument("--shard-frames", type=int, default=10_000, help="kept frames per shard")
    m.add_argument("--sims", type=int, default=None,
                   help="simulations per shard, stepped as one batch (default: the folder's own when it resumes, "
                        "else 8)")
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--min-episode-s", type=float, default=3.0)
    m.add_argument("--max-episode-s", type=float, default=10.0)
    m.add_argument("--target-range-deg", type=float, default=180.0,
                   help="goal direction uniform within ± this of the heading at episode start")
    m.add_argument("--action-noise", type=float, default=0.0, help="std of Gaussian action noise (0: deterministic)")
    # Defaults None: DatasetSettings' own (importing it here would import torch for every --help).
    m.add_argument("--episode-mix", default=None, metavar="KIND=SHARE,...",
                   help="shares of the episode kinds classic (thesis), game (a new command every "
                        "--min/--max-command-s) and school (a smoothly wandering command), summing to 1, "
                        "e.g. classic=0.5,game=0.3,school=0.2 (default classic=1: the shards as before)")
    m.add_argument("--min-command-s", type=float, default=None, help="game episodes: shortest command (default 0.5)")
    m.add_argument("--max-command-s", type=float, default=None, help="game episodes: longest command (default 3)")
    m.add_argument("--school-turn-deg-s", type=float, default=None,
                   help="school episodes: std of the wandering turn rate (deg/s, clipped at twice; default 30)")
    m.add_argument("--school-tau-s", type=float, default=None,
                   help="school episodes: correlation time of the turn rate and of the speed's rate (s; default 2)")
    m.add_argument("--threads", type=int, default=2, help="simulator threads (with --ray local: Ray workers)")
    m.add_argument("--ray", default=None, metavar="ADDRESS|local",
                   help="make shards as Ray tasks: 'local' starts Ray here, else the address of a running cluster")
    m.add_argument("--out", default=None, help="dataset folder (default datasets/<swimmer>)")
    m.add_argument("--quiet", action="store_true", help="no progress bar")
    m.set_defaults(func=_make)

    r = sub.add_parser("dataset-report", help="plots of a dataset's distributions (speed per angle, joints, discards)")
    r.add_argument("dataset")
    r.add_argument("--out", default=None, help="folder for the PNGs (default <dataset>/report)")
    r.add_argument("--allow-incomplete", action="store_true",
                   help="report a dataset whose make-dataset run has not finished (refused without)")
    r.set_defaults(func=_report)

    b = sub.add_parser("bench-dataset", help="dataset generation against bench-sim's 2-thread batch (JSON lines)")
    b.add_argument("--swimmer", default="five_link")
    b.add_argument("--policy", default=None)
    b.add_argument("--grid", type=int, default=80)
    b.add_argument("--frames", type=int, default=1200)
    b.add_argument("--rounds", type=int, default=2)
    b.add_argument("--threads", type=int, default=2)
    b.add_argument("--sims", type=int, default=8)
    b.set_defaults(func=_bench)
