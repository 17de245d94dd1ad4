"""The whole chain in miniature: tiny fluid dataset -> a few DD training steps -> export -> ONNX Runtime
against torch -> the C++ runtime loads and steers it (set_direction, set_goal, set_path).

The full-size runs are `make distil-all` (docs/distillation.md); this checks that every stage hands the
next what it needs, and that training, resuming and the evaluation maths behave.
"""
from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import re
import shutil
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from swimkit import layouts as L
from swimkit.dataset import schema as DS
from swimkit.dataset.generate import DatasetSettings, generate
from swimkit.distil.direct import dataset_controls, export_dd
from swimkit.evaluate.controller import path_metrics
from swimkit.distil.export import onnx_vs_torch
from swimkit.distil.train_dd import DDConfig, load_model, train
from swimkit.export.checker import check_controller
from swimkit.simulate.swimmer_config import load_swimmer

ROOT = Path(__file__).resolve().parents[2]
# The teacher these mechanics tests were written around: the simplified-hydrodynamics policy (fixed; the
# shipped gait_policy.pt is replaced whenever a better one is published).
POLICY = str(ROOT / "models" / "five_link" / "gait_policy_simplified.pt")
LIB = ROOT / "build" / "runtime" / "libswimkit.so"
DEAD_PID = 2 ** 22 + 1   # above Linux's largest process id: the writer of a temporary file that is gone


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("chain")
    generate(DatasetSettings("five_link", POLICY, grid=24, frames=400, shard_frames=400, sims=2,
                             min_episode_s=2.0, max_episode_s=3.0, seed=3), tmp / "ds", threads=2, progress=False)
    cfg = DDConfig(str(tmp / "ds"), str(tmp / "run"), hidden=16, encoder=16, window=20, warmup=4, tbptt=8,
                   batch=8, steps=30, eval_every=10, seed=1)
    result = train(cfg, progress=False)
    return tmp, cfg, result


def test_training_logs_and_resumes_exactly(chain, tmp_path):
    tmp, cfg, result = chain
    rows = list(csv.DictReader((tmp / "run" / "train.csv").open()))
    assert [int(r["step"]) for r in rows] == [10, 20, 30]
    assert all(math.isfinite(float(r["loss"])) for r in rows)
    assert float(rows[0]["rollout_prob"]) < float(rows[-1]["rollout_prob"]) == pytest.approx(0.5)
    assert any(p.name.startswith("events") for p in (tmp / "run" / "tb").iterdir())
    # stop at 20 steps, resume to 30: same weights as the uninterrupted run
    part = dataclasses.replace(cfg, out=str(tmp_path / "part"))
    assert train(part, progress=False, for_steps=13)["partial"]  # stopped mid-way, between evaluations
    train(part, resume=True, progress=False)
    a, b = load_model(tmp / "run").state_dict(), load_model(tmp_path / "part").state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    with pytest.raises(ValueError, match="--resume"):
        train(cfg, progress=False)
    with pytest.raises(ValueError, match="differ"):
        train(dataclasses.replace(cfg, batch=9), resume=True, progress=False)
    # make distil-<swimmer> after a new dataset: the stale run is moved aside and training starts over
    stale = dataclasses.replace(part, batch=9, steps=10, eval_every=10)
    assert train(stale, resume=True, progress=False, restart_stale=True)["steps"] == 10
    assert (tmp_path / "part.stale-1" / "checkpoint.pt").is_file()


def test_distil_dd_refuses_an_incomplete_dataset_unless_asked(chain, tmp_path):
    """A dataset whose make-dataset run has not finished (manifest ``complete: false``): distil-dd stops
    naming it and its missing shards, before making a run folder; --allow-incomplete trains on it and the
    run records that it was allowed."""
    from swimkit.cli import main
    tmp = chain[0]
    part = tmp_path / "ds"
    shutil.copytree(tmp / "ds", part)
    m = json.loads((part / DS.MANIFEST).read_text())
    m["settings"]["frames"], m["complete"] = 2 * m["settings"]["frames"], False   # a second shard never came
    (part / DS.MANIFEST).write_text(json.dumps(m))
    args = ["distil-dd", "--dataset", str(part), "--out", str(tmp_path / "run"), "--hidden", "8", "--encoder", "8",
            "--window", "12", "--warmup", "2", "--tbptt", "4", "--batch", "2", "--steps", "2", "--eval-every", "2",
            "--quiet"]
    with pytest.raises(SystemExit, match=rf"distil-dd: {re.escape(str(part))}: an incomplete dataset \(1 of its 2 shards are "
                                         rf"missing.*--allow-incomplete"):
        main(args)
    assert not (tmp_path / "run").exists()
    main(args + ["--allow-incomplete"])
    meta = json.loads((tmp_path / "run" / "config.json").read_text())
    assert meta["allow_incomplete"] is True and (tmp_path / "run" / "model.pt").is_file()
    # what is made from the run (export) reads the dataset as its training did; a run that was not asked refuses
    from swimkit.distil.run_folder import run_dataset
    assert run_dataset(meta).num_frames == DS.load_dataset(tmp / "ds").num_frames
    with pytest.raises(DS.DatasetError, match="1 of its 2 shards are missing"):
        run_dataset({**meta, "allow_incomplete": False})


