"""The distilled controllers' ONNX files checked against the torch models they were exported from.

Takes a trained model (``direct.DirectDistillation``, ``mm.MotionMatching``) or a ``distil-mm`` run folder
and an ONNX path; hands on the largest |ONNX Runtime - torch| over a torch rollout, and for a run folder
of either kind the exported, contract-checked file (``export_run``, ``export_dd_run``) with what a card
states about it. The evaluation
stage's publishing (``swimkit.evaluate.publish_dd``, ``publish_mm``) writes the files with these.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict

import numpy as np
import onnx
import onnxruntime as ort
import torch

from swimkit.dataset import schema as DS
from swimkit.export.checker import assert_conforms
from swimkit.simulate.swimmer_config import load_swimmer

from . import mm as M
from .direct import DirectDistillation, dataset_controls, export_dd
from .run_folder import run_dataset
from .train_dd import load_model
from .train_mm import load_mm

CONTROL_RATE_HZ = 30.0   # the exported controllers' control rate (Hz)


def onnx_vs_torch_parts(model: DirectDistillation, path: str, state0: np.ndarray, controls: np.ndarray,
                        steps: int = 300) -> Dict[str, float]:
    """|ONNX Runtime - torch| over a ``steps``-step torch rollout, by output: at every step both run on
    the rollout's state and memory, so the numbers measure the graph, not the rollout's sensitivity.
    ``controls``: one control vector, or a sequence (T, C) fed in turn (cycled), e.g. the dataset's
    recorded commands. A sequence is what the graph gets in use: one root-frame target held for hundreds
    of frames asks for endless turning, under which an LSTM cell can integrate to |c| ~ 10^2, where one
    float32 step is above 1e-5 and the comparison would measure rounding, not the graph. Returns the
    largest state and recurrent differences and the largest |recurrent| reached."""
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


def onnx_vs_torch_mm(model: M.MotionMatching, path: str, state0: np.ndarray, control: np.ndarray,
                     steps: int = 300) -> float:
    """Largest |ONNX Runtime - torch| of every output over a ``steps``-step torch rollout (both run on
    the rollout's state and phase at every step, as ``onnx_vs_torch`` does for DD)."""
    sess = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    s = torch.as_tensor(state0[None], dtype=torch.float32)
    u = torch.as_tensor(control[None], dtype=torch.float32)
    r = torch.as_tensor(model.start_recurrent[None], dtype=torch.float32)
    worst = 0.0
    with torch.no_grad():
        for _ in range(steps):
            so, ro, to = sess.run(None, {"state": s.numpy(), "control": u.numpy(), "recurrent_in": r.numpy()})
            s, r, traj = model(s, u, r)
            worst = max(worst, float(np.abs(so - s.numpy()).max()), float(np.abs(ro - r.numpy()).max()),
                        float(np.abs(to - traj.numpy()).max()))
    return worst


def export_run(run: str | Path, path: str) -> Dict[str, Any]:
    """Export a run's model to ``path`` (contract-checked, sidecar from the dataset); returns what the
    card states about the file."""
    run = Path(run)
    meta = json.loads((run / "config.json").read_text())
    ds = run_dataset(meta)
    model = load_mm(run)
    export_mm_args = dict(nominal_speed=model.nominal_speed, control_rate_hz=CONTROL_RATE_HZ)
    M.export_mm(model, load_swimmer(meta["swimmer"]), ds.frames[DS.STATE], model.start_recurrent, path, **export_mm_args)
    assert_conforms(onnx.load(path), "sentis")
    traj = M.trajectory_features(ds, nominal_speed=model.nominal_speed)
    k = int(np.nonzero(traj["valid"])[0][0])
    control = model.control_layout.pack({"past_trajectory": traj["past"][k], "desired_trajectory": traj["designer_direction"][k]})
    err = onnx_vs_torch_mm(model, path, ds.frames[DS.STATE][k], control)
    return {"file": Path(path).name, "domain": Path(path).with_suffix(".domain").name,
            "max_abs_diff_vs_torch_300_steps": err, "profiles": ["barracuda", "sentis"]}


def export_dd_run(run: str | Path, path: str) -> Dict[str, Any]:
    """Export a ``distil-dd`` or ``closed-loop-dd`` run's model to ``path`` (contract-checked, sidecar from
    the dataset, its nominal speed the dataset's mean speed toward the target); returns what the card
    states about the file."""
    run = Path(run)
    meta = json.loads((run / "config.json").read_text())
    ds = run_dataset(meta)
    model = load_model(run)
    speed = float(ds.manifest["summary"]["speed_toward_target_m_s"]["mean"] or 0.0)
    export_dd(model, load_swimmer(meta["swimmer"]), ds.frames[DS.STATE], path, nominal_speed=max(speed, 0.05),
              control_rate_hz=CONTROL_RATE_HZ, speed_range=ds.speed_range)
    assert_conforms(onnx.load(path), "sentis")
    err = onnx_vs_torch(model, path, ds.frames[DS.STATE][0], dataset_controls(ds)[:300])
    return {"file": Path(path).name, "domain": Path(path).with_suffix(".domain").name,
            "max_abs_diff_vs_torch_300_steps": err, "profiles": ["barracuda", "sentis"]}
