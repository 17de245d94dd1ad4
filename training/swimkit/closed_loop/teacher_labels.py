"""The teacher in the fluid as the expert of closed-loop training: how the gait policy goes on from a
state a controller visited.

Takes the gait policy a dataset was made with (``swimkit.gait.teacher.Teacher``), states a controller
visited in the runtime (the contract's body state, ``layouts.body_state_layout``: all in the root frame)
and the control it was given there (the direct-distillation control layout: goal direction in the root
frame, desired speed); hands on, per start state, the teacher's next ``steps`` states in the fluid under
that command, recorded as the dataset records frames (``swimkit.dataset.generate``: the body state from
the observation, the root's velocity the step's pose difference, ``schema.root_step_velocity``).

A start is set up as the dataset's chained episodes start, from a body state and the fluid at rest:
- the body at the origin, heading 0 (the state is in the root frame and the fluid is isotropic), its
  joint angles and rates and the root's velocity as the state has them;
- the last action the joints' current angles (``SwimTask.reset_one``'s rule: the controller does not
  carry the teacher's actions);
- the gait clock (a policy that observes one) at the phase where the last joint's oscillation is, the
  phase ``SwimTask.beat_locking`` pays most for, so the policy is not asked to restart its beat;
- the goal the control's direction (world = root frame at the start), eased in as the policy trained;
  the desired speed the control's, clipped to the teacher's range.
A stroke-generator policy's generator phases are not in the body state: such teachers are refused.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.distil.direct import control_layout
from swimkit.evaluate.rollout import teacher_speed
from swimkit.gait.teacher import Teacher, TeacherError

# Fluids simulated at once: a closed-loop iteration with denser starts at slow requests asked for 3,685
# at once, and its process held 13 GB (two such runs did not fit the 24 GB machine).
CHUNK = 1024


def teacher_windows(teacher: Teacher, starts: np.ndarray, controls: np.ndarray, steps: int, grid: int = 80,
                    threads: int = 2, hydro: str = "cfd", last_actions: Optional[np.ndarray] = None,
                    clock: bool = True, chunk: int = CHUNK) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(states (N, steps + 1, S), controls (N, steps + 1, C), poses (N, steps + 1, 3)): the teacher's
    states from each start state ``starts`` (N, S) under the control ``controls`` (N, C), its goal held
    fixed in the world (module docstring), that control as each state's root frame sees it, and the
    root's x, y, heading in the start's frame; row 0 is the start as given. At most ``chunk`` fluids
    are simulated at once.
    ``last_actions`` (N, joints) replaces the joints' angles as the last action, ``clock=False`` leaves
    the gait clock at 0 (both for measurements of the set-up: ``studies/distil/teacher_restart.py``)."""
    starts = np.asarray(starts, np.float64)
    n = len(starts)
    if n == 0:
        raise ValueError("teacher_windows: no start states")
    if steps < 1:
        raise ValueError(f"teacher_windows: steps must be at least 1, got {steps}")
    if chunk < 1:
        raise ValueError(f"teacher_windows: chunk must be at least 1, got {chunk}")
    if n > chunk:
        parts = [teacher_windows(teacher, starts[a:a + chunk], np.asarray(controls)[a:a + chunk], steps, grid, threads,
                                 hydro, None if last_actions is None else last_actions[a:a + chunk], clock, chunk)
                 for a in range(0, n, chunk)]
        return tuple(np.concatenate([p[k] for p in parts]) for k in range(3))  # type: ignore[return-value]
    task = teacher.make_task(n, grid=grid, hydro=hydro, threads=threads)
    if task.generator is not None:
        raise TeacherError(f"{teacher.source}: a stroke-generator teacher's generator phases are not in the "
                           "body state; it cannot be restarted from a visited state")
    BS, O = L.body_state_layout(task.spec), task.obs_layout
    if starts.shape[1] != BS.total:
        raise ValueError(f"teacher_windows: start states of {BS.total} numbers for {task.spec.name}, got {starts.shape[1]}")
    cl = control_layout(teacher.speed_range is not None)
    easing = teacher.make_easing(n)
    goals = place(task, easing, teacher, starts, np.asarray(controls, np.float64), cl, last_actions)
    if clock:
        set_clock_to_beat(task)
    dt = task.control_dt
    out = np.zeros((n, steps + 1, BS.total))
    out[:, 0] = starts
    ctrl = np.repeat(np.asarray(controls, np.float64)[:, None], steps + 1, axis=1)
    poses = np.zeros((n, steps + 1, 3))
    prev = np.zeros((n, 3))

    def on_action(t: int, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        nonlocal prev
        prev = pose_of(task)
        return action

    def on_step(t: int, result: tuple) -> bool:
        if np.any(result[2]):
            raise RuntimeError(f"{teacher.source}: the simulation diverged {t + 1} steps from a visited state")
        now = pose_of(task)
        state = BS.pack({name: O.get(task.observe(), name) for name in BS.names})
        v = DS.root_step_velocity(prev, now, dt)
        BS.set(state, L.ROOT_LINEAR_VELOCITY, v[:, :2])
        BS.set(state, L.ROOT_ANGULAR_VELOCITY, v[:, 2:])
        out[:, t + 1] = state
        poses[:, t + 1] = now
        cl.set(ctrl[:, t + 1], L.TARGET_DIRECTION, rotate(-now[:, 2], goals))
        return False

    teacher.drive(task, easing, steps=steps, on_action=on_action, on_step=on_step)
    return out, ctrl, poses


def rotate(angle: np.ndarray, v: np.ndarray) -> np.ndarray:
    """2-vectors ``v`` (N, 2) turned by ``angle`` (N,)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], axis=1)


def pose_of(task) -> np.ndarray:
    """(N, 3) every simulation's root x, y, heading."""
    return np.concatenate([task.q_layout.get(task.q, L.ROOT_POSITION), task.heading()[:, None]], axis=1)


def place(task, easing, teacher: Teacher, states: np.ndarray, controls: np.ndarray, cl: L.Layout,
          last_actions: Optional[np.ndarray] = None) -> np.ndarray:
    """Put every simulation's body in the body state ``states`` (N, S) at the origin, heading 0, the fluid
    at rest, and ask it the control ``controls`` (N, C, root frame = world now) with its goal eased in;
    the last action ``last_actions`` or the joints' angles. Returns the goals (N, 2)."""
    BS, Q, V = L.body_state_layout(task.spec), task.q_layout, task.v_layout
    local = cl.get(controls, L.TARGET_DIRECTION)
    goals = local / np.maximum(np.linalg.norm(local, axis=1, keepdims=True), 1e-12)
    span = np.maximum(task.upper - task.lower, 1e-12)
    for i, s in enumerate(states):
        q, v = np.zeros(Q.total), np.zeros(V.total)
        angles = np.clip(BS.get(s, L.JOINT_ANGLES), task.lower, task.upper)
        Q.set(q, L.ROOT_ROTATION, (1.0, 0.0))
        Q.set(q, L.JOINT_ANGLES, angles)
        for name in (L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY, L.JOINT_VELOCITIES):
            V.set(v, name, BS.get(s, name))
        last = (angles - task.lower) / span if last_actions is None else last_actions[i]
        speed = {}
        if teacher.speed_range is not None:
            speed = {"desired_speed": teacher_speed(teacher, float(cl.get(controls[i], L.DESIRED_SPEED)[0]))}
        task.reset_one(i, {"body_state": {"q": q, "v": v, "last_action": np.asarray(last, float)},
                           "target_direction": tuple(goals[i]), "reset_fluid": True, **speed})
        easing.reset(i, goals[i], 0.0)
    return goals


def set_clock_to_beat(task) -> None:
    """Put every simulation's gait clock (``task.task.clock_hz`` > 0) at the phase of its last joint's
    oscillation (``SwimTask.beat_locking``'s: the angle from mid-range and the rate over the clock's rate
    as the oscillator's two coordinates); a policy without a clock is left as it is."""
    if not task.task.clock_hz > 0:
        return
    x = task.joint_angles()[:, -1] - 0.5 * (task.lower[-1] + task.upper[-1])
    y = task.v_layout.get(task.v, L.JOINT_VELOCITIES)[:, -1] / task.clock_rate()
    phase = np.mod(np.arctan2(x, y), 2.0 * np.pi)
    if task.speed_control:
        task.clock_phase[:] = phase
    else:   # the phase is clock_hz's, counted in whole steps
        per_step = 2.0 * np.pi * task.task.clock_hz * task.control_dt
        task.steps[:] = np.round(phase / per_step).astype(task.steps.dtype)
