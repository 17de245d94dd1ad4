"""Body-realism metrics on bodies whose answer is known: a swimmer sliding sideways, a held bend,
crossing capsules, a body in an obstacle, novel poses; and the scenes' seeded command sequence."""
import math

import numpy as np
import pytest

from swimkit.evaluate.body import (LOST_BL, LOST_S, Body, Novelty, crossing_members, lost_from, point_segment_distance,
                                   scene_metrics, school_contacts, segment_distance)
from swimkit.evaluate.rollout import Record
from swimkit.evaluate.scenes import COMMAND_GAP_S, COMMAND_SPEED, command_sequence, path_direction, solo_scenes
from swimkit.simulate import load_swimmer

DT = 1.0 / 30.0


def chain_body(links: int = 3, length: float = 0.3, radius: float = 0.04) -> Body:
    caps = np.array([[0.0, 0.0, -length, 0.0, radius]] * links)
    joints = np.array([[k, k + 1, -length, 0.0] for k in range(links - 1)])
    return Body.from_arrays(caps, joints)


def chain_record(body: Body, velocity, heading: float, bend: float = 0.0, seconds: float = 10.0,
                 beat_hz: float = 1.0, members: int = 1, offsets=None) -> Record:
    """A chain whose root moves at ``velocity`` (world) with the body axis at ``heading``; every joint
    held at ``bend`` plus a small beat."""
    T = int(round(seconds / DT))
    t = np.arange(T + 1) * DT
    n = len(body.capsules)
    joints = np.full((T + 1, members, n - 1), bend) + 0.05 * np.sin(2 * math.pi * beat_hz * t)[:, None, None]
    links = np.zeros((T + 1, members, n, 3))
    offsets = np.zeros((members, 2)) if offsets is None else np.asarray(offsets, float)
    for m in range(members):
        p = offsets[m] + np.outer(t, velocity)
        a = np.full(T + 1, heading)
        for k in range(n):
            links[:, m, k, :2], links[:, m, k, 2] = p, a
            length = body.capsules[k, 0] - body.capsules[k, 2]
            p = p - length * np.stack([np.cos(a), np.sin(a)], 1)
            if k < n - 1:
                a = a + joints[:, m, k]
    root = np.concatenate([links[:, :, 0, :2], links[:, :, 0, 2:3]], -1)
    return Record(DT, root, links, joints, np.gradient(joints, DT, axis=0), np.zeros((T + 1, members), bool),
                  np.full(members, T))


def test_spine_follows_the_axis_and_leaves_limbs_and_fins_off():
    assert Body.from_spec(load_swimmer("five_link")).spine == (0, 1, 2, 3, 4)
    names = lambda s: [load_swimmer(s).links[i].name for i in Body.from_spec(load_swimmer(s)).spine]  # noqa: E731
    assert names("alien") == ["body", "tail1", "tail2"]
    assert names("four_legged") == ["body", "body_rear", "tail"]
    assert "fin_left" not in names("goldfish") and len(names("goldfish")) == 4


def test_sideslip_is_zero_along_the_axis_and_ninety_sideways():
    body = chain_body()
    along = scene_metrics(chain_record(body, (0.2, 0.0), 0.0), body)
    assert along["sideslip_deg_p50"] < 1.0 and along["sideslip_deg_p90"] < 2.0
    sideways = scene_metrics(chain_record(body, (0.0, 0.2), 0.0), body)
    assert sideways["sideslip_deg_p50"] == pytest.approx(90.0, abs=2.0)
    backwards = scene_metrics(chain_record(body, (-0.2, 0.0), 0.0), body)
    assert backwards["sideslip_deg_p50"] == pytest.approx(180.0, abs=2.0)


def test_a_body_curled_into_itself_crosses_itself_and_a_straight_one_never():
    body = chain_body(links=5)
    assert body.self_pairs == ((0, 2), (0, 3), (0, 4), (1, 3), (1, 4), (2, 4))   # joined links may touch
    assert scene_metrics(chain_record(body, (0.2, 0.0), 0.0), body)["self_crossing_share"] == 0.0
    curled = scene_metrics(chain_record(body, (0.2, 0.0), 0.0, bend=1.6), body)   # 4 × 1.6 rad: a full circle
    assert curled["self_crossing_share"] > 0.9


