"""Evaluation of a distilled controller beside its teacher (thesis Fig 4.1): ``swimkit eval-dd``.

Takes a controller ONNX file (run in the C++ runtime through ``swimkit.runtime``, the real library) and
the gait policy it was distilled from (run in the fluid simulator through ``swimkit.gait.teacher``), and
hands on JSON-able rows:

    direction rows   per controller and goal direction (``directions`` evenly spaced around the
                     initial heading; the teacher from rest, the controller from the runtime's start
                     state for a new swimmer): mean and std of speed, speed toward the goal, time
                     to converge, final heading error, all of the body (``Tracks``)
    turn rows        the response to a 90° change of command after steady swimming
    long rows        ``long_frames``-frame runtime rollouts with and without projection, goals changing
    summary          the issue's targets checked (speed within 10 %, convergence within 1.2x, heading)

A speed-conditioned controller (``swimkit.speed_range``) is evaluated with its teacher at the slow,
cruise and fast requests of ``swimkit.evaluate.assess.eval_speeds``: its direction rows name the request
(``speed_name``, ``desired_speed_m_s``), a ``speed`` row per controller and request holds the speed
reached (means over the directions), and the turn, long and summary rows and the paths are those at the
cruise request. A controller without a speed input gets the rows above only, at its nominal speed.

Definitions (docs/distillation.md): travel direction and speed are those of the body's centre
(``Body.centre``) over the last second. A rollout has converged at the first time from which on the
travel direction stays within 15° of the goal, the body's axis (head minus tail, averaged over that
second) points within 15° of the goal too, and the speed stays at or above half its mean over the last
2 s (null when it never does). Mean and std of speed are taken from convergence on (the last half when
it never converges); the final heading error is the travel direction's error over the last 2 s. A root
that slides toward the goal while its body lies across it has not converged. Cards say which track
they were measured on (``CONVERGE_ON``, the summary's ``converge_measured_on``); cards measured on the
root (before it, no such key) are refreshed by ``swimkit refresh-cards``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

from swimkit import layouts as L
from swimkit.export.contract import META_SPEED_RANGE
from swimkit.gait.drivers import rest_start
from swimkit.gait.teacher import Teacher
from swimkit.runtime import Controller

from .assess import eval_speeds
from .body import Body
from .rollout import solo_run

CONVERGED_DEG = 15.0
CONVERGE_ON = "body_centre_facing"   # what the direction rows measure (module docstring); cards record it


def _unit(a: float) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


def median_time(times: List[Optional[float]]) -> Optional[float]:
    """Median of convergence times, a never-converged one counting as the longest (None if most never did)."""
    t = sorted(times, key=lambda v: (v is None, v))
    return t[len(t) // 2]


def path_metrics(xy: np.ndarray, goal: np.ndarray, dt: float, axis: Optional[np.ndarray] = None) -> Dict[str, float]:
    """Metrics of one root path (T+1, 2) toward the unit goal (see the module docstring); with ``axis``
    (T+1, 2: a body's head-to-tail unit vectors) a step counts as converged only once that axis, averaged
    over the last second, points within ``CONVERGED_DEG`` of the goal too (the body faces it)."""
    w = max(1, int(round(1.0 / dt)))
    T = xy.shape[0] - 1
    disp = xy[w:] - xy[:-w]                       # displacement over the last second, at times w..T
    speed = np.linalg.norm(disp, axis=1) / (w * dt)
    angle = lambda v: np.degrees(np.abs(np.angle((v[:, 0] + 1j * v[:, 1]) * complex(goal[0], -goal[1]))))  # noqa: E731
    tail = max(1, int(round(2.0 / dt)))
    final_speed = float(speed[-tail:].mean())
    ok = (angle(disp) < CONVERGED_DEG) & (speed >= 0.5 * final_speed)
    if axis is not None:
        c = np.cumsum(np.vstack([np.zeros((1, 2)), axis]), axis=0)
        ok &= angle(c[w + 1:] - c[1:-w]) < CONVERGED_DEG   # the axis summed over steps t-w+1..t
    bad = np.nonzero(~ok)[0]
    k = 0 if bad.size == 0 else int(bad[-1]) + 1   # first index from which on every frame is ok
    converged = k < speed.size
    t_conv = (k + w) * dt if converged else None
    steady = speed[k:] if converged and speed.size - k >= w else speed[speed.size // 2:]
    end = xy[-1] - xy[-1 - min(tail, T)]
    final_err = math.degrees(abs(math.atan2(goal[0] * end[1] - goal[1] * end[0], goal @ end)))
    return {"speed_mean": float(steady.mean()), "speed_std": float(steady.std()),
            "speed_toward_goal": float((xy[-1] - xy[0]) @ goal / (T * dt)),
            "converge_s": t_conv, "final_heading_error_deg": final_err}


@dataclass(frozen=True)
class Tracks:
    """Runs seen as bodies, each array (runs, T+1, 2): the root's path, the body's centre and its unit
    axis (head minus tail). ``metrics`` measures the body (the module docstring's definitions)."""
    root: np.ndarray
    centre: np.ndarray
    axis: np.ndarray

    @staticmethod
    def of(body: Body, root: np.ndarray, links: np.ndarray) -> "Tracks":
        """From root positions (runs, T+1, 2) and link frames (runs, T+1, links, 3)."""
        centre, axis = body.track(links)
        return Tracks(np.asarray(root, np.float64), centre, axis)

    def after(self, step: int) -> "Tracks":
        """The runs from ``step`` on."""
        return Tracks(self.root[:, step:], self.centre[:, step:], self.axis[:, step:])

    def metrics(self, goals: List[np.ndarray], dt: float) -> List[Dict[str, float]]:
        """``path_metrics`` of run k toward goals[k], on the body's centre, facing its goal."""
        return [path_metrics(self.centre[k], g, dt, self.axis[k]) for k, g in enumerate(goals)]


# -- the teacher in the fluid ---------------------------------------------------------------------------
def policy_paths(policy_path: str, goals: List[np.ndarray], seconds: float, grid: int = 80, hydro: str = "cfd",
                 switch: Optional[List[np.ndarray]] = None, switch_at: float = 0.0, threads: int = 2,
                 speed: Optional[float] = None) -> Tracks:
    """The gait policy's runs from rest at heading 0, one simulation per goal (``Tracks``, len(goals)
    runs); with ``switch``, goal k becomes switch[k] at ``switch_at`` seconds; ``speed``: the desired
    speed asked of a speed-conditioned policy (ignored by one without a speed input)."""
    teacher = Teacher.load(policy_path)
    n = len(goals)
    task = teacher.make_task(n, grid=grid, hydro=hydro, threads=threads)
    easing = teacher.make_easing(n)
    for i, g in enumerate(goals):
        task.reset_one(i, {"heading": 0.0, **rest_start(task.spec), "target_direction": (1.0, 0.0),
                           **({} if speed is None else {"desired_speed": speed})})
        easing.reset(i, g, 0.0)
    steps = int(round(seconds / task.control_dt))
    switch_step = int(round(switch_at / task.control_dt)) if switch is not None else -1
    xy = np.zeros((n, steps + 1, 2))
    links = np.zeros((n, steps + 1, len(task.spec.links), 3))

    def read(t: int) -> None:
        xy[:, t] = task.q_layout.get(task.q, L.ROOT_POSITION)
        links[:, t] = np.stack([s.link_poses() for s in task.sims])

    def turn() -> None:
        for i, g in enumerate(switch):
            easing.reset(i, g, task.heading()[i])

    def on_step(t: int, result: tuple) -> None:
        if np.any(result[2]):
            raise RuntimeError(f"{policy_path}: the teacher's simulation diverged in the evaluation")
        read(t + 1)
        if t + 1 == switch_step:
            turn()

    read(0)
    if switch_step == 0:
        turn()
    teacher.drive(task, easing, steps=steps, on_step=on_step)
    return Tracks.of(Body.from_spec(task.spec), xy, links)


# -- the student in the runtime -------------------------------------------------------------------------
def _request(ctrl: Any, speed: Optional[float]) -> float:
    """The speed to ask of a runtime controller: ``speed``, else its nominal speed (0.3 m/s if none)."""
    return float(speed) if speed is not None else float(ctrl.info["nominal_speed"]) or 0.3


def controller_speed_range(model_path: str) -> Optional[tuple]:
    """(low, high) m/s of a controller file's ``swimkit.speed_range``; None without a speed input."""
    ctrl = Controller.load(model_path)
    try:
        lo, hi = (float(v) for v in ctrl.metadata(META_SPEED_RANGE).split(","))
    except KeyError:
        return None
    finally:
        ctrl.close()
    return lo, hi


def controller_paths(model_path: str, goals: List[np.ndarray], seconds: float, projection: bool = True,
                     switch: Optional[List[np.ndarray]] = None, switch_at: float = 0.0,
                     speed: Optional[float] = None, state: Optional[np.ndarray] = None) -> Tracks:
    """The controller's runs in the runtime at heading 0 (``Tracks``, len(goals) runs), from the state the
    runtime gives a new swimmer (its feasible domain's mean state, zero memory): what a game gets; or
    from ``state`` (the contract's body state). ``speed``: the requested speed (default the controller's
    nominal speed)."""
    ctrl = Controller.load(model_path)
    rate = float(ctrl.info["control_rate_hz"])
    speed = _request(ctrl, speed)
    steps = int(round(seconds * rate))
    body = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4])
    root, links = [], []
    for k, g in enumerate(goals):
        def command(world: Any, sw: int, t: int, k: int = k, g: np.ndarray = g) -> None:
            if t == 0:
                world.set_direction(sw, float(g[0]), float(g[1]), speed)
            if switch is not None and t == int(round(switch_at * rate)):
                world.set_direction(sw, float(switch[k][0]), float(switch[k][1]), speed)
        rec, _ = solo_run(ctrl, steps, command, projection=projection, state=state)
        root.append(rec.root[:, 0, :2])
        links.append(rec.links[:, 0])
    ctrl.close()
    return Tracks.of(body, np.stack(root), np.stack(links))


