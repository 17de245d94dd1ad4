"""Pictures of a motion dataset (``swimkit dataset-report``): takes a dataset folder, writes PNGs.

    speed_per_angle.png   speed toward the goal of every kept episode against its relative goal angle
    joint_ranges.png      each joint's visited angles (violins) inside its limits
    discards.png          episodes per outcome (kept, and each discard reason)
    speed_tracking.png    speed-conditioned policies only: speed toward the goal of every kept episode
                          against the desired speed it was asked for, with the mean per desired-speed bin
    episode_kinds.png     datasets with episode kinds other than classic only: frames kept and
                          discarded per kind (speed_per_angle and speed_tracking then show the classic
                          episodes: a game or school episode has no single goal or speed)

The returned ``episodes_by_kind`` counts episodes and frames per kind (all classic in a dataset without
kinds).

and returns a dict of the numbers drawn, for the command's JSON line (with ``complete``: whether every
shard was there; an incomplete dataset is reported only when asked, ``--allow-incomplete``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List

import numpy as np

from swimkit import layouts as L

from . import schema as S


SPEED_LABEL = "speed toward the goal over the episode (m/s)"


def _save(fig: Any, ax: Any, path: Path, title: str, ylabel: str, legend: bool = True) -> None:
    """Title, y label and legend on ``ax``; ``fig`` written to ``path`` and closed."""
    import matplotlib.pyplot as plt
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if legend:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_report(folder: str | Path, out: str | Path | None = None, allow_incomplete: bool = False) -> Dict[str, Any]:
    """The pictures of the dataset in ``folder`` (in ``out``, default ``<folder>/report``); an incomplete
    dataset is refused unless ``allow_incomplete`` (``S.load_dataset``)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from swimkit.simulate.swimmer_config import load_swimmer

    ds = S.load_dataset(folder, allow_incomplete=allow_incomplete)
    out = Path(out) if out else ds.folder / "report"
    out.mkdir(parents=True, exist_ok=True)
    spec = load_swimmer(ds.manifest["schema"]["swimmer"])
    ep = ds.episodes
    kinds = S.EP_KIND in ep
    classic = S.episode_kind(ep) == S.EPISODE_KINDS.index("classic")
    kept = ep[S.EP_KEPT]
    rel = np.degrees(ep[S.EP_RELATIVE_ANGLE])
    speed = ep[S.EP_SPEED]
    ck = kept & classic   # the per-goal pictures: classic episodes (all, without kinds)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.scatter(rel[ck], speed[ck], s=6, alpha=0.5, label="kept")
    ax.scatter(rel[~kept & classic], speed[~kept & classic], s=6, alpha=0.5, color="tab:red", label="discarded")
    edges = np.linspace(-180, 180, 13)
    mid = 0.5 * (edges[1:] + edges[:-1])
    binned = [float(np.mean(speed[ck][(rel[ck] >= a) & (rel[ck] < b)])) if np.any((rel[ck] >= a) & (rel[ck] < b))
              else float("nan") for a, b in zip(edges[:-1], edges[1:])]
    ax.plot(mid, binned, "k-", lw=2, label="kept, mean per 30°")
    ax.set_xlabel("goal angle relative to the heading at episode start (°)")
    _save(fig, ax, out / "speed_per_angle.png", f"{spec.name}: {int(ck.sum())} kept / {int(classic.sum())} "
          f"{'classic ' if kinds else ''}episodes", SPEED_LABEL)

    angles = L.body_state_layout(spec).get(ds.frames[S.STATE], L.JOINT_ANGLES)
    fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * spec.num_joints + 2), 4.0))
    pos = np.arange(spec.num_joints)
    ax.violinplot([angles[:, j] for j in pos], positions=pos, showextrema=True)
    ax.scatter(pos, spec.joint_lower, marker="_", s=300, color="k", label="limits")
    ax.scatter(pos, spec.joint_upper, marker="_", s=300, color="k")
    ax.set_xticks(pos, spec.joint_names, rotation=30, fontsize=8)
    _save(fig, ax, out / "joint_ranges.png", f"{spec.name}: joint angles over {ds.num_frames} kept frames",
          "joint angle (rad)")

    counts = {r: int(np.sum(ep[S.EP_REASON] == i)) for i, r in enumerate(S.REASONS)}
    fig, ax = plt.subplots(figsize=(5.6, 3.4))
    ax.bar(list(counts), list(counts.values()), color=["tab:green"] + ["tab:red"] * (len(counts) - 1))
    for x, v in enumerate(counts.values()):
        ax.text(x, v, str(v), ha="center", va="bottom", fontsize=8)
    _save(fig, ax, out / "discards.png", f"{spec.name}: episode outcomes", "episodes", legend=False)
    pictures = ["speed_per_angle.png", "joint_ranges.png", "discards.png"]
    result = {"dataset": str(ds.folder), "swimmer": spec.name, "complete": bool(ds.manifest.get("complete", True)),
              "shards": S.shard_count(ds.manifest)[0], "frames_kept": ds.num_frames,
              "episodes": int(kept.size), "episodes_by_reason": counts,
              "episodes_by_kind": S.by_kind(ep),
              "mean_speed_per_30deg": [None if np.isnan(b) else round(b, 4) for b in binned],
              "joint_angle_min": angles.min(0).round(3).tolist(), "joint_angle_max": angles.max(0).round(3).tolist()}
    if ds.speed_range is not None:
        result["speed_tracking"] = speed_tracking(ep[S.EP_DESIRED_SPEED][classic], speed[classic], kept[classic],
                                                  S.judged(ep)[classic], ds.speed_range)
        fig, ax = plt.subplots(figsize=(5.6, 4.0))
        ax.scatter(ep[S.EP_DESIRED_SPEED][ck], speed[ck], s=6, alpha=0.5,
                   label=f"kept {'classic ' if kinds else ''}episodes")
        rows = [r for r in result["speed_tracking"] if r["episodes"]]
        ax.plot([r["desired_m_s"] for r in rows], [r["mean_speed_toward_goal_m_s"] for r in rows], "k-", lw=2,
                label="mean per bin")
        ax.plot(ds.speed_range, ds.speed_range, "--", color="gray", label="as requested")
        ax.set_xlabel("desired speed (m/s)")
        _save(fig, ax, out / "speed_tracking.png", f"{spec.name}: speed tracking", SPEED_LABEL)
        pictures.append("speed_tracking.png")
    if kinds:
        rows = result["episodes_by_kind"]
        fig, ax = plt.subplots(figsize=(5.6, 3.4))
        x = np.arange(len(rows))
        for dx, key, color in ((-0.2, "frames_kept", "tab:green"), (0.2, "frames_discarded", "tab:red")):
            vals = [r[key] for r in rows.values()]
            ax.bar(x + dx, vals, 0.4, color=color, label=key.replace("_", " "))
            for xi, v in zip(x + dx, vals):
                ax.text(xi, v, str(v), ha="center", va="bottom", fontsize=8)
        ax.set_xticks(x, [f"{k}\n{r['episodes_kept']}/{r['episodes']} episodes kept" for k, r in rows.items()], fontsize=8)
        _save(fig, ax, out / "episode_kinds.png", f"{spec.name}: frames per episode kind", "frames")
        pictures.append("episode_kinds.png")
    result["pictures"] = [str(out / n) for n in pictures]
    return result


def speed_tracking(desired: np.ndarray, reached: np.ndarray, kept: np.ndarray, judged: np.ndarray,
                   speed_range: tuple, bins: int = 5) -> List[Dict[str, Any]]:
    """Per desired-speed bin (``bins`` equal bins over the range), over every episode (``kept`` and
    ``judged``: masks, judged = subject to the discard rule): the bin's middle, its kept episodes and
    their mean speed toward the goal (None when empty), and the fraction of its judged episodes kept
    (the discard rule's bias by request; None when none was judged)."""
    edges = np.linspace(speed_range[0], speed_range[1], bins + 1)
    which = np.clip(np.searchsorted(edges, desired, side="right") - 1, 0, bins - 1)
    out = []
    for b in range(bins):
        sel = (which == b) & kept
        j = (which == b) & judged
        out.append({"desired_m_s": round(float(0.5 * (edges[b] + edges[b + 1])), 4), "episodes": int(sel.sum()),
                    "mean_speed_toward_goal_m_s": round(float(reached[sel].mean()), 4) if sel.any() else None,
                    "kept_fraction": round(float(kept[j].mean()), 3) if j.any() else None})
    return out
