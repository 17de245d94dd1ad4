"""Where the level of detail's cost goes in the demo's crowd (``make demo``'s 1,000-member panel).

Three worlds of the same crowd (``dense_layout(members)``, ``render.build``): no camera; the camera at the
view's centre (``school.crowd_lod``) with one band no member reaches; the camera with the demo's bands.
They are stepped in turn (each first every other step) for --warmup seconds, then timed for --seconds.
Prints one JSON line per world: steps/s, and the steering's and the whole step's ms (``World.stats()``'s
``last_steering_ms``, wall time around ``World.step``).

    .venv/bin/python studies/runtime/lod_crowd_cost.py [--model M] [--members 1000]
"""
from __future__ import annotations

import argparse
import json
import time

from swimkit.evaluate import school as S
from swimkit.evaluate.scenes import dense_layout
from swimkit.runtime.render import body_length, build


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", default=str(S.ROOT / "models" / "five_link" / "direct_distillation.onnx"))
    p.add_argument("--members", type=int, default=S.CROWD_MEMBERS)
    p.add_argument("--warmup", type=float, default=2.0)
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--seed", type=int, default=3)
    a = p.parse_args()
    layout = dense_layout(a.members)
    worlds = {}
    for name in ("no camera", "camera, no member in a band", "camera, the demo's bands"):
        ctrl, world, _, _ = build(a.model, a.members, seed=a.seed, layout=layout)
        if name != "no camera":
            S.crowd_lod(world, layout, body_length(ctrl))
            if "no member" in name:
                world.set_lod_bands([(1e6, 2)])
        worlds[name] = (ctrl, world)
    rate = float(next(iter(worlds.values()))[0].info["control_rate_hz"])
    warm, timed = int(round(a.warmup * rate)), int(round(a.seconds * rate))
    wall = dict.fromkeys(worlds, 0.0)
    steer = dict.fromkeys(worlds, 0.0)
    order = list(worlds)
    for step in range(warm + timed):
        for name in (order if step % 2 else order[::-1]):
            world = worlds[name][1]
            t0 = time.perf_counter()
            world.step(1.0 / rate)
            dt = time.perf_counter() - t0
            if step >= warm:
                wall[name] += dt
                steer[name] += world.stats()["last_steering_ms"]
    for name, (ctrl, world) in worlds.items():
        print(json.dumps({"world": name, "members": a.members, "timed_steps": timed,
                          "steps_per_s": round(timed / wall[name], 1),
                          "steering_ms": round(steer[name] / timed, 2),
                          "step_ms": round(1e3 * wall[name] / timed, 2)}), flush=True)
        world.close()
        ctrl.close()


if __name__ == "__main__":
    main()