def long_rollout(model_path: str, frames: int, projection: bool, seed: int = 0,
                 speed: Optional[float] = None) -> Dict[str, Any]:
    """``frames`` runtime frames with a new random goal direction every 3-8 s: bounded, finite, swimming?"""
    ctrl = Controller.load(model_path)
    rate = float(ctrl.info["control_rate_hz"])
    speed = _request(ctrl, speed)
    rng = np.random.default_rng(seed)
    change = {"next": 0}

    def command(world: Any, sw: int, t: int) -> None:
        if t == change["next"]:
            world.set_direction(sw, *_unit(rng.uniform(-math.pi, math.pi)), speed)
            change["next"] = t + int(rng.uniform(3, 8) * rate)

    rec, stats = solo_run(ctrl, frames, command, projection=projection)
    ctrl.close()
    after = rec.states[1:, 0]
    xy = rec.root[:, 0, :2].astype(np.float64)
    step = np.linalg.norm(np.diff(xy, axis=0), axis=1) * rate
    return {"frames": frames, "projection": projection,
            "nonfinite_frames": int((~np.isfinite(after)).any(1).sum()), "max_abs_state": float(np.nanmax(np.abs(after), initial=0.0)),
            "mean_speed": float(step.mean()), "bound_resets": int(stats["bound_resets"]),
            "nonfinite_resets": int(stats["nonfinite_resets"]),
            "projected_fraction": float(stats["projected_states"]) / frames}


