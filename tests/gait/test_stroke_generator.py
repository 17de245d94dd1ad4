"""The stroke-generator action space (TaskSettings / RunConfig ``action_space = "stroke_generator"``): the
generator's map, its place in the task and the observation, a seeded miniature trained with it, exported
and its ONNX checked against torch, and the direct default left as it was."""
import json

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch

from swimkit import layouts as L
from swimkit.export import contract as C
from swimkit.export.checker import check_controller
from swimkit.gait.config import RunConfig
from swimkit.gait.export import FrozenPolicy, run_generator
from swimkit.gait.ppo import PPOConfig
from swimkit.gait.train import train
from swimkit.simulate.stroke_generator import StrokeGenerator
from swimkit.simulate.swimmer_config import load_swimmer
from swimkit.simulate.task import SwimTask, TaskSettings

GEN = TaskSettings(action_space="stroke_generator", action_smoothing=1.0)


def modulation(gen, amp, hz_share, offset, bias):
    """One modulation vector of a generator, the same for every group."""
    g = gen.groups
    return gen.modulation_layout.pack({L.STROKE_AMPLITUDE: np.full(g, amp), L.STROKE_FREQUENCY: np.full(g, hz_share),
                                       L.STROKE_PHASE_OFFSET: np.full(g, offset), L.STROKE_BIAS: np.full(g, bias)})


def test_groups_follow_the_gait_priors_and_right_limbs_mirror_the_left():
    alien = StrokeGenerator(load_swimmer("alien"))
    # shoulders free, elbows one mirrored pair, two tail joints: five groups
    assert alien.groups == 5 and alien.action_dim == 20
    m = modulation(alien, 1.0, 0.5, 0.5, 0.0)
    for phase in np.linspace(-3, 3, 7):
        a = alien.joint_actions(np.full(5, phase), m)
        spec = load_swimmer("alien")
        lo, hi = np.array(spec.joint_lower), np.array(spec.joint_upper)
        q = lo + a * (hi - lo)
        names = spec.joint_names
        for left, right in (("shoulder_left", "shoulder_right"), ("elbow_left", "elbow_right")):
            assert q[names.index(left)] == pytest.approx(-q[names.index(right)], abs=1e-9)   # mirror images
    five = StrokeGenerator(load_swimmer("five_link"))
    assert five.groups == load_swimmer("five_link").num_joints and np.all(five.sign == 1)


def test_the_generator_beats_at_its_frequency_and_swings_about_its_bias():
    gen = StrokeGenerator(load_swimmer("five_link"), max_hz=2.0, dt=1 / 30)
    m = modulation(gen, 0.4, 0.25, 0.5, 0.75)          # 0.5 Hz, bias +0.5 of the half range
    phase, out = np.zeros(gen.groups), []
    for _ in range(60):                                  # two seconds: one period
        out.append(gen.joint_actions(phase, m))
        phase = gen.advance(phase, m)
    out = np.array(out)
    np.testing.assert_allclose(phase, 0.0, atol=1e-9)   # back where it started after one period
    assert out.max() == pytest.approx(0.5 + 0.5 * 0.9, abs=1e-3) and out.min() == pytest.approx(0.5 + 0.5 * 0.1, abs=1e-3)
    zero = gen.joint_actions(np.zeros(gen.groups), modulation(gen, 0.0, 0.0, 0.5, 0.5))
    np.testing.assert_allclose(zero, 0.5)               # no swing, no bias: mid-range


def test_the_task_observes_the_phase_acts_through_the_generator_and_carries_it_in_a_body_state():
    task = SwimTask(2, "alien", hydro="simplified", seed=0, task=GEN)
    assert task.action_dim == 20 and task.obs_layout.names[-1] == L.STROKE_GENERATOR
    for i in range(2):
        task.reset_one(i)
    m = np.tile(modulation(task.generator, 1.0, 0.5, 0.5, 0.5), (2, 1))
    expected = task.joint_command(m)
    task.step(m)
    np.testing.assert_allclose(task.last_action, expected)          # smoothing 1: what the generator said
    np.testing.assert_allclose(task.generator_phase, 2 * np.pi * 1.0 / 30)
    sc = task.obs_layout.get(task.observe(), L.STROKE_GENERATOR)
    np.testing.assert_allclose(sc, task.generator.state(task.generator_phase), atol=1e-6)
    state = task.body_state(0)
    task.reset_one(1, {"body_state": state})
    np.testing.assert_allclose(task.generator_phase[1], state["generator_phase"])
    task.reset_one(1)
    np.testing.assert_allclose(task.generator_phase[1], 0.0)        # a fresh episode starts at phase 0
    with pytest.raises(ValueError, match="action_space"):
        SwimTask(1, "alien", hydro="simplified", task=TaskSettings(action_space="cpg"))


