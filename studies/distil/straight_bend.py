"""Does a controller hold its body bent to one side straight ahead? One JSON line per file.

Takes controller files (.onnx) or distil/closed-loop run folders (exported first) and runs each in the
runtime straight ahead (+x) for ``SECONDS`` at ``FACTORS`` of its nominal speed, from the runtime's start
state; prints per factor the summed joint angle averaged over the last 15 s (the bend: 0 for a straight
body; its sign says the side) and the largest joint's standard deviation there (the beat).

    .venv/bin/python studies/distil/straight_bend.py runs/mm/five_link_mix models/five_link/motion_matching.onnx
"""
from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

from swimkit.distil.export import export_run
from swimkit.evaluate.rollout import solo_run
from swimkit.runtime import Controller

SECONDS, SETTLE_S = 20.0, 5.0
FACTORS = (0.5, 1.0, 1.25)


def bend_and_beat(path: str) -> dict:
    ctrl = Controller.load(path)
    try:
        pace, rate = float(ctrl.info["nominal_speed"]), float(ctrl.info["control_rate_hz"])
        out = {}
        for f in FACTORS:
            rec, _ = solo_run(ctrl, int(SECONDS * rate),
                              lambda w, sw, t, f=f: w.set_direction(sw, 1.0, 0.0, f * pace) if t == 0 else None)
            j = rec.joints[int(SETTLE_S * rate):, 0]
            out[str(f)] = {"bend_rad": round(float(j.sum(1).mean()), 3), "beat_rad": round(float(j.std(0).max()), 3)}
        return out
    finally:
        ctrl.close()


def main(argv: list[str]) -> None:
    tmp = tempfile.TemporaryDirectory()
    for given in argv:
        path = given
        if not given.endswith(".onnx"):
            path = str(Path(tmp.name) / (Path(given).name + ".onnx"))
            export_run(given, path)
        print(json.dumps({"file": given, **bend_and_beat(path)}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
