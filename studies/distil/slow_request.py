"""Why closed-loop DD controllers overshoot the slow request: the teacher coasts.

Takes a motion dataset and DD controller ONNX files. Prints JSON lines:

    teacher    in the dataset, the teacher's travel speed (root displacement over 1 s) 0-4 s after its
               desired speed dropped from above 0.3 m/s to below 0.17 m/s and stayed there (median over
               such drops): how fast the gait policy slows down in the fluid
    controller per ONNX file, the mean speed over 16 directions at the slow request (½ the controller's
               nominal speed) for 10 s, from the runtime's start state (the domain's mean, moving) and
               from the teacher's evaluation start (straight and still, ``rest_start.rest_state``)
    requests   in the dataset, the root's speed (mean, median) of the frames whose desired speed lies within
               0.01 m/s of each of ``REQUESTS`` (the labels a closed-loop expert draws at that request),
               all of them and those whose request has held ``SETTLED_S`` or longer

    .venv/bin/python studies/distil/slow_request.py datasets/five_link_mix models/five_link/direct_distillation.onnx ...
    .venv/bin/python studies/distil/slow_request.py datasets/goldfish_mix      # the dataset's rows only
"""
from __future__ import annotations

import json
import math
import sys

import numpy as np

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.distil.export import CONTROL_RATE_HZ
from swimkit.evaluate.controller import controller_paths
from swimkit.runtime import Controller
from swimkit.simulate.swimmer_config import load_swimmer

from rest_start import rest_state

DROP_FROM, DROP_TO = 0.3, 0.17       # m/s: a drop of the desired speed from above the first to below the second
AFTER_S = (0, 1, 2, 3, 4)
DIRECTIONS = 16
SECONDS = 10.0
REQUESTS, REQUEST_BAND = (0.14, 0.275, 0.35), 0.01   # m/s: the requests the dataset's speeds are read at
SETTLED_S = 2.0                                      # s: a "settled" frame's request has held this long


def teacher_after_drops(ds: DS.Dataset, rate: float) -> dict:
    rp, desired = ds.frames["root_pose"], ds.frames["desired_speed"].ravel()
    w, horizon = int(round(rate)), int(round(AFTER_S[-1] * rate))
    rows = []
    for chain in ds.chains():
        xy, d = rp[chain][:, :2], desired[chain]
        for k in np.nonzero((d[1:] < DROP_TO) & (d[:-1] > DROP_FROM))[0] + 1:
            if k >= w and k + horizon < len(chain) and np.all(d[k:k + horizon] == d[k]):
                rows.append([np.linalg.norm(xy[k + int(s * rate)] - xy[k + int(s * rate) - w]) * rate / w
                             for s in AFTER_S])
    med = np.median(np.asarray(rows), 0) if rows else [None] * len(AFTER_S)
    return {"row": "teacher", "drops": len(rows),
            "travel_speed_m_s_after_s": {str(s): (None if v is None else round(float(v), 3)) for s, v in zip(AFTER_S, med)}}


def speed_at_requests(ds: DS.Dataset, swimmer: str) -> dict:
    S = L.body_state_layout(load_swimmer(swimmer))
    speed = np.linalg.norm(S.get(np.asarray(ds.frames[DS.STATE], np.float64), L.ROOT_LINEAR_VELOCITY), axis=1)
    desired = ds.frames["desired_speed"].ravel()
    held = np.zeros(len(desired))              # seconds since the request last changed, per frame
    for chain in ds.chains():
        d = desired[chain]
        start = np.maximum.accumulate(np.where(np.r_[True, d[1:] != d[:-1]], np.arange(len(chain)), 0))
        held[chain] = (np.arange(len(chain)) - start) / CONTROL_RATE_HZ
    out = {"row": "requests", "settled_s": SETTLED_S}
    for r in REQUESTS:
        near = np.abs(desired - r) < REQUEST_BAND
        row = {}
        for name, m in (("all", near), ("settled", near & (held >= SETTLED_S))):
            row[name] = {"frames": int(m.sum()), "speed_mean": round(float(speed[m].mean()), 3) if m.any() else None,
                         "speed_median": round(float(np.median(speed[m])), 3) if m.any() else None}
        out[str(r)] = row
    return out


def controller_slow(path: str, swimmer: str) -> dict:
    ctrl = Controller.load(path)
    rate, nominal = float(ctrl.info["control_rate_hz"]), float(ctrl.info["nominal_speed"])
    ctrl.close()
    goals = [np.array([math.cos(a), math.sin(a)]) for a in np.arange(DIRECTIONS) * 2 * math.pi / DIRECTIONS]
    out = {"row": "controller", "model": path, "slow_request_m_s": round(0.5 * nominal, 3)}
    for name, state in (("from_domain_mean", None), ("from_rest", rest_state(swimmer))):
        tracks = controller_paths(path, goals, SECONDS, speed=0.5 * nominal, state=state)
        out[name] = round(float(np.mean([m["speed_mean"] for m in tracks.metrics(goals, 1.0 / rate)])), 3)
    return out


def main(argv: list[str]) -> None:
    if len(argv) < 1:
        sys.exit(__doc__)
    ds = DS.load_dataset(argv[0])
    print(json.dumps(teacher_after_drops(ds, CONTROL_RATE_HZ)))
    print(json.dumps(speed_at_requests(ds, ds.manifest["settings"]["swimmer"])))
    for path in argv[1:]:
        print(json.dumps(controller_slow(path, ds.manifest["settings"]["swimmer"])))


if __name__ == "__main__":
    main(sys.argv[1:])
