"""closed-loop-mm (swimkit.closed_loop.mm_dagger) in miniature, on the tiny dataset: the control and phase the
runtime fed a motion-matching network rebuilt from its record, the dataset's labels of recorded frames,
and two DAgger iterations ending in a run folder publish-mm's export takes and a controller the runtime
steps. The stage's quality is measured by ``swimkit closed-loop-mm`` and ``swimkit evaluate``
(docs/motion_matching.md), not here."""
import dataclasses
import json

import numpy as np
import pytest
import torch

from swimkit import layouts as L
from swimkit.closed_loop.labels import DatasetExpert
from swimkit.closed_loop.beat import BEAT_SLACK, BeatTable, beat_gap, fit_beat_table, window_beat
from swimkit.closed_loop.pace import pace_gap
from swimkit.closed_loop.tie import fit_pose_to_root, mm_free_run, mm_tie_gap
from swimkit.closed_loop.mm_dagger import (MMClosedLoopConfig, PhaseExpert, future_samples, mirror_rollout, replay_phase, rollout_mm,
                                           teacher_mm_windows, train, visited_layout, visited_mm_controls)
from swimkit.dataset import schema as DS
from swimkit.distil import mm as M
from swimkit.distil.direct import dataset_controls
from swimkit.distil.export import export_run
from swimkit.distil.phase import PhaseConfig, load_phase_model, train_phase
from swimkit.distil.train_mm import MMConfig, MMData, load_mm, train as train_mm
from swimkit.evaluate.rollout import solo_run
from swimkit.evaluate.scenes import Command, Scene
from swimkit.gait.teacher import Teacher
from swimkit.runtime import Controller
from swimkit.simulate.swimmer_config import load_swimmer

from evaluate_helpers import TEACHER


@pytest.fixture(scope="module")
def mm_run(tiny):
    """A periodic autoencoder and a motion-matching controller trained a few steps on the tiny dataset."""
    tmp, _ = tiny
    train_phase(PhaseConfig(str(tmp / "ds"), str(tmp / "phase"), channels=2, window=11, hidden=8, kernel=3,
                            batch=16, steps=20, eval_every=10, seed=1), progress=False)
    cfg = MMConfig(str(tmp / "ds"), str(tmp / "phase"), str(tmp / "mm"), experts=2, hidden=16, gate_hidden=8,
                   transform=16, window=6, batch=8, steps=20, eval_every=10, seed=1)
    train_mm(cfg, progress=False)
    return tmp, cfg


def snapping_expert(tmp, cfg):
    """The tiny dataset, the MM run's model, its training data and an expert of one match that snaps."""
    ds = DS.load_dataset(tmp / "ds")
    model = load_mm(tmp / "mm")
    data = MMData(ds, load_phase_model(tmp / "phase"), cfg.window, cfg.validation_frames, cfg.seed)
    return ds, model, data, PhaseExpert(DatasetExpert(ds, neighbours=1, eligible=data.ok), data, model,
                                        keep=np.zeros(13), keep_phase=0.0, replay=1)


