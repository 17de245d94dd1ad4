"""Film strips: body outlines at fixed intervals along the route, the picture motion is judged by.

Takes ``Record`` values (``swimkit.evaluate.rollout``) and the swimmer's ``Body``; hands on PNGs (one
panel per side: the teacher in the fluid above, the controller in the runtime below, the same scale) and
the school scenes' time-lapse GIFs (one panel, or several side by side: ``make demo``'s). Capsules are
drawn at their real thickness; in the strips colour is time (dark: early, yellow: late), a thin line
is the root's path, and a body crossing itself (a limb through the tail) is edged red.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import imageio.v2 as imageio
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from .body import Body, crossing_members  # noqa: E402
from .rollout import Record  # noqa: E402

ARC_POINTS = 8


def capsule_polygons(body: Body, seg: np.ndarray) -> list[np.ndarray]:
    """Outlines (a stadium each) of every capsule, from its axis ends (``Body.segments``)."""
    out = []
    for (p0, p1), r in zip(seg, body.capsules[:, 4]):
        d = p1 - p0
        a = math.atan2(d[1], d[0]) if np.hypot(*d) > 1e-9 else 0.0
        arc = np.linspace(-math.pi / 2, math.pi / 2, ARC_POINTS)
        front = p1 + r * np.stack([np.cos(a + arc), np.sin(a + arc)], 1)
        back = p0 + r * np.stack([np.cos(a + math.pi + arc), np.sin(a + math.pi + arc)], 1)
        out.append(np.concatenate([front, back]))
    return out


def draw_outlines(ax, rec: Record, body: Body, every_s: float, members: Optional[Sequence[int]] = None,
                  cmap: str = "viridis") -> None:
    """Outlines of ``members`` (all) every ``every_s`` seconds up to each run's end, and the root paths; an
    outline whose body crosses itself there (``Body.self_crossing``) is edged red."""
    members = range(rec.members) if members is None else members
    colour = plt.get_cmap(cmap)
    step = max(1, int(round(every_s / rec.dt)))
    polys, colours, edges, widths, heads = [], [], [], [], []
    for m in members:
        end = int(rec.end[m])
        ax.plot(rec.root[:end + 1, m, 0], rec.root[:end + 1, m, 1], color="0.6", lw=0.6, zorder=1)
        for t in range(0, end + 1, step):
            seg = body.segments(rec.links[t, m])
            shape = capsule_polygons(body, seg)
            crossed = bool(body.self_crossing(seg))
            polys += shape
            colours += [colour(t / max(rec.steps, 1))] * len(shape)
            edges += ["#e00000" if crossed else "k"] * len(shape)
            widths += [1.0 if crossed else 0.25] * len(shape)
            heads.append(body.axis_points(seg)[0])
    ax.add_collection(PolyCollection(polys, facecolors=colours, edgecolors=edges, linewidths=widths, alpha=0.85,
                                     zorder=2))
    if heads:   # the head of every outline: which way the body points
        h = np.array(heads)
        ax.plot(h[:, 0], h[:, 1], "o", color="k", ms=2.0, zorder=3)
    ax.set_aspect("equal")
    ax.autoscale_view()


def scene_strip(png: str | Path, body: Body, panels: Sequence[tuple[str, Record]], every_s: float,
                title: str = "", path: Optional[np.ndarray] = None) -> str:
    """One scene's film strip: a panel per (label, record), the same limits; ``path``: the designer path."""
    boxes = []
    for _, rec in panels:
        xy = rec.root[..., :2].reshape(-1, 2)
        boxes.append((xy.min(0) - body.length, xy.max(0) + body.length))
    lo = np.min([b[0] for b in boxes], 0)
    hi = np.max([b[1] for b in boxes], 0)
    if path is not None:
        lo, hi = np.minimum(lo, path.min(0) - 0.3), np.maximum(hi, path.max(0) + 0.3)
    w, h = hi - lo
    width = 11.0
    height = min(20.0, max(2.2, width * h / max(w, 1e-6)) * len(panels) + 0.6)
    fig, axes = plt.subplots(len(panels), 1, figsize=(width, height), squeeze=False)
    for ax, (label, rec) in zip(axes[:, 0], panels):
        if path is not None:
            ax.plot(path[:, 0], path[:, 1], color="tab:blue", lw=2.5, alpha=0.25, zorder=0)
        draw_outlines(ax, rec, body, every_s)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_title(label, fontsize=9)
        ax.tick_params(labelsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / height))
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return str(png)


