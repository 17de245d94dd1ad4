"""swimkit.gait.stroke_prior: the prescribed limb stroke, its steering, and cloning it into a PPO learner."""
import json

import numpy as np
import pytest

from swimkit import layouts as L
from swimkit.gait.config import RunConfig
from swimkit.gait.stroke_prior import StrokePrior, StrokeSettings, clone_prior, limb_layout, stroke_actions
from swimkit.gait.train import build_learner
from swimkit.simulate.swimmer_config import load_swimmer

ONE = np.ones(1)


def test_limb_strokes_mirror_left_and_right_and_hold_the_tail():
    legs = limb_layout(load_swimmer("four_legged"))   # hip, knee: FL, FR; the spine; hip, knee: BL, BR; the tail
    np.testing.assert_array_equal(legs[0], [0, 1, 0, 1, 0, 0, 1, 0, 1, 1])       # the tail is 1 down the midline
    np.testing.assert_array_equal(legs[1], [0, 0, 0, 0, -1, 1, 1, 1, 1, -1])
    np.testing.assert_array_equal(legs[2], [1, 1, -1, -1, 0, 1, 1, -1, -1, 0])
    ph = 2 * np.pi * 0.5 * 0.7
    a = stroke_actions(ph * ONE, ONE, 0.8 * ONE, 3.0 * ONE, legs)[0]
    np.testing.assert_allclose(a[2:4], 1 - a[0:2])                  # the right front leg mirrors the left
    np.testing.assert_allclose(a[0], 0.5 + 0.5 * np.sin(ph))
    np.testing.assert_allclose(a[1], 0.5 + 0.5 * np.sin(ph - 0.8))  # the knee lags its hip
    np.testing.assert_allclose(a[5], 0.5 + 0.5 * np.sin(ph - 3.0))  # the back pair lags
    np.testing.assert_allclose(a[[4, 9]], 0.5)                       # spine and tail held straight
    arms = limb_layout(load_swimmer("alien"))         # shoulders, elbows, then the midline tail
    b = stroke_actions(ONE, ONE, ONE, ONE, arms)[0]
    np.testing.assert_allclose(b[4:], 0.5)
    np.testing.assert_allclose(b[2:4], 1 - b[0:2])


def test_each_side_scales_on_its_own():
    legs = limb_layout(load_swimmer("four_legged"))
    args = (2.2 * ONE, ONE, 0.8 * ONE, 3.0 * ONE, legs)
    sym = stroke_actions(*args)[0]
    held_r, same = (stroke_actions(*args, right_amp=r * ONE)[0] for r in (0.0, -1.0))
    held_l = stroke_actions(*args, left_amp=0 * ONE)[0]
    np.testing.assert_allclose(held_r[2:4], 0.5)          # 0 holds the right front leg
    np.testing.assert_allclose(held_r[:2], sym[:2])       # and leaves the left one alone
    np.testing.assert_allclose(same[2:4], same[0:2])      # -1: the left stroke, unmirrored
    np.testing.assert_allclose(held_l[:2], 0.5)
    np.testing.assert_allclose(held_l[2:4], sym[2:4])


def _obs(layout, clock_phase, v_d, err_deg):
    o = np.zeros((len(err_deg), layout.total))
    err = np.radians(err_deg)
    layout.set(o, L.GAIT_CLOCK, np.stack([np.sin(clock_phase) * np.ones_like(err), np.cos(clock_phase) * np.ones_like(err)], 1))
    layout.set(o, L.DESIRED_SPEED, np.full((len(err), 1), v_d))
    layout.set(o, L.TARGET_DIRECTION, np.stack([np.cos(err), np.sin(err)], 1))
    return o


