"""ONNX Runtime against torch for a direct-distillation run, under two command sequences: the dataset's
first control held for every frame, and the dataset's recorded controls. One JSON line per sequence.

    .venv/bin/python studies/distil/onnx_vs_torch_controls.py runs/dd/five_link models/five_link/direct_distillation.onnx

Takes a ``distil-dd`` run folder and the ONNX file exported from it; hands on, per sequence, the largest
difference of the state outputs and of the recurrent outputs over ``--steps`` frames (both run on the
torch rollout's state and memory, as ``publish-dd`` checks) and the largest |recurrent| reached: a held
root-frame target asks for endless turning, under which an LSTM cell may integrate far beyond the
range where float32 resolves 1e-5.
"""
from __future__ import annotations

import argparse
import json

import numpy as np
import torch


def compare(run: str, onnx_path: str, held: bool, steps: int):
    import onnxruntime as ort
    from swimkit.dataset import schema as DS
    from swimkit.distil.direct import dataset_controls
    from swimkit.distil.train_dd import load_model
    meta = json.load(open(f"{run}/config.json"))
    ds = DS.load_dataset(meta["config"]["dataset"])
    model = load_model(run)
    sess = ort.InferenceSession(onnx_path, providers=["CPUExecutionProvider"])
    controls = dataset_controls(ds)
    s = torch.as_tensor(ds.frames[DS.STATE][0][None], dtype=torch.float32)
    r = torch.zeros(1, model.recurrent.total)
    ds_max = dr_max = r_abs = 0.0
    with torch.no_grad():
        for t in range(steps):
            u = torch.as_tensor(controls[0 if held else t % len(controls)][None], dtype=torch.float32)
            so, ro = sess.run(None, {"state": s.numpy(), "control": u.numpy(), "recurrent_in": r.numpy()})
            s, r = model(s, u, r)
            ds_max = max(ds_max, float(np.abs(so - s.numpy()).max()))
            dr_max = max(dr_max, float(np.abs(ro - r.numpy()).max()))
            r_abs = max(r_abs, float(r.abs().max()))
    return {"run": run, "controls": "held" if held else "recorded", "steps": steps,
            "max_state_diff": ds_max, "max_recurrent_diff": dr_max, "max_abs_recurrent": r_abs}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("onnx")
    ap.add_argument("--steps", type=int, default=300)
    a = ap.parse_args()
    for held in (True, False):
        print(json.dumps(compare(a.run, a.onnx, held, a.steps)), flush=True)


if __name__ == "__main__":
    main()
