"""A seeded miniature of ``swimkit evaluate``: the runtime's reference controller and a tiny trained
one, each beside a teacher in a small fluid, every scene shortened; the card, its rows and its pictures."""
import json
import subprocess
import sys
from pathlib import Path

from swimkit.evaluate.model import LIMBED_ONLY, SCENE_ORDER, SCHOOL_TARGETS, TARGETS

from evaluate_helpers import REFERENCE_DD, TEACHER

MINI = ["--grid", "24", "--scene-seconds", "4", "--school-seconds", "4", "--school-members", "3", "--quiet"]


def evaluate(model: Path, out: Path, *extra: str) -> list[dict]:
    cmd = [sys.executable, "-m", "swimkit.cli", "evaluate", str(model), "--out", str(out), *MINI, *extra]
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=out.parent, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    return [json.loads(line) for line in run.stdout.splitlines()]


def check_card(rows: list[dict], folder: Path) -> dict:
    scenes = [r["scene"] for r in rows if "scene" in r and r["side"] == "controller"]
    assert scenes == list(SCENE_ORDER)
    for r in rows:
        if r.get("side") == "controller":
            # five_link has no limbs: the limbs' targets are not judged, nor in the card's target set
            assert set(r["targets"]) == set(SCHOOL_TARGETS if r["scene"] == "school" else TARGETS) - set(LIMBED_ONLY)
            assert 0.0 <= r["projection_share"] <= 1.0 and r["novelty_p99"] >= r["novelty_p50"] >= 0.0
    card = json.loads((folder / "evaluation.json").read_text())
    assert card["summary"] == rows[-1]["summary"]
    assert card["summary"]["target_set"] == [k for k in SCHOOL_TARGETS if k not in LIMBED_ONLY]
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
