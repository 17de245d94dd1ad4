import json
import os

import numpy as np
import pytest
import torch

import gait_helpers  # noqa: F401  (registers the reach task)
from swimkit.gait.export import FrozenPolicy, check_onnx
from swimkit.gait.ppo import PPOConfig, parse_override
from swimkit.gait.train import RunConfig, atomic_write_bytes, load_checkpoint, train

REACH = gait_helpers.REACH_ID


def reach_cfg(tmp, steps, seed=0, **kw):
    ppo = PPOConfig(num_envs=8, num_steps=32, minibatch_size=64, update_epochs=4, learning_rate=3e-3,
                    hidden_sizes=(32, 32), total_steps=steps, seed=seed, **kw)
    return RunConfig(env_id=REACH, out=str(tmp), ppo=ppo, checkpoint_every=1)


def test_learning_improves_reward_on_a_small_task(tmp_path):
    s = train(reach_cfg(tmp_path, 256 * 40), progress=False, export=False, plot=False, log=lambda m: None)
    from swimkit.gait.train import read_csv
    d = read_csv(tmp_path / "progress.csv")
    first, last = np.nanmean(d["mean_episode_return"][:3]), np.nanmean(d["mean_episode_return"][-3:])
    assert last > first + 3.0, (first, last)
    assert s["env_steps"] == 256 * 40 and "wall_s" in s and np.isfinite(s["mean_episode_return"])