def test_the_default_action_space_is_the_joints_and_unchanged():
    task = SwimTask(1, "alien", hydro="simplified", seed=0)
    assert task.generator is None and task.action_dim == 6 and L.STROKE_GENERATOR not in task.obs_layout
    assert "generator_phase" not in (task.reset_one(0) or task.body_state(0))
    assert L.gait_observation_layout(load_swimmer("alien"), clock=True) == L.gait_observation_layout(
        load_swimmer("alien"), clock=True, generator=0)


def mini(tmp_path, action_space="stroke_generator"):
    ppo = PPOConfig(num_envs=4, num_steps=16, minibatch_size=32, update_epochs=1, hidden_sizes=(16, 16),
                    total_steps=4 * 16 * 2, seed=3)
    return RunConfig(swimmer="alien", hydro="simplified", clock_hz=1.0, action_smoothing=0.2,
                     speed_range=(0.03, 0.15), sim_threads=1, action_space=action_space, out=str(tmp_path),
                     ppo=ppo).resolved()


def test_a_seeded_miniature_trains_exports_and_its_onnx_agrees_with_torch(tmp_path):
    s = train(mini(tmp_path / "a"), progress=False, plot=False, log=lambda m: None)
    assert s["env_steps"] == 128 and s["onnx"]["max_abs_diff"] < 1e-4
    cfg = json.loads((tmp_path / "a" / "config.json").read_text())
    assert cfg["action_space"] == "stroke_generator" and cfg["resolved"]["policy_action_dim"] == 20
    path = tmp_path / "a" / "policy.onnx"
    assert check_controller(str(path)) == []
    meta = {p.key: p.value for p in onnx.load(str(path)).metadata_props}
    gen = run_generator(cfg, load_swimmer("alien"))
    assert L.Layout.parse(meta[C.META_RECURRENT_LAYOUT]) == gen.state_layout
    # a rollout of the ONNX alone, its recurrent state fed back, against the torch policy in the task
    pol = FrozenPolicy.load(tmp_path / "a")
    task = SwimTask(1, "alien", hydro="simplified", seed=5,
                    task=TaskSettings(action_space="stroke_generator", clock_hz=1.0, action_smoothing=0.2,
                                      speed_range=(0.03, 0.15)))
    task.reset_one(0)
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    state_l, control_l = (L.Layout.parse(meta[k]) for k in (C.META_STATE_LAYOUT, C.META_CONTROL_LAYOUT))
    rec = np.array([[float(v) for v in meta[C.META_RECURRENT_INIT].split(",")]], np.float32)
    for _ in range(20):
        obs = task.observe()
        np.testing.assert_allclose(task.obs_layout.get(obs, L.STROKE_GENERATOR), rec, atol=1e-5)
        feeds = {C.INPUT_STATE: state_l.pack({k: task.obs_layout.get(obs, k) for k in state_l.names}),
                 C.INPUT_CONTROL: control_l.pack({k: task.obs_layout.get(obs, k) for k in control_l.names}),
                 C.INPUT_RECURRENT: rec}
        action, rec = sess.run([C.OUTPUT_ACTION, C.OUTPUT_RECURRENT], feeds)
        m = pol.act(obs)
        np.testing.assert_allclose(action, task.joint_command(m), atol=1e-5)
        task.step(m)
    # seeded: a second run gives the same weights
    train(mini(tmp_path / "b"), progress=False, export=False, plot=False, log=lambda m: None)
    a, b = (torch.load(tmp_path / n / "checkpoint.pt", weights_only=False)["learner"]["model"] for n in "ab")
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_a_mirror_loss_is_refused_with_the_generator(tmp_path):
    rc = mini(tmp_path)
    rc = rc.replace(ppo=rc.ppo.replace(mirror_coef=0.1))
    with pytest.raises(ValueError, match="stroke generator"):
        train(rc, progress=False, export=False, plot=False, log=lambda m: None)


