"""Level of detail through the binding (swk_world_set_camera, swk_world_set_lod_bands): the default bands
and the checks on bad ones, band assignment by distance (at once for a swimmer the camera comes to), a far
swimmer's read-backs interpolated between ticks and as smooth as at full rate, and arrival events that
still fire for far swimmers, in a school's world as well."""
import numpy as np
import pytest

DT = 1.0 / 30.0


def _far(world, divisor=8):
    """Every swimmer far from the camera: its controller runs every `divisor`-th tick."""
    world.set_camera(-900.0, 0.0)
    world.set_lod_bands([(1.0, divisor)])


def test_bands_default_and_checked(models, runtime):
    from swimkit.runtime import _native as N
    w = runtime.World()
    assert w.lod_bands() == [(20.0, 2), (40.0, 4), (80.0, 8)]
    bad = [
        ([(0.0, 2)], "distance"),
        ([(float("nan"), 2)], "distance"),
        ([(2 * N.MAX_LOD_DISTANCE, 2)], "SWK_MAX_LOD_DISTANCE"),
        ([(5.0, 1)], "SWK_MAX_LOD_DIVISOR"),
        ([(5.0, N.MAX_LOD_DIVISOR + 1)], "SWK_MAX_LOD_DIVISOR"),
        ([(5.0, 2), (5.0, 4)], "increase"),
        ([(5.0, 4), (9.0, 2)], "increase"),
        ([(float(k + 1), k + 2) for k in range(N.MAX_LOD_BANDS + 1)], "SWK_MAX_LOD_BANDS"),
    ]
    for bands, words in bad:
        with pytest.raises(runtime.SwimkitError, match=words) as e:
            w.set_lod_bands(bands)
        assert e.value.status == N.INVALID_ARGUMENT
    assert w.lod_bands() == [(20.0, 2), (40.0, 4), (80.0, 8)]  # a refused call changes nothing
    w.set_lod_bands([(N.MAX_LOD_DISTANCE, N.MAX_LOD_DIVISOR)])
    assert w.lod_bands() == [(N.MAX_LOD_DISTANCE, N.MAX_LOD_DIVISOR)]
    for x, y in ((float("inf"), 0.0), (0.0, 2 * N.POSITION_LIMIT)):
        with pytest.raises(runtime.SwimkitError) as e:
            w.set_camera(x, y)
        assert e.value.status == N.INVALID_ARGUMENT
    with pytest.raises(runtime.SwimkitError) as e:
        w.lod(12345)
    assert e.value.status == N.NOT_FOUND


def test_band_assignment(models, runtime):
    c = runtime.Controller.load(models / "mm.onnx")
    w = runtime.World()
    at = [3.0, 30.0, 60.0, 150.0]
    fish = [w.add_swimmer(c, x, 0.0, heading=np.pi / 2) for x in at]
    for _ in range(60):
        w.step(DT)
    assert [w.lod(f) for f in fish] == [1, 1, 1, 1]  # no camera yet
    w.set_camera(0.0, 0.0)
    for _ in range(8):
        w.step(DT)
    assert [w.lod(f) for f in fish] == [1, 2, 4, 8]
    w.set_lod_bands([(50.0, 3)])
    for _ in range(8):
        w.step(DT)
    assert [w.lod(f) for f in fish] == [1, 1, 3, 3]
    w.set_camera(150.0, 0.0)  # the camera comes to the farthest: every tick from the next step
    w.step(DT)
    assert w.lod(fish[3]) == 1
    w.set_lod_bands([])
    w.step(DT)
    assert [w.lod(f) for f in fish] == [1, 1, 1, 1]


def test_far_swimmer_interpolated_and_smooth(models, runtime):
    """Stepped at twice the control rate, a far swimmer's roots read half way through a tick lie half
    way between the ticks' roots, and its links move per tick about as much as a full-rate twin's."""
    c = runtime.Controller.load(models / "mm.onnx")
    dt = 0.5 / c.info["control_rate_hz"]
    worlds = [runtime.World(), runtime.World()]
    fish = []
    for w in worlds:
        fish.append(w.add_swimmer(c))
        w.set_direction(fish[-1], 1.0, -0.3, 0.5)
    _far(worlds[1])
    roots, moves, divisors = [], [[], []], []
    last = [None, None]
    for t in range(400):
        for k, w in enumerate(worlds):
            w.step(dt)
            links = w.links(fish[k])
            if t % 2 == 1:  # odd steps read a tick's pose
                if last[k] is not None and t > 100:
                    moves[k].append(np.hypot(*(links[:, :2] - last[k][:, :2]).T).max())
                last[k] = links
        roots.append(worlds[1].root(fish[1]))
        divisors.append(worlds[1].lod(fish[1]))
    roots = np.array(roots)
    mid = roots[2:-1:2, :2]  # even steps, t >= 2: half way through the tick from t - 1 to t + 1
    assert np.abs(mid - 0.5 * (roots[1:-2:2, :2] + roots[3::2, :2])).max() < 1e-4
    assert np.mean(np.array(divisors) == 8) > 0.5
    assert 0 < max(moves[1]) < 1.5 * max(moves[0]) + 0.01


