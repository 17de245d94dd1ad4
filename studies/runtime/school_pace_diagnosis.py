"""Where a school's pace along its path goes: per member and frame, how fast the body's centre moves
against the commanded speed, how much of that is progress along the path, how far it is from the path,
and how long it stays stalled (and next to what), beside the controller alone on the same path.

Takes controller files; prints one JSON line per file and scene (``scenes.school_scenes``):

    pace_share        ``body.school_pace`` over the commanded speed (what the targets read)
    speed_share       the members' mean centre speed (over 1 s) over the commanded speed
    path_efficiency   pace over that speed: the share of the distance swum that is progress on the path
    off_path_m        distance of each body's centre from the path polyline: median, 90th percentile, max
    stalled_share     member-time with the centre slower than STALL_SHARE of the commanded speed (over 1 s),
                      and of it the share within NEAR_BL body lengths of an obstacle
    longest_stall_s   the longest such stall of any member, and the members stalled over 10 s at a stretch
    solo_straight     the controller alone asked straight ahead at the school's speed: its speed share
    solo_path         the controller alone on the scene's looped path with the scene's obstacles (avoidance on):
                      its pace share (``body.path_progress`` of its centre)

    .venv/bin/python studies/runtime/school_pace_diagnosis.py models/five_link/direct_distillation.onnx
    options: --scene school dense_school; --seconds 120; --no-solo; --no-path-following (the school's
             centre walks the waypoints, the runtime before swk_path_following)
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit.evaluate.body import path_progress, point_segment_distance  # noqa: E402
from swimkit.evaluate.rollout import runtime_rollout, school_scene  # noqa: E402
from swimkit.evaluate.scenes import STARTUP_S, school_scenes  # noqa: E402
from swimkit.evaluate.school import controller_body  # noqa: E402
from swimkit.runtime import Controller, World  # noqa: E402
from swimkit.runtime.render import SchoolSteering  # noqa: E402
from school_quality import scene_parser  # noqa: E402  (the studies' shared arguments)

STALL_SHARE = 0.3     # a centre slower than this share of the commanded speed (over 1 s) is stalled
NEAR_BL = 0.5         # an obstacle surface within this many body lengths of the centre counts as next to it


def path_distance(path: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Distance of points xy (..., 2) from the closed polyline ``path``."""
    b = np.roll(path, -1, 0)
    return np.min([point_segment_distance(xy, path[k], b[k]) for k in range(len(path))], axis=0)


def obstacle_distance(layout, length: float, xy: np.ndarray) -> np.ndarray:
    d = np.full(xy.shape[:-1], np.inf)
    for cx, cy, r in layout.circles_m(length):
        d = np.minimum(d, np.hypot(xy[..., 0] - cx, xy[..., 1] - cy) - r)
    for nx, ny, off in layout.half_planes_m(length):
        d = np.minimum(d, xy @ np.array([nx, ny]) - off)
    return d


def stalls(slow: np.ndarray, dt: float) -> tuple[float, int]:
    """Longest run of True in any column of slow (T, M), seconds, and the columns with a run over 10 s."""
    longest, over = 0, 0
    for m in range(slow.shape[1]):
        run = best = 0
        for s in slow[:, m]:
            run = run + 1 if s else 0
            best = max(best, run)
        longest = max(longest, best)
        over += best * dt > 10.0
    return longest * dt, over


def centre_stats(centre: np.ndarray, dt: float, speed: float, path: np.ndarray, layout, length: float) -> dict:
    """The numbers above for body centres (T, M, 2) dt apart."""
    w = max(1, int(round(1.0 / dt)))
    v = np.linalg.norm(centre[w:] - centre[:-w], axis=-1) / (w * dt)      # (T - w, M) over 1 s
    walked = np.array([path_progress(path, centre[:, m]) for m in range(centre.shape[1])]).T
    seconds = (centre.shape[0] - 1) * dt
    pace = float(np.mean(walked[-1] - walked[0])) / seconds
    off = path_distance(path, centre)
    slow = v < STALL_SHARE * speed
    near = obstacle_distance(layout, length, centre[w:]) < NEAR_BL * length
    longest, over = stalls(slow, dt)
    return {"pace_share": round(pace / speed, 3), "speed_share": round(float(v.mean()) / speed, 3),
            "path_efficiency": round(pace / max(float(v.mean()), 1e-9), 3),
            "off_path_m": [round(float(np.median(off)), 2), round(float(np.percentile(off, 90)), 2),
                           round(float(off.max()), 2)],
            "stalled_share": round(float(slow.mean()), 3),
            "stalled_near_obstacle": round(float((slow & near).sum() / max(1, slow.sum())), 3),
            "longest_stall_s": round(longest, 1), "members_stalled_10s": over}


def solo(model: str, scene, seconds: float, path: bool) -> float:
    """The controller alone: straight ahead (+x, open water) or on the scene's path among its obstacles;
    its centre's speed share or pace share."""
    body, length, speed, _ = controller_body(model)
    ctrl = Controller.load(model)
    world = World(projection=True)
    lay = scene.layout
    pts = lay.path_m(length)
    try:
        if path:
            start = pts[-1] + 0.1 * (pts[0] - pts[-1])
            head = float(np.arctan2(*(pts[0] - pts[-1])[::-1]))
            sw = world.add_swimmer(ctrl, float(start[0]), float(start[1]), head)
            for cx, cy, r in lay.circles_m(length):
                world.add_circle(cx, cy, r)
            for nx, ny, off in lay.half_planes_m(length):
                world.add_half_plane(nx, ny, off)
            world.set_path(sw, pts, speed, loop=True)
        else:
            sw = world.add_swimmer(ctrl, 0.0, 0.0, 0.0)
            world.set_direction(sw, 1.0, 0.0, speed)
        rate = float(ctrl.info["control_rate_hz"])
        rec = runtime_rollout(world, [sw], int(ctrl.info["joint_count"]), rate, int(round(seconds * rate)))
    finally:
        world.close()
        ctrl.close()
    first = int(round(STARTUP_S / rec.dt))
    c = body.centre(body.segments(rec.links[first:]))[:, 0]
    t = (len(c) - 1) * rec.dt
    if path:
        w = path_progress(pts, c)
        return round(float(w[-1] - w[0]) / t / speed, 3)
    return round(float(np.linalg.norm(c[-1] - c[0])) / t / speed, 3)


def main() -> None:
    scenes = school_scenes()
    p = scene_parser(__doc__, scenes)
    p.add_argument("--no-solo", action="store_true")
    p.add_argument("--no-path-following", action="store_true")
    a = p.parse_args()
    steering = SchoolSteering(path_following=not a.no_path_following)
    for m in a.models:
        body, length, speed, _ = controller_body(m)
        for name in a.scene:
            sc = scenes[name]
            rec, _ = school_scene(m, a.seconds, sc.members, layout=sc.layout, steering=steering)
            first = int(round(STARTUP_S / rec.dt))
            centre = body.centre(body.segments(rec.links[first:]))
            line = {"model": m, "scene": name, "path_following": steering.path_following, **centre_stats(centre, rec.dt, speed, sc.layout.path_m(length),
                                                              sc.layout, length)}
            if not a.no_solo:
                line["solo_straight"] = solo(m, sc, 30.0, path=False)
                line["solo_path"] = solo(m, sc, a.seconds, path=True)
            print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main()