def test_a_warm_start_across_action_spaces_and_the_stroke_prior_are_refused(tmp_path):
    from swimkit.gait.options import ConfigError
    from swimkit.gait.stroke_prior import StrokePrior
    from swimkit.gait.train import build_learner

    train(mini(tmp_path / "direct", "joints"), progress=False, export=False, plot=False, log=lambda m: None)
    with pytest.raises(ConfigError, match="action-space"):
        build_learner(mini(tmp_path / "gen").replace(init_from=str(tmp_path / "direct")))
    task = SwimTask(1, "alien", hydro="simplified",
                    task=TaskSettings(action_space="stroke_generator", clock_hz=1.0, speed_range=(0.03, 0.15)))
    with pytest.raises(ValueError, match="stroke-generator run"):
        StrokePrior(task.spec, task.obs_layout, (0.03, 0.15))


def test_coupling_pulls_the_groups_phases_together_and_exports(tmp_path):
    spec = load_swimmer("five_link")
    m = np.tile(modulation(StrokeGenerator(spec), 0.5, 0.5, 0.5, 0.5), (1, 1))
    start = np.array([[0.0, 1.0, -1.0, 2.0]])
    spread = lambda p: 1.0 - abs(np.mean(np.exp(1j * p)))  # noqa: E731   0 when in phase
    free, coupled = start.copy(), start.copy()
    gen_free, gen_coupled = StrokeGenerator(spec), StrokeGenerator(spec, coupling=4.0)
    for _ in range(90):
        free, coupled = gen_free.advance(free, m), gen_coupled.advance(coupled, m)
    assert spread(free) == pytest.approx(spread(start)) and spread(coupled) < 0.01 * spread(start)
    rc = mini(tmp_path).replace(generator_coupling=4.0)
    s = train(rc, progress=False, plot=False, log=lambda m: None)
    assert s["onnx"]["max_abs_diff"] < 1e-4      # the graph's coupling is the numpy generator's


def test_a_start_stroke_is_the_prescribed_limb_stroke_and_a_fresh_policy_strokes_it(tmp_path):
    from swimkit.gait.stroke_prior import limb_layout, stroke_actions
    from swimkit.gait.train import build_learner

    spec = load_swimmer("alien")
    gen = StrokeGenerator(spec)
    m = gen.stroke_modulation(0.5, lag=-1.6, amplitude=0.9)
    phase = np.linspace(-np.pi, np.pi, 13)
    want = stroke_actions(phase, np.full(13, 0.9), np.full(13, -1.6), np.zeros(13), limb_layout(spec))
    got = gen.joint_actions(np.repeat(phase[:, None], gen.groups, 1), np.tile(m, (13, 1)))
    np.testing.assert_allclose(got, want, atol=1e-12)       # limbs swing as prescribed, the tail is held
    assert np.ptp(want, 0).max() > 0.85 and np.ptp(want[:, limb_layout(spec)[2] == 0], 0).max() == 0.0
    _, hz, _, _ = gen.parameters(m)
    np.testing.assert_allclose(hz, 0.5)
    with pytest.raises(ValueError, match="beat"):
        gen.stroke_modulation(3.0)
    # a fresh learner's mean is that modulation at any observation, and the recorded option says so
    rc = mini(tmp_path).replace(generator_start_hz=0.5, generator_start_lag=-1.6)
    learner = build_learner(rc)
    obs = np.random.default_rng(0).normal(size=(64, learner.obs_dim))
    np.testing.assert_allclose(learner.act(obs), np.tile(gen.stroke_modulation(0.5, -1.6), (64, 1)), atol=0.02)
    plain = build_learner(mini(tmp_path / "plain")).act(obs)
    np.testing.assert_allclose(plain, 0.5, atol=0.02)
    with pytest.raises(ValueError, match="action_space"):
        mini(tmp_path, "joints").replace(generator_start_hz=0.5)


def test_a_generator_policy_swims_a_body_of_as_many_joint_groups(tmp_path):
    from swimkit.evaluate.assess import body_mismatch

    train(mini(tmp_path), progress=False, export=False, plot=False, log=lambda m: None)
    pol = FrozenPolicy.load(tmp_path)
    assert body_mismatch(pol, "alien", tmp_path) is None          # 5 groups, 20 numbers, 6 joints
    assert "joint groups" in body_mismatch(pol, "five_link", tmp_path)
