"""The desired trajectory the runtime builds for a motion-matching controller from set_direction,
set_goal and set_path, read back through a probe controller whose future_trajectory output is its
desired_trajectory input (and which keeps the body still, so every tick sees the same pose)."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from swimkit import layouts as L
from swimkit.export import contract as C
from swimkit.export.reference_models import FUTURE_TIMES, PAST_TIMES, reference_geometry
from swimkit.export.writer import export_controller


class Echo(torch.nn.Module):
    """next_state = state; future_trajectory = the desired trajectory."""

    def __init__(self, control: L.Layout):
        super().__init__()
        self.control = control

    def forward(self, state, control):
        return state * 1.0, self.control.get(control, L.DESIRED_TRAJECTORY) * 1.0


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    joints = 4
    state = L.controller_state_layout(L.KIND_MOTION_MATCHING, joints)
    control = L.controller_control_layout(L.KIND_MOTION_MATCHING, past_samples=len(PAST_TIMES),
                                          future_samples=len(FUTURE_TIMES))
    meta = C.metadata_for(C.KIND_MOTION_MATCHING, reference_geometry(joints), state, control,
                          past_times=PAST_TIMES, future_times=FUTURE_TIMES, nominal_speed=0.5)
    return export_controller(Echo(control), str(tmp_path_factory.mktemp("probe") / "echo.onnx"), meta)


def _desired(runtime, probe, steer):
    ctrl = runtime.Controller.load(probe, allow_missing_domain=True)
    world = runtime.World()
    sw = world.add_swimmer(ctrl, 0.0, 0.0, 0.0)
    steer(world, sw)
    world.step(1 / 30)
    out = world.trajectory(sw).reshape(-1, 4)
    world.close()
    ctrl.close()
    return out


def test_direction_is_the_straight_line(runtime, probe):
    got = _desired(runtime, probe, lambda w, s: w.set_direction(s, 0.0, 1.0, 0.6))
    t = np.asarray(FUTURE_TIMES)
    assert got == pytest.approx(np.stack([0 * t, 0.6 * t, 0 * t, 0.6 + 0 * t], 1), abs=1e-5)


def test_path_walks_the_waypoints_at_the_speed(runtime, probe):
    # 1 m ahead, then 1 m to the left: at 1.5 m/s the last samples have turned the corner
    got = _desired(runtime, probe, lambda w, s: w.set_path(s, [(1.0, 0.0), (1.0, 1.0)], 1.5))
    for (x, y, vx, vy), t in zip(got, FUTURE_TIMES):
        s = 1.5 * t
        want = (s, 0.0, 1.5, 0.0) if s <= 1.0 else (1.0, s - 1.0, 0.0, 1.5)
        assert (x, y, vx, vy) == pytest.approx(want, abs=1e-4)


def test_goal_trajectory_rests_on_the_goal(runtime, probe):
    # 0.6 m ahead at 1 m/s: the samples from 0.6 s on rest on the goal with zero velocity
    got = _desired(runtime, probe, lambda w, s: w.set_goal(s, 0.6, 0.0, 1.0, arrival_radius=0.1))
    for (x, y, vx, vy), t in zip(got, FUTURE_TIMES):
        want = (t, 0.0, 1.0, 0.0) if t <= 0.6 else (0.6, 0.0, 0.0, 0.0)
        assert (x, y, vx, vy) == pytest.approx(want, abs=1e-4)
    # inside the last half metre the arrival slow-down makes the route end exactly at the horizon
    got = _desired(runtime, probe, lambda w, s: w.set_goal(s, 0.0, -0.3, 0.5, arrival_radius=0.1))
    assert got[-1] == pytest.approx((0.0, -0.3, 0.0, -0.3), abs=1e-4)
    assert got[0] == pytest.approx((0.0, -0.05, 0.0, -0.3), abs=1e-4)
