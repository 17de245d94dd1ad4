"""How long a big school keeps its order: the benchmark's spaced grid (``swk_bench --lod``'s
``bench_world``: rows 1.5 body lengths apart along the heading and 0.7 across, a path through the
grid's middle along +x, two circles before its front, walls 3 m off its sides, the lane half its width
and 1 m), stepped for ``--seconds``, at the school speed asked.

Prints one JSON line per model, speed and reading time (every 2 s): members heading more than 20 degrees
off the school's mean heading (``disordered``), their mean head-to-tail link angle (``bend_rad``: a
body swimming straight undulates within about 0.6 rad, a curled one passes 1), and with ``--camera``
(the camera at the grid's corner, the default LOD bands) the members running every tick.

    .venv/bin/python studies/runtime/school_order.py models/five_link/direct_distillation.onnx --speed 0 0.5
    options: --members 1000, --seconds 40, --speed (m/s; 0: the controller's nominal speed), --camera
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

import swimkit.runtime as runtime  # noqa: E402
from swimkit.evaluate.body import Body  # noqa: E402

DISORDER_RAD = math.radians(20.0)
READ_EVERY_S = 2.0


def bench_school(ctrl: runtime.Controller, members: int, speed: float) -> tuple[runtime.World, list[int]]:
    """The benchmark's school of ``members`` (runtime_cpp/bench/bench_common.h, spaced) at ``speed``."""
    length = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4]).length
    side = math.ceil(math.sqrt(members))
    sx, sy = 1.5 * length, 0.7 * length
    ex, ey = side * sx, side * sy
    world = runtime.World()
    school = world.create_school(speed=speed)
    ids = []
    for i in range(members):
        ids.append(world.add_swimmer(ctrl, x=(i % side) * sx, y=(i // side) * sy, heading=0.0))
        world.add_member(school, ids[-1])
    world.add_circle(ex + 3.0, 0.3 * ey, 1.5)
    world.add_circle(ex + 6.0, 0.7 * ey, 1.5)
    world.add_half_plane(0.0, 1.0, -3.0)
    world.add_half_plane(0.0, -1.0, -(ey + 3.0))
    world.set_school_path(school, np.array([[ex + 12.0, 0.5 * ey], [-8.0, 0.5 * ey]], np.float32), loop=True)
    world.set_school_path_following(school, lane=0.5 * ey + 1.0)
    return world, ids


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="+")
    p.add_argument("--members", type=int, default=1000)
    p.add_argument("--seconds", type=float, default=40.0)
    p.add_argument("--speed", type=float, nargs="+", default=[0.0], help="m/s; 0: the nominal speed")
    p.add_argument("--camera", action="store_true", help="level of detail, the camera at the grid's corner")
    a = p.parse_args()
    for model in a.models:
        ctrl = runtime.Controller.load(model)
        try:
            rate = float(ctrl.info["control_rate_hz"])
            for asked in a.speed:
                speed = asked if asked > 0 else float(ctrl.info["nominal_speed"])
                world, ids = bench_school(ctrl, a.members, speed)
                try:
                    if a.camera:
                        world.set_camera(0.0, 0.0)
                    every = int(round(READ_EVERY_S * rate))
                    for step in range(1, int(round(a.seconds * rate)) + 1):
                        world.step(1.0 / rate)
                        if step % every:
                            continue
                        heading = world.roots()[:, 2]
                        mean = np.angle(np.exp(1j * heading).mean())
                        off = np.abs(np.angle(np.exp(1j * (heading - mean))))
                        links = world.all_links().reshape(len(ids), -1, 3)
                        bend = np.abs(np.angle(np.exp(1j * (links[:, -1, 2] - links[:, 0, 2]))))
                        line = {"model": model, "members": len(ids), "speed_m_s": round(speed, 4),
                                "t_s": round(step / rate, 2), "disordered": int((off > DISORDER_RAD).sum()),
                                "bend_rad": round(float(bend.mean()), 3)}
                        if a.camera:
                            line["every_tick"] = int(sum(world.lod(i) == 1 for i in ids))
                        print(json.dumps(line), flush=True)
                finally:
                    world.close()
        finally:
            ctrl.close()


if __name__ == "__main__":
    main()
