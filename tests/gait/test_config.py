"""The run configuration as data: JSON round trip, removed options, the override rules, the CLI."""
import dataclasses
import json

import numpy as np
import pytest

from swimkit.gait.aids import AidConfig
from swimkit.gait.cli import build_parser, config_from_args
from swimkit.gait.config import RunConfig, read_config
from swimkit.gait.options import ConfigError, override
from swimkit.gait.ppo import PPOConfig


def cli_config(*args, base=None):
    return config_from_args(build_parser().parse_args(["train-gait", *args]), base=base)


def names(cls):
    return {f.name for f in dataclasses.fields(cls)}


def test_thesis_defaults():
    c = PPOConfig()
    assert (c.learning_rate, c.weight_decay, c.gamma, c.clip_coef) == (1e-4, 5e-5, 0.99, 0.2)
    assert (c.num_envs, c.num_steps, c.minibatch_size) == (32, 256, 64)


@pytest.mark.parametrize("rc", [
    RunConfig(),
    RunConfig(swimmer="alien", hydro="cfd", grid=40, clock_hz=1.5, action_smoothing=0.2, sim_threads=1,
              ppo=PPOConfig(hidden_sizes=(64, 32), target_kl=0.02, learning_rate=3e-4, seed=7),
              aids=AidConfig(curriculum=False, forward_axis=(0.0, 1.0), goal_spread=0.0, stage_steps=8192)),
])
def test_run_config_round_trips_through_json_with_every_field(rc):
    d = json.loads(json.dumps(rc.to_dict()))
    assert set(d) == names(RunConfig) and set(d["ppo"]) == names(PPOConfig) and set(d["aids"]) == names(AidConfig)
    back = RunConfig.from_dict(d)
    assert back == rc and isinstance(back.ppo.hidden_sizes, tuple) and isinstance(back.aids.forward_axis, tuple)
    assert RunConfig.from_dict({"swimmer": "alien"}) == RunConfig(swimmer="alien")  # older records: defaults


def test_removed_options_load_only_with_the_value_every_run_now_has():
    ppo = {**PPOConfig().__dict__, "squash": "clip", "noise_correlation": 0.0}
    assert PPOConfig.from_dict(ppo) == PPOConfig()
    assert AidConfig.from_dict({"aid_mode": "servo"}) == AidConfig()
    assert AidConfig.from_dict({"goal_switch_prob": 0.0}) == AidConfig()   # removed 2026-12-18
    with pytest.raises(ConfigError, match="goal_switch_prob=0.5 was removed"):
        AidConfig.from_dict({"goal_switch_prob": 0.5})
    with pytest.raises(ConfigError, match=r"noise_correlation=0\.9 was removed .*dropped-options"):
        PPOConfig.from_dict({**ppo, "noise_correlation": 0.9})
    with pytest.raises(ConfigError, match="aids: option aid_mode='push' was removed"):
        RunConfig.from_dict({"aids": {"aid_mode": "push"}})
    assert RunConfig.from_dict({"swimmer": "alien", "velocity_per_request": False}) == RunConfig(swimmer="alien")
    with pytest.raises(ConfigError, match="velocity_per_request=True was removed"):
        RunConfig.from_dict({"velocity_per_request": True})
    with pytest.raises(ConfigError, match="beat_while_facing=True was removed"):
        RunConfig.from_dict({"beat_while_facing": True})
    with pytest.raises(ConfigError, match="velocity_toward_goal=True was removed"):
        RunConfig.from_dict({"velocity_toward_goal": True})
    assert RunConfig.from_dict({"swimmer": "alien", "velocity_after_turn": 0.0}) == RunConfig(swimmer="alien")
    with pytest.raises(ConfigError, match="velocity_after_turn=2.0 was removed"):
        RunConfig.from_dict({"velocity_after_turn": 2.0})


@pytest.mark.parametrize("record, message", [
    ({"ppo": {"lerning_rate": 1e-3}}, r"ppo: unknown PPOConfig fields \['lerning_rate'\]"),
    ({"ppo": {"norm_obs": "yes"}}, "ppo: norm_obs takes true or false, got 'yes'"),
    ({"grid": 40.5}, "grid takes an integer, got 40.5"),
    ({"hydro": "lbm"}, "hydro must be one of"),
    ({"aids": {"forward_axis": [1.0]}}, "forward_axis takes 2 comma-separated floats"),
])
def test_bad_records_name_the_field_and_value(record, message):
    with pytest.raises(ConfigError, match=message):
        RunConfig.from_dict(record, "run/config.json")


