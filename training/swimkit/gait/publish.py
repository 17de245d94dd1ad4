"""Train (or take) a run and publish its gait policy under ``models/<swimmer>/``:

    gait_policy.pt      policy-only checkpoint (weights, normaliser, action map, run config)
    gait_policy.onnx    deterministic policy, opset 9, checked against PyTorch with onnxruntime
    gait_policy.json    command, budget, hydro model, wall time, final reward, mean speed to target
    targets8.png        trajectories toward 8 target directions
    learning_curve.png  from the run's progress.csv
    rollout.mp4 / .png  one unaided episode over the vorticity field (grid fluid), target drawn

Usage: ``python -m swimkit.gait.publish --swimmer five_link --steps 1000000 [--from-run DIR]``.
"""
from __future__ import annotations

import argparse
import json
import shlex
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import torch


def publish(run: Path, models: Path, command: str) -> dict[str, Any]:
    from .evaluate import eval_returns, rollout_video, target_rollouts, targets8_figure
    from .export import FrozenPolicy, export_onnx
    from .plots import learning_curve
    from .train import atomic_torch_save, load_checkpoint

    state = load_checkpoint(run / "checkpoint.pt")
    rc = state["run_config"]
    ls = state["learner"]
    sw = rc["swimmer"]
    dst = models / sw
    dst.mkdir(parents=True, exist_ok=True)
    small = {"run_config": rc, "learner": {k: ls[k] for k in ("config", "model", "obs_rms", "action_map",
                                                               "global_step", "wall_s")}}
    atomic_torch_save(small, dst / "gait_policy.pt")
    pol = FrozenPolicy.load(dst / "gait_policy.pt")
    onnx_res = export_onnx(pol, dst / "gait_policy.onnx", rc)
    ro = target_rollouts(pol.act, rc, steps=256)
    targets8_figure(ro, dst / "targets8.png", title=f"{sw} gait policy ({rc['hydro']} hydrodynamics)")
    learning_curve(run / "progress.csv", dst / "learning_curve.png", title=f"{sw} ({rc['hydro']})")
    ev = eval_returns(pol.act, rc, episodes=16)
    try:
        video = rollout_video(pol, rc, dst / "rollout.mp4")
    except Exception as e:  # noqa: BLE001 - the policy and its numbers stay useful without the video
        video = {"video_error": f"{type(e).__name__}: {e}"}
    summ = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    info = {
        "swimmer": sw, "command": command, "hydro": rc["hydro"], "grid": rc["grid"],
        "env_steps": int(ls["global_step"]), "wall_s": round(float(ls["wall_s"]), 1),
        "final_training_return_last10": summ.get("mean_episode_return"),
        "curriculum_stage": summ.get("curriculum_stage"), "v_eps_final": summ.get("v_eps"),
        "eval_unaided": ev,
        "mean_speed_toward_target_8dirs_m_s": round(float(ro["speed_toward_target"].mean()), 4),
        "min_speed_toward_target_8dirs_m_s": round(float(ro["speed_toward_target"].min()), 4),
        "speed_toward_target_per_direction_m_s": [round(float(x), 4) for x in ro["speed_toward_target"]],
        "swimmer_length_m": None,
        "onnx": {"opset": onnx_res["opset"], "max_abs_diff_vs_torch": onnx_res["max_abs_diff"]},
        "rollout_video": video,
        "ppo": rc["ppo"], "aids": rc.get("aids"),
        "torch_version": torch.__version__,
    }
    try:
        from swimkit.simulate import load_swimmer
        info["swimmer_length_m"] = round(float(load_swimmer(sw).total_length), 4)
    except Exception:  # noqa: BLE001
        pass
    (dst / "gait_policy.json").write_text(json.dumps(info, indent=2, default=str) + "\n")
    return info


_AID_SWITCHES = {"curriculum": "--no-curriculum", "slerp": "--no-slerp", "retry": "--no-retry",
                 "init_variation": "--no-init-variation", "gait_priors": "--no-gait-priors"}


