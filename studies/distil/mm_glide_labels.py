"""What closed-loop-mm's expert labels a gliding body with: a motion-matching controller run straight
ahead at fractions of its pace in the runtime, every visited state from 5 s on labelled as
``swimkit closed-loop-mm`` labels it (``closed_loop.labels.DatasetExpert``, the run's settings).

Takes a closed-loop-mm run folder and its exported ONNX; prints one JSON line per speed factor: the mean
|joint velocity| (rad/s) of the visited states, of their matched frames, of the frames after those and of
the labels; the dataset's own at that request (10th / 50th / 90th percentile, frames within 0.02 m/s of
it); how many distinct frames were matched and where they lie in their chains.

Two changes to the search, tried on these labels (not trained): ``--min-stroke-quantile Q`` leaves out the
frames whose stroke strength (the largest mean |joint velocity| within ``--stroke-window-s`` either side in
the chain) lies below the Q-quantile of their request's (10 bins over the speed range); ``--history-lags``
adds the joint angles that many frames back to the search, weighted by ``--history-weight`` over their
standard deviation. ``--replay-s S`` labels as closed-loop-mm's option does: a search every S seconds,
the matches played on between, as the search baseline plays recorded frames. ``--teacher-s S`` also
restarts the dataset's teacher in the fluid from a visited state every second (``closed_loop.teacher_labels``,
as ``closed-loop-dd --teacher-every-s`` labels) and prints its mean |joint velocity| over its first S seconds.

    .venv/bin/python studies/distil/mm_glide_labels.py runs/clmm/five_link_mix_i5 out/clmm/b/motion_matching.onnx
    .venv/bin/python studies/distil/mm_glide_labels.py ... --min-stroke-quantile 0.3 --stroke-window-s 1.2
    .venv/bin/python studies/distil/mm_glide_labels.py ... --history-lags 8 16 24 --history-weight 2
    .venv/bin/python studies/distil/mm_glide_labels.py ... --replay-s 1
    .venv/bin/python studies/distil/mm_glide_labels.py ... --teacher-s 1.3
"""
from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np
from scipy.ndimage import maximum_filter1d
from scipy.spatial import cKDTree

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.closed_loop.dagger import ClosedLoopConfig, label_keep, match_weights, replay_steps, visited_controls
from swimkit.closed_loop.labels import DatasetExpert
from swimkit.closed_loop.run import run_exported
from swimkit.closed_loop.teacher_labels import teacher_windows
from swimkit.gait.teacher import Teacher
from swimkit.distil.direct import control_layout, dataset_controls
from swimkit.distil.export import CONTROL_RATE_HZ
from swimkit.distil.run_folder import run_dataset
from swimkit.evaluate.scenes import STRAIGHT_FACTORS, Command, Scene
from swimkit.simulate.swimmer_config import load_swimmer

FROM_S = 5.0
SPEED_BINS = 10


def stroking(ds, joint_speed: np.ndarray, requested, quantile: float, window: int) -> np.ndarray:
    """(frames,) False where a frame's stroke strength lies below ``quantile`` of its request bin's."""
    keep = np.ones(ds.num_frames, bool)
    if quantile <= 0:
        return keep
    strength = np.empty_like(joint_speed)
    for chain in ds.chains():
        strength[chain] = maximum_filter1d(joint_speed[chain], size=2 * window + 1, mode="nearest")
    lo, hi = ds.speed_range if requested is not None else (0.0, 1.0)
    bins = (np.zeros(ds.num_frames, int) if requested is None else
            np.clip(((requested - lo) / max(hi - lo, 1e-9) * SPEED_BINS).astype(int), 0, SPEED_BINS - 1))
    for b in np.unique(bins):
        members = bins == b
        keep[members] = strength[members] >= np.quantile(strength[members], quantile)
    return keep


