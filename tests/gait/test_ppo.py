import json
import os

import numpy as np
import pytest
import torch

import gait_helpers  # noqa: F401  (registers the reach task)
from swimkit.gait.config import RunConfig
from swimkit.gait.ppo import PPOConfig
from swimkit.gait.train import atomic_write_bytes, load_checkpoint, train

REACH = gait_helpers.REACH_ID


def reach_cfg(tmp, steps, seed=0, **kw):
    ppo = PPOConfig(num_envs=8, num_steps=32, minibatch_size=64, update_epochs=4, learning_rate=3e-3,
                    hidden_sizes=(32, 32), total_steps=steps, seed=seed, **kw)
    return RunConfig(env_id=REACH, out=str(tmp), ppo=ppo, checkpoint_every=1)


def test_learning_improves_reward_on_a_small_task(tmp_path):
    s = train(reach_cfg(tmp_path, 256 * 40), progress=False, export=False, plot=False, log=lambda m: None)
    from swimkit.gait.plots import read_csv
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


def test_resume_removes_the_temporaries_of_killed_checkpoint_writes(tmp_path):
    """A checkpoint write killed before its rename leaves ``.checkpoint.pt.tmp<pid>``: the resumed run
    removes it (and those of its other files), and keeps every file that only looks like one."""
    dead = 2 ** 22 + 1   # above Linux's largest process id: a writer that is gone
    train(reach_cfg(tmp_path, 256), progress=False, export=False, plot=False, log=lambda m: None)
    stale = [f".checkpoint.pt.tmp{dead}", f".progress.csv.tmp{dead}"]
    look_alikes = [f".checkpoint.pt.tmp{os.getppid()}", f"checkpoint.pt.tmp{dead}", ".checkpoint.pt.tmpx",
                   f".policy_notes.txt.tmp{dead}"]
    for name in stale + look_alikes:
        (tmp_path / name).write_bytes(b"half")
    train(reach_cfg(tmp_path, 256 * 2), resume=True, progress=False, export=False, plot=False, log=lambda m: None)
    assert [n for n in stale if (tmp_path / n).exists()] == []
    assert [n for n in look_alikes if (tmp_path / n).read_bytes() != b"half"] == []
    assert load_checkpoint(tmp_path / "checkpoint.pt")["learner"]["global_step"] == 256 * 2


def test_atomic_write_keeps_old_file_when_interrupted(tmp_path, monkeypatch):
    p = tmp_path / "f.bin"
    atomic_write_bytes(p, b"old")

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(p, b"new-content")
    assert p.read_bytes() == b"old"


def test_foreign_env_runs_write_no_onnx(tmp_path):
    # A controller file is a contract kind, and every kind needs a swimmer: a foreign env's run has none.
    s = train(reach_cfg(tmp_path, 256 * 2), progress=False, export=True, plot=True, log=lambda m: None)
    assert "not the swimmer env" in s["onnx"]["skipped"] and not (tmp_path / "policy.onnx").exists()
    assert (tmp_path / "learning_curve.png").stat().st_size > 1000
    cfg = json.loads((tmp_path / "config.json").read_text())
    assert cfg["ppo"]["learning_rate"] == 3e-3 and cfg["resolved"]["torch_threads"] == 1


def test_the_gait_command_line_alone_refuses_to_judge_before_it_trains(tmp_path):
    """A swimmer's train-gait evaluates its run after training, and gait-bench times a run to a speed:
    the evaluation stage's, which ``python -m swimkit.gait.cli`` has not (``swimkit.gait.cli.Judges``)."""
    from swimkit.gait.cli import main
    with pytest.raises(SystemExit, match=r"the evaluation after training \(--no-eval skips it\) needs the evaluation stage"):
        main(["train-gait", "--swimmer", "four_link", "--hydro", "simplified", "--out", str(tmp_path / "run")])
    with pytest.raises(SystemExit, match=r"the time to speed \(--max-wall 0 skips it\) needs the evaluation stage"):
        main(["gait-bench", "--swimmer", "five_link", "--hydro", "simplified", "--out", str(tmp_path / "bench")])
    assert not any(tmp_path.iterdir())


def test_cli_trains_a_foreign_env_and_resume_reads_its_recorded_config(tmp_path, capsys):
    from swimkit.gait.cli import main
    rc = main(["train-gait", "--env", REACH, "--steps", "512", "--num-envs", "4", "--num-steps", "64",
               "--out", str(tmp_path), "--no-progress", "--set", "hidden_sizes=16,16"])
    assert rc == 0
    js = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert js["env_steps"] == 512 and {"wall_s", "mean_episode_return"} <= set(js)
    assert not (tmp_path / "policy.onnx").exists()  # no contract kind for a foreign env
    # --resume with only a new budget: env, batch shape and network come from config.json
    assert main(["train-gait", "--out", str(tmp_path), "--resume", "--steps", "1024", "--no-progress"]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["env_steps"] == 1024
    cfg = json.loads((tmp_path / "config.json").read_text())
    assert (cfg["env_id"], cfg["ppo"]["num_envs"], cfg["ppo"]["hidden_sizes"]) == (REACH, 4, [16, 16])
    assert cfg["ppo"]["total_steps"] == 1024
    # an option that would change the run is refused, naming the field and both values
    with pytest.raises(SystemExit, match=r"ppo.hidden_sizes: \[16, 16\] -> \[32, 32\]"):
        main(["train-gait", "--out", str(tmp_path), "--resume", "--set", "hidden_sizes=32,32"])


def test_evaluation_builds_the_env_the_policy_was_trained_in():
    from swimkit.evaluate.gait_rollouts import eval_returns, target_rollouts
    rc = {"swimmer": "four_link", "hydro": "simplified", "grid": 80, "sim_threads": 1, "max_episode_steps": 8,
          "clock_hz": 1.0, "action_smoothing": 0.5, "aids": {}}
    n_obs = 5 + 3 * 3 + 2 + 2
    def act(obs):
        assert obs.shape[1] == n_obs  # the clock is in every observation the policy sees
        return np.full((obs.shape[0], 3), 0.5, np.float32)
    ev = eval_returns(act, rc, episodes=2)
    ro = target_rollouts(act, rc, n_dirs=2, steps=8)
    assert np.isfinite(ev["eval_return_mean"]) and ro["speed_toward_target"].shape == (2,)
