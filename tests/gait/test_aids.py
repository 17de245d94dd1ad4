import math

import numpy as np
import pytest

from swimkit.gait.aids import AidConfig, Curriculum, RetryBuffer, TargetEasing, gait_prior_map, slerp2
from swimkit.gait.ppo import ActionMap


def test_aid_velocity_follows_eq_3_9():
    cfg = AidConfig(kp=1.0, kd=0.1)
    cur = Curriculum(length=1.0, dt=1 / 30, cfg=cfg)
    assert cur.v_eps == pytest.approx(0.2)  # h / 5
    v_fwd = np.array([0.0, 0.1, 0.25, 0.2])
    v_prev = np.array([0.0, 0.05, 0.3, 0.1])
    got = cur.aid(v_fwd, v_prev)
    want = -1.0 * (v_fwd - 0.2) / 30 - 0.1 * (v_fwd - v_prev)
    want[v_fwd >= 0.2] = 0.0  # no aid once the swimmer is at or above v_eps
    np.testing.assert_allclose(got, want)
    assert got[0] > 0 and got[2] == 0 and got[3] == 0


def test_aid_clip_bounds_the_push_by_the_deficit():
    cur = Curriculum(1.0, 1 / 30, AidConfig(aid_clip=True))
    v_fwd, v_prev = np.array([0.1, 0.1, 0.19]), np.array([0.05, 3.0, 0.0])
    got = cur.aid(v_fwd, v_prev)
    assert got[0] == 0.0                                  # eq. 3.9 negative -> 0
    assert got[1] == pytest.approx(0.1)                   # large k_d kick capped at v_eps - v_fwd
    assert 0 <= got[2] <= 0.2 - 0.19 + 1e-12


def test_curriculum_schedule_halves_on_60_percent_and_stays_otherwise():
    cfg = AidConfig(stage_steps=100, window_episodes=4, zero_after=3)
    cur = Curriculum(length=2.0, dt=1 / 30, cfg=cfg)
    assert cur.v_eps == pytest.approx(0.4)
    assert not cur.observe(50, [10.0])            # not enough steps yet
    assert cur.observe(50, [10.0])                 # first stage: no predecessor, advances
    assert cur.stage == 1 and cur.v_eps == pytest.approx(0.2) and cur.prev_avg == pytest.approx(10.0)
    assert not cur.observe(100, [5.0])             # 50 % of 10 < 60 %: stay
    assert cur.stage == 1 and cur.v_eps == pytest.approx(0.2)
    cur.returns.clear()
    assert cur.observe(100, [6.0])                 # 60 %: advance
    assert cur.stage == 2 and cur.v_eps == pytest.approx(0.1)
    assert cur.observe(100, [4.0])                 # 4 >= 0.6 * 6 -> stage 3 = zero_after: v_eps 0
    assert cur.v_eps == 0.0 and not cur.active
    np.testing.assert_array_equal(cur.aid(np.zeros(3), np.zeros(3)), np.zeros(3))
    assert not cur.observe(1000, [100.0])          # finished


def test_curriculum_threshold_with_negative_reference():
    assert Curriculum.passes(-1.3, -1.0, 0.6)     # within 40 % of |ref| below it
    assert not Curriculum.passes(-1.5, -1.0, 0.6)
    assert Curriculum.passes(0.6, 1.0, 0.6) and not Curriculum.passes(0.59, 1.0, 0.6)


def test_curriculum_off_gives_no_aid():
    cur = Curriculum(1.0, 1 / 30, AidConfig(curriculum=False))
    assert cur.v_eps == 0.0
    assert np.all(cur.aid(np.array([-1.0]), np.array([0.0])) == 0)


def test_curriculum_state_roundtrip():
    cfg = AidConfig(stage_steps=10)
    a = Curriculum(1.0, 0.1, cfg)
    a.observe(10, [1.0, 2.0])
    b = Curriculum(1.0, 0.1, cfg)
    b.load_state_dict(a.state_dict())
    assert b.state_dict() == a.state_dict()


