"""Top-down render of a school steering around obstacles along a path, run by the runtime library.

Takes a controller file (its swimmer's capsules come from the file's geometry) and hands on a GIF (or
MP4, by the file name) of a school following a looped path between circles and walls:

    swimkit render-school --model models/five_link/direct_distillation.onnx --out docs/images/school.gif

Members start from different states drawn from the controller's feasible domain (its sidecar), so their
gaits are out of step from the first frame.
"""
from __future__ import annotations

import io
import math
from pathlib import Path

import imageio.v2 as imageio
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from swimkit.export.domain import Domain  # noqa: E402
from swimkit.export import contract as C  # noqa: E402

from . import Controller, World  # noqa: E402

# The scene for a swimmer of REFERENCE_LENGTH metres; it is scaled by the controller's body length.
REFERENCE_LENGTH = 0.8
CIRCLES = [(3.6, 0.3, 0.9), (7.2, -1.0, 0.8), (5.0, 2.6, 0.6)]
FLOOR, CEILING = -3.0, 3.6                      # walls: solid below y = FLOOR and above y = CEILING
PATH = [(10.5, -0.5), (10.5, 2.0), (-1.0, 2.0), (-1.0, -1.5)]
VIEW = (-3.0, 12.5, -3.6, 4.2)
# The runtime's body-aware steering and contact resolution (swk_body_steering); False steers by root
# points, or by the steering alone, for comparisons.
BODY_STEERING = True
CONTACT_RESOLUTION = True
SEPARATION_BL = 0.6                             # school separation_radius: a gap between bodies, body lengths


def body_length(ctrl: Controller) -> float:
    """Sum of the capsules' segment lengths plus the widest diameter: the swimmer's length at rest."""
    caps = ctrl.links()
    return float(np.hypot(caps[:, 2] - caps[:, 0], caps[:, 3] - caps[:, 1]).sum() + 2 * caps[:, 4].max())


def domain_states(model: str, count: int, seed: int) -> np.ndarray | None:
    """``count`` states of the controller's feasible-domain sample (None without a sidecar)."""
    side = Controller.load(model, allow_missing_domain=True)
    name = side.metadata(C.META_DOMAIN_FILE)
    side.close()
    path = Path(model).parent / name if name else None
    if path is None or not path.is_file():
        return None
    d = Domain.from_bytes(path.read_bytes())
    pick = np.random.default_rng(seed).choice(d.points.shape[0], count)
    return (d.points[pick] @ d.components) * d.scale + d.mean


def build(model: str, members: int, seed: int, speed: float = 0.0):
    ctrl = Controller.load(model)
    world = World(projection=True)
    speed = speed or float(ctrl.info["nominal_speed"]) or 0.4
    length = body_length(ctrl)
    k = max(1.0, length / REFERENCE_LENGTH)
    # A learned swimmer turns in seconds, not instantly: strong alignment and a firm pull toward the path
    # keep the school from chasing its members' every sideways push. Separation and avoidance measure
    # gaps between bodies (the runtime's body steering).
    school = world.create_school(speed=speed, neighbor_radius=1.6 * k, separation_radius=SEPARATION_BL * length,
                                 w_separation=0.8, w_alignment=1.6, w_cohesion=0.3, w_goal=1.6,
                                 w_avoid=4.0, avoid_distance=1.3 * k)
    world.set_school_body_steering(school, enabled=BODY_STEERING, resolve=BODY_STEERING and CONTACT_RESOLUTION)
    rng = np.random.default_rng(seed)
    states = domain_states(model, members, seed)
    ids = []
    # Rows of bodies nose to tail with room between them, staggered, all facing the path's first leg.
    columns = 4
    for m in range(members):
        row, col = divmod(m, columns)
        x = -3.0 * k + 0.2 * length + (col + 0.5 * (row % 2)) * 1.45 * length + rng.uniform(-0.05, 0.05) * length
        y = -2.45 * k + row * 0.7 * length + rng.uniform(-0.05, 0.05) * length
        ids.append(world.add_swimmer(ctrl, x=x, y=y, heading=rng.uniform(-0.2, 0.2),
                                     state=None if states is None else states[m]))
        world.add_member(school, ids[-1])
    for cx, cy, r in CIRCLES:
        world.add_circle(cx * k, cy * k, r * k)
    world.add_half_plane(0.0, 1.0, FLOOR * k)
    world.add_half_plane(0.0, -1.0, -CEILING * k)
    world.set_school_path(school, [(x * k, y * k) for x, y in PATH], loop=True)
    return ctrl, world, ids, k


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


def render_school(model: str, out: str, members: int = 16, seconds: float = 32.0, fps: int = 8,
                  seed: int = 3) -> dict:
    ctrl, world, ids, k = build(model, members, seed=seed)
    swimmer = ctrl.metadata(C.META_SWIMMER) or Path(model).stem
    steps_per_frame = round(30 / fps)
    frames = []
    trail = []
    fig = plt.figure(figsize=(6.2, 3.1), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    x0, x1, y0, y1 = (v * k for v in VIEW)
    floor, ceiling = FLOOR * k, CEILING * k
    path = [(x * k, y * k) for x, y in PATH]
    for f in range(int(seconds * fps)):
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
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, floor - y0, color="#5c4b3a", zorder=1))
        ax.add_patch(plt.Rectangle((x0, ceiling), x1 - x0, y1 - ceiling, color="#5c4b3a", zorder=1))
        for cx, cy, r in ((x * k, y * k, r * k) for x, y, r in CIRCLES):
            ax.add_patch(plt.Circle((cx, cy), r, color="#c9a66b", zorder=1))
        ax.plot(*zip(*(path + path[:1])), ls=":", color="#9fd3ff", lw=0.8, zorder=1)
        t = np.array(trail)
        ax.plot(t[:, 0], t[:, 1], color="#f4d35e", lw=0.8, alpha=0.6, zorder=2)
        segs, widths = body_segments(world, ctrl, ids)
        ax.add_collection(LineCollection(segs, linewidths=widths * 55 / k, colors="#f95738", capstyle="round", zorder=3))
        ax.text(x0 + 0.2, y1 - 0.12, f"swimkit runtime: {len(ids)} {swimmer} ({ctrl.info['kind'].replace('_', ' ')})"
                f" following a path around obstacles, t = {world.stats()['steps'] / 30:4.1f} s", color="white",
                fontsize=7, va="top")
        buf = io.BytesIO()
        fig.savefig(buf, format="png", facecolor="#0d3b66")
        buf.seek(0)
        frames.append(imageio.imread(buf)[:, :, :3])
    plt.close(fig)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    if str(out).endswith(".mp4"):
        imageio.mimsave(out, frames, fps=fps)
    else:
        imageio.mimsave(out, frames, duration=1000 / fps, loop=0)
    st = world.stats()
    world.close()
    ctrl.close()
    return {"school_render": str(out), "model": model, "swimmer": swimmer, "members": len(ids), "frames": len(frames),
            "projected_states": int(st["projected_states"]), "resets": int(st["nonfinite_resets"] + st["bound_resets"])}
