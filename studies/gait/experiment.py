"""Thesis Fig 4.4 / Table 4.1: curriculum vs plain PPO, several seeds, equal budget (`make experiment-curriculum`).

    .venv/bin/python studies/gait/experiment.py --swimmers four_link four_legged --seeds 3 --steps 1007616 \\
        --set learning_rate=3e-4 --aid aid_clip=true --clock-hz 1.0 --action-smoothing 0.2 --jobs 2 \\
        --out runs/experiment_curriculum        # again with --eval-only: only the table

Takes the gait run options (``swimkit.gait.cli.add_run_options``: one ``RunConfig`` that every arm
starts from) and hands on ``<out>/table.json`` and ``<out>/learning_curves.png``. Each (swimmer,
condition, seed) is one ``Arm`` with its own ``RunConfig`` (the plain arm with the curriculum off) and
run folder ``<out>/<swimmer>/<condition>/s<seed>``; an arm already trained to the budget is skipped, a
partly trained one resumes. ``--jobs 2`` trains two arms at once in worker processes, one simulator
thread each (the PPO update is single-threaded, so two jobs keep both cores busy); each arm logs to
its ``train.log``. ``--ray local|HOST:PORT`` trains every arm as a Ray task of ``--sim-threads`` CPUs
instead, on a local Ray instance or a cluster (``swimkit.cluster``): the task trains in a scratch
folder on its machine (fed with the run folder's files when it resumes) and hands the files back,
and they land in the same run folders a local run writes. Afterwards every policy is evaluated
*without* the aid velocity (deterministic, 16 episodes, random goals/headings) — the curriculum's
own training returns are inflated by the aid — and the table gives average / median / max / min
over seeds of that final episode reward (and of the last training returns for reference).
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import swimkit

swimkit.limit_blas_threads()  # before anything imports numpy

import numpy as np  # noqa: E402

from swimkit import cluster  # noqa: E402
from swimkit.gait.cli import add_run_options, config_from_args  # noqa: E402
from swimkit.gait.config import RunConfig, read_config  # noqa: E402
from swimkit.evaluate.gait_rollouts import eval_returns  # noqa: E402
from swimkit.gait.export import FrozenPolicy  # noqa: E402
from swimkit.gait.options import ConfigError  # noqa: E402
from swimkit.gait.plots import spread_curves  # noqa: E402
from swimkit.gait.unattended import train_logged, train_shipped  # noqa: E402

CONDITIONS = ("plain", "curriculum")
EVAL_SEED = 4242


@dataclass(frozen=True)
class Arm:
    """One training run of the experiment."""
    swimmer: str
    condition: str      # "plain" or "curriculum"
    seed: int
    config: RunConfig

    @property
    def run(self) -> Path:
        return Path(self.config.out)

    @property
    def name(self) -> str:
        return f"{self.swimmer}/{self.condition}/s{self.seed}"

    def trained(self) -> bool:
        summary = self.run / "summary.json"
        return summary.exists() and json.loads(summary.read_text()).get("env_steps", 0) >= self.config.ppo.total_steps


def plan(base: RunConfig, swimmers: list[str], seeds: list[int], root: Path, jobs: int) -> list[Arm]:
    """Every arm: ``base`` with its swimmer, seed and folder; the plain arm without the curriculum;
    one simulator thread each when arms train side by side."""
    threads = 1 if jobs > 1 else base.sim_threads
    return [Arm(sw, cond, s, base.replace(
                swimmer=sw, out=str(root / sw / cond / f"s{s}"), sim_threads=threads,
                ppo=base.ppo.replace(seed=s),
                aids=base.aids if cond == "curriculum" else replace(base.aids, curriculum=False)))
            for sw in swimmers for cond in CONDITIONS for s in seeds]


def check_folders(arms: list[Arm]) -> None:
    """A run folder already there must hold its arm's config (else the table would mix runs)."""
    clash = []
    for arm in arms:
        if (arm.run / "config.json").exists():
            diff = read_config(arm.run).differences(arm.config)
            if diff:
                clash.append(f"{arm.run} ({'; '.join(diff)})")
    if clash:
        raise ConfigError("run folders hold runs with other settings: " + ", ".join(clash)
                          + "; give another --out")


def train_arm(arm: Arm) -> str | None:
    """Train (or resume) one arm, logging to its train.log; None, or the run folder if it failed."""
    return None if train_logged(arm.config) else str(arm.run)


def train_arms_on_ray(todo: list[Arm], address: str) -> list[str]:
    """Train ``todo`` as Ray tasks (``address``: "local" or a cluster's HOST:PORT), each of its
    simulator threads' CPUs, writing the files each hands back into its run folder; the failed arms'
    run folders. A task that fails outside the training (its worker died, swimkit is missing there)
    is reported on stderr and in the arm's train.log, naming the arm."""
    if not todo:
        return []
    cluster.connect(address)
    calls = {arm.name: (arm.config, cluster.folder_files(arm.run)) for arm in todo}
    by_name = {arm.name: arm for arm in todo}
    failed = []
    for name, result, error in cluster.results(train_shipped, calls, num_cpus=todo[0].config.sim_threads):
        arm = by_name[name]
        if error is not None:
            msg = f"arm {name} ({arm.run}): its Ray task failed: {error}"
            print(f"experiment: {msg}", file=sys.stderr)
            arm.run.mkdir(parents=True, exist_ok=True)
            with open(arm.run / "train.log", "a") as log:
                print(msg, file=log)
            failed.append(str(arm.run))
            continue
        ok, files = result
        cluster.write_files(arm.run, files)
        if not ok:
            failed.append(str(arm.run))
    return failed


