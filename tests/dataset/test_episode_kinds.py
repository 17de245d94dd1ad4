"""Episode kinds of a motion dataset (``--episode-mix``): the default makes the classic shards it always
made; game-rate episodes change command every 0.5-3 s and school-like ones steer smoothly, without a
fluid reset inside an episode; the mix's shares; resuming; the discard rule per kind; the report.

Tiny datasets at a coarse grid of the shipped five_link gait policy (speed-conditioned, so that the
desired speed changes too); docs/dataset.md has the full-size run.
"""
from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from swimkit.dataset import schema as S
from swimkit.dataset.generate import (DatasetSettings, generate, judge_numbers, kind_of, load_policy, make_shard,
                                      parse_mix)

ROOT = Path(__file__).resolve().parents[2]
SIMPLE = str(ROOT / "models" / "five_link" / "gait_policy_simplified.pt")   # no speed input
SPEED = str(ROOT / "models" / "five_link" / "gait_policy.pt")               # speed-conditioned
MIX = "classic=0.34,game=0.33,school=0.33"


def tiny(**kw) -> DatasetSettings:
    base = dict(swimmer="five_link", policy=SPEED, grid=24, frames=720, shard_frames=360, sims=3,
                min_episode_s=2.0, max_episode_s=4.0, seed=3, episode_mix=MIX)
    base.update(kw)
    return DatasetSettings(**base)


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """A mixed dataset, made while counting the task's resets (each one also resets the fluid)."""
    from swimkit.simulate.task import SwimTask
    out = tmp_path_factory.mktemp("mixed")
    resets = []
    real = SwimTask.reset_one
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(SwimTask, "reset_one", lambda self, i, options=None: (resets.append(i), real(self, i, options))[1])
        m = generate(tiny(), out, threads=2, progress=False)
    return out, m, len(resets)


def world_goal(ds: S.Dataset, rows: np.ndarray) -> np.ndarray:
    """The commanded goal's world angle at each frame (target_direction is in the root frame)."""
    t = ds.frames[S.TARGET][rows].astype(np.float64)
    return np.unwrap(np.arctan2(t[:, 1], t[:, 0]) + ds.frames[S.ROOT_POSE][rows, 2])


def kept_of(ds: S.Dataset, kind: str):
    ep = ds.episodes
    sel = ep[S.EP_KEPT] & (S.episode_kind(ep) == S.EPISODE_KINDS.index(kind))
    return [np.nonzero(ds.frames[S.EPISODE] == e)[0] for e in ep[S.EP_ID][sel]]


def test_the_default_makes_the_classic_shards(tmp_path):
    """Classic only, however written and whatever the other kinds' options, gives the bytes of the default
    settings; their shard key names none of the new options (so datasets made before them resume); a
    mixed dataset's key has them."""
    base = dict(policy=SIMPLE, frames=150, shard_frames=150, sims=2)
    _, pb = load_policy(SIMPLE, "five_link")
    default = make_shard(DatasetSettings(swimmer="five_link", policy=SIMPLE, grid=24, frames=150, shard_frames=150,
                                         sims=2, min_episode_s=1.0, max_episode_s=2.0, seed=3), 0, pb)
    for kw in (dict(episode_mix="classic=1"),
               dict(episode_mix="classic=1,game=0,school=0", min_command_s=0.2, max_command_s=0.4,
                    school_turn_deg_s=90.0, school_tau_s=0.5)):
        s = tiny(**base, min_episode_s=1.0, max_episode_s=2.0, **kw)
        assert not s.records_kinds and make_shard(s, 0, pb, threads=2) == default
    import io
    with np.load(io.BytesIO(default)) as z:
        key = json.loads(z["settings"].tobytes().decode())
        assert S.EP_KIND not in z.files
    new = ("episode_mix", "min_command_s", "max_command_s", "school_turn_deg_s", "school_tau_s")
    assert not set(new) & set(key)
    mk = tiny(episode_mix="classic=0.5,game=0.5").content_key("sha", 0)
    assert mk["episode_mix"] == {"classic": 0.5, "game": 0.5} and "min_command_s" in mk and "school_tau_s" not in mk
    assert mk == tiny(episode_mix="game=0.5,classic=0.50", school_tau_s=9.0).content_key("sha", 0)