def test_the_rebuilt_control_and_phase_are_what_the_runtime_fed_the_network(mm_run):
    tmp, cfg = mm_run
    ds = DS.load_dataset(tmp / "ds")
    model = load_mm(tmp / "mm")
    scene = Scene("turns", 3.0, runs=((Command(0.0, "direction", (1.0, 0.0, 0.2)),
                                       Command(1.0, "direction", (-0.3, 1.0, 0.35))),
                                      (Command(0.0, "direction", (0.0, -1.0, 0.1)),)))
    rec = rollout_mm(model, load_swimmer("five_link"), ds, scene, tmp, projection=False)
    controls = visited_mm_controls(scene, rec, model.control_layout)
    replay = replay_phase(model, rec.states, controls)
    S = model.state_layout
    # without the projection the runtime's next state is the network's prediction on the rebuilt inputs
    # (the joint limits aside), so a wrong past or desired trajectory or a wrong phase would show here
    free = ~rec.projected[1:]
    assert free.all()
    for name in (L.ROOT_LINEAR_VELOCITY, L.ROOT_ANGULAR_VELOCITY, L.JOINT_VELOCITIES):
        gap = np.abs(S.get(replay["next_state"], name) - S.get(rec.states[1:], name))[free]
        assert np.percentile(gap, 95) < 1e-3, name
    # the desired trajectory is the command's velocity in the root frame; the first past sample a new
    # swimmer has is its start, at rest
    D = L.TRAJECTORY_SAMPLE
    desired = model.control_layout.get(controls, L.DESIRED_TRAJECTORY).reshape(*controls.shape[:2], -1, D.total)
    speed = np.linalg.norm(D.get(desired, L.SAMPLE_VELOCITY), axis=-1)
    np.testing.assert_allclose(speed[:30, 0], 0.2, atol=1e-5)
    np.testing.assert_allclose(speed[30:, 0], 0.35, atol=1e-5)
    past = model.control_layout.get(controls, L.PAST_TRAJECTORY).reshape(*controls.shape[:2], -1, D.total)
    np.testing.assert_allclose(D.get(past[0], L.SAMPLE_VELOCITY), 0.0)
    assert np.abs(D.get(past[-1], L.SAMPLE_VELOCITY)).max() > 0.01


def test_a_recorded_frame_is_labelled_with_its_successors_phase_and_its_future(mm_run):
    tmp, cfg = mm_run
    ds, model, data, expert = snapping_expert(tmp, cfg)
    i = np.nonzero(data.ok)[0][:5]
    x, u = ds.frames[DS.STATE][i].astype(np.float64), dataset_controls(ds)[i].astype(np.float64)
    recurrent = M.recurrent_value(model.recurrent, data.features[i].numpy(), data.frequency[i].numpy())
    labels, dist, matched = expert.label(x, u, recurrent)
    np.testing.assert_array_equal(matched[:, 0], i)
    O = model.output
    np.testing.assert_allclose(O.get(labels, M.OUT_STATE), ds.frames[DS.STATE][i + 1], atol=1e-5)
    np.testing.assert_allclose(O.get(labels, M.OUT_TRAJECTORY), data.future[i].numpy(), atol=1e-5)
    np.testing.assert_allclose(O.get(labels, L.PHASE_FREQUENCY), data.frequency[i + 1].numpy(), atol=1e-5)
    # frames without a full trajectory or phase window are never matched
    assert not np.isin(np.nonzero(~data.ok)[0], expert.expert.index).any()
    # keep = 1: the phase keeps its own offset and only takes the data's step
    # replay 3: a held pose is labelled with how its match goes on, then searched again
    played = PhaseExpert(expert.expert, data, model, keep=np.zeros(13), keep_phase=0.0, replay=3)
    held = np.repeat(x[:1], 4, 0)
    labels, _, matched = played.label(held, np.repeat(u[:1], 4, 0), np.repeat(recurrent[:1], 4, 0))
    np.testing.assert_array_equal(matched[:, 0], i[0] + np.array([0, 1, 2, 0]))
    np.testing.assert_allclose(O.get(labels, M.OUT_TRAJECTORY), data.future[matched[:, 0]].numpy(), atol=1e-5)
    keep1 = PhaseExpert(expert.expert, data, model, keep=np.zeros(13), keep_phase=1.0, replay=1)
    shifted = recurrent.copy()
    model.recurrent.set(shifted, L.PHASE_FREQUENCY, model.recurrent.get(recurrent, L.PHASE_FREQUENCY) + 0.25)
    labels, _, _ = keep1.label(x, u, shifted)
    np.testing.assert_allclose(O.get(labels, L.PHASE_FREQUENCY), data.frequency[i + 1].numpy() + 0.25, atol=1e-5)