def test_checkpoint_resume_round_trips_exactly(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    train(reach_cfg(a, 256 * 6), progress=False, export=False, plot=False, log=lambda m: None)
    train(reach_cfg(b, 256 * 3), progress=False, export=False, plot=False, log=lambda m: None)
    s3 = load_checkpoint(b / "checkpoint.pt")
    # resume with a larger budget: continues the same run
    train(reach_cfg(b, 256 * 6), resume=True, progress=False, export=False, plot=False, log=lambda m: None)
    sa, sb = load_checkpoint(a / "checkpoint.pt")["learner"], load_checkpoint(b / "checkpoint.pt")["learner"]
    assert s3["learner"]["global_step"] == 256 * 3 and sb["global_step"] == 256 * 6
    for k in sa["model"]:
        assert torch.equal(sa["model"][k], sb["model"][k]), k
    np.testing.assert_array_equal(sa["obs_rms"]["mean"], sb["obs_rms"]["mean"])
    assert sa["episode_returns"] == sb["episode_returns"]
    assert sa["rng"]["numpy"] == sb["rng"]["numpy"]
    assert torch.equal(sa["rng"]["torch"], sb["rng"]["torch"])
    oa, ob = sa["optimizer"]["state"], sb["optimizer"]["state"]
    for k in oa:
        assert torch.equal(oa[k]["exp_avg"], ob[k]["exp_avg"])
    # the CSV of the resumed run has exactly one row per update
    rows = (b / "progress.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 6


def test_resume_drops_log_rows_past_the_checkpoint(tmp_path):
    rc = reach_cfg(tmp_path, 256 * 2)
    train(rc, progress=False, export=False, plot=False, log=lambda m: None)
    with open(tmp_path / "progress.csv", "a") as f:   # a run killed after logging, before saving
        f.write("999999,3,1.0\n")
        f.write("12")                                   # and mid-row
    train(reach_cfg(tmp_path, 256 * 3), resume=True, progress=False, export=False, plot=False, log=lambda m: None)
    rows = (tmp_path / "progress.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 3 and all(r.count(",") == rows[0].count(",") for r in rows)


def test_atomic_write_keeps_old_file_when_interrupted(tmp_path, monkeypatch):
    p = tmp_path / "f.bin"
    atomic_write_bytes(p, b"old")

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(p, b"new-content")
    assert p.read_bytes() == b"old"


def test_onnx_export_matches_pytorch(tmp_path):
    s = train(reach_cfg(tmp_path, 256 * 2), progress=False, export=True, plot=True, log=lambda m: None)
    assert s["onnx"]["max_abs_diff"] < 1e-4
    import onnx
    m = onnx.load(str(tmp_path / "policy.onnx"))
    assert m.opset_import[0].version == 9
    assert (tmp_path / "learning_curve.png").stat().st_size > 1000
    pol = FrozenPolicy.load(tmp_path)
    assert check_onnx(pol, tmp_path / "policy.onnx") < 1e-4
    cfg = json.loads((tmp_path / "config.json").read_text())
    assert cfg["ppo"]["learning_rate"] == 3e-3 and cfg["resolved"]["torch_threads"] == 1


def test_thesis_defaults_and_overrides():
    c = PPOConfig()
    assert (c.learning_rate, c.weight_decay, c.gamma, c.clip_coef) == (1e-4, 5e-5, 0.99, 0.2)
    assert (c.num_envs, c.num_steps, c.minibatch_size) == (32, 256, 64)
    c2 = parse_override(c, "gae_lambda=0.9")
    c2 = parse_override(c2, "norm_obs=false")
    c2 = parse_override(c2, "hidden_sizes=64,64")
    c2 = parse_override(c2, "target_kl=0.02")
    assert c2.gae_lambda == 0.9 and c2.norm_obs is False and c2.hidden_sizes == (64, 64) and c2.target_kl == 0.02
    with pytest.raises(ValueError):
        parse_override(c, "nope=1")


def test_cli_trains_a_foreign_env(tmp_path, capsys):
    from swimkit.gait.cli import main
    rc = main(["train-gait", "--env", REACH, "--steps", "512", "--num-envs", "4", "--num-steps", "64",
               "--out", str(tmp_path), "--no-progress", "--set", "hidden_sizes=16,16"])
    assert rc == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    js = json.loads(line)
    assert js["env_steps"] == 512 and {"wall_s", "mean_episode_return"} <= set(js)
    assert (tmp_path / "policy.onnx").exists()


def test_cli_auto_stage_steps_is_a_tenth_of_the_budget():
    import argparse
    from swimkit.gait.cli import add_subcommands, run_config_from_args
    ap = argparse.ArgumentParser()
    add_subcommands(ap.add_subparsers())
    a = ap.parse_args(["train-gait", "--swimmer", "five_link"])
    rc = run_config_from_args(a, 1_000_000, 0, "x")
    assert rc.aids.stage_steps == (100_000 // 8192) * 8192
    a2 = ap.parse_args(["train-gait", "--aid", "stage_steps=50000", "--no-curriculum"])
    rc2 = run_config_from_args(a2, 1_000_000, 0, "x")
    assert rc2.aids.stage_steps == 50000 and rc2.aids.curriculum is False


def test_cli_clock_reaches_the_env_and_survives_the_run_config_round_trip():
    import argparse
    from swimkit.gait.cli import add_subcommands, run_config_from_args
    from swimkit.gait.train import RunConfig, build_driver
    ap = argparse.ArgumentParser()
    add_subcommands(ap.add_subparsers())
    base = run_config_from_args(ap.parse_args(["train-gait", "--swimmer", "four_link"]), 8192, 0, "x")
    a = ap.parse_args(["train-gait", "--swimmer", "four_link", "--clock-hz", "1.5", "--num-envs", "2"])
    rc = run_config_from_args(a, 8192, 0, "x")
    assert base.clock_hz == 0.0 and rc.clock_hz == 1.5
    assert RunConfig.from_dict(rc.to_dict()).clock_hz == 1.5
    assert RunConfig.from_dict({k: v for k, v in base.to_dict().items() if k != "clock_hz"}).clock_hz == 0.0
    drv = build_driver(RunConfig.from_dict({**rc.to_dict(), "sim_threads": 1}))
    assert drv.obs_dim == build_driver(RunConfig.from_dict({**base.to_dict(), "ppo": rc.to_dict()["ppo"],
                                                            "sim_threads": 1})).obs_dim + 2
    obs = drv.reset(seed=0)
    np.testing.assert_allclose(obs[:, -2:], [[0.0, 1.0]] * 2, atol=1e-6)


@pytest.mark.parametrize("rho", [0.0, 0.9])
def test_correlated_exploration_noise_has_the_set_lag1_correlation(rho):
    from swimkit.gait.ppo import PPO
    from swimkit.gait.train import build_driver
    rc = reach_cfg("unused", 256, noise_correlation=rho, log_std_init=-1.5)
    learner = PPO(rc.ppo, build_driver(rc))
    seen, original = [], learner.act_map
    learner.act_map = lambda a: (seen.append(a.copy()), original(a))[1]
    learner.collect()
    a = np.stack(seen)                        # (steps, envs, dims): one 32-step episode per env
    z = a - a.mean(axis=0, keepdims=True)     # the policy mean barely varies at init: a - mean ~ noise
    lag1 = np.sum(z[1:] * z[:-1]) / np.sum(z * z)
    assert abs(lag1 - rho) < 0.12, lag1
    std = np.exp(-1.5)
    assert 0.7 * std < z.std() < 1.3 * std   # marginal spread stays the policy's sigma
    with pytest.raises(ValueError, match="noise_correlation"):
        PPO(rc.ppo.replace(noise_correlation=1.0), build_driver(rc))


def test_evaluation_builds_the_env_the_policy_was_trained_in():
    from swimkit.gait.evaluate import eval_returns, target_rollouts
    rc = {"swimmer": "four_link", "hydro": "simplified", "grid": 80, "sim_threads": 1, "max_episode_steps": 8,
          "clock_hz": 1.0, "action_smoothing": 0.5, "aids": {}}
    n_obs = 5 + 3 * 3 + 2 + 2
    def act(obs):
        assert obs.shape[1] == n_obs  # the clock is in every observation the policy sees
        return np.full((obs.shape[0], 3), 0.5, np.float32)
    ev = eval_returns(act, rc, episodes=2)
    ro = target_rollouts(act, rc, n_dirs=2, steps=8)
    assert np.isfinite(ev["eval_return_mean"]) and ro["speed_toward_target"].shape == (2,)