def test_prior_beats_at_the_clock_steers_by_the_near_side_and_follows_the_speed():
    spec = load_swimmer("four_legged")
    lay = L.gait_observation_layout(spec, clock=True, speed=True)
    prior = StrokePrior(spec, lay, (0.03, 0.15), StrokeSettings(amp_slow=0.4, amp_fast=1.0, turn_full_deg=60.0))
    ahead, left30, left90, right90 = prior.act(_obs(lay, 1.0, 0.09, [0.0, 30.0, 90.0, -90.0]))
    hips = np.array([0, 2, 5, 7])
    np.testing.assert_allclose(ahead[0], 0.5 + 0.35 * np.sin(1.0))                 # A = 0.7 mid-range
    np.testing.assert_allclose(ahead[hips[[1, 3]]], 1 - ahead[hips[[0, 2]]])       # straight ahead: symmetric
    np.testing.assert_allclose(left30[0] - 0.5, 0.5 * (ahead[0] - 0.5))            # 30 of 60 deg: left side halved
    np.testing.assert_allclose(left30[2], ahead[2])
    np.testing.assert_allclose(left90[hips[[0, 2]]], 0.5)                          # past 60 deg: held
    np.testing.assert_allclose(right90[hips[[1, 3]]], 0.5)
    np.testing.assert_allclose(right90[0], ahead[0])
    slow, fast, above = prior.act(np.concatenate([_obs(lay, 1.0, v, [0.0]) for v in (0.03, 0.15, 0.3)]))
    np.testing.assert_allclose([slow[0], fast[0], above[0]], 0.5 + 0.5 * np.array([0.4, 1.0, 1.0]) * np.sin(1.0))
    quarter, = prior.act(_obs(lay, 1.0 + np.pi / 2, 0.09, [0.0]))
    np.testing.assert_allclose(quarter[0], 0.5 + 0.35 * np.cos(1.0))               # it beats at the clock's phase


def test_prior_bends_the_midline_to_turn_toward_the_target_and_leaves_the_limbs_alone():
    """alien's tail (its midline joint): below mid-range for a target on the left (the side a held bend of -1
    turned the spined, tailed four_legged to), above for one on the right, straight ahead at mid-range; the
    share grows with the error up to ``turn_full_deg``. The arms stroke exactly as without the bend."""
    spec = load_swimmer("alien")
    lay = L.gait_observation_layout(spec, clock=True, speed=True)
    mid = limb_layout(spec)[2] == 0
    bent, plain = (StrokePrior(spec, lay, (0.03, 0.15), StrokeSettings(turn_full_deg=60.0, midline_bend=b))
                   for b in (0.6, 0.0))
    obs = _obs(lay, 1.0, 0.09, [0.0, 30.0, 90.0, -90.0])
    a, p = bent.act(obs), plain.act(obs)
    np.testing.assert_allclose(a[:, mid], np.array([[0.5], [0.35], [0.2], [0.8]]) * np.ones((1, mid.sum())))
    np.testing.assert_allclose(p[:, mid], 0.5)
    np.testing.assert_allclose(a[:, ~mid], p[:, ~mid])
    with pytest.raises(ValueError, match="midline_bend"):
        StrokeSettings(midline_bend=1.5).check()


def test_prior_refuses_an_observation_without_clock_or_speed_and_a_body_without_limbs():
    spec = load_swimmer("four_legged")
    with pytest.raises(ValueError, match="gait_clock"):
        StrokePrior(spec, L.gait_observation_layout(spec, clock=False, speed=True), (0.03, 0.15))
    fish = load_swimmer("five_link")
    with pytest.raises(ValueError, match="no limbs"):
        StrokePrior(fish, L.gait_observation_layout(fish, clock=True, speed=True), (0.1, 0.5))
    with pytest.raises(ValueError, match="turn_full_deg = 0.0"):
        StrokeSettings(turn_full_deg=0.0).check()


def _learner():
    rc = RunConfig(swimmer="four_legged", hydro="simplified", clock_hz=0.4, action_smoothing=0.2, sim_threads=1,
                   speed_range=(0.03, 0.15)).resolved()
    return build_learner(rc.replace(ppo=rc.ppo.replace(num_envs=4, num_steps=48), max_episode_steps=48))


