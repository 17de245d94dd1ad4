"""School scenes: the dense scene's builder (100 members in a 10 x 10 body-length box, none touching
another or an obstacle at the start), the contacts' pair search against every pair, the quality numbers
on bodies whose answer is known, and a seeded miniature of the demo's quality lines and GIF."""
import imageio.v2 as imageio
import numpy as np
import pytest

from swimkit.evaluate import school as S
from swimkit.evaluate.body import (Body, crossing_members, crossing_pairs, frame_contacts, path_progress,
                                   segment_distance)
from swimkit.evaluate.scenes import DENSE_BOX_BL, DENSE_MEMBERS, dense_layout, school_scenes
from swimkit.runtime import Controller, render

MODEL = str(S.ROOT / "models" / "five_link" / "direct_distillation.onnx")


@pytest.fixture(scope="module")
def five_link():
    body, length, speed, _ = S.controller_body(MODEL)
    return body, length, speed


def test_the_dense_scene_starts_100_members_in_the_box_clear_of_each_other_and_the_rocks(five_link):
    body, length, _ = five_link
    scene = school_scenes()["dense_school"]
    assert scene.members == DENSE_MEMBERS == 100
    lay = scene.layout
    side = DENSE_BOX_BL * length
    assert len(lay.circles) == 2 and len(lay.half_planes) == 4
    ctrl, world, ids, k = render.build(MODEL, scene.members, seed=3, layout=lay)
    try:
        links = np.stack([world.links(i) for i in ids])              # (M, links, 3) at the start
    finally:
        world.close()
        ctrl.close()
    assert k == pytest.approx(length) and len(ids) == 100
    seg = body.segments(links)
    assert seg.min() > 0.0 and seg.max() < side                       # every capsule end inside the box
    assert crossing_members(body, links) == set()
    still = np.repeat(links[None], 4, axis=0)                         # 4 frames 1 s apart: 2 s of start-up, 2 measured
    c = frame_contacts(still, 1.0, body, lay.circles_m(length), lay.half_planes_m(length))
    assert c["inside_obstacle_frames"] == 0 and c["crossing_frames_share"] == 0.0
    # the path goes round both rocks, inside the box
    path = lay.path_m(length)
    assert path.min() > 0 and path.max() < side
    for cx, cy, r in lay.circles_m(length):
        assert path[:, 0].min() < cx - r and path[:, 0].max() > cx + r and path[:, 1].min() < cy - r < cy + r < path[:, 1].max()


def test_the_dense_box_grows_with_the_members_and_refuses_more_than_it_holds(five_link):
    _, length, _ = five_link
    assert dense_layout(400).half_planes_m(length)[1][2] == pytest.approx(-2 * DENSE_BOX_BL * length)
    with pytest.raises(ValueError, match="fewer than 160"):
        render.build(MODEL, 160, seed=3, layout=dense_layout())


def test_crossing_pairs_finds_every_intersecting_pair_that_all_pairs_find():
    caps = np.array([[0.1, 0.0, -0.1, 0.0, 0.05], [0.0, 0.0, -0.3, 0.0, 0.04]])
    body = Body.from_arrays(caps, np.array([[0, 1, -0.1, 0.0]]))
    rng = np.random.default_rng(5)
    links = np.zeros((60, 2, 3))
    links[:, 0, :2] = rng.uniform(0, 2.0, (60, 2))
    links[:, :, 2] = rng.uniform(-np.pi, np.pi, (60, 2))
    links[:, 1, :2] = links[:, 0, :2] - 0.1 * np.stack([np.cos(links[:, 0, 2]), np.sin(links[:, 0, 2])], 1)
    seg = body.segments(links)
    r = caps[:, 4]
    every = {(i, j) for i in range(60) for j in range(i + 1, 60)
             if np.any(segment_distance(seg[i][:, None, 0], seg[i][:, None, 1], seg[j][None, :, 0], seg[j][None, :, 1])
                       < r[:, None] + r[None, :])}
    assert len(every) > 5
    assert {tuple(p) for p in crossing_pairs(body, seg)} == every