@pytest.mark.parametrize("obj, item, field, value", [
    (PPOConfig(), "gae_lambda=0.9", "gae_lambda", 0.9),
    (PPOConfig(), "norm_obs=off", "norm_obs", False),
    (PPOConfig(norm_obs=False), "norm_obs=YES", "norm_obs", True),
    (PPOConfig(), "hidden_sizes=64,64,32", "hidden_sizes", (64, 64, 32)),
    (PPOConfig(target_kl=0.1), "target_kl=None", "target_kl", None),
    (PPOConfig(), "target_kl=0.02", "target_kl", 0.02),
    (PPOConfig(), "update_epochs=1e1", "update_epochs", 10),
    (PPOConfig(), "activation=relu", "activation", "relu"),
    (AidConfig(), "forward_axis=0,1", "forward_axis", (0.0, 1.0)),
    (AidConfig(), "stage_steps=100_000", "stage_steps", 100_000),
])
def test_override_rules(obj, item, field, value):
    got = getattr(override(obj, item, "--set"), field)
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("obj, item, message", [
    (PPOConfig(), "norm_obs=maybe", "--set norm_obs=maybe: norm_obs takes true or false, got 'maybe'"),
    (PPOConfig(), "update_epochs=2.5", "update_epochs takes an integer, got '2.5'"),
    (PPOConfig(), "hidden_sizes=", "hidden_sizes takes comma-separated ints"),
    (PPOConfig(), "gae_lambda", "expected NAME=VALUE"),
    (PPOConfig(), "nope=1", "unknown option 'nope'; options: .*gae_lambda"),
    (AidConfig(), "forward_axis=1", "forward_axis takes 2 comma-separated floats"),
    (AidConfig(), "goal_spread=-1", "goal_spread must be >= 0"),
    (AidConfig(), "aid_mode=push", "--set aid_mode=push: option 'aid_mode' was removed"),
])
def test_override_errors_name_the_option_and_value(obj, item, message):
    with pytest.raises(ConfigError, match=message):
        override(obj, item, "--set")


def test_cli_builds_the_config_once_with_only_the_given_options_changed(tmp_path):
    assert cli_config() == RunConfig().resolved()
    assert cli_config().aids.stage_steps == (100_000 // 8192) * 8192   # auto: a tenth of the budget
    rc = cli_config("--swimmer", "four_link", "--steps", "65536", "--seed", "3", "--num-steps", "128",
                    "--no-curriculum", "--no-slerp", "--aid", "stage_steps=50000", "--set", "gae_lambda=0.9",
                    "--clock-hz", "1.5")
    assert (rc.swimmer, rc.ppo.total_steps, rc.ppo.seed, rc.ppo.gae_lambda, rc.clock_hz) == ("four_link", 65536, 3, 0.9, 1.5)
    assert (rc.aids.curriculum, rc.aids.slerp, rc.aids.retry, rc.aids.stage_steps) == (False, False, True, 50000)
    assert rc.max_episode_steps == 128  # the swimmer env's episode is one batch row
    # --config FILE is the base; options given on top replace only themselves
    (tmp_path / "config.json").write_text(json.dumps({**rc.to_dict(), "resolved": {"obs_dim": 21}}))
    assert read_config(tmp_path) == rc
    again = cli_config("--config", str(tmp_path / "config.json"), "--seed", "4")
    assert again == rc.replace(ppo=rc.ppo.replace(seed=4))
    with pytest.raises(ConfigError, match="--aid stage_steps=x: stage_steps takes an integer"):
        cli_config("--aid", "stage_steps=x")


def test_cli_clock_reaches_the_env():
    from swimkit.gait.train import build_driver
    plain = cli_config("--swimmer", "four_link", "--num-envs", "2", "--sim-threads", "1")
    clock = cli_config("--swimmer", "four_link", "--num-envs", "2", "--sim-threads", "1", "--clock-hz", "1.5")
    drv = build_driver(clock)
    assert drv.obs_dim == build_driver(plain).obs_dim + 2
    np.testing.assert_allclose(drv.obs_layout.get(drv.reset(seed=0), "gait_clock"), [[0.0, 1.0]] * 2,
                               atol=1e-6)  # sin, cos at t = 0


def test_w_energy_reaches_the_task_and_scales_the_energy_term():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    a = build_parser().parse_args(["train-gait", "--swimmer", "five_link", "--w-energy", "0.25"])
    rc = config_from_args(a)
    assert rc.w_energy == 0.25 and task_settings_for(rc).w_energy == 0.25
    assert task_settings_for({"swimmer": "five_link"}).w_energy == TaskSettings.w_energy  # older run folders
    terms = []
    for w in (1.0, 0.25):  # bound 0: every watt of positive power is penalised
        env = SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(w_energy=w, energy_bound_scale=0.0))
        env.reset(seed=0)
        _, _, _, _, info = env.step(np.ones((1, env.single_action_space.shape[0]), np.float32))
        terms.append(float(info["reward_energy"][0]))
        env.close()
    assert terms[0] < 0 and terms[1] == pytest.approx(0.25 * terms[0], rel=1e-9)
    with pytest.raises(ValueError, match="w_energy"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(w_energy=-1.0))


