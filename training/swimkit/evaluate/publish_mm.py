"""Publishing a trained motion-matching run as the swimmer's shipped controller (``swimkit publish-mm``).

Takes a ``distil-mm`` run folder and the models folder; hands on ``models/<swimmer>/motion_matching.onnx``
(+ ``.domain`` sidecar; checked for the barracuda and sentis profiles), ``motion_matching.json`` (the
card: dataset and phase-run hashes, training command and wall time, ONNX-vs-torch error over 300 steps,
the four-column evaluation) and ``motion_matching_eval.png`` (``compare.figure_controllers``), and ``motion_matching_evaluation.json``
(the body's, ``swimkit evaluate``). The candidate is exported into ``<run>/publish/`` and moved into
``models/<swimmer>/`` only when ``gates.decide`` lets it replace the shipped file; its card records why. The export
and its check against torch are the distillation stage's (``swimkit.distil.export.export_run``).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, Optional

import torch

from swimkit.dataset import schema as DS
from swimkit.distil.export import export_run

from .compare import evaluate_controllers, figure_controllers
from .gates import publish_staged
from .model import EvaluateSettings

FILES = ("motion_matching.onnx", "motion_matching.domain", "motion_matching.json", "motion_matching_eval.png")


def publish_mm(run: str | Path, models: str | Path, policy_rows: Optional[str] = None, grid: int = 80,
               long_frames: int = 10_000, threads: int = 2) -> Dict[str, Any]:
    run = Path(run)
    meta = json.loads((run / "config.json").read_text())
    swimmer = meta["swimmer"]
    dst = Path(models) / swimmer
    stage = run / "publish"          # the candidate, judged here before it may replace the shipped file
    stage.mkdir(parents=True, exist_ok=True)
    onnx_path = str(stage / "motion_matching.onnx")
    onnx_card = export_run(run, onnx_path)
    dd = dst / "direct_distillation.onnx"
    ds_path = meta["config"]["dataset"]
    policy = None if policy_rows else DS.read_manifest(Path(ds_path))["settings"]["policy"]
    rows, paths = evaluate_controllers(onnx_path, ds_path, dd=str(dd) if dd.is_file() else None, policy=policy,
                                       policy_rows=policy_rows, grid=grid, long_frames=long_frames, threads=threads)
    figure_controllers(rows, paths, str(stage / "motion_matching_eval.png"),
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
    teacher = DS.read_manifest(Path(ds_path))["settings"]["policy"]
    return publish_staged("motion_matching", stage, dst, card, teacher, ds_path, FILES,
                          EvaluateSettings(grid=grid, threads=threads,
                                           allow_incomplete=bool(meta.get("allow_incomplete", False))))