# Below this joint_beat a shipped controller glides instead of swimming (a goldfish MM candidate read
# 0.079 with its tail still; shipped ones read 0.13-0.80): the shipped-controller tests' threshold.
JOINT_BEAT_MIN_RAD = 0.1
JOINT_BEAT_FACTORS = (0.5, 1.0, 1.25)  # of the nominal pace: where a shipped MM must beat


def joint_beat(model_path: str, speed: Optional[float] = None, seconds: float = 10.0) -> float:
    """Largest standard deviation of one joint angle (rad) over the second half of ``seconds`` straight
    ahead from the runtime's start state: near zero when the controller glides instead of swimming."""
    ctrl = Controller.load(model_path)
    rate = float(ctrl.info["control_rate_hz"])
    pace = _request(ctrl, speed)
    steps = int(round(seconds * rate))
    rec, _ = solo_run(ctrl, steps, lambda world, sw, t: world.set_direction(sw, 1.0, 0.0, pace) if t == 0 else None)
    ctrl.close()
    return float(rec.joints[1:, 0][steps // 2:].std(axis=0).max())


def convergence_ok(student: List[Dict[str, Any]], teacher: List[Dict[str, Any]]) -> List[bool]:
    """Per direction: the student converged, within 1.2x of the teacher's time (any time when the
    teacher never converged)."""
    return [s["converge_s"] is not None and (t["converge_s"] is None or s["converge_s"] <= 1.2 * t["converge_s"])
            for s, t in zip(student, teacher)]


# -- everything -----------------------------------------------------------------------------------------
def evaluate(model_path: str, policy_path: str, directions: int = 16, seconds: float = 10.0, grid: int = 80,
             long_frames: int = 10_000, threads: int = 2, dt: float = 1.0 / 30.0):
    """(rows, tracks): the JSON-able rows (module docstring) and both controllers' runs at the cruise
    request (``Tracks``)."""
    angles = [2 * math.pi * k / directions for k in range(directions)]
    goals = [_unit(a) for a in angles]
    rows: List[Dict[str, Any]] = []
    speeds = eval_speeds(controller_speed_range(model_path))
    cruise = speeds[len(speeds) // 2][1]   # None: a controller without a speed input, at its own speed
    reached: Dict[str, Dict[str, Any]] = {}
    for speed_name, v in speeds:
        here = {"gait_policy": policy_paths(policy_path, goals, seconds, grid, threads=threads, speed=v),
                "direct_distillation": controller_paths(model_path, goals, seconds, speed=v)}
        head = {} if v is None else {"speed_name": speed_name, "desired_speed_m_s": v}
        metrics: Dict[str, List[Dict[str, float]]] = {}
        for name, xy in here.items():
            metrics[name] = xy.metrics(goals, dt)
            rows += [{"row": "direction", "controller": name, **head, "direction_deg": round(math.degrees(a), 2), **m}
                     for a, m in zip(angles, metrics[name])]
        if v is not None:
            reached[speed_name] = {"desired_m_s": v}
            for name, ms in metrics.items():
                mean = float(np.mean([m["speed_mean"] for m in ms]))
                rows.append({"row": "speed", "controller": name, **head, "speed_mean": mean,
                             "speed_toward_goal": float(np.mean([m["speed_toward_goal"] for m in ms])),
                             "speed_error": abs(mean - v) / v})
                reached[speed_name][name] = mean
        if v == cruise:
            paths, per = here, metrics
    # the response to a 90° change of command after 5 s toward 0°
    turn = {}
    for name, fn in (("gait_policy", lambda: policy_paths(policy_path, [goals[0]], 10.0, grid, switch=[_unit(math.pi / 2)],
                                                          switch_at=5.0, threads=threads, speed=cruise)),
                     ("direct_distillation", lambda: controller_paths(model_path, [goals[0]], 10.0, switch=[_unit(math.pi / 2)],
                                                                      switch_at=5.0, speed=cruise))):
        m = fn().after(int(round(5.0 / dt))).metrics([_unit(math.pi / 2)], dt)[0]
        turn[name] = m
        rows.append({"row": "turn90", "controller": name, "response_s": m["converge_s"],
                     "final_heading_error_deg": m["final_heading_error_deg"], "speed_mean_after": m["speed_mean"]})
    longs = [long_rollout(model_path, long_frames, proj, speed=cruise) for proj in (True, False)] if long_frames else []
    rows += [{"row": "long", "controller": "direct_distillation", **r} for r in longs]
    teacher, student = per["gait_policy"], per["direct_distillation"]
    speed_ok = [abs(s["speed_mean"] - t["speed_mean"]) <= 0.1 * t["speed_mean"] for s, t in zip(student, teacher)]
    conv_ok = convergence_ok(student, teacher)
    head_ok = [s["final_heading_error_deg"] < CONVERGED_DEG for s in student]
    policy_speed = float(np.mean([t["speed_mean"] for t in teacher]))
    summary = {"row": "summary", "directions": directions, "converge_measured_on": CONVERGE_ON,
               "speed_within_10pct": int(sum(speed_ok)), "converge_within_1p2x": int(sum(conv_ok)),
               "heading_error_below_15deg": int(sum(head_ok)),
               "policy_speed_mean": policy_speed,
               "dd_speed_mean": float(np.mean([s["speed_mean"] for s in student])),
               "policy_converge_s_median": median_time([t["converge_s"] for t in teacher]),
               "dd_converge_s_median": median_time([s["converge_s"] for s in student]),
               "turn90_response_s": {k: v["converge_s"] for k, v in turn.items()}}
    if cruise is not None:
        summary["desired_speed_m_s"] = cruise
        summary["speed_reached_m_s"] = reached
    if longs:
        summary["long_projection_ok"] = bool(longs[0]["nonfinite_frames"] == 0 and longs[0]["max_abs_state"] < 1e3
                                             and longs[0]["mean_speed"] >= 0.5 * policy_speed)
        summary["long_projection_speed_ratio"] = longs[0]["mean_speed"] / max(policy_speed, 1e-9)
        summary["long_no_projection_speed_ratio"] = longs[1]["mean_speed"] / max(policy_speed, 1e-9)
    rows.append(summary)
    return rows, paths


def figure(rows: List[Dict[str, Any]], tracks: Dict[str, Tracks], png: str, title: str = "") -> None:
    """Fig 4.1-style: the body centres' paths toward every direction for teacher and student, speed and
    convergence per direction."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 4, figsize=(17, 4.4))
    cmap = plt.get_cmap("hsv")
    paths = {name: t.centre for name, t in tracks.items()}
    span = max(float(np.abs(p - p[:, :1]).max()) for p in paths.values()) * 1.1
    for ax, (name, xy) in zip(axes[:2], paths.items()):
        for k, p in enumerate(xy):
            ax.plot(p[:, 0] - p[0, 0], p[:, 1] - p[0, 1], color=cmap(k / len(xy)), lw=1.3)
        ax.set_aspect("equal")
        ax.set_xlim(-span, span)
        ax.set_ylim(-span, span)
        ax.set_title(name.replace("_", " "), fontsize=10)
        ax.set_xlabel("x (m)")
    want = next(r for r in rows if r["row"] == "summary").get("desired_speed_m_s")  # the cruise request
    dirs = [r for r in rows if r["row"] == "direction" and r.get("desired_speed_m_s") == want]
    for name, mark in (("gait_policy", "o-"), ("direct_distillation", "s-")):
        d = [r for r in dirs if r["controller"] == name]
        a = [r["direction_deg"] for r in d]
        axes[2].plot(a, [r["speed_mean"] for r in d], mark, label=name.replace("_", " "), ms=4)
        axes[3].plot(a, [12.0 if r["converge_s"] is None else min(r["converge_s"], 12.0) for r in d], mark, label=name.replace("_", " "), ms=4)
    axes[2].set_xlabel("goal direction (°)")
    axes[2].set_ylabel("speed after convergence (m/s)")
    axes[3].set_xlabel("goal direction (°)")
    axes[3].set_ylabel("time to converge (s; 12 = never)")
    for ax in axes[2:]:
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