def test_self_pairs_are_the_same_from_a_config_and_from_its_controller_file():
    from swimkit.evaluate.body import rest_frames
    from swimkit.runtime import Controller
    for swimmer in ("alien", "goldfish", "four_legged", "five_link"):
        spec = Body.from_spec(load_swimmer(swimmer))
        ctrl = Controller.load(f"models/{swimmer}/direct_distillation.onnx")
        joints = ctrl.joints()[:, :4]
        runtime = Body.from_arrays(ctrl.links(), joints)
        ctrl.close()
        assert spec.self_pairs == runtime.self_pairs and len(spec.self_pairs) > 0
        rest = rest_frames(joints, len(runtime.capsules))
        assert not runtime.self_crossing(runtime.segments(rest))     # apart at rest, by definition
    alien = Body.from_spec(load_swimmer("alien"))
    names = [l.name for l in load_swimmer("alien").links]
    assert (names.index("arm_left_lower"), names.index("tail2")) in alien.self_pairs   # a forearm across the tail


def test_still_body_has_no_travel_direction():
    body = chain_body()
    still = scene_metrics(chain_record(body, (0.0, 0.0), 0.0), body)
    assert still["sideslip_windows"] == 0 and still["still_windows"] > 0 and still["sideslip_deg_p50"] is None


def test_bend_is_the_summed_spine_angles_and_the_beat_is_found():
    body = chain_body(links=4)
    m = scene_metrics(chain_record(body, (0.2, 0.0), 0.0, bend=0.3, beat_hz=1.5), body)
    assert m["bend_rad_median"] == pytest.approx(0.9, abs=0.02)
    assert m["stroke_hz"] == pytest.approx(1.5, abs=0.05)
    assert m["projection_share"] == 0.0


def test_segment_distance_matches_dense_sampling():
    rng = np.random.default_rng(0)
    p0, p1, q0, q1 = (rng.normal(size=(200, 2)) for _ in range(4))
    s = np.linspace(0, 1, 400)
    a = p0[:, None] + (p1 - p0)[:, None] * s[None, :, None]
    b = q0[:, None] + (q1 - q0)[:, None] * s[None, :, None]
    brute = np.linalg.norm(a[:, :, None] - b[:, None], axis=-1).min((1, 2))
    got = segment_distance(p0, p1, q0, q1)
    assert np.all(got <= brute + 1e-9) and np.allclose(got, brute, atol=0.01)
    assert point_segment_distance(np.array([0.0, 1.0]), np.array([-1.0, 0.0]), np.array([1.0, 0.0])) == pytest.approx(1.0)


def test_school_contacts_count_crossings_obstacles_and_lost_members():
    body = chain_body()
    apart = chain_record(body, (0.2, 0.0), 0.0, members=2, offsets=[(0, 0), (0, 1.0)])
    c = school_contacts(apart, body, [], [])
    assert c["crossing_frames_share"] == 0.0 and c["lost_members"] == 0
    overlapping = chain_record(body, (0.2, 0.0), 0.0, members=2, offsets=[(0, 0), (0.1, 0.05)])
    c = school_contacts(overlapping, body, [], [])
    assert c["crossing_frames_share"] == 1.0 and c["crossing_pairs_per_frame"] == 1.0
    # a circle the first member swims through after ~5 s; a floor below both never touched
    c = school_contacts(apart, body, [(1.0, 0.0, 0.1)], [(0.0, 1.0, -2.0)])
    assert 0 < c["inside_obstacle_frames"] < c["frames"]
    c = school_contacts(apart, body, [], [(0.0, 1.0, 0.5)])     # solid below y = 0.5: member 0 is in it
    assert c["inside_obstacle_member_frames_share"] == pytest.approx(0.5)
    assert crossing_members(body, overlapping.links[0]) == {0, 1} and crossing_members(body, apart.links[0]) == set()
    far = chain_record(body, (0.2, 0.0), 0.0, members=2, offsets=[(0, 0), (0, 10.0)])
    assert school_contacts(far, body, [], [])["lost_members"] == 2


