"""Motion datasets (swimkit.dataset): content, reproducibility, resuming, Ray, and bad input (an
incomplete dataset, the leftovers of a killed run, a cluster that cannot be joined).

Tiny datasets at a coarse grid of the shipped five_link gait policy in the fluid; the full-size
runs are `swimkit make-dataset` / `make datasets` (docs/dataset.md).
"""
from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from swimkit import layouts as L
from swimkit.dataset import schema as S
from swimkit.dataset.generate import DatasetSettings, generate, make_shard, load_policy
from swimkit.simulate.swimmer_config import load_swimmer

ROOT = Path(__file__).resolve().parents[2]
# The teacher these mechanics tests were written around: the simplified-hydrodynamics policy (fixed; the
# shipped gait_policy.pt is replaced whenever a better one is published).
POLICY = str(ROOT / "models" / "five_link" / "gait_policy_simplified.pt")
DEAD_PID = 2 ** 22 + 1   # above Linux's largest process id: the writer of a temporary file that is gone


def tiny(**kw) -> DatasetSettings:
    base = dict(swimmer="five_link", policy=POLICY, grid=24, frames=360, shard_frames=180, sims=3,
                min_episode_s=1.0, max_episode_s=2.0, seed=5)
    base.update(kw)
    return DatasetSettings(**base)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("ds")
    m = generate(tiny(), out, threads=2, progress=False)
    return out, m


def test_manifest_and_columns(made):
    out, m = made
    assert m["complete"] and len(m["shards"]) == 2
    ds = S.load_dataset(out, "five_link")
    assert ds.num_frames == m["summary"]["frames_kept"] >= 360
    spec = load_swimmer("five_link")
    for name, (shape, dtype) in S.frame_columns(spec).items():
        assert ds.frames[name].shape == (ds.num_frames, *shape) and ds.frames[name].dtype == np.dtype(dtype)
    assert m["policy"]["sha256"] == S.file_sha256(Path(POLICY))
    for sh in m["shards"]:
        assert S.file_sha256(out / sh["file"]) == sh["sha256"]
    # every kept episode's frames are there, in step order, with a constant unit goal direction
    kept = ds.episodes[S.EP_KEPT]
    assert kept.any() and (m["summary"]["episodes_kept"] == kept.sum())
    for eid, length in zip(ds.episodes[S.EP_ID][kept], ds.episodes[S.EP_LENGTH][kept]):
        rows = np.nonzero(ds.frames[S.EPISODE] == eid)[0]
        assert rows.size == length and np.array_equal(ds.frames[S.STEP][rows], np.arange(length))
        assert np.allclose(np.linalg.norm(ds.frames[S.TARGET][rows], axis=1), 1.0, atol=1e-5)
    frac = ds.episodes[S.EP_RELATIVE_ANGLE]
    assert np.all(np.abs(frac) <= np.pi) and ds.episodes[S.EP_LENGTH].max() <= 60


def test_root_velocities_retrace_the_root_path(made):
    """state's root velocities are those the runtime's midpoint integrator turns pose t-1 into pose t."""
    ds = S.load_dataset(made[0])
    BS = L.body_state_layout(load_swimmer("five_link"))
    dt = ds.manifest["control_dt"]
    checked = 0
    for rows in ds.chains():
        pose = ds.frames[S.ROOT_POSE][rows]
        st = ds.frames[S.STATE][rows].astype(np.float64)
        v = BS.get(st, L.ROOT_LINEAR_VELOCITY)[1:]
        w = BS.get(st, L.ROOT_ANGULAR_VELOCITY)[1:, 0]
        mid = pose[:-1, 2] + 0.5 * w * dt
        x = pose[:-1, 0] + (np.cos(mid) * v[:, 0] - np.sin(mid) * v[:, 1]) * dt
        y = pose[:-1, 1] + (np.sin(mid) * v[:, 0] + np.cos(mid) * v[:, 1]) * dt
        assert np.allclose(x, pose[1:, 0], atol=2e-6) and np.allclose(y, pose[1:, 1], atol=2e-6)
        assert np.allclose(np.angle(np.exp(1j * (pose[:-1, 2] + w * dt - pose[1:, 2]))), 0, atol=2e-6)
        checked += rows.size - 1
    assert checked > 300


