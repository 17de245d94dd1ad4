"""Publishing a trained direct-distillation run as the swimmer's shipped controller.

Takes a ``distil-dd`` run folder and the models folder; hands on
``models/<swimmer>/direct_distillation.onnx`` (+ ``.domain`` sidecar, checked against the contract for
the barracuda and sentis profiles), ``direct_distillation.json`` (the card: dataset manifest hash,
training command, wall time, ONNX-vs-torch error, evaluation summary) and ``direct_distillation_eval.png``
(the Fig 4.1-style evaluation beside the gait policy: ``controller.evaluate``), and
``direct_distillation_evaluation.json`` (the body's, ``swimkit evaluate``). The candidate is exported into
``<run>/publish/`` and moved into ``models/<swimmer>/`` only when ``gates.decide`` lets it replace the
shipped file; its card records why (``publish``). The export and its check
against torch are the distillation stage's (``swimkit.distil.export.export_dd_run``).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict

import torch

from swimkit.distil.export import export_dd_run
from swimkit.distil.run_folder import run_dataset

from .controller import evaluate, figure
from .gates import publish_staged
from .model import EvaluateSettings

FILES = ("direct_distillation.onnx", "direct_distillation.domain", "direct_distillation.json",
         "direct_distillation_eval.png")


def publish(run: str | Path, models: str | Path, evaluate_long: int = 10_000, grid: int = 80,
            threads: int = 2) -> Dict[str, Any]:
    run = Path(run)
    meta = json.loads((run / "config.json").read_text())
    ds = run_dataset(meta)
    swimmer = meta["swimmer"]
    dst = Path(models) / swimmer
    stage = run / "publish"          # the candidate, judged here before it may replace the shipped file
    stage.mkdir(parents=True, exist_ok=True)
    onnx_path = str(stage / "direct_distillation.onnx")
    onnx_card = export_dd_run(run, onnx_path)
    policy = ds.manifest["settings"]["policy"]
    rows, paths = evaluate(onnx_path, policy, grid=grid, long_frames=evaluate_long, threads=threads)
    figure(rows, paths, str(stage / "direct_distillation_eval.png"), title=f"{swimmer}: gait policy (fluid) vs "
                                                                        f"direct distillation (runtime)")
    trained = torch.load(run / "model.pt", map_location="cpu", weights_only=False)
    card = {"swimmer": swimmer, "kind": "direct_distillation", "onnx": onnx_card,
            "dataset": {"path": meta["config"]["dataset"], "manifest_sha256": meta["dataset_manifest_sha256"],
                        "frames": meta["dataset_frames"], "policy_sha256": ds.manifest["policy"]["sha256"]},
            "training": {"command": " ".join(meta["command"]), "config": meta["config"],
                         "wall_s": round(float(trained["wall_s"]), 1),
                         "val_one_step_rms": trained["val_one_step_rms"], "val_rollout_rms": trained["val_rollout_rms"]},
            "evaluation": rows[-1], "evaluation_rows": rows[:-1]}
    return publish_staged("direct_distillation", stage, dst, card, policy, meta["config"]["dataset"],
                          FILES, EvaluateSettings(grid=grid, threads=threads,
                                                  allow_incomplete=bool(meta.get("allow_incomplete", False))))
