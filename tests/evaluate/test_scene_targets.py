"""The per-scene body targets against the teacher's numbers: the stroke's amplitude must be the teacher's
within STROKE_RATIO_MAX either way (alien's DD rows with arms held back: 0.45 of its teacher's)."""
from swimkit.evaluate.model import LIMB_STILL_RAD, STROKE_RATIO_MAX, scene_targets, swing_shares

TEACHER = {"sideslip_deg_p50": 5.0, "sideslip_deg_p90": 10.0, "bend_rad_p5": -0.1, "bend_rad_p95": 0.1,
           "amplitude_m": 0.28}


def controller(amplitude):
    return {"sideslip_deg_p50": 6.0, "sideslip_deg_p90": 12.0, "bend_rad_median": 0.0, "novelty_p99_ratio": 0.9,
            "projection_share": 0.0, "amplitude_m": amplitude}


def test_the_stroke_target():
    assert scene_targets(controller(0.28), TEACHER)["stroke"]
    assert scene_targets(controller(0.28 * STROKE_RATIO_MAX * 0.99), TEACHER)["stroke"]
    assert scene_targets(controller(0.28 / STROKE_RATIO_MAX * 1.01), TEACHER)["stroke"]
    assert not scene_targets(controller(0.1278), TEACHER)["stroke"]            # alien's shipped DD, straight ahead
    assert not scene_targets(controller(0.28 * STROKE_RATIO_MAX * 1.01), TEACHER)["stroke"]   # thrashing
    assert not scene_targets(controller(None), TEACHER)["stroke"]
    assert not scene_targets(controller(0.28), {**TEACHER, "amplitude_m": 0.0})["stroke"]
    # the other targets are unchanged by it
    met = scene_targets(controller(0.1), TEACHER)
    assert met["sideslip_median"] and met["sideslip_p90"] and met["bend"] and met["novelty"] and met["projection"]


def test_the_limbs_target_holds_each_limbs_swing_to_the_teachers():
    limbed = {**TEACHER, "limb_joints": [3, 4, 5], "limb_swing_rad": [0.35, 0.30, 0.02]}   # the last is held still

    def swing(*s):
        return scene_targets({**controller(0.28), "limb_swing_rad": list(s)}, limbed)["limbs"]
    assert swing(0.30, 0.28, 0.0)
    assert swing(0.35 / STROKE_RATIO_MAX * 1.01, 0.30 * STROKE_RATIO_MAX * 0.99, LIMB_STILL_RAD)
    assert not swing(0.16, 0.18, 0.0)                     # arms folded along the body (alien's closed-loop DD)
    assert not swing(0.35, 0.30 * STROKE_RATIO_MAX * 1.01, 0.0)       # one limb thrashing
    assert not swing(0.35, 0.30, STROKE_RATIO_MAX * LIMB_STILL_RAD * 1.01)   # a still limb flapping
    assert not swing(0.35, 0.30)                          # a different body
    assert not scene_targets(controller(0.28), limbed)["limbs"]
    assert "limbs" not in scene_targets(controller(0.28), TEACHER)   # no limbs, no target


def test_the_card_tables_limb_swing_cell():
    assert swing_shares([0.16, 0.30, 0.2], [0.32, 0.30, 0.01]) == "0.50–1.00×"   # the still limb is left out
    assert swing_shares([0.2, 0.4], None) == "0.30 rad"                         # a teacher's own row
    assert swing_shares(None, [0.3]) == "–" and swing_shares([0.1], [0.01]) == "–"