@pytest.mark.parametrize("model", ["dd.onnx", "mm.onnx"])
def test_far_members_arrive(models, runtime, model):
    """A far swimmer sent to a goal arrives (an arrived event, within the radius) on the same step as its
    full-rate twin, beside a far school that keeps swimming."""
    c = runtime.Controller.load(models / model)
    worlds = [runtime.World(), runtime.World()]
    goal = []
    for w in worlds:
        goal.append(w.add_swimmer(c, 0.0, -10.0))
        w.set_goal(goal[-1], 6.0, -9.0, 0.5, 0.3)
        school = w.create_school()
        for i in range(6):
            w.add_member(school, w.add_swimmer(c, 1.5 * (i % 3), 1.0 * (i // 3)))
        w.set_school_goal(school, 30.0, 0.5)
    _far(worlds[1])
    arrived = [None, None]
    far_steps = 0
    for t in range(900):
        for k, w in enumerate(worlds):
            w.step(DT)
            if arrived[k] is None and any(s == goal[k] and kind == "arrived" for s, kind, _ in w.events()):
                arrived[k] = t
                st = w.status(goal[k])
                assert "arrived" in st["flags"] and st["goal_distance"] <= 0.3
        far_steps += worlds[1].lod(goal[1]) == 8
    assert arrived[0] is not None and arrived[1] is not None
    assert abs(arrived[1] - arrived[0]) <= 30
    assert far_steps > 0  # it did run at the far band's rate on its way


@pytest.mark.parametrize("model", ["dd.onnx", "mm.onnx"])
def test_pose_error_within_the_stated_bound(models, runtime, model):
    """docs/runtime.md's bound: 1 s after a swimmer goes far (divisor 8), its links lie within 0.25 m of
    where full rate puts them, and over 4 s its mean speed is within 10 % of full rate's."""
    c = runtime.Controller.load(models / model)
    worlds = [runtime.World(), runtime.World()]
    fish = []
    for w in worlds:
        fish.append([w.add_swimmer(c, 20.0 * i, 0.0, heading=0.4 * i) for i in range(4)])
        for f in fish[-1]:
            w.set_direction(f, 1.0, 0.0, 0.5)
    for _ in range(60):
        for w in worlds:
            w.step(DT)
    _far(worlds[1])
    speeds = [[], []]
    for t in range(1, 121):
        for k, w in enumerate(worlds):
            w.step(DT)
            speeds[k].append([np.hypot(*w.state(f)[:2]) for f in fish[k]])
        if t == 30:
            err = max(np.hypot(*(worlds[0].links(a)[:, :2] - worlds[1].links(b)[:, :2]).T).max()
                      for a, b in zip(fish[0], fish[1]))
            assert 0.0 < err <= 0.25
    assert all(worlds[1].lod(f) == 8 for f in fish[1])
    assert abs(np.mean(speeds[1]) / np.mean(speeds[0]) - 1.0) <= 0.10


def test_a_removal_keeps_the_moved_swimmers_past(models, runtime):
    """Removing a far swimmer moves the last row into its place, ring and all: the moved swimmer plays on
    exactly as its twin in a world where nobody was removed (solo swimmers do not steer by each other)."""
    c = runtime.Controller.load(models / "mm.onnx")
    worlds = [runtime.World(), runtime.World()]
    fish = []
    for w in worlds:
        _far(w)
        fish.append([w.add_swimmer(c, 4.0 * k, 0.0, heading=0.3 * k) for k in range(3)])
        for k, f in enumerate(fish[-1]):
            w.set_direction(f, np.cos(0.5 * k), np.sin(0.5 * k), 0.3)
    for _ in range(75):   # 2.5 s: past the first 1.5 s at full rate, so the rings hold their own motion
        for w in worlds:
            w.step(DT)
    assert worlds[0].lod(fish[0][2]) == 8
    worlds[1].remove_swimmer(fish[1][0])
    for _ in range(40):
        for w in worlds:
            w.step(DT)
        np.testing.assert_allclose(worlds[1].links(fish[1][2]), worlds[0].links(fish[0][2]), atol=1e-5)
        np.testing.assert_allclose(worlds[1].links(fish[1][1]), worlds[0].links(fish[0][1]), atol=1e-5)
