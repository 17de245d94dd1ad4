"""Evaluation of a trained gait policy on the simulator (no aid velocity, deterministic policy).

Takes a policy (a ``FrozenPolicy``, or its ``act`` with the run config it trained with); hands on

    target_rollouts  one episode per target direction (8 by default, heading 0), eased targets
    eval_returns     episode returns with random goals/headings, as in training but unaided
    mean_speed_toward_targets  target_rollouts' mean speed toward the target (gait-bench's time to speed)
    targets8_figure  trajectories toward 8 target directions (models/<swimmer>/targets8.png)
    rollout_video    a rollout over the vorticity field with the target drawn
    evaluate_run     all of the above for a run folder; returns a stats dict

The rollouts go through the teacher's loop (``swimkit.gait.teacher.Teacher.drive``), stepped as training's
env steps (``as_trained``). They were measured on ``SwimVecEnv``, and keep its numbers: each
simulation is first started once from a random state as its ``reset(seed=seed)`` does (``seeded_task``),
and an episode that ends (a diverged simulation) starts again from a random state (``restart_ended``).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from swimkit.gait.aids import AidConfig
from swimkit.gait.drivers import SwimDriver, task_settings_for
from swimkit.gait.export import FrozenPolicy
from swimkit.gait.teacher import Teacher
from swimkit.simulate.task import SwimTask


def seeded_task(teacher: Teacher, n: int, grid: int, hydro: str, threads: int, seed: int) -> SwimTask:
    """``teacher.make_task`` with every simulation started once from a random state, as
    ``SwimVecEnv.reset(seed=seed)`` starts them: the starts and restarts drawn after come from its
    generator where that left it."""
    task = teacher.make_task(n, grid=grid, hydro=hydro, threads=threads, seed=seed)
    for i in range(n):
        task.reset_one(i)
    return task


def restart_ended(task: SwimTask, result: tuple) -> None:
    """Start the episodes a step ``result`` ended again from random states, as ``SwimVecEnv`` does after
    its step (an ended episode is a diverged simulation here: episodes outlast the rollouts)."""
    for i in np.flatnonzero(np.asarray(result[2], bool) | np.asarray(result[3], bool)):
        task.reset_one(int(i))


def target_rollouts(act: Callable[[np.ndarray], np.ndarray], rc: dict[str, Any], n_dirs: int = 8,
                    steps: int = 256, seed: int = 123, slerp: bool | None = None,
                    heading: float = 0.0) -> dict[str, Any]:
    """Roll out ``act`` toward ``n_dirs`` evenly spaced world directions from random starts at ``heading``,
    in the fluid the run trained in (``rc``: hydro, grid, sim_threads); ``slerp`` overrides its easing."""
    if slerp is not None:
        rc = {**rc, "aids": {**rc.get("aids", {}), "slerp": bool(slerp)}}
    teacher = Teacher.acting(act, rc)
    task = seeded_task(teacher, n_dirs, rc["grid"], rc["hydro"], rc.get("sim_threads", 2), seed)
    angles = np.arange(n_dirs) * 2 * math.pi / n_dirs
    goals = np.stack([np.cos(angles), np.sin(angles)], -1)
    easing = teacher.make_easing(n_dirs)
    for i in range(n_dirs):
        easing.reset(i, goals[i], heading)
        task.reset_one(i, {"heading": heading, "target_direction": easing.current[i].copy(), "reset_fluid": True})
    com = np.zeros((steps + 1, n_dirs, 2))
    root = np.zeros((steps + 1, n_dirs, 2))
    rew = np.zeros((steps, n_dirs))
    alive = np.ones(n_dirs, bool)

    def on_step(t: int, result: tuple) -> None:
        _, r, term, trunc, info = result
        c = np.asarray(info["com_position"], np.float64)
        p = np.asarray(info["root_position"], np.float64)
        if t == 0:
            com[0], root[0] = c, p
        com[t + 1] = np.where(alive[:, None], c, com[t])
        root[t + 1] = np.where(alive[:, None], p, root[t])
        rew[t] = np.where(alive, r, 0.0)
        alive[:] &= ~(np.asarray(term, bool) | np.asarray(trunc, bool))
        restart_ended(task, result)

    teacher.drive(task, easing, steps=steps, on_step=on_step, as_trained=True)
    dt = float(task.control_dt)
    disp = com[-1] - com[1]
    speed = (disp * goals).sum(-1) / (dt * (steps - 1))
    half = steps // 2
    speed_late = ((com[-1] - com[half]) * goals).sum(-1) / (dt * (steps - half))
    return {"angles": angles, "goals": goals, "com": com, "root": root, "reward": rew,
            "returns": rew.sum(0), "speed_toward_target": speed, "speed_late": speed_late,
            "diverged": (~alive).tolist(), "dt": dt}


def eval_returns(act: Callable[[np.ndarray], np.ndarray], rc: dict[str, Any], episodes: int = 16,
                 seed: int = 999) -> dict[str, float]:
    """Unaided episode returns with random goals and headings (the training distribution), through the
    training's own driver (``SwimDriver``, its aids off but the easing)."""
    aids = AidConfig.from_dict(rc.get("aids", {}), "run config: aids")
    aids = AidConfig(**{**aids.__dict__, "curriculum": False, "retry": False})
    steps = int(rc.get("max_episode_steps", 256))
    drv = SwimDriver(rc["swimmer"], episodes, aids, hydro=rc["hydro"], grid=rc["grid"],
                     threads=rc.get("sim_threads", 2), seed=seed, max_episode_steps=steps,
                     task_settings=task_settings_for(rc))
    obs = drv.reset(seed=seed)
    ret = np.zeros(episodes)
    spd = np.zeros(episodes)
    alive = np.ones(episodes, bool)
    for _ in range(steps):
        res = drv.step(act(obs))
        ret += np.where(alive, res.reward, 0.0)
        if "speed_toward_target" in res.extras:
            spd += np.where(alive, res.extras["speed_toward_target"], 0.0)
        alive &= ~(res.terminated | res.truncated)
        obs = res.obs
    drv.close()
    return {"eval_return_mean": float(ret.mean()), "eval_return_median": float(np.median(ret)),
            "eval_return_min": float(ret.min()), "eval_return_max": float(ret.max()),
            "eval_speed_toward_target": float(spd.mean() / steps)}


