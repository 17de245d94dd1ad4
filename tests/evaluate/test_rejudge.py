"""Body cards judged again from the metrics they hold (``evaluate/rejudge.py``) and the bend's reflected range
(``model.bend_met``): a shipped card's verdicts are reproduced but for the rule that changed, the file is
rewritten once, bad files are named, and the publishing gate compares a candidate with the shipped card
judged again, not with the summary stored in it."""
import json
import subprocess
import sys

import pytest
from evaluate_helpers import DD_ROOT, FILES, MINI, ROOT, TEACHER, stage_candidate

from swimkit.evaluate.gates import publish_staged
from swimkit.evaluate.model import bend_met, scene_targets
from swimkit.evaluate.rejudge import changes, rejudge, rejudge_files

MODELS = ROOT / "models"
GOLDFISH_MM = MODELS / "goldfish" / "motion_matching_evaluation.json"
FIVE_LINK_DD = MODELS / "five_link" / "direct_distillation_evaluation.json"


def test_a_bend_is_met_in_the_teachers_range_or_its_reflection():
    assert bend_met(0.1, 0.066, 0.288) and bend_met(-0.167, 0.066, 0.288)   # goldfish MM's, to the other side
    assert not bend_met(0.0, 0.066, 0.288)          # straighter than the teacher ever is, either way
    assert not bend_met(0.3, 0.066, 0.288) and not bend_met(-0.3, 0.066, 0.288)
    assert bend_met(0.0, -0.1, 0.1) and not bend_met(-0.12, -0.1, 0.1)
    assert not bend_met(None, -0.1, 0.1) and not bend_met(0.0, None, None)
    teacher = {"sideslip_deg_p50": 1.0, "sideslip_deg_p90": 2.0, "bend_rad_p5": 0.066, "bend_rad_p95": 0.288}
    mine = {"sideslip_deg_p50": 1.0, "sideslip_deg_p90": 2.0, "bend_rad_median": -0.167, "novelty_p99_ratio": 1.0,
            "projection_share": 0.0}
    assert scene_targets(mine, teacher)["bend"]


def card_judged_before():
    """goldfish's shipped MM card as the old bend rule judged it (its straight_050 bend refused)."""
    card = json.loads(GOLDFISH_MM.read_text())
    entry = card["scenes"]["straight_050"]
    t, c = entry["teacher"], entry["controller"]
    assert not t["bend_rad_p5"] <= c["bend_rad_median"] <= t["bend_rad_p95"]   # outside the range itself
    entry["targets"]["bend"] = False
    return card


def test_rejudging_reproduces_every_verdict_but_the_changed_rule():
    before = card_judged_before()
    after = rejudge(before)
    assert changes(before, after) == ["straight_050: bend ✗->✓"]
    assert after["scenes"]["straight_050"]["targets"]["bend"] is True
    assert after["summary"]["targets_missed"] == 5 and after["summary"]["passes"] is False   # the shipped count
    assert rejudge(after) == after                                   # judged again: nothing moves
    teacher_card = json.loads((MODELS / "goldfish" / "gait_policy_evaluation.json").read_text())
    assert rejudge(teacher_card) == teacher_card                     # no targets, nothing to judge


def test_changes_name_added_and_removed_targets():
    card = json.loads(GOLDFISH_MM.read_text())
    fewer = json.loads(json.dumps(card))
    del fewer["scenes"]["school"]["targets"]["limbs"]
    assert changes(fewer, card) == [f"school: limbs added {'✓' if card['scenes']['school']['targets']['limbs'] else '✗'}"]
    assert changes(card, fewer) == ["school: limbs removed"]
    assert changes(card, card) == []


def test_every_shipped_card_is_judged_under_todays_targets():
    cards = sorted(MODELS.glob("*/*_evaluation.json"))
    assert len(cards) >= 15
    for path in cards:
        card = json.loads(path.read_text())
        assert rejudge(card) == card, f"{path}: judged under older targets (swimkit rejudge-cards)"


