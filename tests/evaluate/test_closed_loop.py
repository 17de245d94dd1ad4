"""The closed-loop stage (swimkit.closed_loop) in miniature: nearest-frame labels, the controls the
runtime built, and two DAgger iterations on the tiny dataset's DD run ending in a controller the runtime
loads and steps. The stage's quality is measured by ``swimkit closed-loop-dd`` and ``swimkit evaluate``
(docs/distillation.md), not here."""
import dataclasses
import json
import math

import numpy as np
import pytest
import torch

from swimkit import layouts as L
from swimkit.closed_loop.dagger import (ClosedLoopConfig, WindowMirror, label_keep, match_weights, train,
                                       training_scene, visited_controls)
from swimkit.closed_loop.labels import DatasetExpert, keep_for
from swimkit.dataset import schema as DS
from swimkit.distil.direct import dataset_controls, export_dd
from swimkit.distil.train_dd import load_model
from swimkit.evaluate.rollout import Record, solo_run
from swimkit.evaluate.scenes import DIRECTION_SECONDS, DIRECTIONS, STRAIGHT_FACTORS, Command, Scene
from swimkit.runtime import Controller
from swimkit.simulate.swimmer_config import load_swimmer


def test_a_recorded_frame_is_labelled_with_its_successor(tiny):
    tmp, _ = tiny
    ds = DS.load_dataset(tmp / "ds")
    expert = DatasetExpert(ds, neighbours=1)
    x, u = ds.frames[DS.STATE].astype(np.float64), dataset_controls(ds).astype(np.float64)
    chain = ds.chains()[0]
    i = chain[:5]
    labels, dist, matched = expert.label(x[i], u[i], keep=0.0)
    np.testing.assert_array_equal(matched[:, 0], i)
    np.testing.assert_allclose(dist, 0.0, atol=1e-9)
    np.testing.assert_allclose(labels, x[i + 1], atol=1e-6)
    # keep = 1: the data's step from where the controller is (a small drift is never corrected)
    off = x[i] + 1e-3
    labels, _, _ = expert.label(off, u[i], keep=1.0)
    np.testing.assert_allclose(labels - off, x[i + 1] - x[i], atol=1e-6)
    # the last frame of a chain has no successor: it is never the match
    last = chain[-1]
    _, k = expert.tree.query(expert.features(x[last:last + 1], u[last:last + 1]))
    assert expert.index[k[0]] != last
    with pytest.raises(ValueError, match="keep"):
        expert.label(x[i], u[i], keep=1.5)
    # k matches: the mean of their labels
    four = DatasetExpert(ds, neighbours=4)
    labels, _, matched = four.label(off, u[i], keep=0.5)
    assert matched.shape == (5, 4)
    np.testing.assert_allclose(labels, (x[matched + 1] + 0.5 * (off[:, None] - x[matched])).mean(1), atol=1e-6)
    per_entry = np.ones(x.shape[1])                                  # the root's velocity snaps, the rest keep
    per_entry[L.body_state_layout(int(ds.manifest["schema"]["joints"]))[L.ROOT_LINEAR_VELOCITY].slice] = 0.0
    labels, _, matched = four.label(off, u[i], keep=per_entry)
    np.testing.assert_allclose(labels, (x[matched + 1] + per_entry * (off[:, None] - x[matched])).mean(1), atol=1e-6)
    assert keep_for(0.0, 1 / 30) == 0.0 and keep_for(1 / 30, 1 / 30) == pytest.approx(0.5)


