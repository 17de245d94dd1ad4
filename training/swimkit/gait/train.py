"""A gait-training run: run folder, logging, atomic checkpoints, exact resume, final outputs.

Takes a ``config.RunConfig``; hands on the run folder (``rc.out``) and a summary dict::

    config.json        the whole RunConfig (every field) + the sizes it resolved to ("resolved")
    checkpoint.pt      latest learner state (atomic: temp file + fsync + os.replace)
    progress.csv       one row per PPO update
    tb/                TensorBoard event files
    summary.json       final numbers (the JSON line printed at the end)
    policy.onnx        deterministic policy, normalisation and action mapping folded in
    learning_curve.png drawn from progress.csv after training

A killed write leaves a temporary file (``.checkpoint.pt.tmp<pid>``, ...); a run started in the folder
removes those of the files it writes (``WRITTEN``; ``swimkit.files.remove_stale_temporaries``).
"""
from __future__ import annotations

import csv
import io
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from swimkit.files import atomic_torch_save, atomic_write_bytes, remove_stale_temporaries

from .config import RunConfig, read_config
from .drivers import GymDriver, SwimDriver, task_settings_for
from .options import ConfigError
from .ppo import PPO


# Atomic files live in swimkit.files (shared with the dataset and distillation stages).


def load_checkpoint(path: Path) -> dict[str, Any]:
    return torch.load(path, map_location="cpu", weights_only=False)


# ------------------------------------------------------------------------------------------ build
def build_driver(rc: RunConfig, seed: int | None = None):
    seed = rc.ppo.seed if seed is None else seed
    if rc.is_swim:
        return SwimDriver(rc.swimmer, rc.ppo.num_envs, rc.aids, hydro=rc.hydro, grid=rc.grid,
                          threads=rc.sim_threads, seed=seed, max_episode_steps=rc.max_episode_steps,
                          task_settings=task_settings_for(rc))
    return GymDriver(rc.env_id, rc.ppo.num_envs)


def build_learner(rc: RunConfig, fresh: bool = True) -> PPO:
    """A learner; a ``fresh`` one with ``rc.init_from`` starts from that policy (``warm_start``), one
    about to load a checkpoint does not read it (the file may have been replaced since)."""
    learner = PPO(rc.ppo, build_driver(rc))
    if fresh and rc.init_from and rc.is_swim:
        from .warm_start import warm_start
        learner.warm_start_info = warm_start(learner, rc.init_from, rc.speed_range)
    if fresh and rc.generator_start_hz > 0:
        m = learner.driver.generator.stroke_modulation(rc.generator_start_hz, rc.generator_start_lag)
        learner.start_mean(2.0 * m - 1.0)      # the action map's u = (a + 1) / 2 is the modulation
    return learner


# ------------------------------------------------------------------------------------------ logs
CSV_FIELDS = ["global_step", "update", "wall_s", "steps_per_s", "collect_steps_per_s",
              "mean_episode_return", "mean_episode_length", "episodes", "batch_reward_mean",
              "policy_loss", "value_loss", "entropy", "approx_kl", "clipfrac", "explained_variance",
              "action_std", "lr", "update_s", "curriculum_stage", "v_eps", "aid_velocity",
              "speed_toward_target", "forward_speed", "diverged", "retries", "mirror_loss"]


def _trim_csv(path: Path, max_step: int) -> None:
    """Keep the header and complete rows up to ``max_step`` (a killed run may have logged rows past
    its last checkpoint, or half a row)."""
    if not path.exists():
        return
    keep = []
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return
    header = rows[0]
    for r in rows[1:]:
        if len(r) != len(header):
            continue
        try:
            if int(float(r[0])) <= max_step:
                keep.append(r)
        except ValueError:
            continue
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    w.writerows(keep)
    atomic_write_bytes(path, buf.getvalue().encode())


# ------------------------------------------------------------------------------------------ train
# The files a run writes atomically into its folder (train-gait's stroke prior writes the last two).
WRITTEN = ("checkpoint.pt", "config.json", "progress.csv", "summary.json", "prior_assess.json", "stroke_prior.json")