def lagged(angles: np.ndarray, chains, lags) -> np.ndarray:
    """(frames, joints x lags) the joint angles ``lags`` frames back in each chain (its first frame before it)."""
    out = []
    for lag in lags:
        back = np.empty_like(angles)
        for chain in chains:
            back[chain] = angles[chain[np.maximum(np.arange(chain.size) - lag, 0)]]
        out.append(back)
    return np.concatenate(out, 1)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", type=Path, help="a closed-loop-mm run folder")
    p.add_argument("onnx", help="its exported controller")
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--min-stroke-quantile", type=float, default=0.0)
    p.add_argument("--stroke-window-s", type=float, default=0.6)
    p.add_argument("--history-lags", type=int, nargs="*", default=[])
    p.add_argument("--history-weight", type=float, default=1.0)
    p.add_argument("--replay-s", type=float, help="closed-loop-mm's --replay-s (default: the run's)")
    p.add_argument("--teacher-s", type=float, default=0.0,
                   help="restart the teacher from a visited state every second for this long (0: not)")
    a = p.parse_args()
    meta = json.loads((a.run / "config.json").read_text())
    ds = run_dataset(meta)
    S = L.body_state_layout(load_swimmer(meta["swimmer"]))
    known = {k: v for k, v in meta["closed_loop"].items() if k in ClosedLoopConfig.__dataclass_fields__}
    cfg = ClosedLoopConfig(**{**known, "base": "", "out": ""})
    if a.replay_s is not None:
        cfg = dataclasses.replace(cfg, replay_s=a.replay_s)
    joint_speed = np.abs(S.get(np.asarray(ds.frames[DS.STATE], np.float64), L.JOINT_VELOCITIES)).mean(1)
    requested = control_layout(True).get(dataset_controls(ds), L.DESIRED_SPEED)[:, 0] if ds.speed_range else None
    eligible = stroking(ds, joint_speed, requested, a.min_stroke_quantile,
                        int(round(a.stroke_window_s * CONTROL_RATE_HZ)))
    expert = DatasetExpert(ds, cfg.control_weight, cfg.neighbours, eligible=eligible,
                           state_weights=match_weights(cfg, S))
    pace = float(meta["closed_loop"].get("pace", 0.0)) or float(
        ds.manifest["summary"]["speed_toward_target_m_s"]["mean"])
    scene = Scene("straight", a.seconds, runs=tuple((Command(0.0, "direction", (1.0, 0.0, f * pace)),)
                                                    for f in STRAIGHT_FACTORS))
    rec = run_exported(a.onnx, scene, True)
    commands = visited_controls(scene, rec, ds.speed_range)
    X = expert.states
    speed = lambda x: np.abs(S.get(x, L.JOINT_VELOCITIES)).mean(-1)  # noqa: E731
    keep = label_keep(cfg, S)
    if a.history_lags:   # the expert's tree again, with the lagged joint angles beside its features
        H = lagged(S.get(X, L.JOINT_ANGLES), ds.chains(), a.history_lags)
        scale = a.history_weight / (H.std(0) + 1e-6)
        feats = expert.features(X[expert.index], np.asarray(dataset_controls(ds), np.float64)[expert.index])
        tree = cKDTree(np.concatenate([feats, H[expert.index] * scale], 1))
    start = np.empty(ds.num_frames, int)
    for chain in ds.chains():
        start[chain] = chain[0]
    t0 = int(round(FROM_S * CONTROL_RATE_HZ))
    for m, f in enumerate(STRAIGHT_FACTORS):
        st = rec.states[t0:-1, m]
        if a.history_lags:
            ang = S.get(rec.states[:, m], L.JOINT_ANGLES)
            hist = np.concatenate([ang[np.maximum(np.arange(t0, len(ang) - 1) - lag, 0)] for lag in a.history_lags], 1)
            dist, k = tree.query(np.concatenate([expert.features(st, commands[t0:-1, m]), hist * scale], 1),
                                 k=cfg.neighbours)
            i = expert.index[k.reshape(len(st), -1)]
            dist = dist.reshape(len(st), -1)[:, 0]
            labels = (X[i + 1] + keep * (st[:, None] - X[i])).mean(1)
        else:
            labels, dist, i = expert.label(st, commands[t0:-1, m], keep, replay_steps(cfg))
        row = {"factor": f, "request_m_s": round(f * pace, 3), "visited": round(float(speed(st).mean()), 3),
               "matched": round(float(speed(X[i.ravel()]).mean()), 3),
               "matched_next": round(float(speed(X[i.ravel() + 1]).mean()), 3),
               "labels": round(float(speed(labels).mean()), 3), "match_distance_p50": round(float(np.median(dist)), 2),
               "distinct_frames": int(np.unique(i).size), "distinct_chains": int(np.unique(start[i.ravel()]).size),
               "lookups": int(i.size),
               "offset_in_chain_p50": float(np.median(i.ravel() - start[i.ravel()]))}
        if a.teacher_s > 0:
            every = int(CONTROL_RATE_HZ)
            ts, _, _ = teacher_windows(Teacher.load(ds.manifest["settings"]["policy"]), st[::every], commands[t0:-1:every, m],
                                    int(round(a.teacher_s * CONTROL_RATE_HZ)), grid=int(ds.manifest["settings"]["grid"]),
                                    hydro=str(ds.manifest["settings"]["hydro"]))
            row["teacher"] = round(float(speed(ts[:, 1:]).mean()), 3)
            row["teacher_last_half_s"] = round(float(speed(ts[:, -int(CONTROL_RATE_HZ // 2):]).mean()), 3)
        if requested is not None:
            near = np.abs(requested - f * pace) < 0.02
            row["dataset_p10_p50_p90"] = [round(float(v), 3) for v in np.percentile(speed(X[near]), [10, 50, 90])]
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
