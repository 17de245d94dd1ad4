"""The publishing gate: a candidate replaces the shipped file only when it meets every body target, or
misses fewer while no worse on the root path; a refused one stays staged with the reason on its card."""
import json

from swimkit.evaluate.compare import resummarise
from swimkit.evaluate.gates import decide, publish_staged, root_path_losses
from swimkit.evaluate.model import LIMBED_ONLY, SCHOOL_TARGETS

from evaluate_helpers import DD_ROOT, FILES, MINI, ROOT, TEACHER, stage_candidate

MODELS = ROOT / "models"

def body(missed):
    return {"targets_missed": missed}


def test_decide():
    assert decide("direct_distillation", body(0), {}, None, None)[0]            # meets all: always
    ok, why = decide("direct_distillation", body(3), DD_ROOT, None, None)        # a first file must meet all
    assert not ok and "first" in why
    assert decide("direct_distillation", body(3), DD_ROOT, body(5), DD_ROOT)[0]
    ok, why = decide("direct_distillation", body(5), DD_ROOT, body(5), DD_ROOT)
    assert not ok and "5" in why
    # body cards judged on different targets (a shipped card from before the stroke target) are not compared
    ok, why = decide("direct_distillation", {**body(3), "target_set": ["a", "stroke"]}, DD_ROOT,
                     {**body(5), "target_set": ["a"]}, DD_ROOT)
    assert not ok and "make evaluate-all" in why
    worse = {**DD_ROOT, "converge_within_1p2x": 9}
    ok, why = decide("direct_distillation", body(3), worse, body(5), DD_ROOT)
    assert not ok and "converge_within_1p2x 9 < 10" in why


def test_a_count_that_drops_but_meets_its_target_is_no_loss():
    shipped = {**DD_ROOT, "speed_within_10pct": 16, "converge_within_1p2x": 16, "heading_error_below_15deg": 16}
    # goldfish's tied DD: 15 of 16 still meets the 14 of 16 target
    assert root_path_losses("direct_distillation", {**shipped, "converge_within_1p2x": 15}, shipped) == []
    assert root_path_losses("direct_distillation", {**shipped, "converge_within_1p2x": 14}, shipped) == []
    assert root_path_losses("direct_distillation", {**shipped, "converge_within_1p2x": 13}, shipped) == \
        ["converge_within_1p2x 13 < 16"]
    # alien's tied DD: 13 against a shipped 14 (which meets the target) is a loss
    assert root_path_losses("direct_distillation", {**DD_ROOT, "speed_within_10pct": 13},
                            {**DD_ROOT, "speed_within_10pct": 14}) == ["speed_within_10pct 13 < 14"]
    # a count without a target may not drop at all
    assert root_path_losses("direct_distillation", {**shipped, "heading_error_below_15deg": 15}, shipped) == \
        ["heading_error_below_15deg 15 < 16"]
    # the target scales with the directions of the card
    assert root_path_losses("direct_distillation", {**shipped, "directions": 8, "converge_within_1p2x": 7},
                            {**shipped, "converge_within_1p2x": 8}) == []
    assert decide("direct_distillation", body(3), {**shipped, "converge_within_1p2x": 15}, body(12), shipped)[0]


MM_ROOT = {"mm_path_within_half_bl": True, "mm_goal_within_half_bl": True, "long_projection_ok": True,
           "mm_reached_path_end": True, "mm_beats_at_every_pace": True}


def test_an_mm_the_shipped_file_tests_would_fail_is_never_published():
    # even one meeting every body target: a published MM must reach the path's end and beat at every pace
    # (tests/distil/test_shipped_motion_matching.py), or make test fails after the publish
    for flag in ("mm_reached_path_end", "mm_beats_at_every_pace", "mm_path_within_half_bl"):
        for shipped in ((body(20), MM_ROOT), (None, None)):
            ok, why = decide("motion_matching", body(0), {**MM_ROOT, flag: False}, *shipped, body(17))
            assert not ok and flag in why and "shipped-file tests" in why
    ok, why = decide("motion_matching", body(3), {k: v for k, v in MM_ROOT.items() if k != "mm_beats_at_every_pace"},
                     body(20), MM_ROOT)
    assert not ok and "mm_beats_at_every_pace" in why        # a card without the check is not trusted
    assert decide("motion_matching", body(0), MM_ROOT, body(20), MM_ROOT)[0]