def test_energy_bound_scale_reaches_the_task_and_sets_the_free_power():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    a = build_parser().parse_args(["train-gait", "--swimmer", "five_link", "--energy-bound-scale", "0"])
    rc = config_from_args(a)
    assert rc.energy_bound_scale == 0.0 and task_settings_for(rc).energy_bound_scale == 0.0
    assert task_settings_for({"swimmer": "five_link"}).energy_bound_scale == TaskSettings.energy_bound_scale
    terms = {}
    for scale in (0.0, 0.5):  # the same full-range kick: penalised from 0 W, free below the thesis' bound
        env = SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(energy_bound_scale=scale))
        env.reset(seed=0)
        _, _, _, _, info = env.step(np.ones((1, env.single_action_space.shape[0]), np.float32))
        terms[scale] = (float(info["reward_energy"][0]), float(info["power"][0]))
        env.close()
    power = terms[0.0][1]
    assert 0 < power < env._task.energy_bound  # this kick is below the thesis' 200 W bound ...
    assert terms[0.0][0] == pytest.approx(-power, rel=1e-9) and terms[0.5][0] == 0.0  # ... so only bound 0 costs
    with pytest.raises(ValueError, match="energy_bound_scale"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1,
                   task_settings=TaskSettings(energy_bound_scale=-0.1))


def test_energy_per_metre_divides_the_energy_term_by_the_request():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    a = build_parser().parse_args(["train-gait", "--swimmer", "five_link", "--speed-range", "0.1", "0.5",
                                   "--energy-per-metre"])
    rc = config_from_args(a)
    assert rc.energy_per_metre is True and task_settings_for(rc).energy_per_metre is True
    assert task_settings_for({"swimmer": "five_link"}).energy_per_metre is False   # older run folders
    terms = {}
    for per_metre in (False, True):
        env = SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(energy_bound_scale=0.0, speed_range=(0.1, 0.5),
                                                    energy_per_metre=per_metre))
        env.reset(seed=0, options={"desired_speed": 0.25})
        _, _, _, _, info = env.step(np.ones((1, env.single_action_space.shape[0]), np.float32))
        terms[per_metre] = float(info["reward_energy"][0])
        env.close()
    assert terms[False] < 0 and terms[True] == pytest.approx(terms[False] / 0.25, rel=1e-9)
    with pytest.raises(ValueError, match="energy_per_metre"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1,
                   task_settings=TaskSettings(energy_per_metre=True))


def test_beat_locking_pays_a_tail_that_beats_at_the_clocks_phase():
    from swimkit import layouts as L
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    rc = cli_config("--swimmer", "five_link", "--clock-hz", "1", "--speed-range", "0.1", "0.5", "--w-beat", "0.2")
    assert rc.w_beat == 0.2 and task_settings_for(rc).w_beat == 0.2
    assert task_settings_for({"swimmer": "five_link"}).w_beat == 0.0   # older run folders: no such term
    mean = {}
    for name, offset in (("locked", 0.0), ("anti", np.pi), ("still", None)):
        env = SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(clock_hz=1.0, speed_range=(0.1, 0.5), w_beat=0.2))
        obs, _ = env.reset(seed=0, options={"desired_speed": 0.3})   # the clock's rate: 1 Hz at mid-range
        n = env.single_action_space.shape[0]
        got = []
        for _ in range(90):
            s, c = env.observation_layout.get(obs[0], L.GAIT_CLOCK)
            a = np.full((1, n), 0.5, np.float32)
            if offset is not None:   # the tail's target leads the clock a little: the servo lags it
                a[0, -1] = 0.5 + 0.5 * np.sin(np.arctan2(s, c) + offset + 0.6)
            obs, _, _, _, info = env.step(a)
            got.append(float(info["reward_beat"][0]))
        mean[name] = np.mean(got[30:])
        env.close()
    assert 0.1 < mean["locked"] <= 0.2 and mean["anti"] < -0.1 and abs(mean["still"]) < 0.02
    with pytest.raises(ValueError, match="w_beat"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(w_beat=0.1))


