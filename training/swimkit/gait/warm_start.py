"""Start a gait run from a trained policy (``RunConfig.init_from``): fine-tuning in the fluid a policy
learned with the simplified hydrodynamics, or adding the desired-speed input to a trained gait.

Takes a fresh ``PPO`` learner and the path of a policy of the same swimmer (a run folder, its
checkpoint.pt or a published gait_policy.pt); hands back what it copied. The learner's networks,
log sigma and observation normaliser take the source's values; the observation is matched slice by
slice by name (``swimkit.layouts.gait_observation_layout`` of each run's settings), so an input the
source did not have (``desired_speed``, ``gait_clock``) enters with zero first-layer weights and
leaves the source's behaviour unchanged at the start. The optimiser, step counters and episode
statistics start fresh: this is a new run, recorded as such.
"""
from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np
import torch

from swimkit import layouts as L

from .options import ConfigError


def _source_layout(run_config: dict[str, Any], spec: Any) -> L.Layout:
    return L.gait_observation_layout(spec, clock=float(run_config.get("clock_hz", 0.0)) > 0,
                                     speed=run_config.get("speed_range") is not None)


def _new_input_stats(name: str, size: int, speed_range: Any) -> tuple[np.ndarray, np.ndarray]:
    """Mean and variance for an input the source never saw: a uniform draw over the speed range for
    the desired speed, (0, 1/2) for a clock's sin/cos."""
    if name == L.DESIRED_SPEED and speed_range is not None:
        lo, hi = float(speed_range[0]), float(speed_range[1])
        return np.full(size, 0.5 * (lo + hi)), np.full(size, max((hi - lo) ** 2 / 12.0, 1e-6))
    return np.zeros(size), np.full(size, 0.5)


def warm_start(learner: Any, source: str | Path, speed_range: Any = None) -> dict[str, Any]:
    path = Path(source)
    if path.is_dir():
        path = path / "checkpoint.pt"
    if not path.is_file():
        raise ConfigError(f"--init-from {source}: no such policy (a run folder, checkpoint.pt or gait_policy.pt)")
    s = torch.load(path, map_location="cpu", weights_only=False)
    ls, rc = (s["learner"] if "learner" in s else s), s.get("run_config") or {}
    drv = learner.driver
    spec = getattr(drv, "spec", None)
    if spec is None or rc.get("swimmer") != drv.info.get("swimmer"):
        raise ConfigError(f"--init-from {source}: a policy of swimmer {rc.get('swimmer')!r}, "
                          f"this run's is {drv.info.get('swimmer')!r}")
    src_layout, dst_layout = _source_layout(rc, spec), drv.obs_layout
    src_model = ls["model"]
    if src_model["actor.0.weight"].shape[1] != src_layout.total:
        raise ConfigError(f"--init-from {source}: its input width {src_model['actor.0.weight'].shape[1]} "
                          f"is not that of its recorded settings ({src_layout.total})")
    dst_model = learner.model.state_dict()
    bad = [k for k, v in dst_model.items() if not k.endswith(".0.weight")
           and (k not in src_model or tuple(src_model[k].shape) != tuple(v.shape))]
    if bad or set(src_model) != set(dst_model):
        raise ConfigError(f"--init-from {source}: its networks differ from this run's ({', '.join(bad) or 'layers'}); "
                          "hidden sizes and the action must match")
    new_inputs = [sl.name for sl in dst_layout if sl.name not in src_layout]
    rms = learner.obs_rms
    for key, value in src_model.items():
        if not key.endswith(".0.weight"):
            dst_model[key] = value.clone()
            continue
        w = torch.zeros_like(dst_model[key])
        for sl in dst_layout:
            if sl.name in src_layout:
                w[:, sl.slice] = value[:, src_layout[sl.name].slice]
        dst_model[key] = w
    learner.model.load_state_dict(dst_model)
    mean, var = np.zeros(dst_layout.total), np.ones(dst_layout.total)
    src_mean, src_var = np.asarray(ls["obs_rms"]["mean"]), np.asarray(ls["obs_rms"]["var"])
    for sl in dst_layout:
        if sl.name in src_layout:
            mean[sl.slice], var[sl.slice] = src_mean[src_layout[sl.name].slice], src_var[src_layout[sl.name].slice]
        else:
            mean[sl.slice], var[sl.slice] = _new_input_stats(sl.name, sl.size, speed_range)
    # One batch's weight: the statistics of the new water take over within a few batches.
    rms.load_state_dict({"mean": mean, "var": var, "count": float(learner.cfg.batch_size)})
    return {"init_from": str(path), "sha256": hashlib.sha256(path.read_bytes()).hexdigest(), "new_inputs": new_inputs, "source_hydro": rc.get("hydro"),
            "source_env_steps": int(ls.get("global_step", 0))}