def mean_speed_toward_targets(act: Callable[[np.ndarray], np.ndarray], rc: dict[str, Any], steps: int = 128) -> float:
    """The mean over 8 target directions of ``target_rollouts``' speed toward the target in ``steps`` steps
    (``gait-bench``'s time to speed)."""
    return float(np.mean(target_rollouts(act, rc, steps=steps)["speed_toward_target"]))


def paths_panel(ax: Any, com: np.ndarray, angles: np.ndarray) -> None:
    """COM paths ``com`` (steps, directions, 2; from the origin) in one colour per target direction, an
    arrow and label at each target's bearing; equal axes around the origin."""
    import matplotlib.pyplot as plt

    cmap = plt.get_cmap("hsv")
    span = max(1e-3, float(np.abs(com).max()))
    for i, ang in enumerate(angles):
        col = cmap(i / len(angles))
        g = np.array([math.cos(ang), math.sin(ang)])
        ax.plot(com[:, i, 0], com[:, i, 1], color=col, lw=1.5)
        ax.plot(com[-1, i, 0], com[-1, i, 1], "o", color=col, ms=3)
        ax.annotate("", xy=g * span * 1.15, xytext=g * span * 0.95,
                    arrowprops=dict(arrowstyle="->", color=col, lw=1.5))
        ax.text(*(g * span * 1.27), f"{math.degrees(ang):.0f}°", color=col, ha="center", va="center", fontsize=7)
    ax.plot(0, 0, "k+", ms=10)
    ax.set_aspect("equal")
    ax.set_xlim(-span * 1.4, span * 1.4)
    ax.set_ylim(-span * 1.4, span * 1.4)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def targets8_figure(ro: dict[str, Any], png: str | Path, title: str = "") -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.6, 5.6))
    paths_panel(ax, ro["com"] - ro["com"][:1], ro["angles"])
    st = ro["speed_toward_target"]
    ax.set_title(f"{title}\nmean speed toward target {np.mean(st):.3f} m/s (min {np.min(st):.3f})", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def rollout_video(policy: FrozenPolicy, rc: dict[str, Any], path: str | Path, steps: int = 180,
                  target_angle: float = math.pi / 2, seed: int = 7, hydro: str = "cfd") -> dict[str, Any]:
    """One unaided episode toward ``target_angle`` drawn with the simulator's renderer
    (``swimkit.simulate.render.FrameRecorder``: vorticity field, body, trail, target arrow).

    ``hydro="cfd"`` (default) plays the policy in the grid fluid so the vorticity is visible, even
    when it was trained with the simplified model (then the video shows how the gait transfers)."""
    from swimkit.simulate.render import FrameRecorder

    teacher = Teacher.acting(policy.act, rc)
    task = seeded_task(teacher, 1, rc["grid"], hydro, 1, seed)
    goal = np.array([[math.cos(target_angle), math.sin(target_angle)]])
    easing = teacher.make_easing(1)
    easing.reset(0, goal[0], 0.0)
    task.reset_one(0, {"heading": 0.0, "target_direction": easing.current[0].copy(), "reset_fluid": True})
    sim = task.sims[0]
    rec = FrameRecorder(size_px=480, title=f"{rc['swimmer']} gait policy (trained: {rc['hydro']}, shown: {hydro})")
    trail: list[np.ndarray] = []

    def on_step(t: int, result: tuple) -> bool:
        _, _, term, trunc, info = result
        trail.append(np.asarray(info["com_position"][0], float))
        restart_ended(task, result)
        rec.capture(sim, target=goal[0], trail=np.array(trail), caption=f"t={t / 30:.1f}s")
        return bool(term[0] or trunc[0])

    frames = teacher.drive(task, easing, steps=steps, on_step=on_step, as_trained=True)
    rec.save_video(path)
    rec.save_png(Path(path).with_suffix(".png"), index=len(rec.frames) // 2)
    rec.close()
    return {"video": str(path), "frames": frames, "renderer": "swimkit.simulate.render.FrameRecorder",
            "video_hydro": hydro}


def evaluate_run(run: str | Path, video: bool = True, out_dir: str | Path | None = None,
                 steps: int = 256) -> dict[str, Any]:
    run = Path(run)
    out = Path(out_dir) if out_dir else (run if run.is_dir() else run.parent)
    out.mkdir(parents=True, exist_ok=True)
    policy = FrozenPolicy.load(run)
    rc = policy.run_config
    ro = target_rollouts(policy.act, rc, steps=steps)
    targets8_figure(ro, out / "targets8.png", title=f"{rc['swimmer']} ({rc['hydro']})")
    res: dict[str, Any] = {
        "mean_speed_toward_target": float(np.mean(ro["speed_toward_target"])),
        "min_speed_toward_target": float(np.min(ro["speed_toward_target"])),
        "speed_toward_target_per_direction": [round(float(s), 4) for s in ro["speed_toward_target"]],
        "target_episode_return_mean": float(np.mean(ro["returns"])),
        "targets8_png": str(out / "targets8.png"),
    }
    res.update(eval_returns(policy.act, rc))
    if video:
        try:
            res.update(rollout_video(policy, rc, out / "rollout.mp4"))
        except Exception as e:  # noqa: BLE001 - the stats stay useful without the video
            res["video_error"] = f"{type(e).__name__}: {e}"
    (out / "eval.json").write_text(json.dumps(res, indent=2))
    return res