def test_quality_counts_crossings_obstacles_pace_and_lost_members(five_link):
    body, length, speed = five_link
    lay = dense_layout()
    path = lay.path_m(length)
    dt, T = 0.5, 24                                   # 12 s: the walk ends short of the leg's far corner
    # two members walking the path's first leg at the commanded speed, side by side 0.5 body lengths apart
    leg = (path[1] - path[0]) / np.linalg.norm(path[1] - path[0])
    start = path[0] + length * leg                       # the whole body on the first leg
    heading = np.arctan2(leg[1], leg[0])
    links = np.zeros((T + 1, 2, len(body.capsules), 3))
    for m, side in enumerate((0.0, 0.5 * length)):
        root = start + np.outer(np.arange(T + 1) * dt * speed, leg) + side * np.array([-leg[1], leg[0]])
        for k in range(len(body.capsules)):
            links[:, m, k, :2] = root - 0.2 * k * leg      # a straight chain of the five_link's 0.2 m links
            links[:, m, k, 2] = heading
    q = S.quality(links, dt, body, lay, length, speed)
    assert q["crossing_frames_share"] == 0.0 and q["inside_obstacle_frames"] == 0 and q["lost_members"] == 0
    assert q["pace_share"] == pytest.approx(1.0, abs=0.02)
    assert q["targets"] == {"crossings": True, "no_obstacle": True, "pace": True, "none_lost": True}
    crossed = links.copy()
    crossed[:, 1, :, :2] = links[:, 0, :, :2] + np.array([0.02, 0.03])   # member 1 through member 0
    q = S.quality(crossed, dt, body, lay, length, speed)
    assert q["crossing_frames_share"] == 1.0 and q["crossing_pairs_per_frame"] == 1.0 and not q["targets"]["crossings"]
    slow = links.copy()
    slow[:, :, :, :2] = links[0, :, :, :2] + (links[:, :, :, :2] - links[0, :, :, :2]) * 0.5
    assert S.quality(slow, dt, body, lay, length, speed)["pace_share"] == pytest.approx(0.5, abs=0.02)
    assert path_progress(path, path[[0, 1, 2, 3, 0, 1]])[-1] == pytest.approx(
        np.linalg.norm(np.roll(path, -1, 0) - path, axis=1).sum() + np.linalg.norm(path[1] - path[0]))


class _Circling:
    """Stands in for a World whose roots all sit on one point that goes round the demo path's inside on
    an ellipse (cutting every corner of that narrow loop), a turn every 100 steps, the way the path runs."""

    def __init__(self, path: np.ndarray):
        self.hub, self.half = path.mean(0), 0.3 * (path.max(0) - path.min(0))
        nxt = np.roll(path, -1, 0)
        self.way = np.sign(np.sum(path[:, 0] * nxt[:, 1] - nxt[:, 0] * path[:, 1]))
        self.t = 0

    def roots(self) -> np.ndarray:
        a = self.way * 2.0 * np.pi * self.t / 100.0 - 0.5 * np.pi
        return np.array([[*(self.hub + self.half * np.array([np.cos(a), np.sin(a)])), 0.0]])


def test_one_loop_stops_after_a_whole_turn_of_a_centre_that_cuts_the_corners():
    lay = school_scenes()["school"].layout
    stop = S.one_loop(lay, 1.0, every_steps=1)
    world = _Circling(lay.path_m(1.0))
    fired = None
    for t in range(400):
        world.t = t
        if stop(world, t):
            fired = t
            break
    check = max(1, int(round(S.LOOP_CHECK_S * 30)))   # the rule looks every `check` samples
    assert fired is not None and 100 <= fired <= 100 + check, fired


