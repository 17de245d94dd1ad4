"""Whether two builds of libswimkit move swimmers alike: a refactor's check that behaviour is unchanged.

Runs one world in a child process per library (``SWIMKIT_RUNTIME_LIB``): 60 swimmers of MODEL on a
3 m grid, each toward its own direction at 0.25 m/s, the camera at the grid's corner (so LOD bands 1
and 2 and play-back take part), one swimmer removed half-way (a row and its past move); 10 s at 30 Hz.
Then a school of 40 on a grid tighter than their length (body steering and contact resolution at
their defaults), toward a goal past a rock and along a wall, 10 s; and the same school with every
member far from the camera (divisor 4). Prints one JSON line per world: the
largest distance between a link origin's two positions over every step and swimmer (m), and whether
the two runs are bit for bit equal (angles included).

    .venv/bin/python studies/runtime/same_motion.py /tmp/before/libswimkit.so build/runtime/libswimkit.so
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

STEPS, REMOVE_AT, SWIMMERS, KEPT = 300, 150, 60, 50
MEMBERS, MEMBER_SPACING_M = 40, 0.8


def run_school(c, runtime, lod: bool = False) -> np.ndarray:
    """lod: every member far from the camera (divisor 4), so LOD's steering and play-back take part."""
    w = runtime.World()
    if lod:
        w.set_camera(-900.0, 0.0)
        w.set_lod_bands([(1.0, 4)])
    w.add_circle(6.0, 0.3, 1.0)
    w.add_half_plane(0.0, 1.0, -3.5)
    school = w.create_school()
    fish = []
    for k in range(MEMBERS):
        f = w.add_swimmer(c, MEMBER_SPACING_M * (k % 8), MEMBER_SPACING_M * (k // 8 - 2), heading=0.05 * k)
        w.add_member(school, f)
        fish.append(f)
    w.set_school_goal(school, 14.0, 0.0)
    links = []
    for _ in range(STEPS):
        w.step(1 / 30)
        links.append(np.stack([w.links(f) for f in fish]))
    return np.array(links)


def run_world(model: str, out: str) -> None:
    from swimkit import runtime
    c = runtime.Controller.load(model)
    w = runtime.World()
    w.set_camera(0.0, 0.0)
    fish = [w.add_swimmer(c, 3.0 * (k % 10), 3.0 * (k // 10), heading=0.1 * k) for k in range(SWIMMERS)]
    for k, f in enumerate(fish):
        w.set_direction(f, float(np.cos(0.3 * k)), float(np.sin(0.3 * k)), 0.25)
    links = []
    for t in range(STEPS):
        w.step(1 / 30)
        if t == REMOVE_AT:
            w.remove_swimmer(fish.pop(5))
        links.append(np.stack([w.links(f) for f in fish[:KEPT]]))
    np.savez(out, solo=np.array(links), school=run_school(c, runtime), school_lod=run_school(c, runtime, lod=True))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("lib_a")
    p.add_argument("lib_b")
    p.add_argument("--model", default="models/five_link/motion_matching.onnx")
    p.add_argument("--world-out", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.world_out:
        run_world(a.model, a.world_out)
        return
    with tempfile.TemporaryDirectory() as tmp:
        runs = []
        for k, lib in enumerate((a.lib_a, a.lib_b)):
            if not Path(lib).is_file():
                raise SystemExit(f"same_motion: {lib}: no such library")
            out = os.path.join(tmp, f"{k}.npz")
            subprocess.run([sys.executable, __file__, a.lib_a, a.lib_b, "--model", a.model, "--world-out", out],
                           env={**os.environ, "SWIMKIT_RUNTIME_LIB": lib}, check=True)
            runs.append(dict(np.load(out)))
    for world, swimmers in (("solo", SWIMMERS), ("school", MEMBERS), ("school_lod", MEMBERS)):
        x, y = runs[0][world], runs[1][world]
        print(json.dumps({"model": a.model, "world": world, "steps": STEPS, "swimmers": swimmers,
                          "max_link_diff_m": float(np.hypot(*(x - y)[..., :2].transpose(-1, *range(x.ndim - 1))).max()),
                          "bit_equal": bool((x == y).all())}))


if __name__ == "__main__":
    main()