def test_a_mixed_shard_does_not_depend_on_threads_and_has_every_kind(mixed):
    out, m, _ = mixed
    _, pb = load_policy(SPEED, "five_link")
    assert make_shard(tiny(), 1, pb, threads=1) == (out / S.shard_name(1)).read_bytes()
    ds = S.load_dataset(out)
    assert ds.manifest["schema"]["episode_kinds"] == list(S.EPISODE_KINDS)
    kinds = S.episode_kind(ds.episodes)
    assert [int(kind_of(int(s), parse_mix(MIX)) == S.EPISODE_KINDS[k]) for s, k in
            zip(ds.episodes[S.EP_SEED], kinds)] == [1] * kinds.size
    for kind in S.EPISODE_KINDS:
        assert kept_of(ds, kind), kind
    assert m["summary"]["episodes_by_kind"] == S.by_kind(ds.episodes)


def test_game_episodes_change_command_every_half_to_three_seconds_without_a_fluid_reset(mixed):
    """Inside a game episode the goal (and the desired speed) jumps at gaps of 0.5-3 s, and only there;
    the policy sees each new goal eased in from the heading it has then, as an episode's first; the task
    was reset once per episode (a reset clears the fluid), while commands changed inside episodes."""
    out, _, resets = mixed
    ds = S.load_dataset(out)
    dt = ds.manifest["control_dt"]
    lo, hi = round(0.5 / dt), round(3.0 / dt)
    alpha = 0.05   # the policy's slerp rate (run config aids)
    changes = 0
    for rows in kept_of(ds, "game"):
        g = world_goal(ds, rows)
        jump = np.nonzero(np.abs(np.diff(g)) > 1e-4)[0] + 1           # frames a new goal is in force
        v = ds.frames[S.DESIRED_SPEED][rows]
        assert np.array_equal(np.nonzero(np.diff(v) != 0)[0] + 1, jump)
        gaps = np.diff(np.concatenate([[0], jump]))
        assert np.all((gaps >= lo) & (gaps <= hi)), gaps
        assert rows.size - (jump[-1] if jump.size else 0) <= hi
        for f in np.concatenate([[0], jump]):   # the eased goal: alpha of the way from the heading
            t, p = ds.frames[S.TARGET][rows[f]], ds.frames[S.POLICY_TARGET][rows[f]]
            a = math.atan2(t[1], t[0])
            if abs(a) < 3.0:
                assert math.atan2(p[1], p[0]) == pytest.approx(alpha * a, abs=1e-4)
        changes += jump.size
    assert changes > 0
    # every recorded episode began with a reset; the only others: episodes started in the step a shard filled
    episodes = ds.episodes[S.EP_ID].size
    assert episodes <= resets <= episodes + 2 * (tiny().sims - 1)


def test_school_episodes_steer_smoothly_within_the_speed_range(mixed):
    """A school episode starts at the heading, and its goal turns every step by at most twice the turn
    rate's std per step; its desired speed varies inside the trained range."""
    ds = S.load_dataset(mixed[0])
    dt = ds.manifest["control_dt"]
    bound = 2 * math.radians(DatasetSettings.school_turn_deg_s) * dt
    for rows in kept_of(ds, "school"):
        assert np.allclose(ds.frames[S.TARGET][rows[0]], [1.0, 0.0], atol=1e-6)
        turn = np.abs(np.diff(world_goal(ds, rows)))
        assert turn.max() <= bound + 1e-5 and np.all(turn > 0)
        v = ds.frames[S.DESIRED_SPEED][rows]
        assert ds.speed_range[0] - 1e-6 <= v.min() < v.max() <= ds.speed_range[1] + 1e-6
    sch = S.episode_kind(ds.episodes) == S.EPISODE_KINDS.index("school")
    assert np.all(ds.episodes[S.EP_RELATIVE_ANGLE][sch] == 0)


def test_the_mix_shares_hold_over_many_episodes():
    mix = parse_mix("classic=0.5,game=0.3,school=0.2")
    seeds = np.random.SeedSequence(7).generate_state(20_000)
    kinds = [kind_of(int(s), mix) for s in seeds]
    for kind, share in mix.items():
        assert kinds.count(kind) / len(kinds) == pytest.approx(share, abs=0.015)
    assert kind_of(5, parse_mix("game=1")) == "game"


