"""The stroke of DD run folders straight ahead: how far a closed-loop stage changed a controller's limb swing.

Takes ``distil-dd`` or ``closed-loop-dd`` run folders; exports each run's model (``publish-dd``'s export,
into ``--out``) and runs it in the runtime in the evaluation's three straight scenes (½, 1 and 1¼ the
pace). Prints one JSON line per run and scene: the stroke amplitude (``evaluate.body``'s definition, m),
the speed reached, the median sideslip, and each joint's standard deviation (rad) after the first 2 s.
The teacher's amplitude in the same scenes is on the shipped DD's body card.

    .venv/bin/python studies/distil/run_stroke.py runs/dd/alien_mix2 runs/cl/alien2_su_cw4_s0
"""
import argparse
import json
from pathlib import Path

import numpy as np

from swimkit.distil.export import export_dd_run
from swimkit.evaluate.body import Body, scene_metrics
from swimkit.evaluate.rollout import controller_scene
from swimkit.evaluate.scenes import STRAIGHT_FACTORS, solo_scenes
from swimkit.runtime import Controller

SETTLE_STEPS = 60   # 2 s at 30 Hz before the joints' spread is taken


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", default="out/run_stroke", help="folder for the exported ONNX files")
    a = p.parse_args()
    Path(a.out).mkdir(parents=True, exist_ok=True)
    for run in map(Path, a.runs):
        if not (run / "config.json").is_file():
            raise SystemExit(f"run_stroke: {run}: no config.json (not a run folder)")
        onnx = Path(a.out) / f"{run.name}.onnx"
        export_dd_run(run, str(onnx))
        c = Controller.load(str(onnx))
        body = Body.from_arrays(c.links(), c.joints()[:, :4])
        for s in solo_scenes(float(c.info["nominal_speed"]), True)[:len(STRAIGHT_FACTORS)]:
            rec = controller_scene(c, s)
            m = scene_metrics(rec, body)
            print(json.dumps({"run": str(run), "scene": s.name, "amplitude_m": m["amplitude_m"],
                              "speed_m_s": m.get("speed_m_s"), "sideslip_deg_p50": m["sideslip_deg_p50"],
                              "joint_std_rad": np.round(rec.joints[SETTLE_STEPS:, 0].std(0), 3).tolist()}), flush=True)


if __name__ == "__main__":
    main()
