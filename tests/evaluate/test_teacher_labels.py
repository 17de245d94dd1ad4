"""The teacher in the fluid as the closed-loop expert (swimkit.closed_loop.teacher_labels), in miniature:
windows from recorded states in a 24² fluid, the gait clock set to the body's beat, and one DAgger
iteration that trains on them. Whether such labels make a better controller is measured by
``swimkit closed-loop-dd --teacher-every-s`` and the evaluation stage (docs/distillation.md), not here."""
import dataclasses
import json

import numpy as np
import pytest

from swimkit import layouts as L
from swimkit.closed_loop.dagger import ClosedLoopConfig, slow_steps, teacher_starts, train
from swimkit.closed_loop.teacher_labels import set_clock_to_beat, teacher_windows
from swimkit.dataset import schema as DS
from swimkit.distil.direct import control_layout, dataset_controls
from swimkit.evaluate.rollout import Record
from swimkit.evaluate.scenes import STRAIGHT_FACTORS, Command, Scene
from swimkit.gait.teacher import Teacher

from evaluate_helpers import TEACHER


def test_the_teacher_goes_on_from_recorded_states_and_its_goal_stays_put_in_the_world(tiny):
    tmp, _ = tiny
    ds = DS.load_dataset(tmp / "ds")
    teacher = Teacher.load(TEACHER)
    x, u = ds.frames[DS.STATE], dataset_controls(ds)
    chain = ds.chains()[0]
    starts = chain[[10, 30]]
    states, controls, poses = teacher_windows(teacher, x[starts], u[starts], 12, grid=24, threads=1)
    assert states.shape == (2, 13, x.shape[1]) and controls.shape == (2, 13, u.shape[1])
    # memory-bounded: in chunks of one, each start's window is the one it gets alone (a batch of two differs
    # from it by float rounding in the policy, which the servos amplify to ~1e-2 within a few steps)
    chunked = teacher_windows(teacher, x[starts], u[starts], 12, grid=24, threads=1, chunk=1)
    for k in range(2):
        alone = teacher_windows(teacher, x[starts[k:k + 1]], u[starts[k:k + 1]], 12, grid=24, threads=1)
        for a, b in zip(chunked, alone):
            np.testing.assert_array_equal(a[k:k + 1], b)
    np.testing.assert_allclose(states[:, 0], x[starts], atol=1e-6)
    assert np.all(np.isfinite(states))
    BS, CL = L.body_state_layout(5), control_layout(ds.speed_range is not None)
    # the joints keep moving (a teacher restarted from a swimming state swims on)
    assert np.ptp(BS.get(states, L.JOINT_ANGLES), axis=1).max() > 0.05
    # the goal is fixed in the world: each step's root-frame goal turned back by the heading the root
    # velocities integrate to is the start's goal
    w = BS.get(states, L.ROOT_ANGULAR_VELOCITY)[:, 1:, 0]
    heading = np.cumsum(w, axis=1) * ds.manifest["control_dt"]
    np.testing.assert_allclose(poses[:, 1:, 2], heading, atol=1e-4)   # the poses are the start frame's
    np.testing.assert_allclose(poses[:, 0], 0.0)
    local = CL.get(controls[:, 1:], L.TARGET_DIRECTION)
    c, s = np.cos(heading), np.sin(heading)
    world = np.stack([c * local[..., 0] - s * local[..., 1], s * local[..., 0] + c * local[..., 1]], -1)
    goal = CL.get(u[starts], L.TARGET_DIRECTION)
    goal = goal / np.linalg.norm(goal, axis=1, keepdims=True)
    np.testing.assert_allclose(world, np.broadcast_to(goal[:, None], world.shape), atol=1e-4)
    if ds.speed_range is not None:   # the desired speed is the start's, every step
        np.testing.assert_allclose(CL.get(controls, L.DESIRED_SPEED), CL.get(u[starts], L.DESIRED_SPEED)[:, None], atol=1e-6)
    with pytest.raises(ValueError, match="numbers"):
        teacher_windows(teacher, x[starts][:, :-1], u[starts], 4, grid=24, threads=1)


