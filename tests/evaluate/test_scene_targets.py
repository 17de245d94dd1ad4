"""The per-scene body targets against the teacher's numbers: the stroke's amplitude must be the teacher's
within STROKE_RATIO_MAX either way (alien's DD rows with arms held back: 0.45 of its teacher's)."""
from swimkit.evaluate.model import STROKE_RATIO_MAX, scene_targets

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
