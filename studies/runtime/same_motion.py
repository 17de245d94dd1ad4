"""Whether two builds of libswimkit move swimmers alike: a refactor's check that behaviour is unchanged.

Runs one world in a child process per library (``SWIMKIT_RUNTIME_LIB``): 60 swimmers of MODEL on a
3 m grid, each toward its own direction at 0.25 m/s, the camera at the grid's corner (so LOD bands 1
and 2 and play-back take part), one swimmer removed half-way (a row and its past move); 10 s at 30 Hz.
Prints one JSON line: the largest link difference over every step and swimmer, and whether the two
runs are bit for bit equal.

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
    np.save(out, np.array(links))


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
            out = os.path.join(tmp, f"{k}.npy")
            subprocess.run([sys.executable, __file__, a.lib_a, a.lib_b, "--model", a.model, "--world-out", out],
                           env={**os.environ, "SWIMKIT_RUNTIME_LIB": lib}, check=True)
            runs.append(np.load(out))
    diff = float(np.abs(runs[0] - runs[1]).max())
    print(json.dumps({"model": a.model, "steps": STEPS, "swimmers": SWIMMERS, "max_link_diff_m": diff,
                      "bit_equal": bool((runs[0] == runs[1]).all())}))


if __name__ == "__main__":
    main()
