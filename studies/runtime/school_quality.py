"""The demo's school scene judged by its bodies, fast: what ``swimkit evaluate`` prints for the school
without the teacher's fluid runs, plus the pace along the path.

Takes controller files; prints one JSON line per file: the contacts of ``swimkit.evaluate.body.
school_contacts`` (crossing frames and pairs, bodies inside obstacles, lost members, exactly as
``swimkit/evaluate/model.py`` computes them) and

    resolved_*   what contact resolution moved (swk_world_get_contact_stats): the share of member-ticks
                 corrected, the mean and largest correction
    pace_share   the members' mean progress along the looped path (arc length walked by each body's
                 centre, from ``scenes.STARTUP_S`` to the end: ``path_progress``) per second, over the
                 school's commanded speed

    .venv/bin/python studies/runtime/school_quality.py models/five_link/direct_distillation.onnx ...
    options: --seconds 120 --members 16; --root-steering (the runtime's root-point steering) or
             --no-resolve (body steering alone, no contact resolution), for comparisons in one build
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit.evaluate.body import Body, school_contacts  # noqa: E402
from swimkit.evaluate.rollout import school_scene  # noqa: E402
from swimkit.evaluate.scenes import STARTUP_S  # noqa: E402
from swimkit.runtime import Controller, World  # noqa: E402
from swimkit.runtime import render as school_render  # noqa: E402


def path_progress(points: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Arc length (m) walked along the closed polyline ``points`` by a swimmer at ``xy`` (T, 2): a cursor
    on one segment at a time that moves on to the next segment once the swimmer is nearer to it (so a
    cut corner counts, and a swimmer beside the path is not mapped onto a segment it has not reached)."""
    a = points
    b = np.roll(points, -1, axis=0)
    seg = b - a
    seg_len = np.linalg.norm(seg, axis=1)
    start = np.concatenate([[0.0], np.cumsum(seg_len)[:-1]])
    total, n = float(seg_len.sum()), len(points)

    def on(k: int, p: np.ndarray) -> tuple[float, float]:
        u = float(np.clip((p - a[k]) @ seg[k] / seg_len[k] ** 2, 0.0, 1.0))
        return u, float(np.linalg.norm(p - (a[k] + u * seg[k])))

    # The start: the segment nearest the first position.
    k = int(np.argmin([on(j, xy[0])[1] for j in range(n)]))
    laps, out = 0, []
    for p in xy:
        while True:
            u, d = on(k, p)
            un, dn = on((k + 1) % n, p)
            if dn < d or (u >= 1.0 and dn <= d + 1e-9):
                k = (k + 1) % n
                laps += k == 0
                continue
            break
        out.append(laps * total + start[k] + u * seg_len[k])
    return np.array(out)


def measure(model: str, seconds: float, members: int) -> dict:
    t0 = time.time()
    contacts = {}
    close = World.close

    def keep_contacts(world):   # the scene's world closes inside school_scene: read its contacts first
        if world._h:
            contacts.update(world.contact_stats())
        close(world)

    World.close = keep_contacts
    try:
        rec, info = school_scene(model, seconds, members)
    finally:
        World.close = close
    k = info["scale"]
    ctrl = Controller.load(model)
    body = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4])
    speed = float(ctrl.info["nominal_speed"]) or 0.4   # what render.build commands the school
    ctrl.close()
    circles = [(x * k, y * k, r * k) for x, y, r in school_render.CIRCLES]
    planes = [(0.0, 1.0, school_render.FLOOR * k), (0.0, -1.0, -school_render.CEILING * k)]
    resolved = contacts
    contacts = school_contacts(rec, body, circles, planes)
    first = int(round(STARTUP_S / rec.dt))
    centre = body.centre(body.segments(rec.links))          # (T+1, M, 2)
    path = np.array(school_render.PATH) * k
    walked = [path_progress(path, centre[first:, m]) for m in range(centre.shape[1])]
    pace = float(np.mean([(s[-1] - s[0]) for s in walked])) / ((centre.shape[0] - 1 - first) * rec.dt)
    return {"model": model, "scene": "school", "members": members, "seconds": seconds, **contacts,
            "pace_m_s": round(float(pace), 4), "speed_m_s": round(speed, 4), "pace_share": round(float(pace / speed), 3),
            "resolved_share": round(resolved.get("moved", 0) / max(1, resolved.get("swimmer_ticks", 0)), 4),
            "resolved_mean_mm": round(1e3 * resolved.get("total_move_m", 0.0) / max(1, resolved.get("moved", 0)), 2),
            "resolved_max_mm": round(1e3 * resolved.get("max_move_m", 0.0), 1), "wall_s": round(time.time() - t0, 1)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="+")
    p.add_argument("--seconds", type=float, default=120.0)
    p.add_argument("--members", type=int, default=16)
    p.add_argument("--root-steering", action="store_true",
                   help="steer by root points only (the runtime before body-aware steering)")
    p.add_argument("--no-resolve", action="store_true", help="body steering without contact resolution")
    a = p.parse_args()
    school_render.BODY_STEERING = not a.root_steering
    school_render.CONTACT_RESOLUTION = not a.no_resolve
    steering = "root" if a.root_steering else ("body" if a.no_resolve else "body+resolve")
    for m in a.models:
        print(json.dumps({**measure(m, a.seconds, a.members), "steering": steering}), flush=True)


if __name__ == "__main__":
    main()
