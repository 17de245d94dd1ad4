"""Do the learned phase channels have a reflection? If each channel's phase moves by a constant under a
left-right mirror of the body, the motion-matching network can be trained on mirrored windows too (as
DD is: ``--mirror``), which might undo the bend MM holds to one side.

Takes a ``train-phase`` run and its dataset, labels every frame's phase (``phase.label_dataset``) as
recorded and reflected (joint angles and velocities negated and swapped by ``gait.symmetry.joint_mirror``,
each joint's translational velocity swapped with its image's and its y negated), and prints one JSON line
per channel: the shift Δψ = ψ(mirrored) − ψ (cycles) as its amplitude-weighted circular mean, how
constant it is (the mean resultant length R: 1 when the shift is the same in every frame), the
amplitude and frequency ratios (mirrored / recorded, medians), and the channel's share of the total
amplitude. A reflection exists for a channel when R is near 1 and the ratios near 1.

    .venv/bin/python studies/distil/phase_mirror.py runs/phase/five_link_mix datasets/five_link_mix
"""
from __future__ import annotations

import argparse
import json
from typing import List, Optional

import numpy as np

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.distil.phase import label_dataset, load_phase_model, phase_input_layout, phase_inputs
from swimkit.body_mirror import joint_mirror
from swimkit.simulate.swimmer_config import load_swimmer


def mirror_inputs(x: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """The phase inputs (frames, 4n) of the reflected body."""
    n = len(perm)
    lay = phase_input_layout(n)
    inv = np.argsort(perm)
    angles, vel = -lay.get(x, L.JOINT_ANGLES)[:, inv], -lay.get(x, L.JOINT_VELOCITIES)[:, inv]
    trans = lay.get(x, "joint_translational_velocities").reshape(len(x), n, 2)[:, inv] * np.array([1.0, -1.0])
    return lay.pack({L.JOINT_ANGLES: angles, L.JOINT_VELOCITIES: vel,
                     "joint_translational_velocities": trans.reshape(len(x), 2 * n)}).astype(np.float32)


def main(argv: Optional[List[str]] = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("phase_run")
    ap.add_argument("dataset")
    a = ap.parse_args(argv)
    ds = DS.load_dataset(a.dataset)
    model = load_phase_model(a.phase_run)
    perm = np.asarray(joint_mirror(load_swimmer(ds.manifest["settings"]["swimmer"])))
    x = phase_inputs(ds)
    rec, mir = label_dataset(model, ds, x), label_dataset(model, ds, mirror_inputs(x, perm))
    v = rec.valid
    total = float(rec.amplitude[v].sum())
    for c in range(model.channels):
        w = rec.amplitude[v, c]
        d = 2 * np.pi * (mir.phase[v, c] - rec.phase[v, c])
        z = np.sum(w * np.exp(1j * d)) / max(float(w.sum()), 1e-12)
        print(json.dumps({"channel": c, "shift_cycles": round(float(np.angle(z) / (2 * np.pi)), 3),
                          "constancy_R": round(float(abs(z)), 3),
                          "amplitude_ratio": round(float(np.median(mir.amplitude[v, c] / np.maximum(w, 1e-9))), 3),
                          "frequency_ratio": round(float(np.median(mir.frequency[v, c]
                                                                   / np.maximum(rec.frequency[v, c], 1e-9))), 3),
                          "amplitude_share": round(float(w.sum()) / max(total, 1e-12), 3),
                          "frames": int(v.sum())}), flush=True)


if __name__ == "__main__":
    main()