def test_the_demo_prints_its_schools_quality_and_draws_both_panels(tmp_path):
    gif = tmp_path / "school.gif"
    lines = S.render_demo(MODEL, str(gif), seconds=6.0, crowd=100, crowd_seconds=4.0, frames=5, seed=3)
    school, crowd, made = lines
    keys = {"crossing_frames_share", "crossing_pairs_per_frame", "inside_obstacle_frames",
            "inside_obstacle_member_frames_share", "lost_members", "pace_m_s", "speed_m_s", "pace_share", "targets"}
    assert keys <= set(school) and keys <= set(crowd)
    assert school["scene"] == "school" and school["members"] == 16 and school["seconds"] == pytest.approx(6.0)
    assert school["frames"] == 6 * 30 - 2 * 30 + 1 and not school["whole_loop"]
    ctrl = Controller.load(MODEL)
    speed = render.school_speed(ctrl)          # the commanded speed the pace is a share of: the model's own
    ctrl.close()
    assert 0.1 < school["pace_share"] < 1.5 and school["speed_m_s"] == pytest.approx(speed, abs=1e-4)
    assert crowd["speed_m_s"] == school["speed_m_s"] and 0.2 < speed < 0.35
    assert crowd["scene"] == "dense_school_100" and crowd["members"] == 100 and crowd["sampled_every_s"] == pytest.approx(1.0)
    assert crowd["lod"] and crowd["timed_steps"] == 2 * 30 and crowd["lod_speedup"] > 0
    for q in (school, crowd):
        assert 0.0 <= q["crossing_frames_share"] <= 1.0 and 0 <= q["lost_members"] <= q["members"]
        assert set(q["targets"]) == {"crossings", "no_obstacle", "pace", "none_lost"}
    frames = imageio.mimread(str(gif))
    assert made["frames"] == len(frames) == 5 and frames[0].shape[1] > 2 * frames[0].shape[0]


def test_a_school_steered_by_root_points_in_the_dense_box_is_seen_crossing():
    """The same quality line counts the crossings a school without body steering makes."""
    scene = school_scenes()["dense_school"]
    _, _, line = S.run_scene(MODEL, scene, seconds=5.0, members=40, steering=render.SchoolSteering(body=False))
    assert line["crossing_frames_share"] > 0.2 and line["crossing_pairs_per_frame"] > 0.2
    assert not line["targets"]["crossings"] and line["resolved_share"] == 0.0


def test_the_demo_crowd_runs_with_level_of_detail_from_its_view_centre_and_is_timed_against_full_rate(five_link):
    """The crowd panel's world has the camera at the view's centre and bands from the view's size; members
    are counted by band and by divisor every frame; the full-rate twin it is timed against leaves the
    drawn frames as they are."""
    _, length, _ = five_link
    big = dense_layout(100)
    links, every, info = S.crowd_frames(MODEL, big, 100, frames=4, every_s=1.0, timing_s=1.0)
    x0, x1, y0, y1 = big.view_m(length)
    assert info["lod"] and info["camera_m"] == pytest.approx([(x0 + x1) / 2, (y0 + y1) / 2], abs=0.01)
    assert [k for _, k in info["bands_m"]] == [2, 4, 8]
    assert [d for d, _ in info["bands_m"]] == pytest.approx([f * (x1 - x0) / 2 for f, _ in S.CROWD_LOD_BANDS], abs=0.01)
    bands, divisors = info["members_by_band"], info["members_by_divisor"]
    assert set(bands) == {"near", "band_2", "band_4", "band_8"} and sum(bands.values()) == pytest.approx(100, abs=0.2)
    assert bands["band_2"] > 0 and bands["band_4"] > 0        # members far from the camera
    assert sum(divisors.values()) == pytest.approx(100, abs=0.2) and set(divisors) <= {"1", "2", "4", "8"}
    assert info["timed_steps"] == 30 and info["steps_per_s_lod"] > 0 and info["steps_per_s_full_rate"] > 0
    assert info["lod_speedup"] == pytest.approx(info["steps_per_s_lod"] / info["steps_per_s_full_rate"], rel=0.02)
    untimed, _, plain = S.crowd_frames(MODEL, big, 100, frames=4, every_s=1.0, timing_s=0.0)
    assert np.array_equal(links, untimed) and "timed_steps" not in plain and plain["lod"]
    full, _, off = S.crowd_frames(MODEL, big, 100, frames=2, every_s=1.0, lod=False)
    assert off == {"lod": False} and full.shape == (2, 100, links.shape[2], 3)
