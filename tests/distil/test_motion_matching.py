"""Motion matching in miniature: tiny fluid dataset -> periodic autoencoder -> a few MM training steps ->
export -> ONNX Runtime against torch -> the C++ runtime follows a path with it; and the pieces' maths
(phase parameters of a known sinusoid, trajectory features, designer trajectories, the search baseline).

The full-size runs are `make mm-all` (docs/motion_matching.md).
"""
from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.dataset.generate import DatasetSettings, generate
from swimkit.distil import mm as M
from swimkit.distil.export import export_run, onnx_vs_torch_mm
from swimkit.distil.phase import PeriodicAutoencoder, PhaseConfig, label_dataset, load_phase_model, train_phase
from swimkit.distil.search import SearchMatcher, route_trajectory
from swimkit.distil.train_mm import MMConfig, MMData, load_mm, train
from swimkit.export.checker import check_controller

ROOT = Path(__file__).resolve().parents[2]
# The teacher these mechanics tests were written around: the simplified-hydrodynamics policy (fixed; the
# shipped gait_policy.pt is replaced whenever a better one is published).
POLICY = str(ROOT / "models" / "five_link" / "gait_policy_simplified.pt")
LIB = ROOT / "build" / "runtime" / "libswimkit.so"
DEAD_PID = 2 ** 22 + 1   # above Linux's largest process id: the writer of a temporary file that is gone


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mm")
    generate(DatasetSettings("five_link", POLICY, grid=24, frames=480, shard_frames=480, sims=2,
                             min_episode_s=2.0, max_episode_s=3.0, seed=5), tmp / "ds", threads=2, progress=False)
    phase = train_phase(PhaseConfig(str(tmp / "ds"), str(tmp / "phase"), channels=3, window=21, hidden=8,
                                    kernel=5, batch=16, steps=60, eval_every=20, seed=1), progress=False)
    cfg = MMConfig(str(tmp / "ds"), str(tmp / "phase"), str(tmp / "run"), experts=2, hidden=16, gate_hidden=8,
                   transform=16, window=6, batch=8, steps=20, eval_every=10, seed=1)
    return tmp, phase, cfg, train(cfg, progress=False)


def test_phase_parameters_of_a_known_sinusoid():
    """The FFT layer reads frequency, amplitude and offset of a latent curve that is a pure sinusoid."""
    m = PeriodicAutoencoder(inputs=2, channels=1, window=61, dt=1 / 30)
    tau = m.tau
    for f, a, b in ((1.5, 0.8, 0.2), (3.0, 2.0, -1.0)):
        latent = (a * torch.sin(2 * math.pi * f * tau + 0.7) + b).reshape(1, 1, -1)
        p = m.parameters_of(latent)
        assert float(p["frequency"]) == pytest.approx(f, rel=0.12)
        assert float(p["amplitude"]) == pytest.approx(a, rel=0.12)
        assert float(p["offset"]) == pytest.approx(b, abs=0.05 * a)


def test_phase_training_learns_and_labels_every_frame(chain):
    tmp, phase, _, _ = chain
    rows = list(csv.DictReader((tmp / "phase" / "train.csv").open()))
    assert [int(r["step"]) for r in rows] == [20, 40, 60]
    assert float(rows[-1]["loss"]) < float(rows[0]["loss"])
    assert (tmp / "phase" / "phase_manifold.png").stat().st_size > 10_000
    ds = DS.load_dataset(tmp / "ds")
    lab = label_dataset(load_phase_model(tmp / "phase"), ds)
    assert lab.features.shape == (ds.num_frames, 6) and lab.valid.sum() > ds.num_frames // 2
    assert np.all(lab.frequency[lab.valid] > 0) and np.all(lab.frequency[~lab.valid] == 0)