def test_a_replaying_expert_plays_its_matches_on_between_searches(tiny):
    """replay = R: a search at every R-th step, the matched frames advanced between; a match that would
    leave its chain is searched again."""
    tmp, _ = tiny
    ds = DS.load_dataset(tmp / "ds")
    expert = DatasetExpert(ds, neighbours=2)
    x, u = ds.frames[DS.STATE].astype(np.float64), dataset_controls(ds).astype(np.float64)
    chain = ds.chains()[0]
    held = np.repeat(x[chain[3:4]], 12, 0)            # a body that stays in one recorded pose
    held_u = np.repeat(u[chain[3:4]], 12, 0)
    _, _, every = expert.label(held, held_u, keep=0.0)
    assert (every == every[0]).all()                  # a search every step finds the same frames
    labels, dist, played = expert.label(held, held_u, keep=0.0, replay=5)
    for t in range(12):
        np.testing.assert_array_equal(played[t], every[0] + t % 5)
    np.testing.assert_allclose(labels, x[played + 1].mean(1), atol=1e-6)
    np.testing.assert_allclose(dist[::5], 0.0, atol=1e-9)
    assert np.all(dist[1:5] > 0)                      # the played frames move away from the held pose
    end = chain[-2]                                   # the last frame with a successor
    near_end = np.repeat(x[end - 1:end], 4, 0)
    _, _, m = DatasetExpert(ds, neighbours=1).label(near_end, np.repeat(u[end - 1:end], 4, 0), keep=0.0, replay=4)
    assert m[0, 0] == end - 1 and m[1, 0] == end and m[2, 0] == end - 1   # the chain ends: a fresh search
    with pytest.raises(ValueError, match="replay"):
        expert.label(held, held_u, keep=0.0, replay=0)
    with pytest.raises(ValueError, match="--replay-s"):
        ClosedLoopConfig(base="", out="", replay_s=-1.0).check()


def test_without_the_root_in_the_search_a_drifted_speed_matches_the_recorded_pose(tiny):
    tmp, _ = tiny
    ds = DS.load_dataset(tmp / "ds")
    lay = L.body_state_layout(load_swimmer("five_link"))
    x, u = ds.frames[DS.STATE].astype(np.float64), dataset_controls(ds).astype(np.float64)
    i = ds.chains()[0][10:15]
    drifted = x[i].copy()
    lay.set(drifted, L.ROOT_LINEAR_VELOCITY, lay.get(drifted, L.ROOT_LINEAR_VELOCITY) * 1.6)   # swims 60 % fast
    cfg = ClosedLoopConfig(base="", out="", root_match_weight=0.0)
    w = match_weights(cfg, lay)
    assert w[lay[L.ROOT_LINEAR_VELOCITY].slice].max() == 0 and w[lay[L.JOINT_ANGLES].slice].min() == 1
    blind = DatasetExpert(ds, neighbours=1, state_weights=w)
    _, dist, matched = blind.label(drifted, u[i], keep=0.0)
    np.testing.assert_array_equal(matched[:, 0], i)          # the pose and the command find the recorded frame
    np.testing.assert_allclose(dist, 0.0, atol=1e-9)
    _, dist, _ = DatasetExpert(ds, neighbours=1).label(drifted, u[i], keep=0.0)
    assert np.all(dist > 0)                                   # with the root in the search, the speed counts
    with pytest.raises(ValueError, match="state_weights"):
        DatasetExpert(ds, state_weights=-w)
    with pytest.raises(ValueError, match="--root-match-weight"):
        ClosedLoopConfig(base="", out="", root_match_weight=-1.0).check()


def test_the_root_velocities_snap_to_the_data_the_joints_decay():
    lay = L.body_state_layout(4)
    keep = label_keep(ClosedLoopConfig(base="", out="", half_life_s=0.3, root_half_life_s=0.0), lay)
    for name in (L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY, L.COM_VELOCITY):
        assert np.all(keep[lay[name].slice] == 0.0)
    assert np.allclose(keep[lay[L.JOINT_ANGLES].slice], 0.5 ** (1 / 9))


