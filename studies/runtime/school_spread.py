"""How far a school strings out along its looped path: the 10th-90th percentile range of its members'
progress along the path (each body's centre, ``body.path_progress``, in body lengths) at half time and
at the end of the demo's school scene, beside its pace and lost members.

Takes one controller file and start seeds; prints one JSON line per seed:

    .venv/bin/python studies/runtime/school_spread.py models/five_link/direct_distillation.onnx 3 4 5 6
    SWIMKIT_RUNTIME_LIB=<a build with a patch>/libswimkit.so  (the same command)
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit.evaluate.body import path_progress  # noqa: E402
from swimkit.evaluate.scenes import school_scenes  # noqa: E402
from swimkit.evaluate.school import controller_body, run_scene  # noqa: E402

EVERY = 15   # steps between the centre samples path_progress walks (0.5 s)


def spread_bl(centres: np.ndarray, path: np.ndarray, upto: int, length: float) -> float:
    """p90 - p10 of the members' progress along ``path`` from step 0 to ``upto`` of ``centres``
    (steps, members, 2), in body lengths of ``length`` metres."""
    prog = [path_progress(path, centres[:upto + 1:EVERY, m])[-1] for m in range(centres.shape[1])]
    lo, hi = np.percentile(np.asarray(prog) / length, [10, 90])
    return round(float(hi - lo), 1)


def main() -> None:
    if len(sys.argv) < 3:
        sys.exit("usage: school_spread.py MODEL.onnx SEED [SEED ...]")
    model, seeds = sys.argv[1], [int(s) for s in sys.argv[2:]]
    scene = school_scenes()["school"]
    _, length, _, _ = controller_body(model)
    path = scene.layout.path_m(length)
    for seed in seeds:
        rec, _, line = run_scene(model, scene, seed=seed)
        centres = rec.links[:, :, :, :2].mean(2)
        half, end = centres.shape[0] // 2, centres.shape[0] - 1
        print(json.dumps({"model": model, "seed": seed, "spread_bl_half_time": spread_bl(centres, path, half, length),
                          "spread_bl_end": spread_bl(centres, path, end, length), "pace_share": line["pace_share"],
                          "lost_members": line["lost_members"]}), flush=True)


if __name__ == "__main__":
    main()