def test_the_teachers_windows_join_the_controllers_run_and_are_labelled_by_the_teacher(mm_run):
    tmp, cfg = mm_run
    ds, model, data, expert = snapping_expert(tmp, cfg)
    scene = Scene("turns", 2.5, runs=((Command(0.0, "direction", (1.0, 0.0, 0.2)),
                                       Command(1.2, "direction", (-0.3, 1.0, 0.35))),))
    rec = rollout_mm(model, load_swimmer("five_link"), ds, scene, tmp, projection=False)
    controls = visited_mm_controls(scene, rec, model.control_layout)
    recurrent = replay_phase(model, rec.states, controls)["recurrent"]
    x, u, y = teacher_mm_windows(Teacher.load(TEACHER), model, expert, scene, rec, recurrent, ds.speed_range,
                                 cfg.window, 30, grid=24, hydro="cfd")
    starts = [31, 61]                                                     # a second of history, then every 30 steps
    V, O, C = visited_layout(model), model.output, model.control_layout
    assert x.shape == (2, cfg.window + 1, V.total) and u.shape[:2] == y.shape[:2] == (2, cfg.window + 1)
    # row 0 is the controller's own step: its state, its phase, its past trajectory and the command in force
    np.testing.assert_allclose(V.get(x[:, 0], "state"), rec.states[starts, 0], atol=1e-6)
    np.testing.assert_allclose(V.get(x[:, 0], L.PHASE_SIN), model.recurrent.get(recurrent[starts, 0], L.PHASE_SIN), atol=1e-6)
    np.testing.assert_allclose(u[:, 0], controls[starts, 0], atol=1e-5)
    # later rows are the teacher's: each label's state is the next row's input, its future the teacher's path
    np.testing.assert_allclose(O.get(y[:, 2:], "state"), V.get(x[:, 2:], "state"), atol=1e-6)
    assert not np.allclose(V.get(x[:, 1:], "state"), rec.states[[s + 1 for s in starts], 0][:, None], atol=1e-3)
    # row 1's future 1/6 s on: the teacher's next 5 steps, their root-frame step velocities integrated
    fut = O.get(y[:, 2], M.OUT_TRAJECTORY).reshape(2, len(M.FUTURE_TIMES), 4)
    S = model.state_layout
    v, w = S.get(V.get(x[:, 2:7], "state"), L.ROOT_LINEAR_VELOCITY), S.get(V.get(x[:, 2:7], "state"), L.ROOT_ANGULAR_VELOCITY)[..., 0]
    h = np.cumsum(w, 1) / 30.0 - 0.5 * w / 30.0                          # each step's mid-heading from row 1's
    ahead = np.stack([np.cos(h) * v[..., 0] - np.sin(h) * v[..., 1], np.sin(h) * v[..., 0] + np.cos(h) * v[..., 1]], -1).sum(1) / 30.0
    np.testing.assert_allclose(fut[:, 0, :2], ahead, atol=2e-3)
    assert np.all(np.isfinite(y)) and np.all(np.isfinite(u))
    with pytest.raises(ValueError):
        future_samples(rec, future_times=(10.0,))                        # longer than the record