def test_trajectory_features_are_the_root_path_in_the_root_frame(chain):
    tmp = chain[0]
    ds = DS.load_dataset(tmp / "ds")
    tr = M.trajectory_features(ds, nominal_speed=0.4, direction_speed="nominal")
    t = int(np.nonzero(tr["valid"])[0][3])
    pose = ds.frames[DS.ROOT_POSE]
    c, s = math.cos(pose[t, 2]), math.sin(pose[t, 2])
    for k, tk in enumerate(M.FUTURE_TIMES):
        j = t + int(round(tk * 30))
        d = pose[j, :2] - pose[t, :2]
        got = L.TRAJECTORY_SAMPLE.get(tr["future"][t, 4 * k: 4 * k + 4], L.SAMPLE_POSITION)
        assert got == pytest.approx([c * d[0] + s * d[1], -s * d[0] + c * d[1]], abs=1e-5)
    # the designer path ends where the swimmer really is at the horizon, walked at one speed
    assert tr["designer_path"][t, -4:-2] == pytest.approx(tr["future"][t, -4:-2], abs=1e-4)
    v = tr["designer_path"][t].reshape(-1, 4)[:, 2:]
    assert np.linalg.norm(v, axis=1) == pytest.approx(np.full(len(v), np.linalg.norm(v[0])), rel=1e-4)
    # the direction trajectory is the straight line of the goal at the nominal speed
    g = ds.frames[DS.TARGET][t]
    assert tr["designer_direction"][t, -4:] == pytest.approx([0.4 * g[0], 0.4 * g[1], 0.4 * g[0], 0.4 * g[1]], rel=1e-4)
    # or at the pace of the frame's own episode: its mean root speed, one per episode
    ep = M.trajectory_features(ds, nominal_speed=0.4)["designer_direction"]  # the default
    v = L.body_state_layout(int(ds.manifest["schema"]["joints"])).get(ds.frames[DS.STATE], L.ROOT_LINEAR_VELOCITY)
    same = ds.frames[DS.EPISODE] == ds.frames[DS.EPISODE][t]
    pace = float(np.linalg.norm(v[same], axis=1).mean())
    assert ep[t, -4:] == pytest.approx([pace * g[0], pace * g[1], pace * g[0], pace * g[1]], rel=1e-4)
    speeds = np.linalg.norm(ep[:, -2:], axis=1)
    assert len(np.unique(np.round(speeds, 6))) > 1 and np.ptp(speeds[same]) < 1e-6
    with pytest.raises(ValueError, match="direction_speed"):
        M.trajectory_features(ds, direction_speed="fast")


def test_mm_resume_and_train_phase_remove_killed_writes_and_refuse_an_incomplete_dataset(chain, tmp_path):
    """distil-mm --resume and train-phase (which starts over) remove the temporary files killed writes of
    their own files left (``.checkpoint.pt.tmp<pid>``, ``.model.pt.tmp<pid>``), nothing else; both refuse
    an incomplete dataset unless asked."""
    tmp, _, cfg, _ = chain
    look_alikes = [f".model.pt.tmp{os.getppid()}", f"model.pt.tmp{DEAD_PID}", ".model.pt.tmpx", f".notes.tmp{DEAD_PID}"]
    run = tmp_path / "run"
    shutil.copytree(tmp / "run", run)
    for name in [f".checkpoint.pt.tmp{DEAD_PID}", f".config.json.tmp{DEAD_PID}"] + look_alikes:
        (run / name).write_bytes(b"half")
    train(dataclasses.replace(cfg, out=str(run)), resume=True, progress=False)
    assert sorted(p.name for p in run.iterdir() if ".tmp" in p.name) == sorted(look_alikes)
    phase = tmp_path / "phase"
    phase.mkdir()
    for name in [f".model.pt.tmp{DEAD_PID}"] + look_alikes:
        (phase / name).write_bytes(b"half")
    pcfg = PhaseConfig(str(tmp / "ds"), str(phase), channels=2, window=11, hidden=4, kernel=3, batch=4, steps=2,
                       eval_every=2)
    train_phase(pcfg, progress=False)
    assert sorted(p.name for p in phase.iterdir() if ".tmp" in p.name) == sorted(look_alikes)
    part = tmp_path / "ds"
    shutil.copytree(tmp / "ds", part)
    m = json.loads((part / DS.MANIFEST).read_text())
    m["settings"]["frames"], m["complete"] = 3 * m["settings"]["frames"], False
    (part / DS.MANIFEST).write_text(json.dumps(m))
    with pytest.raises(DS.DatasetError, match=r"2 of its 3 shards are missing"):
        train_phase(dataclasses.replace(pcfg, dataset=str(part)), progress=False)
    with pytest.raises(DS.DatasetError, match=r"2 of its 3 shards are missing"):
        train(dataclasses.replace(cfg, dataset=str(part), out=str(tmp_path / "mm")), progress=False)
    assert not (tmp_path / "mm").exists()
    assert train_phase(dataclasses.replace(pcfg, dataset=str(part)), progress=False,
                       allow_incomplete=True)["steps"] == 2


