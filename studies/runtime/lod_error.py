"""The level of detail's pose error against full rate (swk_world_set_camera, swk_world_set_lod_bands).

Two worlds are set up alike and stepped alike at full rate for --warmup seconds (they stay bit for bit
equal); then one puts every swimmer in a band of tick divisor k and both run on. Prints one JSON line per
controller, scene and divisor:

    link_err_m      {horizon s: mean / max over swimmers of the largest link-origin distance between the
                    two worlds}, `horizon` seconds after LOD began (root drift included)
    shape_err_m     the same with each body in its own root frame (the pose of the body alone)
    heading_err_rad the same for the root heading
    speed_ratio, beat_ratio, amplitude_ratio
                    over the whole run after warm-up: mean root speed, tail-beat frequency (upward zero
                    crossings of the last joint about its mean) and RMS of the last joint, LOD over full
    angle_at_band   link_err_m's max at 1 s over the default band's distance for that divisor (rad seen
                    from the camera at the band's near edge)
    step_ms_ratio   the LOD world's step time over the full-rate world's, same run
    share_at_divisor
                    the share of swimmer-steps run at divisor k (the others ran every tick: steering
                    engaged by a neighbour, an obstacle or a near path point)
Divisor 1 is the control: no LOD, the second world's swimmers started 1 mrad off in heading.

Scenes: `solo` (swimmers each on its own looped square path of --solo-side m, apart, different phases)
and `school` (a spaced school on a looped path past two circles).

    .venv/bin/python studies/runtime/lod_error.py models/five_link/motion_matching.onnx
    options: --divisors 1 2 4 8; --swimmers 16; --warmup 3; --seconds 20; --scene solo school; --solo-side 20
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "training"))

from swimkit import runtime  # noqa: E402

DT = 1.0 / 30.0
HORIZONS = (0.25, 0.5, 1.0, 2.0, 4.0)
NUDGE_RAD = 1e-3
DEFAULT_BANDS = {2: 20.0, 4: 40.0, 8: 80.0}  # the header's default bands: divisor -> distance


def scene_build(ctrl, scene: str, n: int, nudge: float = 0.0, side: float = 20.0) -> runtime.World:
    """nudge: every swimmer's start heading turned by this much (rad); side: the solo squares' side, m."""
    w = runtime.World()
    if scene == "solo":
        for i in range(n):
            ox, oy = 3 * side * (i % 4), 3 * side * (i // 4)
            sq = np.array([[0, 0], [side, 0], [side, side], [0, side]], dtype=np.float32) + (ox, oy)
            start = i % 4
            fish = w.add_swimmer(ctrl, float(sq[start][0]) + 0.3 * i / n, float(sq[start][1]),
                                 heading=float(i) * 0.7 + nudge)
            w.set_path(fish, np.roll(sq, -((start + 1) % 4), axis=0), speed=0.5, loop=True, arrival_radius=0.3)
    else:
        school = w.create_school()
        side = int(np.ceil(np.sqrt(n)))
        for i in range(n):
            fish = w.add_swimmer(ctrl, 1.6 * (i % side), 0.8 * (i // side), heading=nudge)
            w.add_member(school, fish)
        ext = 1.6 * side
        w.add_circle(ext + 4.0, 0.2 * ext, 1.5)
        w.add_circle(ext + 8.0, 0.8 * ext, 1.5)
        w.set_school_path(school, [[ext + 14.0, 0.5 * ext], [-8.0, 0.5 * ext]], loop=True)
    return w


def pose_read(w: runtime.World, ids) -> tuple:
    links = np.stack([w.links(int(i)) for i in ids])  # [n][links][3]
    states = np.stack([w.state(int(i)) for i in ids])
    return links, states


def in_root_frame(links: np.ndarray) -> np.ndarray:
    root = links[:, :1, :]
    c, s = np.cos(root[..., 2]), np.sin(root[..., 2])
    dx, dy = links[..., 0] - root[..., 0], links[..., 1] - root[..., 1]
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)


def beat_stats(tail: np.ndarray, seconds: float) -> tuple:
    """Per swimmer: upward zero crossings per second about the mean, and RMS, of a joint's angle."""
    x = tail - tail.mean(axis=0)
    ups = ((x[:-1] < 0) & (x[1:] >= 0)).sum(axis=0)
    return ups / seconds, np.sqrt((x ** 2).mean(axis=0))