def test_two_iterations_fine_tune_an_mm_controller_publish_mm_exports_and_the_runtime_runs(mm_run):
    tmp, _ = mm_run
    cfg = MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "clmm"), iterations=2, steps=3, runs=1,
                             startups=1, seconds=6.0, teacher_every_s=2.0)
    result = train(cfg, progress=False)
    rows = [json.loads(x) for x in (tmp / "clmm" / "iterations.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [0, 1, 2] and rows[-1]["final"] and result["iterations"] == 2
    assert rows[1]["teacher_windows"] > rows[0]["teacher_windows"] > 0 and rows[0]["teacher_loss"] > 0
    assert rows[1]["visited_frames"] > rows[0]["visited_frames"] > 0     # DAgger aggregates the iterations
    denser = train(dataclasses.replace(cfg, out=str(tmp / "clmm_slow"), iterations=1, steps=1, teacher_slow_every_s=0.5),
                   progress=False)                         # the straight run at half the pace asks less than it
    assert denser["rows"][0]["teacher_windows"] > rows[0]["teacher_windows"]
    for r in rows:
        assert r["label_distance_p90"] >= r["label_distance_p50"] >= 0
        assert 0 <= r["commands_projection_share"] <= 1
    base, tuned = load_mm(tmp / "mm"), load_mm(tmp / "clmm")
    assert any(not torch.equal(a, b) for a, b in zip(base.state_dict().values(), tuned.state_dict().values()))
    np.testing.assert_array_equal(tuned.start_recurrent, base.start_recurrent)
    meta = json.loads((tmp / "clmm" / "config.json").read_text())
    assert meta["closed_loop"]["iterations"] == 2 and meta["config"]["phase"] == str(tmp / "phase")  # publish-mm reads these
    with pytest.raises(ValueError, match="--resume"):
        train(cfg, progress=False)
    again = train(cfg, resume=True, progress=False)       # a finished run resumes to the same model
    assert again["iterations"] == 2
    assert all(torch.equal(a, b) for a, b in zip(tuned.state_dict().values(), load_mm(tmp / "clmm").state_dict().values()))
    train(dataclasses.replace(cfg, iterations=3), resume=True, progress=False)    # a run given one more round
    rows = [json.loads(x) for x in (tmp / "clmm" / "iterations.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [0, 1, 2, 3] and rows[2]["visited_frames"] > rows[1]["visited_frames"]
    with pytest.raises(ValueError, match="control_weight"):
        train(dataclasses.replace(cfg, iterations=3, control_weight=1.0), resume=True, progress=False)
    card = export_run(tmp / "clmm", str(tmp / "clmm.onnx"))           # what publish-mm exports and checks
    assert card["max_abs_diff_vs_torch_300_steps"] < 1e-3
    ctrl = Controller.load(str(tmp / "clmm.onnx"))
    try:
        rec, _ = solo_run(ctrl, 30, lambda w, sw, t: w.set_direction(sw, 1.0, 0.0, 0.2))
    finally:
        ctrl.close()
    assert np.all(np.isfinite(rec.root)) and np.ptp(rec.joints[:, 0], axis=0).max() > 0


def test_a_mirrored_rollout_is_the_reflected_run_and_doubles_the_visited_windows(mm_run):
    tmp, _ = mm_run
    spec = load_swimmer("five_link")
    scene = Scene("turns", 1.0, runs=((Command(0.0, "direction", (1.0, 0.5, 0.2)),
                                       Command(0.5, "direction", (0.0, -1.0, 0.3))),))
    model = load_mm(tmp / "mm")
    rec = rollout_mm(model, spec, DS.load_dataset(tmp / "ds"), scene, tmp)
    msc, mrec = mirror_rollout(scene, rec, spec)
    assert [c.args for c in msc.runs[0]] == [(1.0, -0.5, 0.2), (0.0, 1.0, 0.3)]
    np.testing.assert_array_equal(mrec.root[..., 1], -rec.root[..., 1])
    np.testing.assert_array_equal(mrec.root[..., 2], -rec.root[..., 2])
    S = L.body_state_layout(spec)
    for name, part in ((L.JOINT_ANGLES, slice(None)), (L.ROOT_LINEAR_VELOCITY, 1), (L.ROOT_ANGULAR_VELOCITY, slice(None))):
        np.testing.assert_array_equal(S.get(mrec.states, name)[..., part], -S.get(rec.states, name)[..., part])
    np.testing.assert_array_equal(S.get(mrec.states, L.ROOT_LINEAR_VELOCITY)[..., 0], S.get(rec.states, L.ROOT_LINEAR_VELOCITY)[..., 0])
    back_scene, back = mirror_rollout(msc, mrec, spec)   # twice is the run itself (a chain: no joints swap)
    np.testing.assert_array_equal(back.states, rec.states)
    assert back_scene.runs == scene.runs
    # the reflected run's controls are the real run's reflected: the desired trajectory's y and vy negated
    u, mu = visited_mm_controls(scene, rec, model.control_layout), visited_mm_controls(msc, mrec, model.control_layout)
    des, mdes = (model.control_layout.get(x, L.DESIRED_TRAJECTORY).reshape(*x.shape[:2], -1, 4) for x in (u, mu))
    np.testing.assert_allclose(mdes, des * np.array([1.0, -1.0, 1.0, -1.0]), atol=1e-6)
    plain = MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "clmm_plain"), iterations=1, steps=1, runs=1,
                               startups=0, seconds=6.0)
    one = train(plain, progress=False)["rows"][0]["visited_frames"]
    two = train(dataclasses.replace(plain, out=str(tmp / "clmm_mirror"), mirror=True), progress=False)
    assert two["rows"][0]["visited_frames"] == 2 * one


def test_bad_settings_and_runs_name_their_option_or_file(mm_run, tiny):
    tmp, _ = mm_run
    with pytest.raises(ValueError, match="--teacher-every-s"):
        train(MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "bad"), teacher_every_s=-1.0), progress=False)
    with pytest.raises(ValueError, match="--half-life-s"):
        train(MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "bad"), half_life_s=-1.0), progress=False)
    with pytest.raises(ValueError, match="not a distil-mm run"):
        train(MMClosedLoopConfig(base=str(tmp / "run"), out=str(tmp / "bad")), progress=False)   # a DD run
    with pytest.raises(FileNotFoundError, match="not a finished distil-mm run"):
        train(MMClosedLoopConfig(base=str(tmp / "nothing"), out=str(tmp / "bad")), progress=False)
    assert not (tmp / "bad").exists()