def test_path_share_picks_the_designer_kind_per_window(chain):
    tmp, _, cfg, _ = chain
    ds = DS.load_dataset(tmp / "ds")
    data = MMData(ds, load_phase_model(tmp / "phase"), cfg.window, cfg.validation_frames, cfg.seed)
    designers = {k: data.designers[i] for i, k in enumerate(("designer_direction", "designer_path"))}
    starts = data.train_starts[:40]
    for share, kind in ((1.0, "designer_path"), (0.0, "designer_direction")):
        data.path_share = share
        b = data.batch(np.random.default_rng(0), len(starts), starts)
        assert torch.equal(b["designer"][:, 0], designers[kind][torch.as_tensor(starts)])
    data.path_share = 0.75
    many = np.resize(starts, 400)
    b = data.batch(np.random.default_rng(0), len(many), many)
    on_path = (b["designer"][:, 0] == designers["designer_path"][torch.as_tensor(many)]).all(1).float().mean()
    assert 0.65 < float(on_path) < 0.85
    with pytest.raises(ValueError, match="path-share"):
        MMConfig("d", "p", "o", path_share=1.5).check()


def test_a_mirrored_window_is_the_reflected_body_trajectories_and_negated_phase(chain):
    from swimkit.body_mirror import observation_mirror
    from swimkit.simulate.swimmer_config import load_swimmer
    tmp, _, cfg, _ = chain
    ds = DS.load_dataset(tmp / "ds")
    data = MMData(ds, load_phase_model(tmp / "phase"), cfg.window, cfg.validation_frames, cfg.seed, mirror_share=1.0)
    starts = data.train_starts[:20]
    plain = MMData(ds, load_phase_model(tmp / "phase"), cfg.window, cfg.validation_frames, cfg.seed)
    b = plain.batch(np.random.default_rng(0), len(starts), starts)
    m = data.batch(np.random.default_rng(0), len(starts), starts)          # every window reflected
    spec = load_swimmer("five_link")
    index, scale, shift = observation_mirror(spec, L.body_state_layout(spec))
    assert np.allclose(m["state"].numpy(), shift + scale * b["state"].numpy()[..., index], atol=1e-6)
    S = L.body_state_layout(spec)
    assert torch.equal(S.get(m["state"], L.JOINT_ANGLES), -S.get(b["state"], L.JOINT_ANGLES))   # a chain: each its own image
    for k in ("past", "future", "designer"):
        t, r = b[k].reshape(*b[k].shape[:-1], -1, 4), m[k].reshape(*m[k].shape[:-1], -1, 4)
        assert torch.equal(r[..., 0::2], t[..., 0::2]) and torch.equal(r[..., 1::2], -t[..., 1::2])   # y, vy negated
    assert torch.equal(m["features"], -b["features"]) and torch.equal(m["frequency"], b["frequency"])
    assert all(torch.equal(v, w) for v, w in zip(data.mirror(m).values(), b.values()))    # an involution
    data.mirror_share = 0.5
    many = np.resize(starts, 400)
    half = data.batch(np.random.default_rng(1), len(many), many)
    flipped = (half["features"][:, 0] != plain.features[torch.as_tensor(many)]).any(1).float().mean()
    assert 0.4 < float(flipped) < 0.6
    with pytest.raises(ValueError, match="mirror-share"):
        MMConfig("d", "p", "o", mirror_share=-0.1).check()


def test_phase_mirror_study_reports_each_channel(chain, distil_study):
    """studies/distil/phase_mirror.py on the miniature: one line per channel, a shift in cycles, a
    constancy in [0, 1], ratios of positive amplitudes, the shares summing to 1."""
    import contextlib
    import io
    tmp, _, _, _ = chain
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        distil_study("phase_mirror").main([str(tmp / "phase"), str(tmp / "ds")])
    rows = [json.loads(line) for line in out.getvalue().splitlines()]
    assert [r["channel"] for r in rows] == [0, 1, 2]
    assert all(-0.5 <= r["shift_cycles"] <= 0.5 and 0.0 <= r["constancy_R"] <= 1.0 + 1e-9 for r in rows)
    assert all(r["amplitude_ratio"] > 0 and r["frames"] > 0 for r in rows)
    assert abs(sum(r["amplitude_share"] for r in rows) - 1.0) < 0.01


def test_route_trajectory_matches_the_runtime_definition():
    """The Python copy used by the search baseline gives runtime_cpp's test_route_trajectory numbers."""
    out = route_trajectory(np.array([1.0, 1.0, math.pi / 2]), np.array([[1.0, 2.0], [0.0, 2.0]]), 1.0, (0.5, 1.5, 3.0))
    assert out == pytest.approx([0.5, 0, 1, 0, 1, 0.5, 0, 1, 1, 1, 0, 0], abs=1e-6)