def train(rc: RunConfig, resume: bool = False, progress: bool = True, export: bool = True,
          plot: bool = True, log=print, folder: str | Path | None = None) -> dict[str, Any]:
    """Train ``rc`` into ``rc.out``. With ``resume`` a run already there continues from its checkpoint;
    its recorded config.json must match ``rc`` except for the execution fields and the budget
    (``RunConfig.differences``), else a ``ConfigError`` names what differs. ``folder`` writes the run's
    files there instead, still naming ``rc.out`` as their run folder (a task on a cluster machine
    trains in a scratch folder whose files then go to ``rc.out``)."""
    run = Path(rc.out)
    out = run if folder is None else Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(out, WRITTEN.__contains__)
    ckpt_path = out / "checkpoint.pt"
    if resume and (out / "config.json").exists():
        recorded = read_config(out)
        diff = recorded.differences(rc)
        if diff:
            raise ConfigError(f"{run} holds a run with other settings ({'; '.join(diff)}); "
                              "give a new run folder or drop the differing options")
    if resume and ckpt_path.exists():
        state = load_checkpoint(ckpt_path)
        learner = build_learner(rc, fresh=False)
        learner.load_state_dict(state["learner"])
        if state.get("warm_start"):
            learner.warm_start_info = state["warm_start"]
        _trim_csv(out / "progress.csv", learner.global_step)
        log(f"resumed {run} at step {learner.global_step} (update {learner.update_idx})")
    else:
        if resume:
            log(f"no checkpoint in {run}; starting a new run")
        learner = build_learner(rc)
        for name in ("progress.csv",):
            if (out / name).exists():
                (out / name).unlink()
    cfg_d = rc.to_dict()
    cfg_d["resolved"] = {"obs_dim": learner.obs_dim, "policy_action_dim": learner.act_dim,
                         "env_action_dim": learner.act_map.env_dim, "torch_threads": torch.get_num_threads(),
                         **getattr(learner.driver, "info", {})}
    atomic_write_bytes(out / "config.json", json.dumps(cfg_d, indent=2, default=str).encode())

    from torch.utils.tensorboard import SummaryWriter
    tb = SummaryWriter(str(out / "tb"), purge_step=learner.global_step or None)
    csv_path = out / "progress.csv"
    new_csv = not csv_path.exists()
    csv_f = open(csv_path, "a", newline="")
    writer = csv.DictWriter(csv_f, fieldnames=CSV_FIELDS, extrasaction="ignore")
    if new_csv:
        writer.writeheader()
        csv_f.flush()

    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=rc.ppo.total_steps, initial=learner.global_step, unit="step",
                   dynamic_ncols=True, mininterval=1.0)
    t_start = time.perf_counter()
    try:
        while learner.global_step < rc.ppo.total_steps:
            st = learner.train_batch()
            writer.writerow({k: st.get(k, "") for k in CSV_FIELDS})
            csv_f.flush()
            for k, v in st.items():
                if isinstance(v, (int, float)) and np.isfinite(v):
                    tb.add_scalar(f"gait/{k}", v, learner.global_step)
            if bar is not None:
                bar.update(rc.ppo.batch_size)
                post = {"sps": f"{st['steps_per_s']:.0f}", "R": f"{st['mean_episode_return']:.2f}"}
                if rc.is_swim:
                    post["stage"] = int(st.get("curriculum_stage", 0))
                    post["v_eps"] = f"{st.get('v_eps', 0.0):.3f}"
                bar.set_postfix(post)
            if learner.update_idx % rc.checkpoint_every == 0 or learner.global_step >= rc.ppo.total_steps:
                atomic_torch_save({"run_config": rc.to_dict(), "learner": learner.state_dict(),
                                   "warm_start": getattr(learner, "warm_start_info", None)}, ckpt_path)
    finally:
        if bar is not None:
            bar.close()
        csv_f.close()
        tb.close()
    summary: dict[str, Any] = {
        "env_steps": learner.global_step,
        "wall_s": round(learner.wall_s, 2),
        "session_wall_s": round(time.perf_counter() - t_start, 2),
        "mean_episode_return": learner.mean_return(10),
        "env_steps_per_s": round((learner.global_step) / max(learner.wall_s, 1e-9), 1),
        "updates": learner.update_idx,
        "run": str(run),
    }
    if rc.init_from:
        summary["warm_start"] = getattr(learner, "warm_start_info", None)
    if rc.is_swim:
        summary["curriculum_stage"] = learner.driver.curriculum.stage
        summary["v_eps"] = learner.driver.curriculum.v_eps
    if export:
        from .export import export_onnx
        summary["onnx"] = export_onnx(learner, out / "policy.onnx", rc)
        if "path" in summary["onnx"]:
            summary["onnx"]["path"] = str(run / "policy.onnx")
    if plot:
        from .plots import learning_curve
        learning_curve(out / "progress.csv", out / "learning_curve.png",
                       title=f"{rc.swimmer if rc.is_swim else rc.env_id} seed {rc.ppo.seed}")
    atomic_write_bytes(out / "summary.json", json.dumps(summary, indent=2, default=str).encode())
    return summary