def test_action_map_inverse_undoes_the_gait_priors_ties():
    lr = _learner()
    a = np.random.default_rng(0).uniform(-1, 1, (5, lr.act_map.policy_dim))
    np.testing.assert_allclose(lr.act_map.inverse(lr.act_map(a)), a, atol=1e-5)


def test_cloning_brings_the_learner_to_act_as_the_prior():
    lr = _learner()
    prior = StrokePrior(lr.driver.spec, lr.driver.obs_layout, (0.03, 0.15))
    obs = lr.driver.reset(seed=3)
    for _ in range(10):                               # a quarter beat in: the stroke is under way
        obs = lr.driver.step(prior.act(obs).astype(np.float32)).obs
    before = np.abs(lr.act(obs) - prior.act(obs)).max()
    stats = clone_prior(lr, prior, rounds=2, steps=48, epochs=40, minibatch=64, lr=3e-3)
    assert [s["driver"] for s in stats] == ["prior", "learner"]
    assert stats[-1]["samples"] == 2 * 4 * 48
    after = np.abs(lr.act(obs) - prior.act(obs)).mean()
    assert before > 0.2 and after < 0.05, (before, after)


def test_gait_prior_command_names_the_bad_option(tmp_path):
    from swimkit.gait.cli import main
    base = ["gait-prior", "--swimmer", "four_legged", "--hydro", "simplified", "--out", str(tmp_path / "p")]
    with pytest.raises(SystemExit, match="--amp-fast 1.5"):
        main(base + ["--clock-hz", "0.4", "--speed-range", "0.03", "0.15", "--amp-fast", "1.5"])
    with pytest.raises(SystemExit, match="--speed-range"):
        main(base + ["--clock-hz", "0.4"])
    with pytest.raises(SystemExit, match="--assess-only needs --assess-prior"):
        main(base + ["--clock-hz", "0.4", "--speed-range", "0.03", "0.15", "--assess-only"])
    assert not (tmp_path / "p").exists()


def test_gait_prior_assess_only_evaluates_the_stroke_and_clones_nothing(tmp_path, monkeypatch):
    """--assess-only: the prescribed stroke itself is evaluated and written to prior_assess.json, and the
    command stops there: no checkpoint, config or stroke_prior.json (the evaluation is replaced by a
    recording stand-in; assess itself is tested in test_speed_control.py). The evaluation is the evaluation
    stage's, handed in as ``swimkit.evaluate.cli.gait_judges()``; without it the command refuses first."""
    import swimkit.evaluate.assess as assess_module
    from swimkit.evaluate.cli import gait_judges
    from swimkit.gait.cli import main
    seen = []

    def fake_assess(policy, rc, st, progress=None):
        seen.append((policy, st.grid))
        return {"summary": [{"start": "rest"}], "verdict": {"score": [1, 0, 0.0]}}

    monkeypatch.setattr(assess_module, "assess", fake_assess)
    out = tmp_path / "p"
    argv = ["gait-prior", "--swimmer", "four_legged", "--hydro", "simplified", "--clock-hz", "0.4",
            "--speed-range", "0.03", "0.15", "--num-envs", "2", "--assess-prior", "--assess-only",
            "--eval-grid", "40", "--out", str(out)]
    with pytest.raises(SystemExit, match="--assess-prior needs the evaluation stage"):
        main(argv)
    assert not seen and not out.exists()
    assert main(argv, judges=gait_judges()) == 0
    assert len(seen) == 1 and isinstance(seen[0][0], StrokePrior) and seen[0][1] == 40
    rec = json.loads((out / "prior_assess.json").read_text())
    assert rec["verdict"]["score"] == [1, 0, 0.0] and rec["stroke"]["turn_hold"] == StrokeSettings().turn_hold
    assert sorted(p.name for p in out.iterdir()) == ["prior_assess.json"]
