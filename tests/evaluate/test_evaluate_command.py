"""A seeded miniature of ``swimkit evaluate``: the runtime's reference controller and a tiny trained
one, each beside a teacher in a small fluid, every scene shortened; the card, its rows and its pictures."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from swimkit.dataset.generate import DatasetSettings, generate
from swimkit.distil.direct import export_dd
from swimkit.distil.train_dd import DDConfig, load_model, train
from swimkit.dataset import schema as DS
from swimkit.evaluate.model import SCENE_ORDER, TARGETS
from swimkit.simulate.swimmer_config import load_swimmer

ROOT = Path(__file__).resolve().parents[2]
TEACHER = ROOT / "models" / "five_link" / "gait_policy_simplified.pt"   # a fixed teacher of five_link
REFERENCE_DD = ROOT / "build" / "runtime" / "models" / "dd.onnx"       # make runtime-models
MINI = ["--grid", "24", "--scene-seconds", "4", "--school-seconds", "4", "--school-members", "3", "--quiet"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A five_link dataset of 400 frames in a 24² fluid and a DD controller trained 30 steps on it."""
    tmp = tmp_path_factory.mktemp("tiny")
    generate(DatasetSettings("five_link", str(TEACHER), grid=24, frames=400, shard_frames=400, sims=2,
                             min_episode_s=2.0, max_episode_s=3.0, seed=3), tmp / "ds", threads=2, progress=False)
    train(DDConfig(str(tmp / "ds"), str(tmp / "run"), hidden=16, encoder=16, window=20, warmup=4, tbptt=8,
                   batch=8, steps=30, eval_every=10, seed=1), progress=False)
    ds = DS.load_dataset(tmp / "ds")
    path = export_dd(load_model(tmp / "run"), load_swimmer("five_link"), ds.frames[DS.STATE], str(tmp / "dd.onnx"), nominal_speed=0.2,
                     control_rate_hz=30.0, speed_range=ds.speed_range)
    return tmp, Path(path)


def evaluate(model: Path, out: Path, *extra: str) -> list[dict]:
    cmd = [sys.executable, "-m", "swimkit.cli", "evaluate", str(model), "--out", str(out), *MINI, *extra]
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=out.parent, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    return [json.loads(line) for line in run.stdout.splitlines()]


def check_card(rows: list[dict], folder: Path) -> dict:
    scenes = [r["scene"] for r in rows if "scene" in r and r["side"] == "controller"]
    assert scenes == list(SCENE_ORDER)
    for r in rows:
        if r.get("side") == "controller" and r["scene"] != "school":
            assert set(r["targets"]) == set(TARGETS)
            assert 0.0 <= r["projection_share"] <= 1.0 and r["novelty_p99"] >= r["novelty_p50"] >= 0.0
    card = json.loads((folder / "evaluation.json").read_text())
    assert card["summary"] == rows[-1]["summary"]
    assert set(card["scenes"]) == set(SCENE_ORDER)
    for name, entry in card["scenes"].items():
        assert Path(entry["film_strip"]).stat().st_size > 10_000, name   # a picture, not an empty canvas
        if name != "school":
            assert entry["teacher"]["sideslip_windows"] + entry["teacher"]["still_windows"] > 0
    assert (folder / "school.gif").stat().st_size > 10_000
    return card


def test_reference_controller_beside_a_teacher(tiny, tmp_path):
    tmp, _ = tiny
    rows = evaluate(REFERENCE_DD, tmp_path / "out", "--teacher", str(TEACHER), "--dataset", str(tmp / "ds"))
    card = check_card(rows, tmp_path / "out" / "models" / "dd")
    assert card["teacher"] == str(TEACHER)


def test_tiny_trained_controller_beside_its_teacher(tiny, tmp_path):
    tmp, model = tiny
    (tmp / "gait_policy.pt").write_bytes(TEACHER.read_bytes())   # the teacher beside the file, as shipped
    table = tmp_path / "table.md"
    rows = evaluate(model, tmp_path / "out", "--dataset", str(tmp / "ds"), "--beside", "--table", str(table))
    card = check_card(rows, tmp_path / "out" / tmp.name / "dd")
    assert json.loads((tmp / "dd_evaluation.json").read_text())["summary"] == card["summary"]
    text = table.read_text()
    assert "| five_link | dd.onnx |" in text and "### school" in text


def test_a_missing_file_or_teacher_is_named(tmp_path):
    run = subprocess.run([sys.executable, "-m", "swimkit.cli", "evaluate", str(tmp_path / "nope.onnx")],
                         capture_output=True, text=True)
    assert run.returncode != 0 and "nope.onnx" in run.stderr
    run = subprocess.run([sys.executable, "-m", "swimkit.cli", "evaluate", str(REFERENCE_DD), "--quiet"],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode != 0 and "gait_policy.pt" in run.stderr and "--teacher" in run.stderr
