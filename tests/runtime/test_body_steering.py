"""Body-aware steering through the binding: two school members on a collision course never touch (the
gap between their capsules stays > 0 in every frame; by the steering alone and with contact resolution),
a body does not enter an obstacle, contact resolution keeps a crowded school apart and says what it
moved, and the settings (swk_body_steering) come with their defaults and checks."""
import math

import numpy as np
import pytest


def _capsules(world, ctrl, swimmer):
    """(links, 2, 2) capsule ends in the world and (links,) radii."""
    shapes = ctrl.links()
    frames = world.links(swimmer)
    c, s = np.cos(frames[:, 2:3]), np.sin(frames[:, 2:3])
    ends = []
    for e in (0, 2):
        px, py = shapes[:, e:e + 1], shapes[:, e + 1:e + 2]
        ends.append(np.concatenate([frames[:, :1] + c * px - s * py, frames[:, 1:2] + s * px + c * py], 1))
    return np.stack(ends, 1), shapes[:, 4]


def _point_segment(p, a, b):
    ab = b - a
    u = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    return np.linalg.norm(p - (a + ab * u[..., None]), axis=-1)


def _crosses(a0, a1, b0, b1):
    def side(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])
    return ((side(b0, b1, a0) > 0) != (side(b0, b1, a1) > 0)) & ((side(a0, a1, b0) > 0) != (side(a0, a1, b1) > 0))


def body_gap(world, ctrl, a, b):
    """Smallest gap between two swimmers' capsule surfaces (negative: they overlap)."""
    sa, ra = _capsules(world, ctrl, a)
    sb, rb = _capsules(world, ctrl, b)
    A0, A1 = sa[:, None, 0], sa[:, None, 1]
    B0, B1 = sb[None, :, 0], sb[None, :, 1]
    d = np.minimum.reduce([_point_segment(A0, B0, B1), _point_segment(A1, B0, B1),
                           _point_segment(B0, A0, A1), _point_segment(B1, A0, A1)])
    d = np.where(_crosses(A0, A1, B0, B1), 0.0, d)
    return float((d - ra[:, None] - rb[None, :]).min())


def _course(runtime, ctrl, b_pose, seconds=20.0, **body):
    w = runtime.World()
    school = w.create_school(w_alignment=0.0, w_cohesion=0.0, w_goal=0.0)  # each keeps its heading
    w.set_school_body_steering(school, **body)
    a = w.add_swimmer(ctrl, 0.0, 0.0, 0.0)
    b = w.add_swimmer(ctrl, *b_pose)
    w.add_member(school, a)
    w.add_member(school, b)
    gaps = []
    for _ in range(int(seconds * 30)):
        w.step(1 / 30)
        gaps.append(body_gap(w, ctrl, a, b))
    w.close()
    return np.array(gaps)


@pytest.mark.parametrize("name", ["dd.onnx", "mm.onnx"])
@pytest.mark.parametrize("course", [(5.0, 0.05, math.pi), (2.5, -2.5, math.pi / 2)], ids=["head_on", "crossing"])
def test_members_on_a_collision_course_never_touch(models, runtime, name, course):
    """By the steering alone (no contact resolution), and with it; by root points they touch."""
    ctrl = runtime.Controller.load(models / name)
    for body in ({"resolve": False}, {}):
        gaps = _course(runtime, ctrl, course, **body)
        assert gaps.min() > 0.0, f"bodies touched ({body}): smallest gap {gaps.min():.3f} m"
        assert gaps[0] > 2.0 and gaps[-1] > gaps.min() + 0.5   # they did come close, and parted again
    assert _course(runtime, ctrl, course, enabled=False).min() < 0.0 or course[2] == math.pi and name == "dd.onnx"
    ctrl.close()