def test_beat_gate_pays_the_beat_while_facing_the_goal_and_not_while_turning_round():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    rc = cli_config("--swimmer", "five_link", "--clock-hz", "1", "--speed-range", "0.1", "0.5", "--w-beat", "0.2",
                    "--beat-gate", "2")
    assert rc.beat_gate == 2.0 and task_settings_for(rc).beat_gate == 2.0
    assert task_settings_for({"swimmer": "five_link"}).beat_gate == 0.0   # older run folders: paid everywhere
    paid = {}
    for gate in (0.0, 2.0):
        env = SwimVecEnv(3, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(clock_hz=1.0, speed_range=(0.1, 0.5), w_beat=0.2, beat_gate=gate,
                                                    init_angular_speed=0.0))
        env.reset(seed=0, options={"heading": 0.0, "target_direction": (1.0, 0.0), "desired_speed": 0.3})
        for i, deg in ((1, 90.0), (2, 180.0)):   # one goal ahead, one abeam, one straight behind
            a = np.radians(deg)
            env.reset_env(i, {"heading": 0.0, "target_direction": (np.cos(a), np.sin(a)), "desired_speed": 0.3})
        n = env.single_action_space.shape[0]
        a = np.full((3, n), 0.5, np.float32)
        a[:, -1] = 1.0                            # the same tail stroke in every env: the same ungated beat term
        _, _, _, _, info = env.step(a)
        paid[gate] = (info["reward_beat"].copy(), info["reward_direction"].copy())
        env.close()
    ungated, _ = paid[0.0]
    gated, direction = paid[2.0]
    assert np.all(np.abs(ungated) > 1e-3)
    np.testing.assert_allclose(gated, ungated * direction ** 2, rtol=1e-9)
    assert abs(gated[0]) > 0.9 * abs(ungated[0])          # facing the goal: nearly the whole term
    assert abs(gated[2]) < 1e-3 * abs(ungated[2])         # turning round: none of it
    with pytest.raises(ValueError, match="beat_gate"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(beat_gate=1.0))


def test_heading_shaping_pays_the_alignment_gained_and_nothing_else():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    rc = cli_config("--swimmer", "five_link", "--w-heading", "3")
    assert rc.w_heading == 3.0 and task_settings_for(rc).w_heading == 3.0
    assert task_settings_for({"swimmer": "five_link"}).w_heading == 0.0   # older run folders: no such term
    totals = {}
    for w in (0.0, 3.0):
        env = SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(w_heading=w, init_angular_speed=0.0))
        env.reset(seed=0, options={"heading": 0.0, "target_direction": (0.0, 1.0)})   # a goal 90° to the left
        n = env.single_action_space.shape[0]
        rng = np.random.default_rng(1)
        terms, rewards = [], []
        for _ in range(120):
            _, r, _, _, info = env.step(rng.uniform(0, 1, (1, n)).astype(np.float32))
            terms.append(float(info["reward_heading"][0]))
            rewards.append(float(r[0]))
        heading = float(info["root_heading"][0])
        totals[w] = (np.array(terms), np.array(rewards))
        env.close()
    terms, rewards = totals[3.0]
    assert np.all(totals[0.0][0] == 0.0)
    # it telescopes: the sum is w x (alignment at the end - alignment at the start, 0 for a goal at 90°)
    assert terms.sum() == pytest.approx(3.0 * np.sin(heading), abs=1e-6)
    assert abs(np.sin(heading)) > 0.01   # the random strokes did turn the body, so the check could fail
    # and, step by step, the same episode's other terms are untouched
    np.testing.assert_allclose(rewards - totals[0.0][1], terms, atol=1e-9)
    with pytest.raises(ValueError, match="w_heading"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(w_heading=-1))