def test_the_window_mirror_reflects_half_a_batch_and_is_its_own_inverse():
    spec = load_swimmer("five_link")
    state = L.body_state_layout(spec)
    control = L.controller_control_layout(L.KIND_DIRECT_DISTILLATION, speed=True)
    m = WindowMirror(spec, state, control)
    gen = torch.Generator().manual_seed(0)
    s, u = torch.randn(64, 5, state.total, generator=gen), torch.randn(64, 5, control.total, generator=gen)
    ms, mu, my = m.apply(np.random.default_rng(1), s, u, s.clone())
    flipped = ~torch.isclose(ms, s).all(-1).all(-1)
    assert 16 < int(flipped.sum()) < 48 and torch.equal(ms, my)
    f = flipped.nonzero()[0, 0]
    assert torch.allclose(state.get(ms[f], L.JOINT_ANGLES), -state.get(s[f], L.JOINT_ANGLES))   # joints on the midline
    assert torch.allclose(state.get(ms[f], L.ROOT_ANGULAR_VELOCITY), -state.get(s[f], L.ROOT_ANGULAR_VELOCITY))
    assert torch.allclose(control.get(mu[f], L.TARGET_DIRECTION), control.get(u[f], L.TARGET_DIRECTION) * torch.tensor([1.0, -1.0]))
    assert torch.allclose(control.get(mu[f], L.DESIRED_SPEED), control.get(u[f], L.DESIRED_SPEED))
    index, scale = m.parts[0]
    assert torch.allclose(ms[f][..., index] * scale, s[f])           # reflected twice: the window again


def test_visited_controls_are_the_command_in_the_root_frame():
    steps = 4
    root = np.zeros((steps + 1, 1, 3))
    root[:, 0, 2] = math.pi / 2                     # facing +y
    rec = Record(dt=1 / 30, root=root, links=np.zeros((steps + 1, 1, 2, 3)), joints=np.zeros((steps + 1, 1, 1)),
                 joint_velocities=np.zeros((steps + 1, 1, 1)), projected=np.zeros((steps + 1, 1), bool),
                 end=np.array([steps]))
    scene = Scene("s", steps / 30, runs=((Command(0.0, "direction", (2.0, 0.0, 0.9)),
                                          Command(2 / 30, "direction", (0.0, 1.0, 0.1))),))
    u = visited_controls(scene, rec, speed_range=(0.2, 0.5))
    lay = L.controller_control_layout(L.KIND_DIRECT_DISTILLATION, speed=True)
    np.testing.assert_allclose(lay.get(u[:2, 0], L.TARGET_DIRECTION), [[0.0, -1.0]] * 2, atol=1e-6)  # +x is to the right
    np.testing.assert_allclose(lay.get(u[2:, 0], L.TARGET_DIRECTION), [[1.0, 0.0]] * 3, atol=1e-6)   # +y straight ahead
    np.testing.assert_allclose(lay.get(u[:, 0], L.DESIRED_SPEED)[:, 0], [0.5, 0.5, 0.2, 0.2, 0.2])   # clamped
    with pytest.raises(ValueError, match="direction commands"):
        visited_controls(Scene("p", 0.1, (Command(0.0, "path", (np.zeros((2, 2)), 0.2)),)), rec, None)


def test_start_ups_head_between_the_evaluations_directions_then_take_commands():
    cfg = ClosedLoopConfig(base="", out="", runs=2, startups=DIRECTIONS, seconds=30.0)
    scene, groups = training_scene(1, cfg, pace=0.3, takes_speed=True)
    runs = scene.run_commands()
    assert [len(groups[k]) for k in ("straight", "startups", "commands")] == [3, DIRECTIONS, 2]
    assert sorted(i for g in groups.values() for i in g) == list(range(len(runs)))
    step = 2 * math.pi / DIRECTIONS
    for j, i in enumerate(groups["startups"]):
        first, *later = runs[i]
        angle = math.atan2(first.args[1], first.args[0]) % (2 * math.pi)
        assert first.time_s == 0.0 and abs((angle % step) - step / 2) < 1e-9      # never an evaluated direction
        assert first.args[2] == pytest.approx(0.3 * STRAIGHT_FACTORS[j % len(STRAIGHT_FACTORS)])
        assert later and all(DIRECTION_SECONDS <= c.time_s < 30.0 for c in later)
    # another iteration draws other command sequences, the same start-ups
    scene2, _ = training_scene(2, cfg, pace=0.3, takes_speed=True)
    assert scene2.run_commands()[groups["startups"][0]][0] == runs[groups["startups"][0]][0]
    assert scene2.run_commands()[groups["commands"][0]] != runs[groups["commands"][0]]
    assert not training_scene(1, dataclasses.replace(cfg, startups=0), 0.3, True)[1]["startups"]