def test_a_body_does_not_enter_an_obstacle(models, runtime):
    """A school member sent past a circle to a goal near a wall, its body by the capsules (steering alone)."""
    ctrl = runtime.Controller.load(models / "mm.onnx")
    w = runtime.World()
    school = w.create_school()
    w.set_school_body_steering(school, resolve=False)
    fish = w.add_swimmer(ctrl, 0.0, 0.1, 0.0)
    w.add_member(school, fish)
    w.add_circle(3.0, 0.0, 0.8)
    w.add_half_plane(0.0, 1.0, -2.0)              # solid below y = -2.0
    w.set_school_goal(school, 7.0, -1.2)
    least_circle = least_wall = np.inf
    for _ in range(900):
        w.step(1 / 30)
        seg, r = _capsules(w, ctrl, fish)
        least_circle = min(least_circle, float((_point_segment(np.array([3.0, 0.0]), seg[:, 0], seg[:, 1]) - 0.8 - r).min()))
        least_wall = min(least_wall, float((seg[..., 1].min(1) - r + 2.0).min()))
    assert least_circle > 0.0 and least_wall > 0.0
    assert np.hypot(*(w.root(fish)[:2] - [7.0, -1.2])) < 1.5
    w.close()
    ctrl.close()


def test_settings_defaults_and_checks(models, runtime):
    from swimkit.runtime import _native as N
    lib = runtime.library()
    d = lib.swk_body_steering_default()
    assert (d.enabled, round(d.clearance, 6), round(d.lookahead, 6), round(d.turn_limit, 6), d.resolve) == (1, 0.15, 1.5, 1.2, 1)
    ctrl = runtime.Controller.load(models / "dd.onnx")
    w = runtime.World()
    school = w.create_school()
    fish = w.add_swimmer(ctrl)
    w.set_school_body_steering(school, enabled=False, lookahead=N.MAX_LOOKAHEAD)
    w.set_body_steering(fish, clearance=0.3, resolve=False)
    assert w.contact_stats() == {"member_pairs": 0, "obstacle_contacts": 0, "moved": 0, "swimmer_ticks": 0,
                                 "total_move_m": 0.0, "max_move_m": 0.0}
    with pytest.raises(runtime.SwimkitError, match="SWK_MAX_LOOKAHEAD"):
        w.set_body_steering(fish, lookahead=N.MAX_LOOKAHEAD * 1.01)
    with pytest.raises(runtime.SwimkitError, match="turn_limit"):
        w.set_school_body_steering(school, turn_limit=4.0)
    with pytest.raises(TypeError):
        w.set_school_body_steering(school, radius=1.0)
    w.close()
    ctrl.close()


def test_contact_resolution_keeps_a_crowded_school_apart(models, runtime):
    """Sixteen members started packed through each other: once resolution has untangled them (half a
    second) no two bodies overlap by more than 2 mm after any step (a few rounds a tick leave a dense pack
    that close) and none is inside the wall; the contact statistics count the corrections."""
    ctrl = runtime.Controller.load(models / "dd.onnx")
    w = runtime.World()
    school = w.create_school(separation_radius=0.2)
    ids = []
    for k in range(16):
        ids.append(w.add_swimmer(ctrl, 0.35 * (k % 4), 0.12 * (k // 4), 0.0))
        w.add_member(school, ids[-1])
    w.add_half_plane(0.0, 1.0, -0.3)
    w.set_school_goal(school, 10.0, 0.0)
    worst = wall = np.inf
    for step in range(150):
        w.step(1 / 30)
        for i in range(16):
            seg, r = _capsules(w, ctrl, ids[i])
            wall = min(wall, float((seg[..., 1].min(1) - r + 0.3).min()))
            for j in range(i + 1, 16):
                if step >= 15:
                    worst = min(worst, body_gap(w, ctrl, ids[i], ids[j]))
    st = w.contact_stats()
    assert worst > -2e-3 and wall > -1e-4, (worst, wall)
    assert st["member_pairs"] > 0 and st["moved"] > 0 and 0 < st["max_move_m"] < 0.2
    assert st["swimmer_ticks"] == 16 * 150
    w.close()
    ctrl.close()
