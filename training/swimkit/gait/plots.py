"""Figures, always drawn after training from a run's ``progress.csv`` (never inside the training loop).

Takes the CSV logs that ``train`` writes (read back with ``read_csv``); hands on PNG files.
"""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Sequence

import numpy as np


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """Column name -> values of a ``progress.csv`` (empty cells and text as NaN)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out: dict[str, np.ndarray] = {}
    for k in (rows[0].keys() if rows else []):
        vals = []
        for r in rows:
            try:
                vals.append(float(r[k]))
            except (TypeError, ValueError):
                vals.append(np.nan)
        out[k] = np.asarray(vals)
    return out


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def learning_curve(csv_path: str | Path, png_path: str | Path, title: str = "") -> None:
    d = read_csv(Path(csv_path))
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    if d:
        x = d["global_step"]
        ax[0].plot(x, d["mean_episode_return"], lw=1.5)
        ax[0].set_xlabel("env steps")
        ax[0].set_ylabel("mean episode return (last 10)")
        if "speed_toward_target" in d and np.isfinite(d["speed_toward_target"]).any():
            ax[1].plot(x, d["speed_toward_target"], lw=1.5, label="speed toward target")
            ax[1].set_ylabel("m/s")
        if "v_eps" in d and np.isfinite(d["v_eps"]).any():
            ax[1].plot(x, d["v_eps"], "--", lw=1, label="curriculum v_eps")
        ax[1].set_xlabel("env steps")
        if ax[1].get_legend_handles_labels()[0]:
            ax[1].legend(loc="best", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


def spread_curves(groups: dict[str, Sequence[str | Path]], png_path: str | Path, title: str = "",
                  key: str = "mean_episode_return") -> None:
    """One panel per swimmer-less group list: mean +- min/max band over seeds for each label."""
    plt = _plt()
    panels = sorted({lbl.split("|")[0] for lbl in groups})
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 3.2 * len(panels)), squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        for lbl, paths in sorted(groups.items()):
            if lbl.split("|")[0] != panel:
                continue
            curves = [read_csv(Path(p)) for p in paths]
            curves = [c for c in curves if c]
            if not curves:
                continue
            n = min(len(c[key]) for c in curves)
            x = curves[0]["global_step"][:n]
            y = np.stack([c[key][:n] for c in curves])
            m = np.nanmean(y, 0)
            line, = ax.plot(x, m, lw=1.8, label=f"{lbl.split('|')[1]} (n={len(curves)})")
            ax.fill_between(x, np.nanmin(y, 0), np.nanmax(y, 0), color=line.get_color(), alpha=0.2)
        ax.set_title(panel)
        ax.set_xlabel("env steps")
        ax.set_ylabel("episode return")
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)
