"""Thesis Fig 4.4 / Table 4.1: curriculum vs plain PPO, several seeds, equal budget.

Each (swimmer, condition, seed) trains in its own process (``train-gait --no-eval``); ``--jobs 2``
runs two at once with one simulator thread each (the PPO update is single-threaded, so two jobs
keep both cores busy). Afterwards every policy is evaluated *without* the aid velocity
(deterministic, 16 episodes, random goals/headings) — the curriculum's own training returns are
inflated by the aid — and the JSON table gives average / median / max / min over seeds of that
final episode reward (and of the last training returns for reference).
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np


def _stats(x: list[float]) -> dict[str, float]:
    a = np.asarray(x, float)
    return {"average": round(float(a.mean()), 3), "median": round(float(np.median(a)), 3),
            "max": round(float(a.max()), 3), "min": round(float(a.min()), 3), "n": int(a.size)}


def run_experiment(swimmers: list[str], seeds: list[int], steps: int, hydro: str, out: str,
                   args: Any) -> dict[str, Any]:
    from .evaluate import eval_returns
    from .export import FrozenPolicy
    from .plots import spread_curves

    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    jobs = max(1, int(getattr(args, "jobs", 1)))
    if getattr(args, "eval_only", False):
        jobs = 0
    threads = 1 if jobs > 1 else int(getattr(args, "sim_threads", 2))
    extra: list[str] = []
    for item in getattr(args, "set", []) or []:
        extra += ["--set", item]
    for item in getattr(args, "aid", []) or []:
        extra += ["--aid", item]
    if getattr(args, "num_envs", None):
        extra += ["--num-envs", str(args.num_envs)]
    if getattr(args, "clock_hz", 0.0):
        extra += ["--clock-hz", str(args.clock_hz)]
    if getattr(args, "action_smoothing", 1.0) != 1.0:
        extra += ["--action-smoothing", str(args.action_smoothing)]
    todo = []
    for sw in swimmers:
        for cond in ("plain", "curriculum"):
            for s in seeds:
                run = root / sw / cond / f"s{s}"
                cmd = [sys.executable, "-m", "swimkit.gait.cli", "train-gait", "--swimmer", sw,
                       "--hydro", hydro, "--grid", str(args.grid), "--steps", str(steps), "--seed", str(s),
                       "--out", str(run), "--no-eval", "--no-progress", "--sim-threads", str(threads),
                       "--resume", *extra]
                if cond == "plain":
                    cmd.append("--no-curriculum")
                todo.append((sw, cond, s, run, cmd))
    t0 = time.perf_counter()
    running: list[tuple[Any, subprocess.Popen]] = []
    queue = list(todo)
    failed = []
    while (queue or running) and jobs > 0:
        while queue and len(running) < jobs:
            item = queue.pop(0)
            done_file = item[3] / "summary.json"
            if done_file.exists() and json.loads(done_file.read_text()).get("env_steps", 0) >= steps:
                continue
            item[3].mkdir(parents=True, exist_ok=True)
            log = open(item[3] / "train.log", "w")
            running.append((item, subprocess.Popen(item[4], stdout=log, stderr=subprocess.STDOUT)))
        time.sleep(1.0)
        for r in list(running):
            if r[1].poll() is not None:
                running.remove(r)
                if r[1].returncode != 0:
                    failed.append(str(r[0][3]))
    train_wall = time.perf_counter() - t0

    table: dict[str, Any] = {}
    groups: dict[str, list[str]] = {}
    for sw, cond, s, run, _ in todo:
        if not (run / "checkpoint.pt").exists():
            continue
        pol = FrozenPolicy.load(run)
        ev = eval_returns(pol.act, pol.run_config, episodes=int(getattr(args, "eval_episodes", 16)), seed=4242)
        summ = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
        entry = table.setdefault(sw, {}).setdefault(cond, {"eval": [], "train": [], "speed": []})
        entry["eval"].append(ev["eval_return_mean"])
        entry["speed"].append(ev["eval_speed_toward_target"])
        entry["train"].append(summ.get("mean_episode_return", float("nan")))
        groups.setdefault(f"{sw}|{cond}", []).append(str(run / "progress.csv"))
    result: dict[str, Any] = {"steps": steps, "hydro": hydro, "seeds": seeds, "train_wall_s": round(train_wall, 1),
                              "failed": failed, "table": {}}
    for sw, conds in table.items():
        for cond, e in conds.items():
            result["table"][f"{sw} {'w/' if cond == 'curriculum' else 'w/o'}"] = {
                "final_reward_unaided": _stats(e["eval"]), "final_training_return": _stats(e["train"]),
                "eval_speed_toward_target_mean": round(float(np.mean(e["speed"])), 4),
                "per_seed_unaided": [round(x, 3) for x in e["eval"]]}
        if "plain" in conds and "curriculum" in conds:
            result.setdefault("curriculum_beats_plain", {})[sw] = bool(
                np.mean(conds["curriculum"]["eval"]) > np.mean(conds["plain"]["eval"]))
    spread_curves(groups, root / "learning_curves.png",
                  title=f"curriculum vs plain PPO ({hydro}, {steps} steps, {len(seeds)} seeds; band = min/max)")
    result["plot"] = str(root / "learning_curves.png")
    (root / "table.json").write_text(json.dumps(result, indent=2))
    return result