def test_the_tie_reaches_the_mm_network_and_closed_loop_mm_logs_it(mm_run):
    tmp, cfg = mm_run
    ds = DS.load_dataset(tmp / "ds")
    data = MMData(ds, load_phase_model(tmp / "phase"), cfg.window, cfg.validation_frames, cfg.seed)
    f = fit_pose_to_root(ds, L.body_state_layout(load_swimmer("five_link")), data.train_chains, lags=(2,), steps=50)
    model = load_mm(tmp / "mm").train()
    gap = mm_tie_gap(model, f, data.batch(np.random.default_rng(0), 4))
    gap.backward()
    assert float(gap) > 0 and any(p.grad is not None and float(p.grad.abs().sum()) > 0 for p in model.parameters())
    with pytest.raises(ValueError, match="nothing past step"):      # the windows of 6 steps, a lag of 6
        mm_tie_gap(model, fit_pose_to_root(ds, L.body_state_layout(load_swimmer("five_link")), data.train_chains,
                                           lags=(6,), steps=1), data.batch(np.random.default_rng(0), 4))
    tied = MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "clmm_tie"), iterations=1, steps=2, runs=1,
                              startups=0, seconds=6.0, tie_weight=1.0)
    with pytest.raises(ValueError, match="--tie-weight: the base run's windows of 6 steps"):
        train(tied, progress=False)
    train_mm(dataclasses.replace(cfg, out=str(tmp / "mm8"), window=8), progress=False)   # past the tie's lag of 6
    result = train(dataclasses.replace(tied, base=str(tmp / "mm8")), progress=False)
    assert result["rows"][0]["tie_gap"] > 0