def test_a_resume_removes_the_temporaries_of_killed_checkpoint_writes(chain, tmp_path):
    """A write killed before its rename leaves ``.<name>.tmp<pid>`` in the run folder; --resume removes
    those of the run's own files and keeps whatever only looks like one."""
    tmp, cfg, _ = chain
    run = tmp_path / "run"
    shutil.copytree(tmp / "run", run)
    stale = [f".checkpoint.pt.tmp{DEAD_PID}", f".model.pt.tmp{DEAD_PID}", f".train.csv.tmp{DEAD_PID}"]
    look_alikes = [f".checkpoint.pt.tmp{os.getppid()}", f"checkpoint.pt.tmp{DEAD_PID}", ".checkpoint.pt.tmpx",
                   f".checkpoint.pt.tmp{DEAD_PID}.keep", f".notes.txt.tmp{DEAD_PID}", f"tb/.checkpoint.pt.tmp{DEAD_PID}"]
    for name in stale + look_alikes:
        (run / name).write_bytes(b"half")
    train(dataclasses.replace(cfg, out=str(run)), resume=True, progress=False)
    assert [n for n in stale if (run / n).exists()] == []
    assert [n for n in look_alikes if (run / n).read_bytes() != b"half"] == []
    assert all(torch.equal(a, b) for a, b in zip(load_model(run).state_dict().values(),
                                                 load_model(tmp / "run").state_dict().values()))


def test_export_conforms_and_onnx_runtime_matches_torch(chain, tmp_path, distil_study):
    tmp, cfg, _ = chain
    ds = DS.load_dataset(tmp / "ds")
    model = load_model(tmp / "run")
    path = export_dd(model, load_swimmer("five_link"), ds.frames[DS.STATE], str(tmp_path / "dd.onnx"),
                     nominal_speed=0.3, control_rate_hz=30.0)
    m = onnx.load(path)
    for profile in ("barracuda", "sentis"):
        assert check_controller(m, profile) == []
    assert "LSTM" not in {n.op_type for n in m.graph.node}
    assert (tmp_path / "dd.domain").is_file()
    assert onnx_vs_torch(model, path, ds.frames[DS.STATE][0], ds.frames[DS.TARGET][0], steps=300) <= 1e-5
    # publish-dd drives the check with the recorded command sequence
    assert onnx_vs_torch(model, path, ds.frames[DS.STATE][0], dataset_controls(ds)[:300], steps=300) <= 1e-5
    # the study behind that choice reports both sequences
    study = distil_study("onnx_vs_torch_controls")
    held, recorded = (study.compare(str(tmp / "run"), path, h, 40) for h in (True, False))
    assert held["controls"] == "held" and recorded["controls"] == "recorded"
    assert max(held["max_state_diff"], recorded["max_recurrent_diff"]) <= 1e-5 and recorded["max_abs_recurrent"] > 0


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
def test_runtime_loads_and_steers_the_learned_controller(chain, tmp_path):
    from swimkit.runtime import Controller, World
    tmp, _, _ = chain
    ds = DS.load_dataset(tmp / "ds")
    path = export_dd(load_model(tmp / "run"), load_swimmer("five_link"), ds.frames[DS.STATE],
                     str(tmp_path / "dd.onnx"), nominal_speed=0.3, control_rate_hz=30.0)
    ctrl = Controller.load(path)
    info = ctrl.info
    assert info["kind"] == "direct_distillation" and info["has_domain"]
    assert {"direction", "goal", "path"} <= set(info["capabilities"])
    assert info["state_dim"] == L.body_state_layout(4).total and info["joint_count"] == 4
    world = World()
    a = world.add_swimmer(ctrl, 0.0, 0.0, 0.0)
    b = world.add_swimmer(ctrl, 5.0, 0.0, 0.0)
    c = world.add_swimmer(ctrl, -5.0, 0.0, 0.0)
    world.set_direction(a, 0.0, 1.0, 0.3)
    world.set_goal(b, 8.0, 3.0, 0.3)
    world.set_path(c, [(-5.0, 2.0), (-3.0, 2.0)], 0.3, loop=True)
    for _ in range(90):
        world.step(1.0 / 30.0)
    links = world.all_links()
    assert links.shape == (3 * 5, 3) and np.all(np.isfinite(links))
    assert np.all(np.isfinite(world.roots()))
    world.close()
    ctrl.close()
    # eval-dd of a controller without speed input: one request (its own speed), no speed rows
    from swimkit.evaluate.controller import evaluate
    rows, _ = evaluate(path, POLICY, directions=2, seconds=1.5, grid=16, long_frames=0, threads=1)
    assert [r["row"] for r in rows] == ["direction"] * 4 + ["turn90"] * 2 + ["summary"]
    assert not any("speed_name" in r or "desired_speed_m_s" in r for r in rows)


def test_path_metrics_on_known_paths():
    dt = 1 / 30
    t = np.arange(301) * dt
    goal = np.array([0.0, 1.0])
    # straight at 0.4 m/s toward the goal: converged after the first second, no error
    m = path_metrics(np.stack([0 * t, 0.4 * t], 1), goal, dt)
    assert m["speed_mean"] == pytest.approx(0.4) and m["converge_s"] == pytest.approx(1.0)
    assert m["final_heading_error_deg"] == pytest.approx(0.0, abs=1e-6)
    # 3 s along x, then toward the goal: converges a second after the turn
    xy = np.where(t[:, None] < 3, np.stack([0.3 * t, 0 * t], 1), np.stack([0.9 + 0 * t, 0.3 * (t - 3)], 1))
    m = path_metrics(xy, goal, dt)
    assert 3.5 < m["converge_s"] <= 4.05 and m["speed_toward_goal"] == pytest.approx(0.3 * 7 / 10, rel=1e-3)
    # swimming away never converges
    assert path_metrics(np.stack([0 * t, -0.4 * t], 1), goal, dt)["converge_s"] is None