def test_mm_training_logs_and_exports_a_conforming_controller(chain, tmp_path):
    tmp, _, cfg, result = chain
    rows = list(csv.DictReader((tmp / "run" / "train.csv").open()))
    assert [int(r["step"]) for r in rows] == [10, 20]
    assert all(math.isfinite(float(r["loss"])) for r in rows)
    assert float(rows[-1]["val_transform_rms"]) > 0 and math.isfinite(result["val_rollout_rms"])
    path = str(tmp_path / "motion_matching.onnx")
    card = export_run(tmp / "run", path)
    m = onnx.load(path)
    for profile in ("barracuda", "sentis"):
        assert check_controller(m, profile) == []
    assert (tmp_path / "motion_matching.domain").is_file()
    assert card["max_abs_diff_vs_torch_300_steps"] <= 1e-5
    meta = {p.key: p.value for p in m.metadata_props}
    assert meta["swimkit.recurrent_layout"] == L.phase_recurrent_layout(3).to_metadata()
    # the graph advances the phase: rotated by 2π f dt and blended with the prediction
    model = load_mm(tmp / "run")
    r = torch.as_tensor(model.start_recurrent[None], dtype=torch.float32)
    s = torch.zeros(1, model.state_layout.total)
    u = torch.zeros(1, model.control_layout.total)
    _, r1, _ = model(s, u, r)
    assert not torch.allclose(r1, r)


def test_mm_resumes_exactly(chain, tmp_path):
    import dataclasses
    _, _, cfg, _ = chain
    part = dataclasses.replace(cfg, out=str(tmp_path / "part"))
    assert train(part, progress=False, for_steps=7)["partial"]
    train(part, resume=True, progress=False)
    a, b = load_mm(cfg.out).state_dict(), load_mm(tmp_path / "part").state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_search_baseline_plays_what_it_is_asked_for(chain):
    """Asked for a brisk frame's future trajectory, the search baseline plays swimming of about that
    speed (not a stuck loop), and a designer direction keeps it finite."""
    from swimkit.evaluate.compare import search_course
    ds = DS.load_dataset(chain[0] / "ds")
    matcher = SearchMatcher(ds)
    speeds = np.linalg.norm(ds.frames[DS.STATE][matcher.frames, :2], axis=1)
    k = int(np.argsort(speeds)[int(0.75 * speeds.size)])
    want = M.trajectory_features(ds)["future"][matcher.frames[k]]
    xy = matcher.run(lambda pose: want, 120)[:, :2]
    assert np.linalg.norm(np.diff(xy, axis=0), axis=1).mean() * 30 > 0.5 * speeds[k]
    xy = search_course(matcher, 4.0, goal_dir=np.array([0.0, 1.0]))
    assert xy.shape == (121, 2) and np.all(np.isfinite(xy))


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
def test_runtime_follows_a_path_with_the_learned_controller(chain, tmp_path):
    from swimkit.runtime import Controller, World
    tmp = chain[0]
    path = str(tmp_path / "motion_matching.onnx")
    export_run(tmp / "run", path)
    ctrl = Controller.load(path)
    assert ctrl.info["kind"] == "motion_matching"
    world = World()
    sw = world.add_swimmer(ctrl, 0.0, 0.0, 0.0)
    world.set_path(sw, [(1.0, 0.0), (1.0, 1.0)], 0.3)
    for _ in range(90):
        world.step(1 / 30)
    st, tr = world.state(sw), world.trajectory(sw)
    assert np.all(np.isfinite(st)) and np.all(np.isfinite(tr)) and tr.size == 4 * len(M.FUTURE_TIMES)
    assert np.all(np.isfinite(world.root(sw)))
    world.close()
    ctrl.close()


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
def test_path_check_study_reports_a_run(chain, tmp_path, distil_study):
    """studies/distil/mm_path_check.py on the miniature run: it exports the run and reports the runtime's
    path row of that export (the same record as for the exported file given directly), and a verdict that
    follows its numbers."""
    from swimkit.evaluate.compare import runtime_path_row
    study = distil_study("mm_path_check")
    rec = study.check_run(str(chain[0] / "run"), tmp_path)
    mine = str(tmp_path / "mine.onnx")
    export_run(chain[0] / "run", mine)
    direct = study.check_run(mine, tmp_path)
    assert {k: v for k, v in rec.items() if k != "run"} == {k: v for k, v in direct.items() if k != "run"}
    row = runtime_path_row(mine)
    assert rec["reached_end"] == row["reached_end"] and rec["path_mean_bl"] == round(row["mean_distance_bl"], 3)
    assert rec["reached_end"] == (rec["closest_to_end_m"] <= 0.5) and rec["closest_to_end_m"] >= 0.0
    assert rec["allowed_s"] >= 60.0 and len(rec["joint_beat_rad"]) == 3
    assert rec["time_s"] <= rec["allowed_s"] + 0.1 and rec["path_mean_bl"] >= 0.0
    from swimkit.evaluate.controller import JOINT_BEAT_MIN_RAD
    assert rec["passes"] == (rec["reached_end"] and rec["path_mean_bl"] <= 0.5
                             and min(rec["joint_beat_rad"]) >= JOINT_BEAT_MIN_RAD)


