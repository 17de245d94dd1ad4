"""How much of a swimmer's root motion its pose explains, and whether a controller's sideslip comes
from its root sliding or from its pose (issue: "the root moves because the body swims").

Takes a motion dataset and controller files of its swimmer; hands on JSON lines.

1. The tie f of ``closed_loop.tie`` (the joint angles and velocities now and ``--lags`` steps back -> the
   root's step-consistent velocity: forward, sideways, turning), fitted on the dataset's chains but a
   held-out tenth. Row ``fit``: R² per component on the held-out chains, per
   frame and over one-second means (the sideslip's scale), beside a persistence baseline (last step's
   velocity).
2. Every run is measured twice with the evaluation's sideslip (``body.scene_metrics``): as recorded, and
   with its root carried by f of its own poses instead (the links moved rigidly with it), from the same
   start. Rows ``scene``: the teacher's held-out chains (``source: dataset``) and each controller's
   scenes in the runtime. A controller whose sideslip falls when f carries its root slides its root
   past what its body does; one whose sideslip stays has the slip in its pose (a held bend).

    .venv/bin/python studies/distil/root_from_pose.py datasets/five_link_mix \\
        models/five_link/direct_distillation.onnx models/five_link/motion_matching.onnx
"""
from __future__ import annotations

import argparse
import json
from dataclasses import replace
from typing import Any, Dict, List, Sequence

import numpy as np
import torch

from swimkit import layouts as L
from swimkit.closed_loop.tie import PoseToRoot, chain_arrays, fit_pose_to_root, pose_inputs
from swimkit.dataset import schema as DS
from swimkit.distil.search import root_integrate
from swimkit.evaluate.body import Body, scene_metrics
from swimkit.evaluate.rollout import Record, controller_scene
from swimkit.evaluate.scenes import solo_scenes
from swimkit.export import contract as C
from swimkit.runtime import Controller
from swimkit.simulate import load_swimmer

ROOT_VELOCITY = ("forward", "sideways", "turning")
WINDOW_S = 1.0


def r2(pred: np.ndarray, true: np.ndarray) -> List[float]:
    return [float(1 - ((pred[:, k] - true[:, k]) ** 2).mean() / max(true[:, k].var(), 1e-12)) for k in range(true.shape[1])]


def window_mean(x: np.ndarray, n: int) -> np.ndarray:
    c = np.cumsum(np.concatenate([np.zeros((1, x.shape[1])), x]), axis=0)
    return (c[n:] - c[:-n]) / n


def chain_records(ds: DS.Dataset, chains: Sequence[np.ndarray], dt: float, S: L.Layout) -> List[Record]:
    """The dataset's chains as one-member Records (its link frames, root poses and joints)."""
    out = []
    for ix in chains:
        st = ds.frames[DS.STATE][ix]
        m = lambda a: a[:, None]
        out.append(Record(dt=dt, root=m(ds.frames[DS.ROOT_POSE][ix].astype(np.float64)),
                          links=m(ds.frames[DS.LINKS][ix].astype(np.float64)),
                          joints=m(S.get(st, L.JOINT_ANGLES)), joint_velocities=m(S.get(st, L.JOINT_VELOCITIES)),
                          projected=np.zeros((len(ix), 1), bool), end=np.array([len(ix) - 1])))
    return out


def carried_by(rec: Record, f: PoseToRoot) -> Record:
    """``rec`` with every member's root carried by f of its poses from the same start, links moved with it."""
    root, links = rec.root.copy(), rec.links.copy()
    for m in range(rec.members):
        v = f.predict(pose_inputs(rec.joints[:, m], rec.joint_velocities[:, m], f.lags))
        pose = rec.root[0, m].astype(np.float64)
        for t in range(1, rec.steps + 1):
            pose = root_integrate(pose, v[t, :2], float(v[t, 2]), rec.dt)
            root[t, m] = pose
        # the links' frames relative to the recorded root, placed on the carried one
        d = rec.links[:, m, :, :2] - rec.root[:, m, None, :2]
        a = (root[:, m, 2] - rec.root[:, m, 2])[:, None]
        c, s = np.cos(a), np.sin(a)
        links[:, m, :, 0] = root[:, m, None, 0] + c * d[..., 0] - s * d[..., 1]
        links[:, m, :, 1] = root[:, m, None, 1] + s * d[..., 0] + c * d[..., 1]
        links[:, m, :, 2] = rec.links[:, m, :, 2] + a
    return replace(rec, root=root, links=links)


