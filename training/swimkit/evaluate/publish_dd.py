"""Publishing a trained direct-distillation run as the swimmer's shipped controller.

Takes a ``distil-dd`` run folder and the models folder; hands on
``models/<swimmer>/direct_distillation.onnx`` (+ ``.domain`` sidecar, checked against the contract for
the barracuda and sentis profiles), ``direct_distillation.json`` (the card: dataset manifest hash,
training command, wall time, ONNX-vs-torch error, evaluation summary) and ``direct_distillation_eval.png``
(the Fig 4.1-style evaluation beside the gait policy).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict

import numpy as np
import torch

from swimkit.dataset import schema as DS
from swimkit.files import atomic_write_bytes

from swimkit.distil.direct import DirectDistillation, dataset_controls, export_dd
from swimkit.distil.train_dd import load_model

CONTROL_RATE_HZ = 30.0


def onnx_vs_torch_parts(model: DirectDistillation, path: str, state0: np.ndarray, controls: np.ndarray,
                        steps: int = 300) -> Dict[str, float]:
    """|ONNX Runtime - torch| over a ``steps``-step torch rollout, by output: at every step both run on
    the rollout's state and memory, so the numbers measure the graph, not the rollout's sensitivity.
    ``controls``: one control vector, or a sequence (T, C) fed in turn (cycled), e.g. the dataset's
    recorded commands. A sequence is what the graph gets in use: one root-frame target held for hundreds
    of frames asks for endless turning, under which an LSTM cell can integrate to |c| ~ 10^2, where one
    float32 step is above 1e-5 and the comparison would measure rounding, not the graph. Returns the
    largest state and recurrent differences and the largest |recurrent| reached."""
    import onnxruntime as ort
    sess = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    seq = np.atleast_2d(np.asarray(controls, np.float32))
    s = torch.as_tensor(state0[None], dtype=torch.float32)
    r = torch.zeros(1, model.recurrent.total)
    out = {"max_state_diff": 0.0, "max_recurrent_diff": 0.0, "max_abs_recurrent": 0.0}
    with torch.no_grad():
        for t in range(steps):
            u = torch.as_tensor(seq[t % len(seq)][None])
            so, ro = sess.run(None, {"state": s.numpy(), "control": u.numpy(), "recurrent_in": r.numpy()})
            s, r = model(s, u, r)
            out["max_state_diff"] = max(out["max_state_diff"], float(np.abs(so - s.numpy()).max()))
            out["max_recurrent_diff"] = max(out["max_recurrent_diff"], float(np.abs(ro - r.numpy()).max()))
            out["max_abs_recurrent"] = max(out["max_abs_recurrent"], float(r.abs().max()))
    return out


def onnx_vs_torch(model: DirectDistillation, path: str, state0: np.ndarray, controls: np.ndarray,
                  steps: int = 300) -> float:
    """Largest |ONNX Runtime - torch| of any output (``onnx_vs_torch_parts``)."""
    p = onnx_vs_torch_parts(model, path, state0, controls, steps)
    return max(p["max_state_diff"], p["max_recurrent_diff"])


def publish(run: str | Path, models: str | Path, evaluate_long: int = 10_000, grid: int = 80,
            threads: int = 2) -> Dict[str, Any]:
    from swimkit.simulate.swimmer_config import load_swimmer
    from swimkit.export.checker import assert_conforms
    import onnx

    from .controller import evaluate, figure
    run = Path(run)
    meta = json.loads((run / "config.json").read_text())
    ds = DS.load_dataset(meta["config"]["dataset"])
    spec = load_swimmer(meta["swimmer"])
    model = load_model(run)
    dst = Path(models) / spec.name
    dst.mkdir(parents=True, exist_ok=True)
    onnx_path = str(dst / "direct_distillation.onnx")
    speed = float(ds.manifest["summary"]["speed_toward_target_m_s"]["mean"] or 0.0)
    export_dd(model, spec, ds.frames[DS.STATE], onnx_path, nominal_speed=max(speed, 0.05),
              control_rate_hz=CONTROL_RATE_HZ, speed_range=ds.speed_range)
    assert_conforms(onnx.load(onnx_path), "sentis")
    err = onnx_vs_torch(model, onnx_path, ds.frames[DS.STATE][0], dataset_controls(ds)[:300])
    policy = ds.manifest["settings"]["policy"]
    rows, paths = evaluate(onnx_path, policy, grid=grid, long_frames=evaluate_long, threads=threads)
    figure(rows, paths, str(dst / "direct_distillation_eval.png"), title=f"{spec.name}: gait policy (fluid) vs "
                                                                          f"direct distillation (runtime)")
    trained = torch.load(run / "model.pt", map_location="cpu", weights_only=False)
    card = {"swimmer": spec.name, "kind": "direct_distillation",
            "onnx": {"file": "direct_distillation.onnx", "domain": "direct_distillation.domain",
                     "max_abs_diff_vs_torch_300_steps": err, "profiles": ["barracuda", "sentis"]},
            "dataset": {"path": meta["config"]["dataset"], "manifest_sha256": meta["dataset_manifest_sha256"],
                        "frames": meta["dataset_frames"], "policy_sha256": ds.manifest["policy"]["sha256"]},
            "training": {"command": " ".join(meta["command"]), "config": meta["config"],
                         "wall_s": round(float(trained["wall_s"]), 1),
                         "val_one_step_rms": trained["val_one_step_rms"], "val_rollout_rms": trained["val_rollout_rms"]},
            "evaluation": rows[-1], "evaluation_rows": rows[:-1]}
    atomic_write_bytes(dst / "direct_distillation.json", json.dumps(card, indent=1).encode())
    return card
