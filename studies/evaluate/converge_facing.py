"""Time to converge with and without the body facing its goal: does a controller "converge" by sliding?

The cards' time to converge (``evaluate.controller.path_metrics``, thesis Fig 4.1) read the root's path
only until this study showed what that hides: from the first step on which the root's travel over the
last second stays within ``CONVERGED_DEG`` of the goal at half its final speed or more, so a body sliding
sideways toward the goal counted as converged. The cards now measure ``facing`` (``CONVERGE_ON``).
This study runs the evaluation's ``directions`` scene (16 goals from rest at the controller's pace) for
each controller file in the runtime and for the dataset's teacher in the fluid, and reports per file the
median over the goals of

    root        the card's definition (the root's path)
    centre      the same on the body's centre (``evaluate.body.Body.centre``)
    facing      ``centre``, and the body's axis (head minus tail, averaged over that second) within
                ``CONVERGED_DEG`` of the goal as well: a stable swimming state

and the card's steady speed toward the goals 45–135° to the left and 225–315° to the right.

Prints one JSON line per file (the teacher first).

    .venv/bin/python studies/evaluate/converge_facing.py models/five_link/motion_matching.onnx \
        runs/clmm/five_link_mix_t1w3_slow_s2/publish/motion_matching.onnx --teacher models/five_link/gait_policy.pt
"""
from __future__ import annotations

import argparse
import json
import math
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

from swimkit.distil.export import export_run
from swimkit.evaluate.body import Body
from swimkit.evaluate.compare import runtime_pace
from swimkit.evaluate.controller import median_time, path_metrics
from swimkit.evaluate.rollout import Record, controller_scene, teacher_scene
from swimkit.evaluate.scenes import solo_scenes
from swimkit.gait.teacher import Teacher
from swimkit.runtime import Controller
from swimkit.simulate.swimmer_config import load_swimmer


def medians(rec: Record, body: Body, goals: List[np.ndarray]) -> Dict[str, Any]:
    out: Dict[str, List[Optional[float]]] = {"root": [], "centre": [], "facing": []}
    for m, g in enumerate(goals):
        centre, axis = body.track(rec.links[:, m])
        out["root"].append(path_metrics(rec.root[:, m, :2], g, rec.dt)["converge_s"])
        out["centre"].append(path_metrics(centre, g, rec.dt)["converge_s"])
        out["facing"].append(path_metrics(centre, g, rec.dt, axis)["converge_s"])
    row: Dict[str, Any] = {f"{k}_converge_s_median": (None if median_time(v) is None else round(median_time(v), 3))
                           for k, v in out.items()}
    row["facing_converge_s"] = [None if t is None else round(t, 3) for t in out["facing"]]
    # the card's steady speed per goal (``path_metrics``), averaged over the goals 45-135° to the left and
    # 225-315° to the right: a controller that turns one way more easily swims faster that way
    speed = {round(math.degrees(math.atan2(g[1], g[0])) % 360.0, 2): path_metrics(rec.root[:, m, :2], g, rec.dt)["speed_mean"]
             for m, g in enumerate(goals)}
    for side, lo, hi in (("left", 45.0, 135.0), ("right", 225.0, 315.0)):
        row[f"speed_{side}_m_s"] = round(float(np.mean([v for a, v in speed.items() if lo <= a <= hi])), 3)
    return row


def directions(pace: float):
    """The evaluation's 16-directions scene at ``pace`` and its unit goals."""
    scene = next(s for s in solo_scenes(pace, True) if s.name == "directions")
    return scene, [np.array([math.cos(math.radians(d)), math.sin(math.radians(d))]) for d in scene.meta["angles_deg"]]


def main(argv: Optional[List[str]] = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("models", nargs="+", help="controller files (.onnx) or distil/closed-loop run folders, each "
                                              "run at its own pace")
    ap.add_argument("--teacher", help="the gait policy (.pt) to run in the fluid, at the first file's pace")
    ap.add_argument("--grid", type=int, default=80)
    a = ap.parse_args(argv)
    if a.teacher:
        pace = runtime_pace(a.models[0])
        scene, goals = directions(pace)
        teacher = Teacher.load(a.teacher)
        rec = teacher_scene(teacher, scene, grid=a.grid)
        print(json.dumps({"file": a.teacher, "pace_m_s": round(pace, 4),
                          **medians(rec, Body.from_spec(load_swimmer(teacher.swimmer)), goals)}), flush=True)
    tmp = tempfile.TemporaryDirectory()
    for given in a.models:
        path = given
        if not given.endswith(".onnx"):          # a distil-mm or closed-loop run folder: exported first
            path = str(Path(tmp.name) / (Path(given).name + ".onnx"))
            export_run(given, path)
        pace = runtime_pace(path)
        scene, goals = directions(pace)
        ctrl = Controller.load(path)
        try:
            rec = controller_scene(ctrl, scene)
            body = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4])
        finally:
            ctrl.close()
        print(json.dumps({"file": given, "pace_m_s": round(pace, 4), **medians(rec, body, goals)}), flush=True)


if __name__ == "__main__":
    main()
