"""Start a gait run from a trained policy (``RunConfig.init_from``): fine-tuning in the fluid a policy
learned with the simplified hydrodynamics, or adding the desired-speed input to a trained gait.

Takes a fresh ``PPO`` learner and the path of a policy of the same swimmer (a run folder, its
checkpoint.pt or a published gait_policy.pt), or of a body this one extends by joints (a graft: every
source joint, by name, is one of this body's); hands back what it copied. The learner's networks,
log sigma and observation normaliser take the source's values; the observation is matched entry by
entry by name (``swimkit.layouts.gait_observation_layout`` of each run's settings, a per-joint slice's
entries by joint name), so an input the source did not have (``desired_speed``, ``gait_clock``, a new
joint's angle) enters with zero first-layer weights, and a new joint's action with a zero output row
(mid-range) and the source's mean sigma: the source's behaviour is unchanged at the start. The
optimiser, step counters and episode statistics start fresh: this is a new run, recorded as such.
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


PER_JOINT = (L.JOINT_ANGLES, L.JOINT_VELOCITIES, L.LAST_ACTION)


def _entries(layout: L.Layout, spec: Any) -> dict[tuple[str, str], int]:
    """Every observation entry by (slice, entry) name: a per-joint slice's entries are its joint names,
    another slice's their index."""
    out = {}
    for sl in layout:
        names = list(spec.joint_names) if sl.name in PER_JOINT else [str(i) for i in range(sl.size)]
        out.update({(sl.name, n): sl.start + i for i, n in enumerate(names)})
    return out


def _action_names(spec: Any) -> list[str]:
    """The policy's action dims by name: each is its gait-prior group's first joint (``gait_prior_map``)."""
    from .drivers import gait_prior_expansion

    expand, _ = gait_prior_expansion(spec)
    names = list(spec.joint_names)
    if expand is None:
        return names
    return [names[int(np.flatnonzero(expand[:, k])[0])] for k in range(expand.shape[1])]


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
    if spec is None:
        raise ConfigError(f"--init-from {source}: this run is not a swimmer's")
    src_spec = spec
    if rc.get("swimmer") != drv.info.get("swimmer"):
        from swimkit.simulate.swimmer_config import SwimmerConfigError, load_swimmer
        try:
            src_spec = load_swimmer(rc.get("swimmer"))
        except (SwimmerConfigError, TypeError) as e:
            raise ConfigError(f"--init-from {source}: its swimmer {rc.get('swimmer')!r} does not load ({e})")
        missing = sorted(set(src_spec.joint_names) - set(spec.joint_names))
        missing += sorted(set(_action_names(src_spec)) - set(_action_names(spec)))
        if missing:
            raise ConfigError(f"--init-from {source}: a policy of swimmer {rc.get('swimmer')!r}, this run's is "
                              f"{drv.info.get('swimmer')!r}, which lacks its joints or action ties {missing}")
    src_layout, dst_layout = _source_layout(rc, src_spec), drv.obs_layout
    src_model = ls["model"]
    if src_model["actor.0.weight"].shape[1] != src_layout.total:
        raise ConfigError(f"--init-from {source}: its input width {src_model['actor.0.weight'].shape[1]} "
                          f"is not that of its recorded settings ({src_layout.total})")
    dst_model = learner.model.state_dict()
    actor_out = max((k for k in dst_model if k.startswith("actor.") and k.endswith(".weight")),
                    key=lambda k: int(k.split(".")[1])).rsplit(".", 1)[0]
    by_action = (f"{actor_out}.weight", f"{actor_out}.bias", "log_std")     # one row per action dim
    bad = [k for k, v in dst_model.items() if not k.endswith(".0.weight") and k not in by_action
           and (k not in src_model or tuple(src_model[k].shape) != tuple(v.shape))]
    if bad or set(src_model) != set(dst_model):
        raise ConfigError(f"--init-from {source}: its networks differ from this run's ({', '.join(bad) or 'layers'}); "
                          "hidden sizes must match")
    src_in, dst_in = _entries(src_layout, src_spec), _entries(dst_layout, spec)
    shared_in = [(dst_in[e], i) for e, i in src_in.items() if e in dst_in]
    src_act, dst_act = _action_names(src_spec), _action_names(spec)
    shared_act = [(dst_act.index(n), i) for i, n in enumerate(src_act)]
    new_inputs = [sl.name for sl in dst_layout if sl.name not in src_layout]
    new_joints = [n for n in spec.joint_names if n not in src_spec.joint_names]
    rms = learner.obs_rms
    d_in, s_in = (torch.tensor(c) for c in zip(*shared_in))
    d_act, s_act = (torch.tensor(c) for c in zip(*shared_act))
    for key, value in src_model.items():
        if key.endswith(".0.weight"):
            w = torch.zeros_like(dst_model[key])
            w[:, d_in] = value[:, s_in]
        elif key in by_action:
            w = torch.zeros_like(dst_model[key])
            if key == "log_std":
                w[:] = value.mean()
            w[d_act] = value[s_act]
        else:
            w = value.clone()
        dst_model[key] = w
    learner.model.load_state_dict(dst_model)
    mean, var = np.zeros(dst_layout.total), np.ones(dst_layout.total)
    src_mean, src_var = np.asarray(ls["obs_rms"]["mean"]), np.asarray(ls["obs_rms"]["var"])
    for sl in dst_layout:
        if sl.name in src_layout:   # a new joint's entries: the mean statistics of the slice's other joints
            src_sl = src_layout[sl.name].slice
            mean[sl.slice], var[sl.slice] = src_mean[src_sl].mean(), src_var[src_sl].mean()
        else:
            mean[sl.slice], var[sl.slice] = _new_input_stats(sl.name, sl.size, speed_range)
    mean[d_in.numpy()], var[d_in.numpy()] = src_mean[s_in.numpy()], src_var[s_in.numpy()]
    # One batch's weight: the statistics of the new water take over within a few batches.
    rms.load_state_dict({"mean": mean, "var": var, "count": float(learner.cfg.batch_size)})
    return {"init_from": str(path), "sha256": hashlib.sha256(path.read_bytes()).hexdigest(), "new_inputs": new_inputs,
            "new_joints": new_joints, "source_swimmer": rc.get("swimmer"), "source_hydro": rc.get("hydro"),
            "source_env_steps": int(ls.get("global_step", 0))}
