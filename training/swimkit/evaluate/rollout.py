"""Scenes rolled out, one loop per side: the controller in the runtime, the teacher in the fluid.

Takes a ``Scene`` (``swimkit.evaluate.scenes``) and a controller (``swimkit.runtime.Controller``) or a
teacher (``swimkit.gait.teacher.Teacher``); hands on a ``Record``: per control step and per swimmer
(a scene's side-by-side runs, or a school's members) the root pose, the link frames, the joint angles and
velocities, and whether the runtime's feasible-domain projection changed the state. Both sides record
the same arrays, so every metric (``swimkit.evaluate.body``) reads them the same way.

    runtime_rollout   the runtime's loop: a World, its swimmers, commands at their times
    solo_run          one swimmer alone in a world through that loop (the root-path evaluations use it)
    controller_scene  a solo scene in the runtime, every run side by side in one world (solo swimmers
                      without avoidance do not interact)
    teacher_scene     the same scene in the fluid through ``Teacher.drive`` (runs as one C++ batch)
    school_scene      a school scene (``swimkit.runtime.render.build``: the demo's, or another layout)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from swimkit import layouts as L
from swimkit.gait.drivers import rest_start
from swimkit.gait.teacher import Teacher
from swimkit.runtime import Controller, World
from swimkit.runtime.render import SchoolLayout, SchoolSteering, build as build_school

from .scenes import Command, Scene, path_direction


@dataclass
class Record:
    """One scene's rollout: arrays over steps 0..T (step 0 is the start) and swimmers 0..M-1."""
    dt: float
    root: np.ndarray              # (T+1, M, 3) x, y, heading
    links: np.ndarray             # (T+1, M, links, 3) link frames x, y, angle (origin: the joint pivot)
    joints: np.ndarray            # (T+1, M, n) joint angles
    joint_velocities: np.ndarray  # (T+1, M, n)
    projected: np.ndarray         # (T+1, M) the feasible-domain projection changed the state (runtime)
    end: np.ndarray               # (M,) the last step measured: a finished path ends its run there
    states: Optional[np.ndarray] = None   # (T+1, M, state) the runtime's whole body state (contract layout)

    @property
    def steps(self) -> int:
        return self.root.shape[0] - 1

    @property
    def members(self) -> int:
        return self.root.shape[1]


class _Log:
    """Rows of a Record being filled, one per step."""

    def __init__(self) -> None:
        self.rows: dict[str, list] = {}

    def add(self, **arrays: np.ndarray) -> None:
        for k, v in arrays.items():
            self.rows.setdefault(k, []).append(np.asarray(v))

    def record(self, dt: float, end: Optional[np.ndarray] = None) -> Record:
        a = {k: np.stack(v) for k, v in self.rows.items()}
        m = a["root"].shape[1]
        return Record(dt=dt, end=np.full(m, a["root"].shape[0] - 1) if end is None else end, **a)


# -- the runtime ----------------------------------------------------------------------------------------
def runtime_rollout(world: World, ids: Sequence[int], joints: int, rate_hz: float, steps: int,
                    on_tick: Optional[Callable[[int], None]] = None,
                    stop: Optional[Callable[[int], bool]] = None) -> Record:
    """The runtime's one rollout loop: ``steps`` control steps of ``world`` at ``rate_hz``, recording the
    swimmers ``ids`` (each a controller of ``joints`` joints); ``on_tick(t)`` gives commands before step t;
    ``stop(t)`` true after step t ends the run there (the record holds steps 0..t)."""
    S = L.body_state_layout(joints)
    log = _Log()
    finished = np.full(len(ids), steps)

    def read(t: int) -> None:
        states = np.stack([world.state(i) for i in ids])
        flags = [world.status(i)["flags"] for i in ids]
        for k, f in enumerate(flags):
            if "path_finished" in f and finished[k] == steps:
                finished[k] = t
        log.add(root=np.stack([world.root(i) for i in ids]), links=np.stack([world.links(i) for i in ids]),
                joints=S.get(states, L.JOINT_ANGLES), joint_velocities=S.get(states, L.JOINT_VELOCITIES),
                projected=np.array([t > 0 and "projected" in f for f in flags]), states=states)

    read(0)
    for t in range(steps):
        if on_tick is not None:
            on_tick(t)
        world.step(1.0 / rate_hz)
        read(t + 1)
        if stop is not None and stop(t + 1):
            finished = np.minimum(finished, t + 1)
            break
    return log.record(1.0 / rate_hz, finished)


def solo_run(ctrl: Controller, steps: int, command: Callable[[World, int, int], None], projection: bool = True,
             state: Optional[Sequence[float]] = None) -> tuple[Record, dict]:
    """One swimmer alone in a world, from the origin at heading 0 (from ``state``, else the state the
    runtime gives a new swimmer): ``runtime_rollout`` with ``command(world, swimmer, t)`` before step t;
    returns the record and the world's stats at the end."""
    world = World(projection=projection)
    try:
        sw = world.add_swimmer(ctrl, 0.0, 0.0, 0.0, state=state)
        rec = runtime_rollout(world, [sw], int(ctrl.info["joint_count"]), float(ctrl.info["control_rate_hz"]), steps,
                              lambda t: command(world, sw, t))
        return rec, world.stats()
    finally:
        world.close()


def _runtime_command(world: World, swimmer: int, c: Command) -> None:
    if c.kind == "direction":
        world.set_direction(swimmer, *c.args)
    elif c.kind == "path":
        world.set_path(swimmer, c.args[0], c.args[1])
    else:
        raise ValueError(f"unknown command kind {c.kind!r}")