@pytest.mark.parametrize("text, why", [("classic=0.5,game=0.6", "the shares sum to 1.1, not 1"),
                                       ("classic=0.5,fish=0.5", "unknown episode kind 'fish'"),
                                       ("classic", "'classic' is not kind=share"),
                                       ("classic=1,classic=0", "classic given twice"),
                                       ("classic=x", r"the share of classic must be a number in \[0, 1\], got .x.")])
def test_a_bad_mix_names_the_flag(text, why, tmp_path):
    from swimkit.cli import main
    with pytest.raises(SystemExit, match=rf"make-dataset: --episode-mix '{text}': {why}"):
        main(["make-dataset", "--swimmer", "five_link", "--episode-mix", text, "--out", str(tmp_path / "x"), "--quiet"])
    assert not (tmp_path / "x").exists()


def test_a_mixed_dataset_resumes_and_refuses_another_mix(mixed, tmp_path):
    out = mixed[0]
    part = tmp_path / "part"
    part.mkdir()
    shutil.copy(out / S.shard_name(0), part / S.shard_name(0))
    made = []
    m = generate(tiny(), part, threads=2, progress=False, on_shard=made.append)
    assert made == [1] and m["complete"]
    assert all((part / S.shard_name(k)).read_bytes() == (out / S.shard_name(k)).read_bytes() for k in range(2))
    assert generate(tiny(), part, threads=2, progress=False)["new_frames"] == 0
    for other in (tiny(episode_mix="classic=1"), tiny(episode_mix="classic=0.5,game=0.5"), tiny(school_tau_s=1.0)):
        with pytest.raises(S.DatasetError, match="other settings"):
            generate(other, part, threads=1, progress=False)


def test_each_kind_is_judged_against_its_own_kind(mixed):
    """The classic episodes of a mixed dataset follow the thesis' rule against the classic episodes alone
    (per m/s requested); a game episode's rate is the mean of its commands' slopes."""
    ep = S.load_dataset(mixed[0]).episodes
    kind = S.episode_kind(ep)
    judged = S.judged(ep)
    for shard in np.unique(ep[S.EP_ID] // 1_000_000):
        history = {"mean": [], "rate": []}
        idx = np.nonzero((ep[S.EP_ID] // 1_000_000 == shard) & judged & (kind == 0))[0]
        for k in idx[np.argsort(ep[S.EP_ID][idx], kind="stable")]:
            m, r = ep[S.EP_MEAN_REWARD][k] / ep[S.EP_DESIRED_SPEED][k], ep[S.EP_REWARD_RATE][k] / ep[S.EP_DESIRED_SPEED][k]
            below = bool(history["mean"]) and m < np.mean(history["mean"]) and r < np.mean(history["rate"])
            assert bool(ep[S.EP_KEPT][k]) == (not below)
            history["mean"].append(m)
            history["rate"].append(r)
    # two commands, the reward climbing at 1/s after each, dropping at the change: rate 1, not the whole line's
    dt = 0.1
    r = np.concatenate([2.0 + np.arange(10) * dt, np.arange(20) * dt])
    mean, rate = judge_numbers(r, np.ones(30), dt, [10])
    assert rate == pytest.approx(1.0) and mean == pytest.approx(r.mean())
    assert judge_numbers(r, np.full(30, 0.5), dt, [10])[1] == pytest.approx(2.0)
    assert np.polyfit(np.arange(30) * dt, r, 1)[0] < 0   # the whole line falls


def test_the_report_counts_each_kind(mixed, capsys):
    from swimkit.cli import main
    out = mixed[0]
    main(["dataset-report", str(out), "--out", str(out / "report")])
    row = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    ep = S.load_dataset(out).episodes
    counts = np.bincount(S.episode_kind(ep), minlength=3)
    assert [row["episodes_by_kind"][k]["episodes"] for k in S.EPISODE_KINDS] == counts.tolist()
    assert sum(r["frames_kept"] for r in row["episodes_by_kind"].values()) == row["frames_kept"]
    assert (out / "report" / "episode_kinds.png").is_file()