def train_arms(arms: list[Arm], jobs: int, ray: str | None = None) -> list[str]:
    """Train every arm not yet at its budget, ``jobs`` at a time or on Ray; the failed arms' run folders."""
    todo = [a for a in arms if not a.trained()]
    if ray is not None:
        return train_arms_on_ray(todo, ray)
    if jobs <= 1:
        results = [train_arm(a) for a in todo]
    else:
        with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            results = list(pool.map(train_arm, todo))
    return [r for r in results if r]


def _stats(x: list[float]) -> dict[str, float]:
    a = np.asarray(x, float)
    return {"average": round(float(a.mean()), 3), "median": round(float(np.median(a)), 3),
            "max": round(float(a.max()), 3), "min": round(float(a.min()), 3), "n": int(a.size)}


def table(arms: list[Arm], episodes: int) -> dict[str, Any]:
    """Unaided evaluation of every trained arm, summarised per swimmer and condition."""
    per: dict[str, dict[str, dict[str, list[float]]]] = {}
    for arm in arms:
        if not (arm.run / "checkpoint.pt").exists():
            continue
        pol = FrozenPolicy.load(arm.run)
        ev = eval_returns(pol.act, pol.run_config, episodes=episodes, seed=EVAL_SEED)
        summary = arm.run / "summary.json"
        last = json.loads(summary.read_text()).get("mean_episode_return", float("nan")) if summary.exists() else float("nan")
        e = per.setdefault(arm.swimmer, {}).setdefault(arm.condition, {"eval": [], "train": [], "speed": []})
        e["eval"].append(ev["eval_return_mean"])
        e["speed"].append(ev["eval_speed_toward_target"])
        e["train"].append(last)
    rows: dict[str, Any] = {}
    beats: dict[str, bool] = {}
    for sw, conds in per.items():
        for cond, e in conds.items():
            rows[f"{sw} {'w/' if cond == 'curriculum' else 'w/o'}"] = {
                "final_reward_unaided": _stats(e["eval"]), "final_training_return": _stats(e["train"]),
                "eval_speed_toward_target_mean": round(float(np.mean(e["speed"])), 4),
                "per_seed_unaided": [round(x, 3) for x in e["eval"]]}
        if set(CONDITIONS) <= set(conds):
            beats[sw] = bool(np.mean(conds["curriculum"]["eval"]) > np.mean(conds["plain"]["eval"]))
    out: dict[str, Any] = {"table": rows}
    if beats:
        out["curriculum_beats_plain"] = beats
    return out


def run_experiment(base: RunConfig, swimmers: list[str], seeds: list[int], root: Path, jobs: int = 1,
                   eval_episodes: int = 16, eval_only: bool = False, ray: str | None = None) -> dict[str, Any]:
    """Train (unless ``eval_only``) and evaluate every arm; writes table.json and the learning curves.
    ``ray`` ("local" or a cluster's HOST:PORT) trains the arms as Ray tasks instead of ``jobs`` processes."""
    if ray is not None and jobs > 1:
        raise ConfigError("--jobs: with --ray every arm is a Ray task of --sim-threads CPUs; drop --jobs")
    root.mkdir(parents=True, exist_ok=True)
    arms = plan(base, swimmers, seeds, root, jobs)
    check_folders(arms)
    t0 = time.perf_counter()
    failed = [] if eval_only else train_arms(arms, jobs, ray)
    steps, hydro = base.ppo.total_steps, base.hydro
    result: dict[str, Any] = {"steps": steps, "hydro": hydro, "seeds": seeds,
                              "train_wall_s": round(time.perf_counter() - t0, 1), "failed": failed,
                              **table(arms, eval_episodes)}
    groups: dict[str, list[str]] = {}
    for arm in arms:
        if (arm.run / "checkpoint.pt").exists():
            groups.setdefault(f"{arm.swimmer}|{arm.condition}", []).append(str(arm.run / "progress.csv"))
    spread_curves(groups, root / "learning_curves.png",
                  title=f"curriculum vs plain PPO ({hydro}, {steps} steps, {len(seeds)} seeds; band = min/max)")
    result["plot"] = str(root / "learning_curves.png")
    (root / "table.json").write_text(json.dumps(result, indent=2))
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_run_options(ap)
    ap.set_defaults(steps=300_000)
    ap.add_argument("--swimmers", nargs="+", default=["four_link", "four_legged"])
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0 .. N-1 per arm")
    ap.add_argument("--out", dest="root", default="runs/experiment_curriculum")
    ap.add_argument("--jobs", type=int, default=1, help="arms trained in parallel (one simulator thread each)")
    ap.add_argument("--eval-episodes", type=int, default=16, help="unaided evaluation episodes per run")
    ap.add_argument("--eval-only", action="store_true", help="only evaluate the runs already in --out")
    ap.add_argument("--ray", default=None, metavar="ADDRESS|local",
                    help="train the arms as Ray tasks (--sim-threads CPUs each): 'local' starts Ray on this "
                         "machine's cores, HOST:PORT joins the cluster whose head runs there")
    a = ap.parse_args(argv)
    try:
        res = run_experiment(config_from_args(a), a.swimmers, list(range(a.seeds)), Path(a.root), jobs=a.jobs,
                             eval_episodes=a.eval_episodes, eval_only=a.eval_only, ray=a.ray)
    except (ConfigError, cluster.ClusterError) as e:
        raise SystemExit(f"experiment: {e}") from None
    print(json.dumps(res, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