def test_two_iterations_fine_tune_a_controller_the_runtime_runs(tiny):
    tmp, _ = tiny
    cfg = ClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "cl"), iterations=2, steps=4, runs=1, seconds=6.0,
                           startups=2)
    result = train(cfg, progress=False)
    rows = [json.loads(x) for x in (tmp / "cl" / "iterations.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [0, 1, 2] and rows[-1]["final"] and result["iterations"] == 2
    assert rows[1]["visited_frames"] > rows[0]["visited_frames"] > 0     # DAgger aggregates the iterations
    for r in rows:
        assert r["label_distance_p90"] >= r["label_distance_p50"] >= 0
        assert r["root_gap_m_s_p90"] >= r["root_gap_m_s_p50"] >= 0
        assert list(r["straight_bend_rad_median"]) == ["1.0"]   # one straight run, at the pace: the tiny DD takes no speed
    base, tuned = load_model(tmp / "run"), load_model(tmp / "cl")
    assert any(not torch.equal(a, b) for a, b in zip(base.state_dict().values(), tuned.state_dict().values()))
    meta = json.loads((tmp / "cl" / "config.json").read_text())
    assert meta["closed_loop"]["iterations"] == 2 and meta["config"]["dataset"] == str(tmp / "ds")   # publish-dd reads these
    with pytest.raises(ValueError, match="--resume"):
        train(cfg, progress=False)
    again = train(cfg, resume=True, progress=False)       # a finished run resumes to the same model
    assert all(torch.equal(a, b) for a, b in zip(tuned.state_dict().values(), load_model(tmp / "cl").state_dict().values()))
    assert again["iterations"] == 2
    more = train(dataclasses.replace(cfg, iterations=3), resume=True, progress=False)   # a run given more rounds
    rows = [json.loads(x) for x in (tmp / "cl" / "iterations.jsonl").read_text().splitlines()]
    assert more["iterations"] == 3 and [r["iteration"] for r in rows] == [0, 1, 2, 3] and rows[-1]["final"]
    assert not rows[2].get("final") and rows[2]["visited_frames"] > rows[1]["visited_frames"]
    with pytest.raises(ValueError, match="it has done 3"):
        train(dataclasses.replace(cfg, iterations=2), resume=True, progress=False)
    with pytest.raises(ValueError, match="half_life_s"):
        train(dataclasses.replace(cfg, iterations=3, half_life_s=0.1), resume=True, progress=False)
    tuned = load_model(tmp / "cl")
    ds = DS.load_dataset(tmp / "ds")
    path = export_dd(tuned, load_swimmer("five_link"), ds.frames[DS.STATE], str(tmp / "cl.onnx"), nominal_speed=0.2,
                     control_rate_hz=30.0, speed_range=ds.speed_range)
    ctrl = Controller.load(path)
    try:
        rec, _ = solo_run(ctrl, 30, lambda w, sw, t: w.set_direction(sw, 1.0, 0.0, 0.2))
    finally:
        ctrl.close()
    assert np.all(np.isfinite(rec.root)) and np.ptp(rec.joints[:, 0], axis=0).max() > 0


def test_bad_settings_name_their_option(tiny):
    tmp, _ = tiny
    with pytest.raises(ValueError, match="--half-life-s"):
        train(ClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "bad"), half_life_s=-1.0), progress=False)
    with pytest.raises(ValueError, match="--neighbours"):
        train(ClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "bad"), neighbours=0), progress=False)
    with pytest.raises(FileNotFoundError, match="not a finished distil-dd run"):
        train(ClosedLoopConfig(base=str(tmp / "nothing"), out=str(tmp / "bad")), progress=False)
