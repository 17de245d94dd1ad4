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


def compare(run: str, onnx_path: str, held: bool, steps: int):
    from swimkit.dataset import schema as DS
    from swimkit.distil.direct import dataset_controls
    from swimkit.distil.export import onnx_vs_torch_parts
    from swimkit.distil.run_folder import run_dataset
    from swimkit.distil.train_dd import load_model
    meta = json.load(open(f"{run}/config.json"))
    ds = run_dataset(meta)
    controls = dataset_controls(ds)
    parts = onnx_vs_torch_parts(load_model(run), onnx_path, ds.frames[DS.STATE][0],
                                controls[0] if held else controls[:steps], steps)
    return {"run": run, "controls": "held" if held else "recorded", "steps": steps, **parts}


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