def test_a_card_lacking_a_metric_is_refused_by_name():
    card = json.loads(FIVE_LINK_DD.read_text())
    del card["scenes"]["path"]["controller"]["amplitude_m"]
    with pytest.raises(ValueError, match="'path'.*amplitude_m"):
        rejudge(card)
    del card["scenes"]["school"]["controller"]["crossing_frames_share"]
    card["scenes"]["path"]["controller"]["amplitude_m"] = 0.1
    with pytest.raises(ValueError, match="'school'.*crossing_frames_share"):
        rejudge(card)


def test_the_command_prints_a_line_per_card_and_names_a_bad_one(tmp_path):
    path = tmp_path / "motion_matching_evaluation.json"
    path.write_text(json.dumps(card_judged_before()))
    r = subprocess.run([sys.executable, "-m", "swimkit.cli", "rejudge-cards", str(path)], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    line = json.loads(r.stdout.strip().splitlines()[-1])
    assert line["card"] == str(path) and line["changed"] == ["straight_050: bend ✗->✓"]
    (tmp_path / "bad.json").write_text("[")
    r = subprocess.run([sys.executable, "-m", "swimkit.cli", "rejudge-cards", str(tmp_path / "bad.json")],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode != 0 and "rejudge-cards:" in r.stderr and "bad.json" in r.stderr


def test_rejudge_files_rewrites_a_card_once_and_names_a_bad_one(tmp_path):
    path = tmp_path / "motion_matching_evaluation.json"
    old = card_judged_before()
    old["summary"]["targets_missed"] = 999
    path.write_text(json.dumps(old))
    line = next(rejudge_files([str(path)]))
    assert line["targets_missed_before"] == 999 and line["changed"] == ["straight_050: bend ✗->✓"]
    card = json.loads(path.read_text())
    assert card["rejudged"]["targets_missed_before"] == 999 and card["summary"]["targets_missed"] == line["targets_missed"]
    written = path.read_bytes()
    assert next(rejudge_files([str(path)]))["changed"] == [] and path.read_bytes() == written
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ValueError, match="bad.json"):
        next(rejudge_files([str(tmp_path / "bad.json")]))
    (tmp_path / "root.json").write_text(json.dumps({"evaluation": {}}))
    with pytest.raises(ValueError, match="root.json: not a body card"):
        next(rejudge_files([str(tmp_path / "root.json")]))
    broken = json.loads(written)
    del broken["scenes"]["commands"]
    with pytest.raises(ValueError, match="'commands'"):
        rejudge(broken)


def test_the_gate_compares_with_the_shipped_card_judged_again(tmp_path, tiny):
    stage, dst = stage_candidate(tmp_path)
    card = json.loads(FIVE_LINK_DD.read_text())
    real = rejudge(card)["summary"]["targets_missed"]
    card["summary"]["targets_missed"] = 999       # a stored summary that no longer says what its scenes do
    (dst / "direct_distillation_evaluation.json").write_text(json.dumps(card))
    (dst / "direct_distillation.json").write_text(json.dumps({"evaluation": {}}))
    out = publish_staged("direct_distillation", stage, dst, {"evaluation": DD_ROOT}, str(TEACHER),
                         str(tiny[0] / "ds"), FILES, MINI)
    assert not out["publish"]["published"] and f"the shipped file {real}" in out["publish"]["why"]
    # a shipped card the gate cannot judge again stops it before the candidate's evaluation, naming the card
    del card["scenes"]["commands"]
    (dst / "direct_distillation_evaluation.json").write_text(json.dumps(card))
    stage, _ = stage_candidate(tmp_path / "again")
    with pytest.raises(ValueError, match="direct_distillation_evaluation.json: the shipped body card"):
        publish_staged("direct_distillation", stage, dst, {"evaluation": DD_ROOT}, str(TEACHER),
                       str(tiny[0] / "ds"), FILES, MINI)
    assert not (stage / "evaluation").exists()
    assert (stage / "direct_distillation.onnx").is_file()   # refused: it stays staged