def _due(commands: Sequence[Command], t: int, dt: float) -> list[Command]:
    """The commands that start at step t."""
    return [c for c in commands if int(round(c.time_s / dt)) == t]


def controller_scene(ctrl: Controller, scene: Scene, projection: bool = True) -> Record:
    """A solo scene in the runtime: every run from the origin at heading 0, from the state the runtime
    gives a new swimmer (its feasible domain's mean), side by side in one world."""
    rate = float(ctrl.info["control_rate_hz"])
    world = World(projection=projection)
    runs = scene.run_commands()
    ids = [world.add_swimmer(ctrl, 0.0, 0.0, 0.0) for _ in runs]

    def tick(t: int) -> None:
        for sw, commands in zip(ids, runs):
            for c in _due(commands, t, 1.0 / rate):
                _runtime_command(world, sw, c)

    try:
        return runtime_rollout(world, ids, int(ctrl.info["joint_count"]), rate, scene.steps(1.0 / rate), tick)
    finally:
        world.close()


def school_scene(model: str, seconds: float, members: int, seed: int = 3, layout: Optional[SchoolLayout] = None,
                 stop: Optional[Callable[[World, int], bool]] = None,
                 steering: SchoolSteering = SchoolSteering()) -> tuple[Record, dict]:
    """A school scene in the runtime (``layout``; the demo's by default), steered as ``steering`` says, with
    its scale (``build``) and what contact resolution moved (``World.contact_stats``); ``stop(world, t)``
    true after step t ends the run early."""
    ctrl, world, ids, k = build_school(model, members, seed=seed, steering=steering,
                                       **({} if layout is None else {"layout": layout}))
    rate = float(ctrl.info["control_rate_hz"])
    try:
        rec = runtime_rollout(world, ids, int(ctrl.info["joint_count"]), rate, int(round(seconds * rate)),
                              stop=None if stop is None else (lambda t: stop(world, t)))
        resolution = world.contact_stats()
    finally:
        world.close()
        ctrl.close()
    return rec, {"scale": k, "resolution": resolution}


# -- the fluid ------------------------------------------------------------------------------------------
def teacher_speed(teacher: Teacher, speed: float) -> Optional[float]:
    """The desired speed to give a teacher asked for ``speed``: clipped to its trained range; None when
    it takes no speed."""
    sr = teacher.speed_range
    return None if sr is None else float(np.clip(speed, sr[0], sr[1]))


def teacher_scene(teacher: Teacher, scene: Scene, grid: int = 80, threads: int = 2) -> Record:
    """A solo scene in the fluid: every run from the origin at heading 0 from rest (joints mid-range,
    still: ``rest_start``), the fluid at rest; direction commands ease in as in training; a path is
    steered toward its look-ahead point (``path_direction``) every step."""
    runs = scene.run_commands()
    n = len(runs)
    task = teacher.make_task(n, grid=grid, threads=threads)
    easing = teacher.make_easing(n)
    dt = task.control_dt
    steps = scene.steps(dt)
    for i in range(n):
        task.reset_one(i, {"heading": 0.0, **rest_start(task.spec), "target_direction": (1.0, 0.0), "reset_fluid": True,
                           **({} if teacher.speed_range is None else {"desired_speed": float(np.mean(teacher.speed_range))})})
        easing.reset(i, np.array([1.0, 0.0]), 0.0)
    path: list[Optional[tuple[np.ndarray, int]]] = [None] * n
    finished = np.full(n, steps)
    log = _Log()

    def command(t: int) -> None:
        """Commands due at step t, and the path steering."""
        heading = task.heading()
        xy = task.q_layout.get(task.q, L.ROOT_POSITION)
        for i, commands in enumerate(runs):
            for c in _due(commands, t, dt):
                if c.kind == "direction":
                    easing.reset(i, np.array(c.args[:2], float), float(heading[i]))
                    speed = c.args[2]
                elif c.kind == "path":
                    path[i] = (np.asarray(c.args[0], float), 0)
                    speed = c.args[1]
                else:
                    raise ValueError(f"unknown command kind {c.kind!r}")
                if (v := teacher_speed(teacher, speed)) is not None:
                    task.desired_speed[i] = v
            if path[i] is not None:
                points, cursor = path[i]
                direction, cursor = path_direction(points, cursor, xy[i])
                path[i] = (points, cursor)
                easing.goal[i] = direction
                if cursor == len(points) - 1 and np.linalg.norm(points[-1] - xy[i]) < 0.25 and finished[i] == steps:
                    finished[i] = t

    def read() -> None:
        pose = np.concatenate([task.q_layout.get(task.q, L.ROOT_POSITION), task.heading()[:, None]], axis=1)
        log.add(root=pose, links=np.stack([s.link_poses() for s in task.sims]), joints=task.joint_angles().copy(),
                joint_velocities=task.v_layout.get(task.v, L.JOINT_VELOCITIES).copy(), projected=np.zeros(n, bool))

    def on_step(t: int, result: tuple) -> bool:
        if np.any(result[2]):
            raise RuntimeError(f"{teacher.source}: the simulation diverged in the {scene.name} scene at step {t}")
        read()
        if t + 1 < steps:
            command(t + 1)
        return False

    read()
    command(0)
    teacher.drive(task, easing, steps=steps, on_step=on_step)
    return log.record(dt, finished)