def test_the_pace_holds_a_free_runs_speed_to_the_commands_and_closed_loop_mm_logs_it(mm_run):
    tmp, cfg = mm_run
    ds = DS.load_dataset(tmp / "ds")
    data = MMData(ds, load_phase_model(tmp / "phase"), cfg.window, cfg.validation_frames, cfg.seed)
    S = L.body_state_layout(load_swimmer("five_link"))
    f = fit_pose_to_root(ds, S, data.train_chains, lags=(2,), steps=50)
    B, W = 3, 6
    K = len(M.FUTURE_TIMES)
    ahead = torch.tensor([0.2, 0.0]).repeat(B, W + 1, 1)                 # 0.2 m/s straight ahead

    def designer(v):
        tau = torch.tensor(M.FUTURE_TIMES)[None, None, :, None]
        return L.TRAJECTORY_SAMPLE.pack({L.SAMPLE_POSITION: tau * v[:, :, None], L.SAMPLE_VELOCITY:
                                         v[:, :, None].expand(-1, -1, K, -1)}).reshape(v.shape[0], v.shape[1], -1)
    states = torch.zeros(B, W, S.total)
    S.set(states, L.ROOT_LINEAR_VELOCITY, torch.tensor([0.2, 0.0]))
    assert float(pace_gap(f, S, states, designer(ahead))) == pytest.approx(0.0, abs=1e-12)
    S.set(states, L.ROOT_LINEAR_VELOCITY, torch.tensor([0.1, 0.0]))      # half the speed asked
    assert float(pace_gap(f, S, states, designer(ahead))) == pytest.approx(float((0.1 / f.out_std[0]) ** 2), rel=1e-5)
    S.set(states, L.ROOT_LINEAR_VELOCITY, torch.tensor([0.0, 0.2]))      # as fast, sideways: speed only
    assert float(pace_gap(f, S, states, designer(ahead))) == pytest.approx(0.0, abs=1e-12)
    behind = torch.tensor([-0.2, 0.0]).repeat(B, W + 1, 1)                # a command behind: a turn, not judged
    S.set(states, L.ROOT_LINEAR_VELOCITY, torch.tensor([0.1, 0.0]))
    assert float(pace_gap(f, S, states, designer(behind))) == 0.0
    mixed = ahead.clone()
    mixed[0] = behind[0]                                                  # only the windows ahead count
    assert float(pace_gap(f, S, states, designer(mixed))) == pytest.approx(float((0.1 / f.out_std[0]) ** 2), rel=1e-5)
    with pytest.raises(ValueError, match="pace gap"):
        pace_gap(f, S, states, designer(ahead)[:, 1:])
    model = load_mm(tmp / "mm").train()
    b = data.batch(np.random.default_rng(0), 4)
    b["designer"] = designer(torch.tensor([0.5, 0.0]).repeat(4, cfg.window + 1, 1))     # faster than it swims
    gap = pace_gap(f, S, mm_free_run(model, b), b["designer"])
    gap.backward()
    assert float(gap) > 0 and any(p.grad is not None and float(p.grad.abs().sum()) > 0 for p in model.parameters())
    with pytest.raises(ValueError, match="--pace-weight: must be >= 0"):
        train(MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "bad"), pace_weight=-1.0), progress=False)
    assert not (tmp / "bad").exists()
    paced = MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "clmm_pace"), iterations=1, steps=2, runs=1,
                               startups=0, seconds=6.0, pace_weight=1.0)
    row = train(paced, progress=False)["rows"][0]
    assert row["pace_gap"] > 0 and "tie_gap" not in row


