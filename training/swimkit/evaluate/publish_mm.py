"""Publishing a trained motion-matching run as the swimmer's shipped controller (``swimkit publish-mm``).

Takes a ``distil-mm`` run folder and the models folder; hands on ``models/<swimmer>/motion_matching.onnx``
(+ ``.domain`` sidecar; checked for the barracuda and sentis profiles), ``motion_matching.json`` (the
card: dataset and phase-run hashes, training command and wall time, ONNX-vs-torch error over 300 steps,
the four-column evaluation) and ``motion_matching_eval.png`` (``compare.figure_controllers``).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, Optional

import numpy as np
import torch

from swimkit.dataset import schema as DS
from swimkit.files import atomic_write_bytes

from swimkit.distil import mm as M
from swimkit.distil.train_mm import load_mm

CONTROL_RATE_HZ = 30.0


def onnx_vs_torch_mm(model: M.MotionMatching, path: str, state0: np.ndarray, control: np.ndarray,
                     steps: int = 300) -> float:
    """Largest |ONNX Runtime - torch| of every output over a ``steps``-step torch rollout (both run on
    the rollout's state and phase at every step, as ``publish.onnx_vs_torch`` does for DD)."""
    import onnxruntime as ort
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
    from swimkit.export.checker import assert_conforms
    from swimkit.simulate.swimmer_config import load_swimmer
    import onnx
    run = Path(run)
    meta = json.loads((run / "config.json").read_text())
    ds = DS.load_dataset(meta["config"]["dataset"])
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


def publish_mm(run: str | Path, models: str | Path, policy_rows: Optional[str] = None, grid: int = 80,
               long_frames: int = 10_000, threads: int = 2) -> Dict[str, Any]:
    from .compare import evaluate_controllers, figure_controllers
    run = Path(run)
    meta = json.loads((run / "config.json").read_text())
    swimmer = meta["swimmer"]
    dst = Path(models) / swimmer
    dst.mkdir(parents=True, exist_ok=True)
    onnx_path = str(dst / "motion_matching.onnx")
    onnx_card = export_run(run, onnx_path)
    dd = dst / "direct_distillation.onnx"
    ds_path = meta["config"]["dataset"]
    policy = None if policy_rows else DS.read_manifest(Path(ds_path))["settings"]["policy"]
    rows, paths = evaluate_controllers(onnx_path, ds_path, dd=str(dd) if dd.is_file() else None, policy=policy,
                                       policy_rows=policy_rows, grid=grid, long_frames=long_frames, threads=threads)
    figure_controllers(rows, paths, str(dst / "motion_matching_eval.png"),
                       title=f"{swimmer}: gait policy (fluid), DD and MM (runtime), search-based MM")
    trained = torch.load(run / "model.pt", map_location="cpu", weights_only=False)
    phase_meta = json.loads((Path(meta["config"]["phase"]) / "config.json").read_text()) \
        if Path(meta["config"]["phase"]).is_dir() else {}
    card = {"swimmer": swimmer, "kind": "motion_matching", "onnx": onnx_card,
            "dataset": {"path": ds_path, "manifest_sha256": meta["dataset_manifest_sha256"],
                        "frames": meta["dataset_frames"]},
            "phase": {"run": meta["config"]["phase"], "command": " ".join(phase_meta.get("command", [])),
                      "config": phase_meta.get("config")},
            "training": {"command": " ".join(meta["command"]), "config": meta["config"],
                         "wall_s": round(float(trained["wall_s"]), 1),
                         **{k: trained[k] for k in trained if k.startswith("val_")}},
            "evaluation": rows[-1], "evaluation_rows": rows[:-1]}
    atomic_write_bytes(dst / "motion_matching.json", json.dumps(card, indent=1).encode())
    return card