def test_card_policy_rows_pick_the_request_and_name_the_card(tmp_path):
    """The four-column evaluation reuses a DD card's teacher rows: a speed-conditioned card's rows at the
    requested speed only, and a card of another policy or with missing directions is refused by name."""
    from swimkit.evaluate.compare import card_policy_rows
    from swimkit.evaluate.controller import CONVERGE_ON
    rows = [{"row": "direction", "controller": c, "speed_name": n, "direction_deg": 22.5 * k}
            for c in ("gait_policy", "direct_distillation") for n in ("slow", "cruise", "fast") for k in range(16)]
    card = tmp_path / "direct_distillation.json"
    body = {"converge_measured_on": CONVERGE_ON}
    card.write_text(json.dumps({"dataset": {"policy_sha256": "abc"}, "evaluation": body, "evaluation_rows": rows}))
    got = card_policy_rows(str(card), "abc", 16, "cruise")
    assert len(got) == 16 and {r["speed_name"] for r in got} == {"cruise"}
    assert {r["controller"] for r in got} == {"gait_policy"}
    with pytest.raises(ValueError, match="direct_distillation.json: has 16 gait_policy direction rows at the cruise"):
        card_policy_rows(str(card), "abc", 48, "cruise")
    plain = tmp_path / "plain.json"   # a card of a controller without a speed input: its rows carry no name
    plain.write_text(json.dumps({"dataset": {"policy_sha256": "abc"}, "evaluation": body,
                                 "evaluation_rows": [{k: v for k, v in r.items() if k != "speed_name"} for r in rows[:16]]}))
    assert len(card_policy_rows(str(plain), "abc", 16, "cruise")) == 16
    with pytest.raises(ValueError, match="is not the dataset's"):
        card_policy_rows(str(card), "other", 16, "cruise")
    plain.write_text(json.dumps({"dataset": {"policy_sha256": "abc"}, "evaluation_rows": rows}))  # from before
    with pytest.raises(ValueError, match="plain.json: its rows were measured on the root"):
        card_policy_rows(str(plain), "abc", 16, "cruise")


def test_course_time_scales_with_a_slow_controllers_pace():
    from swimkit.evaluate.compare import GOAL_FLOOR_S, goal_seconds
    from swimkit.evaluate.scenes import PATH_FLOOR_S, designer_path, path_seconds
    course = designer_path()
    length = float(np.linalg.norm(np.diff(np.concatenate([[[0.0, 0.0]], course]), axis=0), axis=1).sum())
    assert 12.5 < length < 14.5          # S-curve 4 m along x, U-turn of radius 1.5 m, 4 m back
    assert path_seconds(course, 0.45) == PATH_FLOOR_S and goal_seconds(0.45) == GOAL_FLOOR_S
    slow = path_seconds(course, 0.06)
    assert slow > 3 * PATH_FLOOR_S and slow * 0.06 > length  # time enough to cover it, with room to turn
    assert goal_seconds(0.06) * 0.06 > 4.0


def test_straight_bend_study_reports_the_summed_joints_of_a_run(chain, tmp_path, distil_study):
    """studies/distil/straight_bend.py: per speed factor the summed joint angle and the beat of the runtime
    run straight ahead, the same for a run folder as for its export."""
    study = distil_study("straight_bend")
    mine = str(tmp_path / "mine.onnx")
    export_run(chain[0] / "run", mine)
    got = study.bend_and_beat(mine)
    assert list(got) == [str(f) for f in study.FACTORS]
    assert all(np.isfinite(v["bend_rad"]) and v["beat_rad"] >= 0 for v in got.values())
    import contextlib
    import io
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        study.main([str(chain[0] / "run")])
    line = json.loads(out.getvalue())
    assert {k: v for k, v in line.items() if k != "file"} == got