def slip(rec: Record, body: Body) -> Dict[str, Any]:
    m = scene_metrics(rec, body)
    return {"sideslip_p50": m.get("sideslip_deg_p50"), "sideslip_p90": m.get("sideslip_deg_p90")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("models", nargs="*", help="controller files (.onnx) of the dataset's swimmer")
    ap.add_argument("--lags", default="3,6", help="steps back whose pose joins the input (comma list; '' for none)")
    ap.add_argument("--steps", type=int, default=4000, help="optimiser steps of the fit")
    ap.add_argument("--scenes", default="straight_050,straight_100,directions,commands")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    torch.set_num_threads(1)
    lags = [int(x) for x in a.lags.split(",") if x]
    ds = DS.load_dataset(a.dataset)
    swimmer = ds.manifest["settings"]["swimmer"]
    spec = load_swimmer(swimmer)
    dt = float(ds.manifest["control_dt"])
    S = L.body_state_layout(spec)
    chains = [c for c in ds.chains() if len(c) > 60]
    rng = np.random.default_rng(a.seed)
    order = rng.permutation(len(chains))
    held = [chains[i] for i in order[: max(1, len(chains) // 10)]]
    train = [chains[i] for i in order[max(1, len(chains) // 10):]]

    f = fit_pose_to_root(ds, S, train, lags, a.steps, a.seed)
    pairs = chain_arrays(ds, held, S, lags)
    Xh, Yh = [p[0] for p in pairs], [p[1] for p in pairs]
    train_frames = int(sum(len(c) for c in train))
    w = int(round(WINDOW_S / dt))
    P = [f.predict(x) for x in Xh]
    persist = [np.concatenate([y[:1], y[:-1]]) for y in Yh]
    pw = lambda zs: np.concatenate([window_mean(z, w) for z in zs])
    fit = {"row": "fit", "swimmer": swimmer, "dataset": a.dataset, "lags": lags, "train_frames": train_frames,
           "held_chains": len(held), "held_frames": int(sum(len(c) for c in held)),
           "r2_frame": dict(zip(ROOT_VELOCITY, np.round(r2(np.concatenate(P), np.concatenate(Yh)), 3).tolist())),
           "r2_1s_mean": dict(zip(ROOT_VELOCITY, np.round(r2(pw(P), pw(Yh)), 3).tolist())),
           "r2_frame_persistence": dict(zip(ROOT_VELOCITY, np.round(r2(np.concatenate(persist), np.concatenate(Yh)), 3).tolist()))}
    print(json.dumps(fit), flush=True)
    body = Body.from_spec(spec)
    recs = chain_records(ds, held, dt, S)
    for name in ("held-out chains",):
        rec_s = [slip(r, body) for r in recs]
        car_s = [slip(carried_by(r, f), body) for r in recs]
        med = lambda rows, k: float(np.nanmedian([r[k] for r in rows if r[k] is not None]))
        print(json.dumps({"row": "scene", "source": "dataset", "scene": name, "runs": len(recs),
                          "recorded_sideslip_p50": round(med(rec_s, "sideslip_p50"), 2),
                          "carried_sideslip_p50": round(med(car_s, "sideslip_p50"), 2),
                          "recorded_sideslip_p90": round(med(rec_s, "sideslip_p90"), 2),
                          "carried_sideslip_p90": round(med(car_s, "sideslip_p90"), 2)}), flush=True)
    wanted = a.scenes.split(",")
    for model in a.models:
        ctrl = Controller.load(model)
        pace = float(ctrl.info["nominal_speed"]) or 0.3
        kind = str(ctrl.info["kind"])
        try:
            ctrl.metadata(C.META_SPEED_RANGE)
            takes_speed = True
        except KeyError:
            takes_speed = kind == "motion_matching"
        cbody = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4])
        for s in solo_scenes(pace, takes_speed):
            if s.name not in wanted:
                continue
            rec = controller_scene(ctrl, s)
            r0, r1 = slip(rec, cbody), slip(carried_by(rec, f), cbody)
            print(json.dumps({"row": "scene", "source": model, "kind": kind, "scene": s.name,
                              "recorded_sideslip_p50": r0["sideslip_p50"] and round(r0["sideslip_p50"], 2),
                              "carried_sideslip_p50": r1["sideslip_p50"] and round(r1["sideslip_p50"], 2),
                              "recorded_sideslip_p90": r0["sideslip_p90"] and round(r0["sideslip_p90"], 2),
                              "carried_sideslip_p90": r1["sideslip_p90"] and round(r1["sideslip_p90"], 2)}),
                  flush=True)
        ctrl.close()


if __name__ == "__main__":
    main()
