"""Cards measured on the body (``controller.CONVERGE_ON``): the direction rows' tracks, the gate's refusal to
compare cards measured on different tracks, and ``swimkit refresh-cards`` on a copy of five_link's
shipped cards (a miniature: 2 directions of 1.5 s in a 16² fluid)."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from swimkit.evaluate.body import Body
from swimkit.evaluate.compare import card_policy_rows
from swimkit.evaluate.controller import CONVERGE_ON, _unit, controller_paths, path_metrics
from swimkit.evaluate.gates import decide
from swimkit.evaluate.refresh import refresh_cards
from swimkit.evaluate.rollout import solo_run
from swimkit.runtime import Controller

ROOT = Path(__file__).resolve().parents[2]
FIVE = ROOT / "models" / "five_link"
MINI = dict(grid=16, long_frames=0, threads=1, directions=2, seconds=1.5)


def test_controller_tracks_are_the_bodys_centre_and_axis_and_the_metrics_read_them():
    model = str(FIVE / "direct_distillation.onnx")
    tracks = controller_paths(model, [_unit(0.0)], 2.0)
    ctrl = Controller.load(model)
    rec, _ = solo_run(ctrl, tracks.root.shape[1] - 1,
                      lambda world, sw, t: world.set_direction(sw, 1.0, 0.0, float(ctrl.info["nominal_speed"]))
                      if t == 0 else None)
    body = Body.from_arrays(ctrl.links(), ctrl.joints()[:, :4])
    ctrl.close()
    centre, axis = body.track(rec.links[:, 0])
    assert np.allclose(tracks.centre[0], centre) and np.allclose(tracks.axis[0], axis)
    assert np.allclose(np.linalg.norm(tracks.axis, axis=-1), 1.0)
    assert not np.allclose(tracks.centre, tracks.root)        # the centre is not the root link's origin
    m = tracks.metrics([_unit(0.0)], 1.0 / 30.0)[0]
    assert m == path_metrics(tracks.centre[0], _unit(0.0), 1.0 / 30.0, tracks.axis[0])
    late = tracks.after(30)
    assert late.root.shape[1] == tracks.root.shape[1] - 30 and np.array_equal(late.centre[0], tracks.centre[0, 30:])


def test_the_gate_refuses_to_compare_cards_measured_on_different_tracks():
    new = {"converge_measured_on": CONVERGE_ON, "converge_within_1p2x": 16}
    ok, why = decide("direct_distillation", {"targets_missed": 1}, new, {"targets_missed": 9}, {"converge_within_1p2x": 3})
    assert not ok and "refresh-cards" in why and "root" in why
    ok, _ = decide("direct_distillation", {"targets_missed": 1}, new, {"targets_missed": 9},
                   {"converge_measured_on": CONVERGE_ON, "converge_within_1p2x": 3})
    assert ok


@pytest.fixture
def shipped_copy(tmp_path):
    """five_link's shipped controllers, teacher and cards, the cards made as they were before the body's
    convergence (no ``converge_measured_on``, no ``refreshed``)."""
    for f in FIVE.glob("*"):
        if f.stem in ("direct_distillation", "motion_matching") or f.name == "gait_policy.pt":
            shutil.copy(f, tmp_path / f.name)
    for kind in ("direct_distillation", "motion_matching"):
        card = json.loads((tmp_path / f"{kind}.json").read_text())
        card["evaluation"].pop("converge_measured_on", None)
        card.pop("refreshed", None)
        (tmp_path / f"{kind}.json").write_text(json.dumps(card))
    return tmp_path


def test_refresh_measures_both_cards_on_the_body_keeps_the_rest_and_runs_once(shipped_copy):
    folder = shipped_copy
    before = {k: json.loads((folder / f"{k}.json").read_text()) for k in ("direct_distillation", "motion_matching")}
    with pytest.raises(ValueError, match="refresh it first"):          # a DD card from before: its rows refused
        card_policy_rows(str(folder / "direct_distillation.json"), before["direct_distillation"]["dataset"]["policy_sha256"],
                         16, "cruise")
    lines = list(refresh_cards(folder, **MINI))
    assert [l["refreshed"] for l in lines] == [True, True] and lines[1]["same_teacher"] is True
    for kind, old in before.items():
        card = json.loads((folder / f"{kind}.json").read_text())
        assert card["evaluation"]["converge_measured_on"] == CONVERGE_ON
        assert card["refreshed"]["replaced"] == "root" and card["refreshed"]["teacher"].endswith("gait_policy.pt")
        assert card["training"] == old["training"] and card["dataset"] == old["dataset"]
        assert (folder / f"{kind}_eval.png").stat().st_size > 1000
    mm = json.loads((folder / "motion_matching.json").read_text())
    search = lambda c: [r for r in c["evaluation_rows"] if r["controller"] == "search_mm"]  # noqa: E731
    # the search baseline's rows kept, its direction rows saying they are of its root
    strip = lambda rows: [{k: v for k, v in r.items() if k != "measured_on"} for r in rows]  # noqa: E731
    assert strip(search(mm)) == strip(search(before["motion_matching"])) != []
    assert {r.get("measured_on") for r in search(mm) if r["row"] == "direction"} == {"root"}
    dirs = [r for r in mm["evaluation_rows"] if r["row"] == "direction" and r["controller"] == "motion_matching"]
    assert len(dirs) == 2
    assert [l["refreshed"] for l in refresh_cards(folder, **MINI)] == [False, False]   # already refreshed


def test_refresh_names_the_card_whose_teacher_is_missing_and_the_command_says_so(shipped_copy):
    (shipped_copy / "gait_policy.pt").unlink()
    with pytest.raises(ValueError, match="direct_distillation.json: no gait policy"):
        list(refresh_cards(shipped_copy, **MINI))
    r = subprocess.run([sys.executable, "-m", "swimkit.cli", "refresh-cards", str(shipped_copy), "--grid", "16"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode != 0 and "refresh-cards:" in r.stderr and "no gait policy" in r.stderr


def test_every_shipped_card_is_measured_on_the_body():
    cards = sorted(ROOT.glob("models/*/direct_distillation.json")) + sorted(ROOT.glob("models/*/motion_matching.json"))
    assert len(cards) >= 9
    for card in cards:
        c = json.loads(card.read_text())
        assert c["evaluation"].get("converge_measured_on") == CONVERGE_ON, card
        # the search baseline plays recorded frames: its directions are measured on its root, and say so
        assert {r.get("measured_on") for r in c.get("evaluation_rows", [])
                if r["controller"] == "search_mm" and r["row"] == "direction"} <= {"root"}, card