def test_slerp_endpoints_and_constant_angle():
    a = np.array([[1.0, 0.0]])
    b = np.array([[0.0, 1.0]])
    np.testing.assert_allclose(slerp2(a, b, 0.0), a, atol=1e-12)
    np.testing.assert_allclose(slerp2(a, b, 1.0), b, atol=1e-12)
    mid = slerp2(a, b, 0.5)[0]
    assert math.atan2(mid[1], mid[0]) == pytest.approx(math.pi / 4)
    assert np.linalg.norm(mid) == pytest.approx(1.0)


def test_target_easing_starts_at_heading_and_converges():
    e = TargetEasing(2, alpha=0.1, enabled=True)
    e.reset(np.arange(2), np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([0.0, 0.0]))
    np.testing.assert_allclose(e.current, [[1, 0], [1, 0]], atol=1e-12)
    prev = None
    for _ in range(200):
        cur = e.step().copy()
        ang = np.arccos(np.clip((cur * e.goal).sum(1), -1, 1))
        if prev is not None:
            assert np.all(ang <= prev + 1e-12)        # monotone approach (ease-out)
        prev = ang
    np.testing.assert_allclose(e.current, e.goal, atol=1e-6)
    off = TargetEasing(1, 0.1, enabled=False)
    off.reset(0, np.array([0.0, 1.0]), 0.0)
    np.testing.assert_allclose(off.current[0], [0, 1])


def test_gait_priors_tie_mirrored_and_synced_joints():
    names = ["tail", "arm_l", "arm_r", "leg_l", "leg_r"]
    M, c = gait_prior_map(names, {"mirror": [["arm_l", "arm_r"]], "sync": [["leg_l", "leg_r"]]})
    assert M.shape == (5, 3)
    am = ActionMap(np.zeros(5), np.ones(5), M, c)
    assert am.policy_dim == 3
    full = am(np.array([[0.0, 0.5, -0.4]]))[0]  # u = 0.5, 0.75, 0.3
    np.testing.assert_allclose(full, [0.5, 0.75, 0.25, 0.3, 0.3], atol=1e-6)
    # with asymmetric limits the tie is exact in angle space
    lim = np.array([[-1, 1], [-0.2, 1.0], [-1.0, 0.2], [-0.5, 0.5], [-1.0, 1.0]])
    M2, c2 = gait_prior_map(names, {"mirror": [["arm_l", "arm_r"]], "sync": [["leg_l", "leg_r"]]}, lim)
    am2 = ActionMap(lim[:, 0], lim[:, 1], M2, c2)
    ang = am2(np.array([[0.3, -0.7, 0.2]]))[0]
    assert ang[2] == pytest.approx(-ang[1], abs=1e-6)
    assert ang[4] == pytest.approx(ang[3], abs=1e-6)


def test_inconsistent_priors_rejected():
    with pytest.raises(ValueError):
        gait_prior_map(["a", "b"], {"mirror": [["a", "b"]], "sync": [["a", "b"]]})


def test_action_map_torch_matches_numpy():
    import torch
    M, c = gait_prior_map(["a", "b", "c"], {"mirror": [["a", "c"]]})
    am = ActionMap(np.array([-1.0, 0, 2]), np.array([1.0, 3, 4]), M, c)
    x = np.random.default_rng(0).normal(size=(10, 2)) * 1.5
    np.testing.assert_allclose(am.torch_module()(torch.tensor(x, dtype=torch.float32)).numpy(), am(x), atol=1e-6)


def test_retry_buffer_only_below_average_and_not_diverged():
    r = RetryBuffer(2, prob=1.0, enabled=True, seed=0)
    for ret in (10.0, 12.0):                       # build an average (11)
        r.snapshot(0, "s")
        r.episode_end(0, ret, diverged=False)
    r.snapshot(0, "low")
    r.episode_end(0, 5.0, diverged=False)          # below average -> retry from its state
    assert r.take(0) == "low" and r.take(0) is None
    r.snapshot(1, "high")
    r.episode_end(1, 50.0, diverged=False)
    assert r.take(1) is None
    r.snapshot(1, "div")
    r.episode_end(1, -50.0, diverged=True)
    assert r.take(1) is None
    off = RetryBuffer(1, 1.0, enabled=False, seed=0)
    off.recent.extend([10.0])
    off.snapshot(0, "x")
    off.episode_end(0, 0.0, False)
    assert off.take(0) is None