def test_a_first_file_is_held_to_the_other_kinds_shipped_file():
    # four_legged ships a DD and no MM: a first MM may miss no more body targets than the DD, and must
    # follow the designer path and reach its goal
    assert decide("motion_matching", body(17), MM_ROOT, None, None, body(17))[0]
    ok, why = decide("motion_matching", body(18), MM_ROOT, None, None, body(17))
    assert not ok and "18" in why and "17" in why
    ok, why = decide("motion_matching", body(3), {**MM_ROOT, "mm_goal_within_half_bl": False}, None, None, body(17))
    assert not ok and "mm_goal_within_half_bl" in why
    ok, why = decide("motion_matching", {**body(3), "target_set": ["a", "stroke"]}, MM_ROOT, None, None,
                     {**body(17), "target_set": ["a"]})
    assert not ok and "make evaluate-all" in why
    # the other kind's file is not read while one of this kind ships
    ok, why = decide("motion_matching", body(10), MM_ROOT, body(8), MM_ROOT, body(17))
    assert not ok and "the shipped file 8" in why


def test_root_path_losses_per_kind():
    mm = {"mm_path_within_half_bl": True, "mm_path_error_vs_search": 1.5, "long_projection_ok": True}
    assert root_path_losses("motion_matching", mm, mm) == []
    assert root_path_losses("motion_matching", {**mm, "mm_path_within_half_bl": False}, mm) == ["mm_path_within_half_bl lost"]
    assert root_path_losses("motion_matching", {**mm, "mm_path_error_vs_search": 2.0}, mm)[0].startswith("mm_path_error")
    assert root_path_losses("motion_matching", {}, {"mm_converges_fastest": False}) == []   # nothing met to lose
    # MM may not converge on the body in fewer directions (four_link's closed-loop candidate of 2026-12-23:
    # 9 of 16 against the shipped 14, with fewer body targets missed)
    conv = "motion_matching_converged"
    assert root_path_losses("motion_matching", {**mm, conv: 9}, {**mm, conv: 14}) == [f"{conv} 9 < 14"]
    # the final heading alone is not compared: alien's candidate faced 12 goals at the end against 13, and
    # converged in 10 directions against 8
    head = "motion_matching_heading_error_below_15deg"
    assert root_path_losses("motion_matching", {**mm, head: 12, conv: 10}, {**mm, head: 13, conv: 8}) == []
    # nor swim the speeds asked worse: five_link's candidate with the pace held to the teacher's windows swam
    # 0.30 m/s at ½ pace (0.13 asked), 1.30 off, against the shipped file's 0.29 at worst
    err = "mm_speed_error_max"
    assert root_path_losses("motion_matching", {**mm, err: 1.30}, {**mm, err: 0.29}) == [f"{err} 1.3 > 0.29"]
    assert root_path_losses("motion_matching", {**mm, err: 0.12}, {**mm, err: 0.29}) == []


def test_resummarise_gives_the_stored_summary_and_the_converged_count():
    for card in sorted(MODELS.glob("*/motion_matching.json")):
        c = json.loads(card.read_text())
        new, old = resummarise(c), c["evaluation"]
        assert {k: v for k, v in new.items() if k in old} == old, card
        mm = [r for r in c["evaluation_rows"] if r["row"] == "direction" and r["controller"] == "motion_matching"]
        assert new["motion_matching_converged"] == sum(r["converge_s"] is not None for r in mm), card