def test_heading_shaping_by_angle_pays_each_degree_the_same_from_straight_behind():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    rc = cli_config("--swimmer", "five_link", "--w-heading", "2", "--heading-measure", "angle")
    assert task_settings_for(rc).heading_measure == "angle"
    assert task_settings_for({"swimmer": "five_link"}).heading_measure == "alignment"   # older run folders
    w, turned = 2.0, {}
    for measure in ("alignment", "angle"):
        env = SwimVecEnv(2, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(w_heading=w, heading_measure=measure, init_angular_speed=0.0))
        env.reset(seed=0)
        for i, a in enumerate((np.pi - 0.05, np.pi / 2)):   # a goal nearly straight behind, and one at 90° left
            env.reset_env(i, {"heading": 0.0, "target_direction": (np.cos(a), np.sin(a))})
        n = env.single_action_space.shape[0]
        rng = np.random.default_rng(1)
        terms = []
        for _ in range(120):
            _, _, _, _, info = env.step(rng.uniform(0, 1, (2, n)).astype(np.float32))
            terms.append(info["reward_heading"].copy())
        heading = info["root_heading"].copy()
        turned[measure] = (np.array(terms).sum(0), heading)
        env.close()
    total, heading = turned["angle"]
    for i, a in enumerate((np.pi - 0.05, np.pi / 2)):   # it telescopes to w x the error angle lost / 90°
        err_end = abs(np.angle(np.exp(1j * (a - heading[i]))))
        assert total[i] == pytest.approx(w * (a - err_end) / (np.pi / 2), abs=1e-6)
    assert abs(total[0]) > 0.01   # the random strokes turned the body
    # the same strokes near straight behind: the cosine pays about a quarter of what the angle pays (its slope is sin e)
    cos_total = turned["alignment"][0][0]
    assert abs(cos_total) < 0.5 * abs(total[0])
    with pytest.raises(ValueError, match="heading_measure"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(heading_measure="cos"))


def test_facing_pays_the_direction_term_on_its_own_at_any_requested_speed():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    rc = cli_config("--swimmer", "five_link", "--w-facing", "0.2")
    assert rc.w_facing == 0.2 and task_settings_for(rc).w_facing == 0.2
    assert task_settings_for({"swimmer": "five_link"}).w_facing == 0.0   # older run folders: no such term
    runs = {}
    for w, speed in ((0.0, 0.1), (0.2, 0.1), (0.2, 0.3)):
        env = SwimVecEnv(2, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(w_facing=w, init_angular_speed=0.0, speed_range=(0.1, 0.3)))
        # one goal ahead, one behind
        env.reset(seed=0, options={"heading": 0.0, "target_direction": (1.0, 0.0), "desired_speed": speed})
        env.reset_env(1, {"heading": 0.0, "target_direction": (-1.0, 0.0), "desired_speed": speed})
        n = env.single_action_space.shape[0]
        rng = np.random.default_rng(1)
        rows = []
        for _ in range(60):
            _, r, _, _, info = env.step(rng.uniform(0, 1, (2, n)).astype(np.float32))
            rows.append((r.copy(), info["reward_facing"].copy(), info["reward_direction"].copy()))
        runs[(w, speed)] = [np.array(x) for x in zip(*rows)]
        env.close()
    r0, f0, _ = runs[(0.0, 0.1)]
    r1, f1, d1 = runs[(0.2, 0.1)]
    _, f3, d3 = runs[(0.2, 0.3)]
    assert np.all(f0 == 0.0)
    np.testing.assert_allclose(f1, 0.2 * d1, atol=1e-12)
    np.testing.assert_allclose(r1 - r0, f1, atol=1e-9)        # the other terms are untouched
    # the request changes what the swimmer observes, not how it moves: the same strokes, the same payment
    np.testing.assert_allclose(d3, d1, atol=1e-12)
    np.testing.assert_allclose(f3, f1, atol=1e-12)
    assert f1[:, 0].mean() > 0.15 > 0.05 > f1[:, 1].mean()    # the goal ahead is paid, the one behind is not
    with pytest.raises(ValueError, match="w_facing"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(w_facing=-1))