def _replay_discards(ep, per_speed: bool) -> None:
    """Assert the discard rule of every judged episode, shard by shard, with rewards per m/s requested
    when ``per_speed``."""
    judged = np.isin(ep[S.EP_REASON], [S.REASONS.index("kept"), S.REASONS.index("below_running_average")])
    shard = ep[S.EP_ID] // 1_000_000
    per = ep[S.EP_DESIRED_SPEED] if per_speed else np.ones(ep[S.EP_ID].size)
    for s in np.unique(shard):
        idx = np.nonzero((shard == s) & judged)[0]
        history = {"mean": [], "rate": []}
        for k in idx[np.argsort(ep[S.EP_ID][idx], kind="stable")]:
            m, r = ep[S.EP_MEAN_REWARD][k] / per[k], ep[S.EP_REWARD_RATE][k] / per[k]
            below = bool(history["mean"]) and m < np.mean(history["mean"]) and r < np.mean(history["rate"])
            assert bool(ep[S.EP_KEPT][k]) == (not below), (k, per_speed)
            history["mean"].append(m)
            history["rate"].append(r)


def test_discard_rule_follows_running_averages(made):
    """Episodes are discarded exactly when mean reward and reward rate are both below the running means
    of the shard's earlier judged episodes (divergences and the shard's cut-off are not judged)."""
    ep = S.load_dataset(made[0]).episodes
    assert np.any(ep[S.EP_REASON] == S.REASONS.index("below_running_average"))
    _replay_discards(ep, per_speed=False)   # a policy without a speed input: judged raw


def test_shards_do_not_depend_on_threads_and_resume_after_a_kill(made, tmp_path):
    out, _ = made
    s = tiny()
    _, pb = load_policy(POLICY, "five_link")
    assert make_shard(s, 1, pb, threads=1) == (out / S.shard_name(1)).read_bytes()
    # A run killed after its first shard: the manifest and shard 0 exist, a temporary file is left over.
    part = tmp_path / "resume"
    part.mkdir()
    shutil.copy(out / S.shard_name(0), part / S.shard_name(0))
    (part / f".{S.shard_name(1)}.tmp123").write_bytes(b"half")
    made_shards = []
    m = generate(s, part, threads=2, progress=False, on_shard=made_shards.append)
    assert made_shards == [1] and m["complete"]
    for k in range(2):
        assert (part / S.shard_name(k)).read_bytes() == (out / S.shard_name(k)).read_bytes()
    # a dataset grows: the same command with more --frames keeps its shards and adds the rest
    grow = tmp_path / "grow"
    generate(tiny(frames=180), grow, threads=2, progress=False)
    added = []
    m = generate(tiny(), grow, threads=2, progress=False, on_shard=added.append)
    assert added == [1] and m["complete"] and (grow / S.shard_name(1)).read_bytes() == (out / S.shard_name(1)).read_bytes()


def test_ray_local_gives_the_same_bytes(made, tmp_path):
    ray = pytest.importorskip("ray")
    out, _ = made
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        generate(tiny(), tmp_path, threads=2, ray_address="local", progress=False)
    finally:
        ray.shutdown()
    for k in range(2):
        assert (tmp_path / S.shard_name(k)).read_bytes() == (out / S.shard_name(k)).read_bytes()