def school_frames(png: str | Path, body: Body, rec: Record, times_s: Sequence[float], circles, half_planes,
                  view: tuple[float, float, float, float], title: str = "") -> str:
    """The school at a few moments, one panel each, zoomed on the members with the obstacles around;
    members whose bodies intersect another's at that moment in red, the others orange; heads as dots."""
    fig, axes = plt.subplots(len(times_s), 1, figsize=(8.0, 4.2 * len(times_s)), squeeze=False)
    for ax, ts in zip(axes[:, 0], times_s):
        t = min(rec.steps, int(round(ts / rec.dt)))
        xy = rec.links[t, :, :, :2].reshape(-1, 2)
        lo, hi = xy.min(0) - body.length, xy.max(0) + body.length
        _scene_background(ax, circles, half_planes, (max(view[0], lo[0]), min(view[1], hi[0]),
                                                     max(view[2], lo[1]), min(view[3], hi[1])))
        crossing = crossing_members(body, rec.links[t])
        for m in range(rec.members):
            seg = body.segments(rec.links[t, m])
            ax.add_collection(PolyCollection(capsule_polygons(body, seg), facecolors="#e00000" if m in crossing
                                             else "#f9a03f", edgecolors="k", linewidths=0.3, zorder=3))
            head = body.axis_points(seg)[0]
            ax.plot(*head, "o", color="k", ms=2.0, zorder=4)
        ax.set_title(f"t = {t * rec.dt:.0f} s: {len(crossing)} of {rec.members} bodies intersect another (red)",
                     fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / (4.2 * len(times_s))))
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return str(png)


def _scene_background(ax, circles, half_planes, view) -> None:
    x0, x1, y0, y1 = view
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_facecolor("#0d3b66")   # water (and a patch of it, for axes drawn without their frame)
    ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color="#0d3b66", zorder=0))
    for cx, cy, r in circles:
        ax.add_patch(plt.Circle((cx, cy), r, color="#c9a66b", zorder=1))
    for nx, ny, off in half_planes:   # solid where n·p < offset: walls along x or y only
        if abs(ny) > abs(nx):
            edge = off / ny
            ax.axhspan(y0 if ny > 0 else edge, edge if ny > 0 else y1, color="#5c4b3a", zorder=1)
        else:
            edge = off / nx
            ax.axvspan(x0 if nx > 0 else edge, edge if nx > 0 else x1, color="#5c4b3a", zorder=1)
    ax.tick_params(labelsize=7)


@dataclass(frozen=True)
class SchoolPanel:
    """One panel of a school time-lapse: link frames (F, M, links, 3) at ``times_s`` (F,), the scene's
    obstacles (circles, half-planes) and view in metres, and the looped path drawn dotted (optional)."""
    title: str
    body: Body
    links: np.ndarray
    times_s: np.ndarray
    circles: Sequence
    half_planes: Sequence
    view: tuple
    path: Optional[np.ndarray] = None


def school_animation(out: str | Path, body: Body, rec: Record, circles, half_planes, view, fps: int = 10,
                     every_s: float = 0.5, title: str = "") -> str:
    """A time-lapse GIF of the whole school scene: one frame every ``every_s`` seconds."""
    step = max(1, int(round(every_s / rec.dt)))
    frames = np.arange(0, rec.steps + 1, step)
    return school_panels_animation(out, [SchoolPanel(title, body, rec.links[frames], frames * rec.dt, circles,
                                                     half_planes, view)], fps=fps)


def school_panels_animation(out: str | Path, panels: Sequence[SchoolPanel], fps: int = 10, height_in: float = 3.0,
                            dpi: int = 80) -> str:
    """A GIF of school panels side by side, each as wide as its view (``height_in`` tall), one frame per
    entry of the panels' ``times_s`` (as many in each): bodies at their real thickness, those whose body
    intersects another's at that moment (``crossing_members``) red, the others orange (as in
    ``school_frames``); the time in each panel's title."""
    count = {len(p.times_s) for p in panels}
    if len(count) != 1:
        raise ValueError(f"panels of unequal frame counts {sorted(count)}")
    widths = [height_in * (p.view[1] - p.view[0]) / (p.view[3] - p.view[2]) for p in panels]
    title_in = 0.25
    fig = plt.figure(figsize=(sum(widths), height_in + title_in), dpi=dpi)
    axes, left = [], 0.0
    for w in widths:
        axes.append(fig.add_axes([left / sum(widths), 0, w / sum(widths), height_in / (height_in + title_in)]))
        left += w
    frames = []
    for f in range(count.pop()):
        for ax, p in zip(axes, panels):
            ax.clear()
            _scene_background(ax, p.circles, p.half_planes, p.view)
            ax.axis("off")
            if p.path is not None:
                ax.plot(*np.concatenate([p.path, p.path[:1]]).T, ls=":", color="#9fd3ff", lw=0.8, zorder=2)
            crossing = crossing_members(p.body, p.links[f])
            polys, colours = [], []
            for m in range(p.links.shape[1]):
                shape = capsule_polygons(p.body, p.body.segments(p.links[f, m]))
                polys += shape
                colours += ["#e00000" if m in crossing else "#f9a03f"] * len(shape)
            few = p.links.shape[1] <= 200   # outlines only where a body is more than a few pixels long
            ax.add_collection(PolyCollection(polys, facecolors=colours, edgecolors="k" if few else "none",
                                             linewidths=0.3, zorder=3))
            ax.set_title(f"{p.title}  t = {p.times_s[f]:5.1f} s", fontsize=7, pad=2)
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        buf.seek(0)
        frames.append(imageio.imread(buf)[:, :, :3])
    plt.close(fig)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(out, frames, duration=1000 / fps, loop=0)
    return str(out)
