"""Top-down render of a school steering around obstacles, through the ctypes binding, to a GIF.

    PYTHONPATH=training .venv/bin/python runtime_cpp/tools/render_school.py \
        build/runtime/models/mm.onnx docs/images/school.gif
"""
import argparse
import io
import math

import imageio.v2 as imageio
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from swimkit.runtime import Controller, World  # noqa: E402

CIRCLES = [(3.6, 0.3, 0.9), (7.2, -1.0, 0.8), (5.0, 2.6, 0.6)]
WALLS = [(0.0, 1.0, -3.0), (0.0, -1.0, -3.6)]   # solid below y = -3 and above y = 3.6
PATH = [(10.5, -0.5), (10.5, 2.0), (-1.0, 2.0), (-1.0, -1.5)]
VIEW = (-3.0, 12.5, -3.6, 4.2)


def build(model: str, members: int, seed: int):
    ctrl = Controller.load(model)
    world = World(projection=True)
    school = world.create_school(speed=0.55, neighbor_radius=1.2, separation_radius=0.45, w_goal=0.9,
                                 w_avoid=4.0, avoid_distance=1.3)
    rng = np.random.default_rng(seed)
    ids = []
    for k in range(members):
        x, y = -2.5 + 0.45 * (k % 6) + rng.uniform(-0.1, 0.1), -2.5 + 0.45 * (k // 6) + rng.uniform(-0.1, 0.1)
        ph = rng.uniform(0, 2 * math.pi)
        rec = np.zeros(ctrl.info["recurrent_dim"], np.float32)
        rec[0], rec[1] = math.cos(ph), math.sin(ph)   # desynchronise the gait phases
        ids.append(world.add_swimmer(ctrl, x=x, y=y, heading=rng.uniform(-0.3, 0.3), recurrent=rec))
        world.add_member(school, ids[-1])
    for c in CIRCLES:
        world.add_circle(*c)
    for w in WALLS:
        world.add_half_plane(*w)
    world.set_school_path(school, PATH, loop=True)
    return ctrl, world, ids


def body_segments(world, ctrl, ids):
    shapes = ctrl.links()
    segs, widths = [], []
    for i in ids:
        frames = world.links(i)
        for (x, y, a), (p0x, p0y, p1x, p1y, r) in zip(frames, shapes):
            c, s = math.cos(a), math.sin(a)
            segs.append([(x + c * p0x - s * p0y, y + s * p0x + c * p0y), (x + c * p1x - s * p1y, y + s * p1x + c * p1y)])
            widths.append(r)
    return segs, np.array(widths)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("out")
    ap.add_argument("--members", type=int, default=36)
    ap.add_argument("--seconds", type=float, default=24.0)
    ap.add_argument("--fps", type=int, default=8)
    args = ap.parse_args()
    ctrl, world, ids = build(args.model, args.members, seed=3)
    steps_per_frame = round(30 / args.fps)
    frames = []
    trail = []
    fig = plt.figure(figsize=(6.2, 3.1), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    x0, x1, y0, y1 = VIEW
    for f in range(int(args.seconds * args.fps)):
        for _ in range(steps_per_frame):
            world.step(1 / 30)
        roots = world.roots()
        trail.append(roots[:, :2].mean(0))
        ax.clear()
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.axis("off")
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color="#0d3b66", zorder=0))
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, -3.0 - y0, color="#5c4b3a", zorder=1))
        ax.add_patch(plt.Rectangle((x0, 3.6), x1 - x0, y1 - 3.6, color="#5c4b3a", zorder=1))
        for cx, cy, r in CIRCLES:
            ax.add_patch(plt.Circle((cx, cy), r, color="#c9a66b", zorder=1))
        ax.plot(*zip(*(PATH + PATH[:1])), ls=":", color="#9fd3ff", lw=0.8, zorder=1)
        t = np.array(trail)
        ax.plot(t[:, 0], t[:, 1], color="#f4d35e", lw=0.8, alpha=0.6, zorder=2)
        segs, widths = body_segments(world, ctrl, ids)
        ax.add_collection(LineCollection(segs, linewidths=widths * 55, colors="#f95738", capstyle="round", zorder=3))
        ax.text(x0 + 0.2, y1 - 0.12, f"swimkit runtime: a school of {len(ids)} following a path around obstacles,"
                f" t = {world.stats()['steps'] / 30:4.1f} s", color="white", fontsize=7, va="top")
        buf = io.BytesIO()
        fig.savefig(buf, format="png", facecolor="#0d3b66")
        buf.seek(0)
        frames.append(imageio.imread(buf)[:, :, :3])
    imageio.mimsave(args.out, frames, duration=1000 / args.fps, loop=0)
    st = world.stats()
    print(f"{args.out}: {len(frames)} frames; {st['projected_states']} projected states, "
          f"{st['nonfinite_resets']} resets")


if __name__ == "__main__":
    main()
