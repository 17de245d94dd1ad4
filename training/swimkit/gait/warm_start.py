"""Start a gait run from a trained policy (``RunConfig.init_from``): fine-tuning in the fluid a policy
learned with the simplified hydrodynamics, or adding the desired-speed input to a trained gait.

Takes a fresh ``PPO`` learner and the path of a policy of the same swimmer (a run folder, its
checkpoint.pt or a published gait_policy.pt), or of a body this one extends by joints (a graft: every
source joint, by name, is one of this body's); hands back what it copied. The learner's networks,
log sigma and observation normaliser take the source's values; the observation is matched entry by
entry by name (``swimkit.layouts.gait_observation_layout`` of each run's settings, a per-joint slice's
entries by joint name), so an input the source did not have (``desired_speed``, ``gait_clock``, a new
joint's angle) enters with zero first-layer weights, and a new joint's action with a zero output row
(mid-range) and the source's mean sigma: the source's behaviour is unchanged at the start. A joint the
source tied to another by a gait prior and this run leaves free (``--no-gait-priors``) gets its own
action, started as the affine image of its group's (a mirrored elbow: the group's mean negated), so it
still moves as the tie moved it. The optimiser, step counters and episode statistics start fresh: this
is a new run, recorded as such.
"""
from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np
import torch

from swimkit import layouts as L

from .export import checkpoint_file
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