def aid_arguments(aids: dict[str, Any], steps: int, batch_size: int) -> list[str]:
    """train-gait arguments that recreate a run's AidConfig (as saved in config.json): the --no-*
    switch of each aid that is off, and --aid NAME=VALUE for every other field that differs from its
    default (stage_steps only where it is not what 0 = auto resolves to for this budget)."""
    from dataclasses import fields

    from .aids import AidConfig, auto_stage_steps

    default = AidConfig()
    args: list[str] = []
    for f in fields(AidConfig):
        if f.name not in aids:
            continue
        value, base = aids[f.name], getattr(default, f.name)
        if f.name in _AID_SWITCHES:
            args += [] if value else [_AID_SWITCHES[f.name]]
            continue
        if isinstance(base, tuple):
            value = tuple(value)
        if value == base or (f.name == "stage_steps" and value == auto_stage_steps(steps, batch_size)):
            continue
        text = (",".join(str(x) for x in value) if isinstance(value, tuple)
                else str(value).lower() if isinstance(value, bool) else str(value))
        args += ["--aid", f"{f.name}={text}"]
    return args


def _reject_folder_options(train_args: list[str]) -> None:
    """The run folder is publish's own (runs/models/<swimmer>_s<seed>): with --out the run went
    elsewhere and a stale folder was published."""
    if any(t in ("--out", "--resume") or t.startswith("--out=") for t in train_args):
        raise SystemExit("publish picks the run folder itself (runs/models/<swimmer>_s<seed>); "
                         "drop --out/--resume from the train-gait arguments")


def _check_run_folder(run: Path, train_argv: list[str]) -> None:
    """Publishing resumes ``run`` after a crash; a folder left by a run with other settings would be
    resumed (and published) silently, so it is refused instead."""
    cfg_path = run / "config.json"
    if not cfg_path.exists():
        return
    from .cli import build_parser, run_config_from_args

    a = build_parser().parse_args(train_argv)
    want = json.loads(json.dumps(run_config_from_args(a, a.steps, a.seed, str(run)).to_dict()))  # tuples as lists
    have = json.loads(cfg_path.read_text())
    for d in (want, have):
        d.pop("out", None)
        d.pop("resolved", None)
        d.get("ppo", {}).pop("total_steps", None)  # a resumed run may extend its budget
    diff = sorted(k for k in set(want) | set(have) if want.get(k) != have.get(k))
    if diff:
        raise SystemExit(f"{run} holds a run with other settings ({', '.join(diff)} differ); "
                         f"move it away or publish it with --from-run {run}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--swimmer", required=True)
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hydro", default="simplified", choices=["cfd", "simplified"])
    ap.add_argument("--from-run", default=None, help="publish an existing run folder instead of training")
    ap.add_argument("--models", default="models")
    ap.add_argument("train_args", nargs="*", help="extra train-gait arguments after --")
    a = ap.parse_args(argv)
    if a.from_run:
        from .ppo import PPOConfig
        run = Path(a.from_run)
        cfg = json.loads((run / "config.json").read_text())
        aids = cfg.get("aids", {}) or {}
        command = (f"swimkit train-gait --swimmer {cfg['swimmer']} --hydro {cfg['hydro']} "
                   f"--steps {cfg['ppo']['total_steps']} --seed {cfg['ppo']['seed']}"
                   + "".join(" " + t for t in aid_arguments(aids, cfg["ppo"]["total_steps"],
                                                           PPOConfig.from_dict(cfg["ppo"]).batch_size))
                   + (f" --clock-hz {cfg['clock_hz']}" if cfg.get("clock_hz") else "")
                   + (f" --action-smoothing {cfg['action_smoothing']}"
                      if cfg.get("action_smoothing", 1.0) != 1.0 else "")
                   + "".join(f" --set {k}={v}" for k, v in cfg["ppo"].items()
                             if k in ("learning_rate", "log_std_init", "update_epochs", "norm_reward",
                                      "noise_correlation")
                             and v != getattr(PPOConfig(), k)))
    else:
        _reject_folder_options(a.train_args)
        run = Path(f"runs/models/{a.swimmer}_s{a.seed}")
        cmd = [sys.executable, "-m", "swimkit.gait.cli", "train-gait", "--swimmer", a.swimmer, "--hydro", a.hydro,
               "--steps", str(a.steps), "--seed", str(a.seed), "--out", str(run), "--resume", "--no-eval",
               "--no-progress", *a.train_args]
        command = "swimkit " + " ".join(shlex.quote(c) for c in cmd[3:])
        _check_run_folder(run, cmd[3:])
        subprocess.run(cmd, check=True)
    print(json.dumps(publish(run, Path(a.models), command), default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
