"""Film strips of far swimmers: the same three swimmers at full rate and at LOD divisors, one panel each.

Three swimmers of MODEL swim straight for --seconds after a 2 s start at full rate (a new swimmer's
first 1.5 s always runs every tick): one on the first side of a square loop at 0.25 m/s, two along lines
at 0.35 and 0.45 m/s. Then each panel's world puts every swimmer in one band of its divisor (1: full
rate). Outlines are drawn every 0.5 s (``swimkit.evaluate.filmstrip``); each panel's title gives the
share of swimmer-steps run at its divisor. A panel may name its own library (``LABEL=DIVISOR@LIB``), to
put two builds side by side: each panel runs in a child process with ``SWIMKIT_RUNTIME_LIB`` set.

    .venv/bin/python studies/runtime/lod_film_strip.py models/five_link/motion_matching.onnx out/lod_strip.png \\
        "full rate=1" "divisor 8=8" "divisor 8, before=8@/tmp/before/libswimkit.so"
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

DT = 1.0 / 30.0
START_S = 2.0
FAR_CAMERA = (-900.0, 0.0)  # every swimmer far beyond the one band's 1 m


def run_panel(model: str, divisor: int, seconds: float, out: str) -> None:
    from swimkit import runtime
    c = runtime.Controller.load(model)
    w = runtime.World()
    square = np.array([[0, 0], [6, 0], [6, 6], [0, 6]], dtype=np.float32)
    ids = []
    for i, speed in enumerate((0.25, 0.35, 0.45)):
        f = w.add_swimmer(c, 0.0, -2.0 * i, heading=0.0)
        if i == 0:
            w.set_path(f, square, speed=speed, loop=True, arrival_radius=0.3)
        else:
            w.set_path(f, np.array([[40.0, -2.0 * i], [41.0, -2.0 * i]], np.float32), speed=speed, loop=False,
                       arrival_radius=0.3)
        ids.append(f)
    for _ in range(int(round(START_S / DT))):
        w.step(DT)
    if divisor > 1:
        w.set_camera(*FAR_CAMERA)
        w.set_lod_bands([(1.0, divisor)])
    links, lods = [], []
    for _ in range(int(round(seconds / DT))):
        w.step(DT)
        links.append(np.stack([w.links(int(i)) for i in ids]))
        lods.append([w.lod(int(i)) for i in ids])
    np.savez(out, links=np.array(links), lods=np.array(lods))
    w.close()
    c.close()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("model")
    p.add_argument("png")
    p.add_argument("panels", nargs="+", help="LABEL=DIVISOR or LABEL=DIVISOR@LIBRARY")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--panel-out", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.panel_out:
        run_panel(a.model, int(a.panels[0]), a.seconds, a.panel_out)
        return
    from swimkit.evaluate import filmstrip
    from swimkit.evaluate.rollout import Record
    from swimkit.evaluate.school import controller_body
    body = controller_body(a.model)[0]
    shown = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, spec in enumerate(a.panels):
            label, _, rest = spec.partition("=")
            divisor, _, lib = rest.partition("@")
            if not label or not divisor.isdigit() or int(divisor) < 1:
                raise SystemExit(f"lod_film_strip: panel {spec!r}: want LABEL=DIVISOR[@LIBRARY], divisor >= 1")
            if lib and not Path(lib).is_file():
                raise SystemExit(f"lod_film_strip: panel {spec!r}: {lib}: no such library")
            env = {**os.environ, "SWIMKIT_RUNTIME_LIB": lib} if lib else dict(os.environ)
            out = os.path.join(tmp, f"{k}.npz")
            subprocess.run([sys.executable, __file__, a.model, a.png, divisor, "--seconds", str(a.seconds),
                            "--panel-out", out], env=env, check=True)
            d = np.load(out)
            links = d["links"]
            steps, members = links.shape[:2]
            rec = Record(dt=DT, root=links[:, :, 0, :], links=links, joints=np.zeros((steps, members, 1)),
                         joint_velocities=np.zeros((steps, members, 1)), projected=np.zeros((steps, members), bool),
                         end=np.full(members, steps - 1))
            share = float((d["lods"] == int(divisor)).mean()) if int(divisor) > 1 else 0.0
            shown.append((f"{label} (swimmer-steps at the divisor: {share:.2f})", rec))
    print(filmstrip.scene_strip(a.png, body, shown, every_s=0.5,
                                title=f"{Path(a.model).parent.name} {Path(a.model).stem}, {a.seconds:g} s: three "
                                      f"swimmers sent straight"))


if __name__ == "__main__":
    main()