def _action_ties(spec: Any, gait_priors: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The (expand, offset) of a run's ``ActionMap`` (full01 = offset + expand u): its gait-prior ties
    when the run had them on (``aids.gait_priors``), else one action per joint."""
    from .drivers import gait_prior_expansion

    expand, offset = gait_prior_expansion(spec) if gait_priors else (None, None)
    n = len(spec.joint_names)
    return (np.eye(n), np.zeros(n)) if expand is None else (expand, offset)


def _action_names_of(spec: Any, expand: np.ndarray) -> list[str]:
    """The action dims of an ``ActionMap``'s ``expand`` by name: each is its gait-prior group's first joint."""
    names = list(spec.joint_names)
    return [names[int(np.flatnonzero(expand[:, k])[0])] for k in range(expand.shape[1])]


def _action_names(spec: Any, gait_priors: bool = True) -> list[str]:
    """The policy's action dims by name, for a run with its gait priors on or off."""
    return _action_names_of(spec, _action_ties(spec, gait_priors)[0])


def _action_sources(src: tuple[Any, np.ndarray, np.ndarray], dst: tuple[Any, np.ndarray, np.ndarray]
                    ) -> list[tuple[int, int, float, float]]:
    """(dst dim, src dim, scale, shift) for every destination action dim whose first joint the source
    moved: a_dst = scale a_src + shift sends that joint where the source sent it. Both maps put a joint
    at full01 = offset_j + expand_jk u_k, u = (a + 1) / 2; equal fulls give the affine map."""
    (s_spec, s_m, s_c), (d_spec, d_m, d_c) = src, dst
    s_names = list(s_spec.joint_names)
    out = []
    for k, name in enumerate(_action_names_of(d_spec, d_m)):
        if name not in s_names:
            continue                                  # a new joint: zero row, mid-range
        j_s, j_d = s_names.index(name), list(d_spec.joint_names).index(name)
        g = int(np.flatnonzero(s_m[j_s])[0])
        m_s, m_d = float(s_m[j_s, g]), float(d_m[j_d, k])
        out.append((k, g, m_s / m_d, (2.0 * (s_c[j_s] - d_c[j_d]) + m_s) / m_d - 1.0))
    return out


def _new_input_stats(name: str, size: int, speed_range: Any) -> tuple[np.ndarray, np.ndarray]:
    """Mean and variance for an input the source never saw: a uniform draw over the speed range for
    the desired speed, (0, 1/2) for a clock's sin/cos."""
    if name == L.DESIRED_SPEED and speed_range is not None:
        lo, hi = float(speed_range[0]), float(speed_range[1])
        return np.full(size, 0.5 * (lo + hi)), np.full(size, max((hi - lo) ** 2 / 12.0, 1e-6))
    return np.zeros(size), np.full(size, 0.5)


def warm_start(learner: Any, source: str | Path, speed_range: Any = None) -> dict[str, Any]:
    try:
        path = checkpoint_file(source)
    except FileNotFoundError as e:
        raise ConfigError(f"--init-from {e}") from None
    s = torch.load(path, map_location="cpu", weights_only=False)
    ls, rc = (s["learner"] if "learner" in s else s), s.get("run_config") or {}
    drv = learner.driver
    spec = getattr(drv, "spec", None)
    if spec is None:
        raise ConfigError(f"--init-from {source}: this run is not a swimmer's")
    src_spec = spec
    src_space, dst_space = str(rc.get("action_space", "joints")), ("joints" if getattr(drv, "generator", None) is None
                                                                   else "stroke_generator")
    if src_space != dst_space:
        raise ConfigError(f"--init-from {source}: a policy acting on {src_space!r}, this run's acts on {dst_space!r} "
                          "(--action-space): their actions mean different things")
    src_ties = bool((rc.get("aids") or {}).get("gait_priors", True))
    if rc.get("swimmer") != drv.info.get("swimmer"):
        from swimkit.simulate.swimmer_config import SwimmerConfigError, load_swimmer
        try:
            src_spec = load_swimmer(rc.get("swimmer"))
        except (SwimmerConfigError, TypeError) as e:
            raise ConfigError(f"--init-from {source}: its swimmer {rc.get('swimmer')!r} does not load ({e})")
        missing = sorted(set(src_spec.joint_names) - set(spec.joint_names))
        if missing:
            raise ConfigError(f"--init-from {source}: a policy of swimmer {rc.get('swimmer')!r}, this run's is "
                              f"{drv.info.get('swimmer')!r}, which lacks its joints {missing}")
    s_m, s_c = _action_ties(src_spec, src_ties)
    d_m, d_c = drv.action_map.expand, drv.action_map.offset
    tied = sorted(set(_action_names_of(src_spec, s_m)) - set(_action_names_of(spec, d_m)))
    if tied:   # this run ties a joint the source moved on its own: its action would be lost
        raise ConfigError(f"--init-from {source}: this run ties joints by gait priors that the source policy moved "
                          f"on their own: {tied} (train without the ties, --no-gait-priors, as the source was)")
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
    act_from = _action_sources((src_spec, s_m, s_c), (spec, d_m, d_c))
    src_act, dst_act = _action_names_of(src_spec, s_m), _action_names_of(spec, d_m)
    untied = [dst_act[k] for k, _, _, _ in act_from if dst_act[k] not in src_act]
    new_inputs = [sl.name for sl in dst_layout if sl.name not in src_layout]
    new_joints = [n for n in spec.joint_names if n not in src_spec.joint_names]
    rms = learner.obs_rms
    d_in, s_in = (torch.tensor(c) for c in zip(*shared_in))
    d_act, s_act = (torch.tensor(c) for c in zip(*((k, g) for k, g, _, _ in act_from)))
    scale, shift = (torch.tensor(c, dtype=torch.float32) for c in zip(*((a, b) for _, _, a, b in act_from)))
    for key, value in src_model.items():
        if key.endswith(".0.weight"):
            w = torch.zeros_like(dst_model[key])
            w[:, d_in] = value[:, s_in]
        elif key in by_action:
            w = torch.zeros_like(dst_model[key])
            if key == "log_std":
                w[:] = value.mean()
                w[d_act] = value[s_act] + torch.log(scale.abs())
            elif key.endswith(".weight"):
                w[d_act] = scale[:, None] * value[s_act]
            else:
                w[d_act] = scale * value[s_act] + shift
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
            "new_joints": new_joints, "untied_actions": untied, "source_swimmer": rc.get("swimmer"), "source_hydro": rc.get("hydro"),
            "source_env_steps": int(ls.get("global_step", 0))}