def test_a_member_is_lost_from_the_frame_it_left_for_longer_than_lost_s():
    dt, length, T = 0.1, 0.5, 200
    centre = np.zeros((T, 3, 2))
    centre[:, 1, 0] = 0.5 * length                        # member 1 stays beside member 0
    centre[60:, 2, 0] = 2 * LOST_BL * length              # member 2 leaves at frame 60 and stays away
    centre[20:20 + int(LOST_S / dt) - 5, 1, 0] = -3 * LOST_BL * length   # member 1 away, but not long enough
    got = lost_from(centre, dt, length)
    assert got.tolist() == [-1, -1, 60]
    assert lost_from(centre[:, :1], dt, length).tolist() == [-1]          # a lone swimmer is never lost


def test_novelty_is_small_on_the_reference_and_large_away_from_it():
    rng = np.random.default_rng(1)
    ref = rng.normal(size=(4000, 6))
    nov = Novelty(ref, np.repeat(np.arange(40), 100))
    near = nov.summary(ref[:500] + 0.01)
    assert near["novelty_p99_ratio"] < 0.2
    same = nov.summary(rng.normal(size=(500, 6)))
    assert 0.6 < same["novelty_p99_ratio"] < 1.5
    assert nov.summary(rng.normal(size=(500, 6)) + 4.0)["novelty_p99_ratio"] > 2.0


def test_command_sequence_is_seeded_and_within_its_ranges():
    a, b = command_sequence(0.3, True), command_sequence(0.3, True)
    assert a == b and a != command_sequence(0.3, True, seed=5)
    gaps = np.diff([c.time_s for c in a])
    assert COMMAND_GAP_S[0] <= gaps.min() and gaps.max() <= COMMAND_GAP_S[1] and a[-1].time_s < 60.0
    speeds = np.array([c.args[2] for c in a])
    assert np.all((speeds >= COMMAND_SPEED[0] * 0.3) & (speeds <= COMMAND_SPEED[1] * 0.3)) and speeds.std() > 0
    # without a speed input only the directions change, and they are the same directions
    fixed = command_sequence(0.3, False)
    assert {c.args[2] for c in fixed} == {0.3} and [c.args[:2] for c in fixed] == [c.args[:2] for c in a]
    names = [s.name for s in solo_scenes(0.3, True)]
    assert names == ["straight_050", "straight_100", "straight_125", "directions", "commands", "path"]


def test_path_direction_looks_ahead_and_never_goes_back():
    pts = np.stack([np.linspace(0, 2, 21), np.zeros(21)], 1)
    d, cur = path_direction(pts, 0, np.array([0.0, 0.1]))
    assert cur == 4 and d[0] > 0 and d[1] < 0
    _, cur2 = path_direction(pts, 10, np.array([0.0, 0.0]))
    assert cur2 == 10


def test_limb_swing_is_each_limb_joints_spread_within_a_stroke():
    caps = np.array([[0.0, 0.0, -0.3, 0.0, 0.04]] * 4)
    joints = np.array([[0, 1, -0.3, 0.0], [1, 2, -0.3, 0.0], [0, 3, -0.1, 0.05]])   # the last hangs off the axis
    body = Body.from_arrays(caps, joints)
    assert body.spine_joints == (0, 1) and body.limb_joints == (2,)
    assert chain_body().limb_joints == ()
    rec = chain_record(body, (0.2, 0.0), 0.0, beat_hz=1.5)                 # every joint beats 0.05 rad
    m = scene_metrics(rec, body)
    assert m["limb_joints"] == [2]
    assert m["limb_swing_rad"][0] == pytest.approx(0.05 / math.sqrt(2), rel=0.1)   # a sinusoid's spread
    rec.joints[:, :, 2] = 0.4                                                # held still, swept back
    assert scene_metrics(rec, body)["limb_swing_rad"][0] < 1e-6
    rec.joints[:, :, 2] = 0.4 + np.linspace(0, 1, len(rec.joints))[:, None]  # a slow drift is little stroke:
    assert scene_metrics(rec, body)["limb_swing_rad"][0] < 0.15 * rec.joints[:, 0, 2].std()   # 1 rad over 10 s
    assert "limb_swing_rad" not in scene_metrics(chain_record(chain_body(), (0.2, 0.0), 0.0), chain_body())
