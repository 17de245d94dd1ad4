"""What closed-loop-mm's expert labels a gliding body with: a motion-matching controller run straight
ahead at fractions of its pace in the runtime, every visited state from 5 s on labelled as
``swimkit closed-loop-mm`` labels it (``closed_loop.labels.DatasetExpert``, the run's settings).

Takes a closed-loop-mm run folder and its exported ONNX; prints one JSON line per speed factor: the mean
|joint velocity| (rad/s) of the visited states, of their matched frames, of the frames after those and of
the labels; the dataset's own at that request (10th / 50th / 90th percentile, frames within 0.02 m/s of
it); how many distinct frames were matched and where they lie in their chains.

    .venv/bin/python studies/distil/mm_glide_labels.py runs/clmm/five_link_mix_i5 out/clmm/b/motion_matching.onnx
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from swimkit import layouts as L
from swimkit.closed_loop.dagger import ClosedLoopConfig, label_keep, match_weights, visited_controls
from swimkit.closed_loop.labels import DatasetExpert
from swimkit.closed_loop.run import run_exported
from swimkit.distil.direct import control_layout, dataset_controls
from swimkit.distil.export import CONTROL_RATE_HZ
from swimkit.distil.run_folder import run_dataset
from swimkit.evaluate.scenes import STRAIGHT_FACTORS, Command, Scene
from swimkit.simulate.swimmer_config import load_swimmer

FROM_S = 5.0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", type=Path, help="a closed-loop-mm run folder")
    p.add_argument("onnx", help="its exported controller")
    p.add_argument("--seconds", type=float, default=20.0)
    a = p.parse_args()
    meta = json.loads((a.run / "config.json").read_text())
    ds = run_dataset(meta)
    S = L.body_state_layout(load_swimmer(meta["swimmer"]))
    known = {k: v for k, v in meta["closed_loop"].items() if k in ClosedLoopConfig.__dataclass_fields__}
    cfg = ClosedLoopConfig(**{**known, "base": "", "out": ""})
    expert = DatasetExpert(ds, cfg.control_weight, cfg.neighbours, state_weights=match_weights(cfg, S))
    pace = float(meta["closed_loop"].get("pace", 0.0)) or float(
        ds.manifest["summary"]["speed_toward_target_m_s"]["mean"])
    scene = Scene("straight", a.seconds, runs=tuple((Command(0.0, "direction", (1.0, 0.0, f * pace)),)
                                                    for f in STRAIGHT_FACTORS))
    rec = run_exported(a.onnx, scene, True)
    commands = visited_controls(scene, rec, ds.speed_range)
    X = expert.states
    speed = lambda x: np.abs(S.get(x, L.JOINT_VELOCITIES)).mean(-1)  # noqa: E731
    requested = control_layout(True).get(dataset_controls(ds), L.DESIRED_SPEED)[:, 0] if ds.speed_range else None
    start = np.empty(ds.num_frames, int)
    for chain in ds.chains():
        start[chain] = chain[0]
    t0 = int(round(FROM_S * CONTROL_RATE_HZ))
    for m, f in enumerate(STRAIGHT_FACTORS):
        st = rec.states[t0:-1, m]
        labels, dist, i = expert.label(st, commands[t0:-1, m], label_keep(cfg, S))
        row = {"factor": f, "request_m_s": round(f * pace, 3), "visited": round(float(speed(st).mean()), 3),
               "matched": round(float(speed(X[i.ravel()]).mean()), 3),
               "matched_next": round(float(speed(X[i.ravel() + 1]).mean()), 3),
               "labels": round(float(speed(labels).mean()), 3), "match_distance_p50": round(float(np.median(dist)), 2),
               "distinct_frames": int(np.unique(i).size), "distinct_chains": int(np.unique(start[i.ravel()]).size),
               "lookups": int(i.size),
               "offset_in_chain_p50": float(np.median(i.ravel() - start[i.ravel()]))}
        if requested is not None:
            near = np.abs(requested - f * pace) < 0.02
            row["dataset_p10_p50_p90"] = [round(float(v), 3) for v in np.percentile(speed(X[near]), [10, 50, 90])]
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
