"""School path following through the binding (swk_path_following): the settings come with their
defaults and checks, and on an L-shaped path a school that follows it from every member's own place
turns the corner within its lane and stays by the second leg; a narrower lane keeps it closer. Catching
up: a straggler behind a school closes on it, while a school strung out many body lengths along the path
keeps its length (its rear half does not hurry into the front). A member alone, far beside the school,
swims to it."""
import numpy as np
import pytest

PATH = np.array([[0.0, 0.0], [12.0, 0.0], [12.0, 12.0]], np.float32)


def _farthest_past_corner(runtime, models, **follow) -> tuple[float, float]:
    """Six dd.onnx members along PATH (open) for 40 s: how far any root swam past the second leg (x beyond
    the corner's), and the members' mean x at the end."""
    ctrl = runtime.Controller.load(str(models / "dd.onnx"))
    world = runtime.World()
    try:
        school = world.create_school(speed=0.5)
        world.set_school_path_following(school, **follow)
        ids = [world.add_swimmer(ctrl, x=-1.0 - 1.2 * (k % 3), y=-0.8 + 0.8 * (k // 3), heading=0.0) for k in range(6)]
        for i in ids:
            world.add_member(school, i)
        world.set_school_path(school, PATH, loop=False)
        far = 0.0
        for _ in range(40 * 30):
            world.step(1.0 / 30.0)
            far = max(far, float(world.roots()[:, 0].max()) - float(PATH[1, 0]))
        return far, float(world.roots()[:, 0].mean())
    finally:
        world.close()
        ctrl.close()


def test_defaults_and_checks(runtime):
    lib = runtime.library()
    d = lib.swk_path_following_default()
    assert (d.enabled, d.lookahead, d.lane, round(d.catch_up, 6)) == (1, 4.0, 0.0, 1.3)
    world = runtime.World()
    try:
        school = world.create_school()
        world.set_school_path_following(school, lookahead=runtime._native.MAX_LOOKAHEAD, catch_up=1.0, lane=2.0)
        with pytest.raises(runtime.SwimkitError):
            world.set_school_path_following(school, catch_up=runtime._native.MAX_CATCH_UP + 0.01)
        with pytest.raises(runtime.SwimkitError):
            world.set_school_path_following(school, lookahead=-1.0)
        with pytest.raises(TypeError):
            world.set_school_path_following(school, speed=1.0)
    finally:
        world.close()


def test_members_turn_the_corner(runtime, models):
    wide, wide_x = _farthest_past_corner(runtime, models)              # lane: neighbor_radius, 1 m
    narrow, narrow_x = _farthest_past_corner(runtime, models, lane=0.2)
    assert wide < 1.0 + 0.5, f"a member {wide:.2f} m past the corner, its lane 1 m"
    assert narrow < wide and narrow < 0.2 + 0.6, (narrow, wide)
    for x in (wide_x, narrow_x):      # the school went round the corner and stays by the second leg
        assert 11.0 < x < 13.5, x


def _along_path(runtime, models, starts, catch_up: float, seconds: float) -> np.ndarray:
    """dd_speed.onnx members (a speed input, 0.2-0.8 m/s: catching up asks more of it) from `starts` ((x, y)
    each, heading +x) following a straight open path along +x at 0.5 m/s for `seconds`: their roots' x at
    the end."""
    ctrl = runtime.Controller.load(str(models / "dd_speed.onnx"))
    world = runtime.World()
    try:
        school = world.create_school(speed=0.5)
        world.set_school_path_following(school, catch_up=catch_up, lane=2.0)
        for x, y in starts:
            world.add_member(school, world.add_swimmer(ctrl, x=x, y=y, heading=0.0))
        world.set_school_path(school, np.array([[-40.0, 0.0], [80.0, 0.0]], np.float32), loop=False)
        for _ in range(int(seconds * 30)):
            world.step(1.0 / 30.0)
        return world.roots()[:, 0].copy()
    finally:
        world.close()
        ctrl.close()


def test_a_straggler_catches_up(runtime, models):
    school = [(-1.2 * (k % 3), 0.6 * (k // 3)) for k in range(6)]
    starts = school + [(-7.0, 0.3)]                     # one member about 6 body lengths behind
    gaps = [float(np.min(x[:-1]) - x[-1]) for x in (_along_path(runtime, models, starts, c, 10.0) for c in (1.3, 1.0))]
    assert gaps[0] < gaps[1] - 0.5, gaps                # it closed at least 0.5 m more when catching up


def test_a_member_alone_rejoins(runtime, models):
    """One member 6 m beside the school, its lane wide enough to keep it there: with no neighbour within
    neighbor_radius it heads for the school's core instead of its own lane point, and joins."""
    ctrl = runtime.Controller.load(str(models / "dd_speed.onnx"))
    world = runtime.World()
    try:
        school = world.create_school(speed=0.5)
        world.set_school_path_following(school, lane=8.0)
        for x, y in [(-1.2 * (k % 3), 0.6 * (k // 3)) for k in range(6)] + [(-1.2, 6.0)]:
            world.add_member(school, world.add_swimmer(ctrl, x=x, y=y, heading=0.0))
        world.set_school_path(school, np.array([[-40.0, 0.0], [80.0, 0.0]], np.float32), loop=False)
        for _ in range(20 * 30):
            world.step(1.0 / 30.0)
        roots = world.roots()[:, :2]
    finally:
        world.close()
        ctrl.close()
    nearest = float(np.min(np.linalg.norm(roots[:-1] - roots[-1], axis=1)))
    assert nearest < 2.0, nearest                       # it swam 6 m across to the others


def test_a_long_file_keeps_its_length(runtime, models):
    starts = [(-1.2 * k, 0.0) for k in range(12)]       # one file, about 18 body lengths nose to tail
    hurried, even = (-np.diff(_along_path(runtime, models, starts, c, 8.0)) for c in (1.3, 1.0))
    # Only its last member, behind the point CATCH_UP_REAR_BL ahead of the rear, hurries: the gaps ahead
    # of it close by less than 0.1 m (a body closing on a tail makes the one ahead hurry on a little).
    assert np.all(np.abs(even - 1.2) < 0.02), even
    assert np.all(hurried[:-1] > 1.1) and hurried[-1] < 1.1, hurried