def test_facing_exponent_pays_a_tight_hold_and_not_a_loose_one():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    rc = cli_config("--swimmer", "five_link", "--w-facing", "0.2", "--facing-exponent", "8")
    assert rc.facing_exponent == 8.0 and task_settings_for(rc).facing_exponent == 8.0
    assert task_settings_for({"swimmer": "five_link"}).facing_exponent == 1.0   # older run folders: the plain term
    paid = {}
    for k in (1.0, 8.0):
        env = SwimVecEnv(2, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                         task_settings=TaskSettings(w_facing=0.2, facing_exponent=k, init_angular_speed=0.0))
        # one goal straight ahead, one 30 deg off
        env.reset(seed=0, options={"heading": 0.0, "target_direction": (1.0, 0.0)})
        env.reset_env(1, {"heading": 0.0, "target_direction": (np.cos(np.pi / 6), np.sin(np.pi / 6))})
        n = env.single_action_space.shape[0]
        _, _, _, _, info = env.step(np.full((2, n), 0.5, np.float32))
        np.testing.assert_allclose(info["reward_facing"], 0.2 * info["reward_direction"] ** k, rtol=1e-12)
        paid[k] = info["reward_facing"].copy()
        env.close()
    assert paid[8.0][0] > 0.8 * paid[1.0][0]          # facing the goal: nearly the same payment
    assert paid[8.0][1] < 0.45 * paid[1.0][1]         # 30 deg off: the sharp term pays under half
    with pytest.raises(ValueError, match="facing_exponent"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(facing_exponent=0.5))


def _gliders_facing(measure: str, w: float, k: float, vd: float):
    """One step of three five_links pointing along +x at a goal along +x: 0 glides toward it, 1 glides
    sideways past it, 2 is at rest. Returns (the step's info, v_avg after it)."""
    from swimkit.simulate import SwimVecEnv, TaskSettings

    env = SwimVecEnv(3, swimmer="five_link", hydro="simplified", threads=1, seed=0,
                     task_settings=TaskSettings(w_facing=w, facing_exponent=k, facing_measure=measure,
                                                speed_range=(vd, vd), init_angular_speed=0.0))
    task = env._task
    rest = 0.5 * (task.lower + task.upper)
    env.reset(seed=0)
    for i, vel in enumerate(((0.2, 0.0), (0.0, 0.2), (0.0, 0.0))):
        v = np.zeros(task.v.shape[1])
        v[:2] = vel
        env.reset_env(i, {"heading": 0.0, "target_direction": (1.0, 0.0), "joint_angles": rest, "velocity": v,
                          "desired_speed": vd})
    _, _, _, _, info = env.step(np.full((3, env.single_action_space.shape[0]), 0.5, np.float32))
    v_avg = task.vel_hist.sum(axis=1) / task.vel_count[:, None]
    env.close()
    return info, v_avg


def test_facing_by_travel_pays_going_toward_the_goal_not_pointing_at_it():
    from swimkit.gait.drivers import task_settings_for
    from swimkit.simulate import SwimVecEnv, TaskSettings

    rc = cli_config("--swimmer", "five_link", "--w-facing", "0.2", "--facing-measure", "travel")
    assert task_settings_for(rc).facing_measure == "travel"
    assert task_settings_for({"swimmer": "five_link"}).facing_measure == "heading"   # older run folders
    w, k, vd = 0.2, 2.0, 0.1
    info, v_avg = _gliders_facing("travel", w, k, vd)
    pace = np.linalg.norm(v_avg, axis=1)
    travel = v_avg[:, 0] / np.maximum(pace, 1e-9)
    expect = w * (((travel + 1) / 2) ** 2) ** k * np.minimum(1.0, pace / vd)
    np.testing.assert_allclose(info["reward_facing"], expect, rtol=1e-9)
    f = info["reward_facing"]
    assert info["reward_direction"][1] > 0.99                 # body 1 points at its goal ...
    assert f[0] > 0.9 * w and f[1] < 0.1 * w and f[2] < 0.05 * w   # ... but only body 0 is paid
    # "both": the mean of the plain heading term and the travel term, the same step replayed
    both, _ = _gliders_facing("both", w, k, vd)
    np.testing.assert_allclose(both["reward_facing"], 0.5 * (w * info["reward_direction"] + f), rtol=1e-9)
    assert both["reward_facing"][1] > 0.45 * w                # pointing at the goal earns the heading half
    with pytest.raises(ValueError, match="facing_measure"):
        SwimVecEnv(1, swimmer="five_link", hydro="simplified", threads=1, task_settings=TaskSettings(facing_measure="body"))
