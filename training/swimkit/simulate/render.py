"""Pictures: the swimmer's capsules over the fluid's vorticity, to PNG, GIF or MP4."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402


def capsule_outline(link, pose, segments: int = 10) -> np.ndarray:
    """Closed outline (k, 2) of a capsule link at a world pose (x, y, angle)."""
    a, b = np.asarray(link.a), np.asarray(link.b)
    axis = b - a
    ang = np.arctan2(axis[1], axis[0]) if np.linalg.norm(axis) > 0 else 0.0
    cap_b = [b + link.radius * np.array([np.cos(t), np.sin(t)]) for t in np.linspace(ang - np.pi / 2, ang + np.pi / 2, segments)]
    cap_a = [a + link.radius * np.array([np.cos(t), np.sin(t)]) for t in np.linspace(ang + np.pi / 2, ang + 3 * np.pi / 2, segments)]
    pts = np.array(cap_b + cap_a)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return pts @ np.array([[c, s], [-s, c]]) + np.asarray(pose[:2])


def draw_swimmer(ax, spec, link_poses, color="#f2c14e", edge="#222222"):
    for link, pose in zip(spec.links, link_poses):
        ax.add_patch(Polygon(capsule_outline(link, pose), closed=True, facecolor=color, edgecolor=edge, lw=0.8, zorder=3))


def draw_frame(ax, sim, target=None, vorticity_limit: float = 10.0, trail=None, title=None):
    """Draws one frame: vorticity (CFD only), the swimmer, its trail and the target direction."""
    ax.clear()
    com, _ = sim.com()
    if sim.settings.hydro == "cfd":
        f = sim.fluid_fields()
        (ox, oy), dx = f["origin"], f["dx"]
        w = f["vorticity"]
        nx, ny = w.shape[0] - 1, w.shape[1] - 1
        ax.imshow(w.T, origin="lower", extent=(ox, ox + nx * dx, oy, oy + ny * dx), cmap="RdBu_r",
                  vmin=-vorticity_limit, vmax=vorticity_limit, interpolation="bilinear", zorder=1)
        half = 0.5 * nx * dx
    else:
        ax.set_facecolor("#dfe9f3")
        half = 1.5 * sim.spec.total_length
    ax.set_xlim(com[0] - half, com[0] + half)
    ax.set_ylim(com[1] - half, com[1] + half)
    if trail is not None and len(trail) > 1:
        t = np.asarray(trail)
        ax.plot(t[:, 0], t[:, 1], color="#444444", lw=1.0, alpha=0.7, zorder=2)
    draw_swimmer(ax, sim.spec, sim.link_poses())
    if target is not None:
        d = np.asarray(target, float) * 0.35 * sim.spec.total_length
        ax.annotate("", xy=(com[0] + d[0], com[1] + d[1]), xytext=(com[0], com[1]),
                    arrowprops=dict(arrowstyle="->", color="#1b7f3b", lw=2), zorder=4)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def render_frame(sim, target=None, size_px: int = 480) -> np.ndarray:
    fig = plt.figure(figsize=(size_px / 100, size_px / 100), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    draw_frame(ax, sim, target)
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return img


class FrameRecorder:
    """Collects frames into one reusable figure and writes a GIF or MP4 (by extension)."""

    def __init__(self, size_px: int = 480, title: str | None = None):
        self.fig = plt.figure(figsize=(size_px / 100, size_px / 100), dpi=100)
        self.ax = self.fig.add_axes([0, 0, 1, 0.94 if title else 1])
        self.title = title
        self.frames: list[np.ndarray] = []

    def capture(self, sim, target=None, trail=None, caption=None):
        draw_frame(self.ax, sim, target, trail=trail)
        if self.title or caption:
            self.fig.suptitle(" ".join(x for x in (self.title, caption) if x), fontsize=9, y=0.985)
        self.fig.canvas.draw()
        self.frames.append(np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy())

    def save_png(self, path, index: int = -1):
        import imageio.v3 as iio
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(path, self.frames[index])

    def save_video(self, path, fps: int = 30):
        import imageio.v2 as imageio
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix == ".gif":
            imageio.mimsave(path, self.frames, duration=1.0 / fps, loop=0)
        else:
            imageio.mimsave(path, self.frames, fps=fps, codec="libx264", macro_block_size=16, quality=7)

    def close(self):
        plt.close(self.fig)