def test_publish_staged_moves_a_better_candidate_and_keeps_a_worse_one_staged(tmp_path, tiny):
    ds = str(tiny[0] / "ds")
    stage, dst = stage_candidate(tmp_path)
    (dst / "direct_distillation_evaluation.json").write_text(
        json.dumps({"summary": {**body(999), "target_set": [k for k in SCHOOL_TARGETS if k not in LIMBED_ONLY]}}))
    (dst / "direct_distillation.json").write_text(json.dumps({"evaluation": {}}))
    card = publish_staged("direct_distillation", stage, dst, {"evaluation": DD_ROOT}, str(TEACHER), ds, FILES, MINI)
    assert card["publish"]["published"], card["publish"]["why"]
    assert all((dst / f).is_file() and not (stage / f).exists() for f in FILES)
    shipped = json.loads((dst / "direct_distillation_evaluation.json").read_text())
    assert shipped["summary"] == card["publish"]["body_summary"]
    assert json.loads((dst / "direct_distillation.json").read_text())["publish"]["published"]
    # the same candidate again, now that the shipped file is itself: it misses as many, so it is refused
    stage, _ = stage_candidate(tmp_path / "again")
    before = (dst / "direct_distillation.onnx").read_bytes()
    card = publish_staged("direct_distillation", stage, dst, {"evaluation": DD_ROOT}, str(TEACHER), ds, FILES, MINI)
    assert not card["publish"]["published"] and "the shipped file" in card["publish"]["why"]
    assert (stage / "direct_distillation.onnx").is_file() and (dst / "direct_distillation.onnx").read_bytes() == before
    assert json.loads((stage / "direct_distillation.json").read_text())["publish"]["published"] is False


def test_the_mm_summary_carries_the_shipped_file_checks():
    card = json.loads((MODELS / "five_link" / "motion_matching.json").read_text())
    # the card as it was before the beat rows: they are added here, as each case needs them
    c = {**card, "evaluation_rows": [r for r in card["evaluation_rows"] if r["row"] != "beat"]}
    path = next(r for r in c["evaluation_rows"] if r["row"] == "path" and r["controller"] == "motion_matching")
    beats = [{"row": "beat", "controller": "motion_matching", "factor": f, "joint_beat_rad": b}
             for f, b in ((0.5, 0.30), (1.0, 0.05), (1.25, 0.20))]
    s = resummarise({**c, "evaluation_rows": c["evaluation_rows"] + beats})
    assert s["mm_reached_path_end"] is path["reached_end"]
    assert s["mm_joint_beat_min_rad"] == 0.05 and s["mm_beats_at_every_pace"] is False
    s = resummarise({**c, "evaluation_rows": c["evaluation_rows"] + [dict(b, joint_beat_rad=0.2) for b in beats]})
    assert s["mm_beats_at_every_pace"] is True
    assert "mm_beats_at_every_pace" not in resummarise(c)      # a card from before the check has no verdict
    assert resummarise(card)["mm_beats_at_every_pace"] is True   # the shipped card's own rows


def test_the_mm_summary_measures_the_speeds_asked_straight_ahead():
    c = json.loads((MODELS / "five_link" / "motion_matching.json").read_text())
    rows = [r for r in c["evaluation_rows"] if r["row"] != "speed"]
    speed = [{"row": "speed", "controller": "motion_matching", "requested_m_s": asked, "speed_m_s": swum}
             for asked, swum in ((0.1, 0.11), (0.2, 0.175), (0.3, 0.31))]
    s = resummarise({**c, "evaluation_rows": rows + speed})
    assert abs(s["mm_speed_error_max"] - 0.125) < 1e-9 and s["mm_pace_within_15pct"] is True
    speed[0]["speed_m_s"] = 0.2                                # twice the speed asked at the slowest request
    s = resummarise({**c, "evaluation_rows": rows + speed})
    assert abs(s["mm_speed_error_max"] - 1.0) < 1e-9 and s["mm_pace_within_15pct"] is False
    assert "mm_speed_error_max" not in resummarise({**c, "evaluation_rows": rows})
