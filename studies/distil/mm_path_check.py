"""The two checks a shipped motion-matching controller must pass (tests/distil/test_shipped_motion_matching.py),
on ``distil-mm`` runs before any is published: the runtime follows the evaluation's designer path to its
end in the time allowed at the controller's pace (``compare.runtime_path_row``), and its joints beat
straight ahead at ``evaluate.JOINT_BEAT_FACTORS`` of that pace (``joint_beat`` ≥ ``JOINT_BEAT_MIN_RAD``).
Each run is exported (contract-checked) into a temporary folder; an ``.onnx`` argument (any controller kind) is
checked as it is. Prints one JSON line per argument, so a seed sweep can pick the runs worth a full
``publish-mm`` (which takes minutes, and refuses a run that fails them: ``gates.SHIPPABLE``).

    .venv/bin/python studies/distil/mm_path_check.py runs/mm/alien_ps_s0 runs/mm/alien_ps_s4
    .venv/bin/python studies/distil/mm_path_check.py models/*/motion_matching.onnx
"""
from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any, Dict

from swimkit.evaluate.compare import beat_rows, runtime_pace, runtime_path_row
from swimkit.evaluate.controller import JOINT_BEAT_MIN_RAD
from swimkit.distil.export import export_run


def check_run(run: str, folder: Path) -> Dict[str, Any]:
    if run.endswith(".onnx"):
        model = run
    else:
        model = str(folder / (Path(run).name + ".onnx"))
        export_run(run, model)
    pace = runtime_pace(model)
    row = runtime_path_row(model)
    beats = [r["joint_beat_rad"] for r in beat_rows(model)]
    return {"run": run, "pace_m_s": round(pace, 4), "allowed_s": round(row["allowed_s"], 1),
            "reached_end": row["reached_end"], "closest_to_end_m": round(row["closest_to_end_m"], 2),
            "time_s": round(row["time_s"], 1),
            "path_mean_bl": round(row["mean_distance_bl"], 3), "path_max_bl": round(row["max_distance_bl"], 3),
            "joint_beat_rad": [round(b, 3) for b in beats],
            "passes": bool(row["reached_end"] and row["mean_distance_bl"] <= 0.5 and min(beats) >= JOINT_BEAT_MIN_RAD)}


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    with tempfile.TemporaryDirectory() as tmp:
        for run in sys.argv[1:]:
            print(json.dumps(check_run(run, Path(tmp))), flush=True)