def test_the_beat_asks_a_free_run_to_stroke_as_the_recorded_windows_do_at_the_speed_asked(mm_run):
    tmp, cfg = mm_run
    ds = DS.load_dataset(tmp / "ds")
    data = MMData(ds, load_phase_model(tmp / "phase"), cfg.window, cfg.validation_frames, cfg.seed)
    S = L.body_state_layout(load_swimmer("five_link"))
    table = fit_beat_table(data, S, seed=0, windows=1024)
    assert bool((table.speed[1:] >= table.speed[:-1]).all()) and bool((table.beat > 0).all())
    again = fit_beat_table(data, S, seed=0, windows=1024)                 # a resumed run refits the same table
    assert torch.equal(table.speed, again.speed) and torch.equal(table.beat, again.beat)
    two = BeatTable(torch.tensor([0.1, 0.3]), torch.tensor([0.2, 0.4]))
    got = two(torch.tensor([0.0, 0.1, 0.2, 0.3, 0.9]))
    assert torch.allclose(got, torch.tensor([0.2, 0.2, 0.3, 0.4, 0.4]))     # linear between, held beyond
    B, W = 3, 8
    K = len(M.FUTURE_TIMES)

    def designer(v):
        tau = torch.tensor(M.FUTURE_TIMES)[None, None, :, None]
        return L.TRAJECTORY_SAMPLE.pack({L.SAMPLE_POSITION: tau * v[:, :, None], L.SAMPLE_VELOCITY:
                                         v[:, :, None].expand(-1, -1, K, -1)}).reshape(v.shape[0], v.shape[1], -1)
    ahead = designer(torch.tensor([0.2, 0.0]).repeat(B, W + 1, 1))       # 0.2 m/s: wanted beat 0.3 / slack
    want = 0.3 / BEAT_SLACK
    t = torch.arange(W, dtype=torch.float32)

    def stroking(amplitude):
        st = torch.zeros(B, W, S.total)
        S.set(st, L.JOINT_ANGLES, (amplitude * torch.sin(t * 2.0))[None, :, None].expand(B, W, S[L.JOINT_ANGLES].stop -
                                                                                        S[L.JOINT_ANGLES].start))
        return st
    beat_of = lambda a: float(window_beat(S, stroking(a)).mean())          # noqa: E731
    big = 2.0 * want / beat_of(1.0)
    assert float(beat_gap(two, S, stroking(big), ahead)) == 0.0             # beating harder is free
    held = torch.zeros(B, W, S.total)                                      # joints held still: the glide
    floor = 1e-3
    assert float(beat_gap(two, S, held, ahead)) == pytest.approx(float(np.log((want + floor) / floor) ** 2), rel=1e-4)
    half = 0.5 * want / beat_of(1.0)
    assert float(beat_gap(two, S, stroking(half), ahead)) == pytest.approx(
        float(np.log((want + floor) / (0.5 * want + floor)) ** 2), rel=1e-3)
    behind = designer(torch.tensor([-0.2, 0.0]).repeat(B, W + 1, 1))     # a turn: not judged
    assert float(beat_gap(two, S, held, behind)) == 0.0
    still = BeatTable(torch.tensor([0.1, 0.3]), torch.tensor([0.001, 0.001]))   # the recorded windows glide
    assert float(beat_gap(still, S, held, ahead)) == 0.0
    with pytest.raises(ValueError, match="beat gap"):
        beat_gap(two, S, held, ahead[:, 1:])
    model = load_mm(tmp / "mm").train()
    b = data.batch(np.random.default_rng(0), 4)
    stiff = BeatTable(torch.tensor([0.0, 1.0]), torch.tensor([5.0, 5.0]))     # more than any network beats
    b["designer"] = designer(torch.tensor([0.2, 0.0]).repeat(4, cfg.window + 1, 1))
    gap = beat_gap(stiff, S, mm_free_run(model, b), b["designer"])
    gap.backward()
    assert float(gap) > 0 and any(p.grad is not None and float(p.grad.abs().sum()) > 0 for p in model.parameters())
    with pytest.raises(ValueError, match="--beat-weight: must be >= 0"):
        train(MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "bad_beat"), beat_weight=-1.0), progress=False)
    beaten = MMClosedLoopConfig(base=str(tmp / "mm"), out=str(tmp / "clmm_beat"), iterations=1, steps=2, runs=1,
                                startups=0, seconds=6.0, beat_weight=1.0)
    row = train(beaten, progress=False)["rows"][0]
    assert "beat_gap" in row and row["beat_gap"] >= 0 and "pace_gap" not in row
