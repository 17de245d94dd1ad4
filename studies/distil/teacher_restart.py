"""How closely the teacher restarted from a recorded state (``closed_loop.teacher_labels``: the fluid at
rest, the last action the joints' angles, the clock at the last joint's beat) follows what it recorded
from there, the fidelity of closed-loop training's teacher labels. (A fluid warmed up first by the
teacher swimming from the frame 1 or 2 s before, the body then put in the frame's state, followed it less
closely: commit b0e0340, docs/results/2026-12-21-teacher-labels.md.)

Takes a dataset; starts the teacher from 16 recorded frames (seeded, each with ``--steps`` more frames of
its episode, at least 2 s in) and prints one JSON line per set-up: per state entry, the RMS difference
from the recorded continuation over the dataset's spread of that entry, after 1, 5, 10, 20 and
``--steps`` steps, and the joints' spread over the window (teacher, recorded).

    .venv/bin/python studies/distil/teacher_restart.py datasets/five_link_mix
"""
from __future__ import annotations

import argparse
import json

import numpy as np

from swimkit import layouts as L
from swimkit.closed_loop.teacher_labels import teacher_windows
from swimkit.dataset import schema as DS
from swimkit.distil.direct import dataset_controls
from swimkit.gait.teacher import Teacher
from swimkit.simulate.swimmer_config import load_swimmer

ENTRIES = (L.JOINT_ANGLES, L.JOINT_VELOCITIES, L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dataset")
    p.add_argument("--steps", type=int, default=40)
    p.add_argument("--starts", type=int, default=16)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    ds = DS.load_dataset(a.dataset)
    teacher = Teacher.load(ds.manifest["settings"]["policy"])
    S, u = ds.frames[DS.STATE], dataset_controls(ds)
    ep, step = ds.frames[DS.EPISODE], ds.frames[DS.STEP]
    i = np.arange(len(ep) - a.steps)
    ok = i[(ep[i] == ep[i + a.steps]) & (step[i] >= 60)]
    starts = np.random.default_rng(a.seed).choice(ok, a.starts, replace=False)
    recorded = np.stack([S[starts + k] for k in range(a.steps + 1)], 1)
    BS = L.body_state_layout(load_swimmer(ds.manifest["settings"]["swimmer"]))
    grid, hydro = int(ds.manifest["settings"]["grid"]), str(ds.manifest["settings"]["hydro"])
    at = [k for k in (1, 5, 10, 20, a.steps) if k <= a.steps]
    for name, kw in (("as closed-loop training starts it", {}),
                     ("the recorded last action", {"last_actions": ds.frames[DS.ACTION][starts - 1]}),
                     ("the clock at 0", {"clock": False})):
        w, _, _ = teacher_windows(teacher, S[starts], u[starts], a.steps, grid=grid, hydro=hydro, **kw)
        row = {"setup": name, "after_steps": at}
        for entry in ENTRIES:
            x, y = BS.get(w, entry), BS.get(recorded, entry)
            row[entry] = [round(float(np.sqrt(((x[:, k] - y[:, k]) ** 2).mean()) / y.std()), 3) for k in at]
        row["joint_spread_teacher_recorded"] = [round(float(BS.get(w, L.JOINT_ANGLES).std(1).mean()), 3),
                                                round(float(BS.get(recorded, L.JOINT_ANGLES).std(1).mean()), 3)]
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