def test_the_clock_is_set_where_the_last_joint_beats():
    teacher = Teacher.load(TEACHER)
    task = teacher.make_task(3, grid=24, threads=1)
    if not task.task.clock_hz > 0:
        pytest.skip("the shipped five_link teacher observes no gait clock")
    mid = 0.5 * (task.lower + task.upper)
    for i, (angle, rate) in enumerate(((0.3, 0.0), (0.0, -1.0), (-0.2, 0.7))):
        angles = mid.copy()
        angles[-1] += angle
        vel = np.zeros(task.v_layout.total)
        task.v_layout.set(vel, L.JOINT_VELOCITIES, np.r_[np.zeros(len(mid) - 1), rate])
        task.reset_one(i, {"heading": 0.0, "joint_angles": angles, "velocity": vel, "target_direction": (1.0, 0.0)})
    assert np.all(np.abs(task.beat_locking()) < 0.99)  # the reset's clock is at 0, not at the beat
    set_clock_to_beat(task)
    # phase counted in whole steps without speed control: within half a step's rotation
    np.testing.assert_allclose(task.beat_locking(), 1.0, atol=0.05)


def test_an_iteration_with_the_teacher_trains_on_its_windows_and_resumes_them(tiny):
    tmp, _ = tiny
    cfg = ClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "clt"), iterations=1, steps=3, runs=1, seconds=6.0,
                           startups=0, teacher_every_s=2.0)
    train(cfg, progress=False)
    rows = [json.loads(r) for r in (tmp / "clt" / "iterations.jsonl").read_text().splitlines()]
    straight = len(STRAIGHT_FACTORS) if DS.load_dataset(tmp / "ds").speed_range is not None else 1
    runs = straight + cfg.runs
    starts = teacher_starts(180, 4, 60)                       # 6 s at 30 Hz, the base run's warm-up 4
    assert rows[0]["teacher_windows"] == runs * len(starts) and rows[0]["teacher_loss"] > 0
    assert "teacher_windows" not in rows[-1] and rows[-1]["final"]   # the final rollout is measured only
    more = train(dataclasses.replace(cfg, iterations=2), resume=True, progress=False)
    rows = [json.loads(r) for r in (tmp / "clt" / "iterations.jsonl").read_text().splitlines()]
    assert more["iterations"] == 2 and rows[1]["teacher_windows"] == 2 * rows[0]["teacher_windows"]   # aggregated
    with pytest.raises(ValueError, match="--teacher-every-s"):
        train(dataclasses.replace(cfg, out=str(tmp / "bad"), teacher_every_s=-1.0), progress=False)
    with pytest.raises(ValueError, match="--teacher-slow-every-s: needs --teacher-every-s"):
        train(dataclasses.replace(cfg, out=str(tmp / "bad"), teacher_every_s=0.0, teacher_slow_every_s=0.5),
              progress=False)


def test_slow_requests_get_denser_teacher_starts():
    slow = np.zeros(31, bool)
    slow[12:22] = True                                        # the run asks less than the pace at steps 12-21
    assert list(teacher_starts(30, 4, 10)) == [4, 14, 24]
    assert list(teacher_starts(30, 4, 10, slow, 3)) == [4, 13, 14, 16, 19, 24]
    assert list(teacher_starts(30, 4, 10, slow, 0)) == [4, 14, 24]      # 0: no denser starts
    scene = Scene("speeds", 0.1, runs=((Command(0.0, "direction", (1.0, 0.0, 0.1)), Command(0.05, "direction", (0.0, 1.0, 0.3))),
                                       (Command(0.0, "direction", (0.0, -2.0, 0.2)),)))
    rec = Record(1.0 / 30.0, np.zeros((4, 2, 3)), np.zeros((4, 2, 1, 3)), np.zeros((4, 2, 4)), np.zeros((4, 2, 4)),
                 np.zeros((4, 2), bool), np.full(2, 3), np.zeros((4, 2, 13)))
    np.testing.assert_array_equal(slow_steps(scene, rec, 0.2), [[True, False]] * 2 + [[False, False]] * 2)