def test_bad_inputs_name_the_file(made, tmp_path):
    out, _ = made
    with pytest.raises(S.DatasetError, match="alien"):
        S.load_dataset(out, "alien")
    with pytest.raises(S.DatasetError, match=r"gait_policy_simplified\.pt.*four_link"):
        load_policy(POLICY, "four_link")
    with pytest.raises(S.DatasetError, match="not a gait-policy checkpoint"):
        bad = tmp_path / "bad.pt"
        bad.write_bytes(b"not a checkpoint")
        load_policy(bad, "five_link")
    with pytest.raises(S.DatasetError, match="no manifest"):
        S.load_dataset(tmp_path)
    # a truncated shard is never read as complete
    cut = tmp_path / "cut"
    shutil.copytree(out, cut)
    data = (cut / S.shard_name(1)).read_bytes()
    (cut / S.shard_name(1)).write_bytes(data[: len(data) // 2])
    with pytest.raises(S.DatasetError, match=S.shard_name(1)):
        S.load_dataset(cut)
    with pytest.raises(S.DatasetError, match="not a readable shard"):
        S.read_shard(cut / S.shard_name(1), load_swimmer("five_link"))
    # an empty dataset
    empty = tmp_path / "empty"
    empty.mkdir()
    m = json.loads((out / S.MANIFEST).read_text())
    m["shards"] = []
    (empty / S.MANIFEST).write_text(json.dumps(m))
    with pytest.raises(S.DatasetError, match="empty"):
        S.load_dataset(empty)
    # generating into another swimmer's folder, or with other settings into a finished one
    with pytest.raises(S.DatasetError, match="other settings"):
        generate(tiny(seed=6), cut, threads=1, progress=False)
    with pytest.raises(ValueError, match="--frames"):
        tiny(frames=0).check()


def test_a_policy_without_speed_input_gives_no_speed_column_and_version_1_still_loads(made, tmp_path):
    out, m = made
    ds = S.load_dataset(out)
    assert ds.speed_range is None and m["schema"]["speed_range"] is None
    assert S.DESIRED_SPEED not in ds.frames and S.EP_DESIRED_SPEED not in ds.episodes
    # the manifest a swimkit before the desired speed wrote: schema version 1, no speed_range key
    old = tmp_path / "v1"
    shutil.copytree(out, old)
    m1 = json.loads((old / S.MANIFEST).read_text())
    m1["schema"]["version"] = 1
    del m1["schema"]["speed_range"]
    (old / S.MANIFEST).write_text(json.dumps(m1))
    ds1 = S.load_dataset(old, "five_link")
    assert ds1.speed_range is None and ds1.num_frames == ds.num_frames
    assert all(np.array_equal(ds1.frames[k], ds.frames[k]) for k in ds.frames)
    m1["schema"]["version"] = 7
    (old / S.MANIFEST).write_text(json.dumps(m1))
    with pytest.raises(S.DatasetError, match="schema version 7"):
        S.load_dataset(old)


def test_a_speed_conditioned_policys_episodes_are_judged_per_requested_speed(tmp_path):
    """With a speed input the discard rule compares reward per m/s requested (the velocity term peaks at
    2 v_d, so raw rewards would discard slow requests for being slow); judged raw when switched off. The
    two datasets differ, and each follows its own rule exactly."""
    speed_policy = str(ROOT / "models" / "five_link" / "gait_policy.pt")
    eps = {}
    for per_speed in (True, False):
        out = tmp_path / str(per_speed)
        generate(tiny(policy=speed_policy, judge_per_requested_speed=per_speed, frames=540, shard_frames=540),
                 out, threads=2, progress=False)
        eps[per_speed] = S.load_dataset(out).episodes
        _replay_discards(eps[per_speed], per_speed)
        assert np.any(~eps[per_speed][S.EP_KEPT])
    with pytest.raises(AssertionError):   # the raw rule would have decided some episode otherwise
        _replay_discards(eps[True], False)


def test_a_dataset_made_before_judging_per_speed_resumes_with_its_own_rule(made, tmp_path):
    """A manifest without ``judge_per_requested_speed`` (made before it existed) resumes with the raw
    rule it was made with, and its shards' keys match; a new folder gets the new default."""
    from swimkit.dataset.generate import resumed_settings, same_content
    out = tmp_path / "old"
    shutil.copytree(made[0], out)
    m = json.loads((out / S.MANIFEST).read_text())
    del m["settings"]["judge_per_requested_speed"]
    (out / S.MANIFEST).write_text(json.dumps(m))
    assert resumed_settings(out)["judge_per_requested_speed"] is False
    assert resumed_settings(tmp_path / "new")["judge_per_requested_speed"] is True
    key = tiny(judge_per_requested_speed=False).content_key("sha", 0)
    old_key = {k: v for k, v in key.items() if k != "judge_per_requested_speed"}
    assert same_content(old_key, key, 0)
    assert not same_content(old_key, tiny().content_key("sha", 0), 0)


def test_resuming_without_sims_keeps_the_folders_own(made, tmp_path):
    """`make-dataset` without --sims resumes a folder with the simulations per shard it was made with (a
    dataset made before the default changed would otherwise be refused as made with other settings); a
    new folder gets the default, and an explicit --sims wins."""
    import argparse
    from swimkit.dataset.cli import add_subcommands, _settings
    out, _ = made
    p = argparse.ArgumentParser()
    add_subcommands(p.add_subparsers())
    args = lambda *extra: p.parse_args(["make-dataset", "--swimmer", "five_link", *extra])
    assert tiny().sims != DatasetSettings.sims           # the fixture's folder was made with 3
    assert _settings(args("--out", str(out))).sims == tiny().sims
    assert _settings(args("--out", str(tmp_path / "new"))).sims == DatasetSettings.sims == 8
    assert _settings(args("--out", str(out), "--sims", "5")).sims == 5
    # and the resumed settings are those the shards were made with: the run adds nothing and refuses nothing
    s = _settings(args("--out", str(out), "--policy", POLICY, "--grid", "24", "--frames", "360",
                       "--shard-frames", "180", "--min-episode-s", "1", "--max-episode-s", "2", "--seed", "5"))
    assert generate(s, out, threads=2, progress=False)["new_frames"] == 0


def _killed_after_one_shard(made, folder: Path) -> Path:
    """The fixture's dataset as a run killed after its first shard leaves it: shard 0, and a manifest
    listing it and saying the dataset is not complete."""
    out, _ = made
    folder.mkdir()
    shutil.copy(out / S.shard_name(0), folder / S.shard_name(0))
    m = json.loads((out / S.MANIFEST).read_text())
    m["shards"], m["complete"] = m["shards"][:1], False
    (folder / S.MANIFEST).write_text(json.dumps(m))
    return folder


def test_an_incomplete_dataset_is_refused_unless_asked(made, tmp_path, capsys):
    """load_dataset and dataset-report refuse a dataset whose manifest is not complete, naming the folder
    and how many shards are missing; allow_incomplete / --allow-incomplete read the shards there."""
    from swimkit.cli import main
    part = _killed_after_one_shard(made, tmp_path / "part")
    missing = rf"{re.escape(str(part))}: an incomplete dataset \(1 of its 2 shards are missing"
    with pytest.raises(S.DatasetError, match=missing):
        S.load_dataset(part)
    ds = S.load_dataset(part, allow_incomplete=True)
    assert ds.num_frames == made[1]["shards"][0]["frames"] < made[1]["summary"]["frames_kept"]
    with pytest.raises(SystemExit, match="dataset-report: " + missing + r".*--allow-incomplete"):
        main(["dataset-report", str(part)])
    assert not (part / "report").exists()
    capsys.readouterr()
    main(["dataset-report", str(part), "--allow-incomplete"])
    row = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert row["complete"] is False and row["shards"] == 1 and (part / "report" / "discards.png").is_file()
    # a manifest written before the flag existed (no "complete") reads as before
    m = json.loads((made[0] / S.MANIFEST).read_text())
    del m["complete"]
    old = tmp_path / "old"
    shutil.copytree(made[0], old)
    (old / S.MANIFEST).write_text(json.dumps(m))
    assert S.load_dataset(old).num_frames == made[1]["summary"]["frames_kept"]


def test_a_resume_removes_the_temporaries_of_killed_writes_and_nothing_else(made, tmp_path):
    """A killed shard or manifest write leaves ``.<name>.tmp<pid>`` (swimkit.files.atomic_write_bytes); the
    next run in the folder removes those, and keeps every file that only looks like one: another name,
    a pid that is no number, no leading dot, a writer still running, a sub-folder's."""
    folder = tmp_path / "ds"
    shutil.copytree(made[0], folder)
    stale = [f".{S.shard_name(1)}.tmp{DEAD_PID}", f".{S.MANIFEST}.tmp{DEAD_PID}", f".{S.shard_name(7)}.tmp{DEAD_PID}"]
    look_alikes = [f".{S.shard_name(1)}.tmp{os.getppid()}", f".{S.shard_name(1)}.tmpx", f"{S.shard_name(1)}.tmp{DEAD_PID}",
                   f".{S.shard_name(1)}.tmp{DEAD_PID}.bak", f".notes.txt.tmp{DEAD_PID}", f".shard-1.npz.tmp{DEAD_PID}",
                   f"report/.{S.MANIFEST}.tmp{DEAD_PID}"]
    (folder / "report").mkdir()
    for name in stale + look_alikes:
        (folder / name).write_bytes(b"half")
    m = generate(tiny(), folder, threads=1, progress=False)
    assert m["complete"] and m["new_frames"] == 0
    assert [n for n in stale if (folder / n).exists()] == []
    assert [n for n in look_alikes if (folder / n).read_bytes() != b"half"] == []
    assert all((folder / sh["file"]).read_bytes() == (made[0] / sh["file"]).read_bytes() for sh in m["shards"])


def test_a_cluster_that_cannot_be_joined_leaves_no_folder_and_is_named(tmp_path, monkeypatch):
    """--ray ADDRESS: a cluster that cannot be joined stops the run before its folder exists; one that
    refuses this process's authentication (Ray 2.60's token default) is named as such, with the fix.
    Ray retries an address nothing answers at for minutes, so those failures are Ray's own errors, raised
    by a stand-in for ray.init (no network); a malformed address goes through Ray itself."""
    ray = pytest.importorskip("ray")
    from swimkit.cluster import ClusterError
    assert not ray.is_initialized()
    with pytest.raises(ClusterError, match="not a Ray address"):
        generate(tiny(), tmp_path / "bad", ray_address="127.0.0.1:notaport", progress=False)
    assert not (tmp_path / "bad").exists()

    def ray_fails(cause: str):
        def init(*args, address=None, **kw):   # what ray.init(address=...) raises (Ray 2.60)
            raise ConnectionError(f"Failed to connect to Ray cluster at {address}") from RuntimeError(cause)
        return init
    monkeypatch.setattr(ray, "init", ray_fails("Failed to connect to GCS. Last connection error: TimedOut: Timed "
                                               "out while waiting for GCS to become available."))
    with pytest.raises(ClusterError, match=r"--ray unreachable\.invalid:6379: no Ray cluster reachable there"):
        generate(tiny(), tmp_path / "new", ray_address="unreachable.invalid:6379", progress=False)
    assert not (tmp_path / "new").exists()
    monkeypatch.setattr(ray, "init", ray_fails(
        "Failed to connect to GCS. Last connection error: Traceback (most recent call last):\n"
        "ray.exceptions.AuthenticationError: RPC error: InvalidAuthToken: Authentication token is missing or "
        "incorrect. Note: RAY_AUTH_MODE is currently 'disabled' (not 'token')."))
    mine = tmp_path / "mine"
    mine.mkdir()   # a folder that was there before the run stays
    with pytest.raises(ClusterError, match=r"did not authenticate this process.*token authentication on by default"
                                           r".*RAY_AUTH_MODE=disabled on every node.*RAY_AUTH_TOKEN") as e:
        generate(tiny(), mine, ray_address="head.invalid:6379", progress=False)
    assert "no Ray cluster reachable" not in str(e.value)
    assert mine.is_dir() and list(mine.iterdir()) == []