def run_pair(ctrl, scene: str, n: int, k: int, warmup: float, seconds: float, joint_index: int, side: float) -> dict:
    # Divisor 1: no LOD, the second world's start headings turned by NUDGE_RAD instead (how far two
    # full-rate runs part from a barely different start: the floor under any approximation).
    worlds = [scene_build(ctrl, scene, n, side=side),
              scene_build(ctrl, scene, n, NUDGE_RAD if k == 1 else 0.0, side=side)]
    ids = [w.ids() for w in worlds]  # the same order in both (ids differ by world)
    for _ in range(int(round(warmup / DT))):
        for w in worlds:
            w.step(DT)
    first = [pose_read(w, i)[0] for w, i in zip(worlds, ids)]
    assert k == 1 or np.array_equal(first[0], first[1]), "the two worlds differ before LOD"
    if k > 1:
        worlds[1].set_camera(0.0, 0.0)
        worlds[1].set_lod_bands([(1e-3, k)])
    steps = int(round(seconds / DT))
    marks = {int(round(h / DT)): h for h in HORIZONS if h <= seconds}
    link_err, shape_err, heading_err = {}, {}, {}
    speed = [[], []]
    tail = [[], []]
    step_s = [0.0, 0.0]
    at_k = 0
    for t in range(1, steps + 1):
        for j, w in enumerate(worlds):
            t0 = time.perf_counter()
            w.step(DT)
            step_s[j] += time.perf_counter() - t0
        reads = [pose_read(w, i) for w, i in zip(worlds, ids)]
        at_k += sum(worlds[1].lod(int(i)) == k for i in ids[1])
        for j in range(2):
            speed[j].append(np.hypot(reads[j][1][:, 0], reads[j][1][:, 1]))
            tail[j].append(reads[j][1][:, joint_index])
        if t in marks:
            (la, _), (lb, _) = reads
            d = np.hypot(la[..., 0] - lb[..., 0], la[..., 1] - lb[..., 1]).max(axis=1)
            ds = np.linalg.norm(in_root_frame(la) - in_root_frame(lb), axis=-1).max(axis=1)
            dh = np.abs((la[:, 0, 2] - lb[:, 0, 2] + np.pi) % (2 * np.pi) - np.pi)
            h = marks[t]
            link_err[h] = [round(float(d.mean()), 4), round(float(d.max()), 4)]
            shape_err[h] = [round(float(ds.mean()), 4), round(float(ds.max()), 4)]
            heading_err[h] = [round(float(dh.mean()), 4), round(float(dh.max()), 4)]
    beat = [beat_stats(np.array(tail[j]), seconds) for j in range(2)]
    out = {
        "divisor": k,
        "link_err_m": link_err,
        "shape_err_m": shape_err,
        "heading_err_rad": heading_err,
        "speed_ratio": round(float(np.mean(speed[1]) / np.mean(speed[0])), 4),
        "beat_ratio": round(float(beat[1][0].mean() / max(beat[0][0].mean(), 1e-9)), 4),
        "amplitude_ratio": round(float(beat[1][1].mean() / max(beat[0][1].mean(), 1e-9)), 4),
        "beat_hz_full": round(float(beat[0][0].mean()), 3),
        "step_ms_ratio": round(step_s[1] / step_s[0], 3),
        "share_at_divisor": round(at_k / (steps * len(ids[1])), 4),
    }
    if 1.0 in link_err and k in DEFAULT_BANDS:
        out["angle_at_band"] = round(link_err[1.0][1] / DEFAULT_BANDS[k], 5)
    for w in worlds:
        w.close()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("models", nargs="+")
    ap.add_argument("--divisors", type=int, nargs="+", default=[1, 2, 4, 8])
    ap.add_argument("--swimmers", type=int, default=16)
    ap.add_argument("--warmup", type=float, default=3.0)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--scene", nargs="+", default=["solo", "school"], choices=["solo", "school"])
    ap.add_argument("--solo-side", type=float, default=20.0, help="m, the side of each solo swimmer's square")
    args = ap.parse_args()
    for path in args.models:
        ctrl = runtime.Controller.load(path)
        state_dim = int(ctrl.info["state_dim"])
        joints = len(ctrl.joints())
        joint_index = state_dim - joints - 1  # the last joint's angle (joint velocities end the state)
        for scene in args.scene:
            for k in args.divisors:
                row = {"model": path, "scene": scene, "swimmers": args.swimmers, "warmup_s": args.warmup,
                       "seconds": args.seconds}
                if scene == "solo":
                    row["solo_side_m"] = args.solo_side
                row.update(run_pair(ctrl, scene, args.swimmers, k, args.warmup, args.seconds, joint_index,
                                    args.solo_side))
                print(json.dumps(row), flush=True)
        ctrl.close()


if __name__ == "__main__":
    main()
