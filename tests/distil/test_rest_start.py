"""studies/distil/rest_start.py: a shipped DD controller's 16 directions from the runtime's default start
must reproduce its card's convergence count exactly (the same runs as the evaluation), and the rest start
must really start the swimmer straight and still."""
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models" / "five_link" / "direct_distillation.onnx"
LIB = ROOT / "build" / "runtime" / "libswimkit.so"
pytestmark = pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")


@pytest.fixture(scope="module")
def study(distil_study):
    return distil_study("rest_start")


def test_default_start_reproduces_the_card_and_rest_is_counted_alike(study):
    lines = study.main(str(MODEL))
    card = json.loads(MODEL.with_suffix(".json").read_text())["evaluation"]
    assert [l["start"] for l in lines] == ["domain_mean", "rest"]
    assert lines[0]["converge_within_1p2x"] == card["converge_within_1p2x"]
    assert lines[0]["dd_converge_s_median"] == pytest.approx(card["dd_converge_s_median"])
    assert all(l["directions"] == 16 and 0 <= l["converge_within_1p2x"] <= 16 for l in lines)


def test_the_rest_state_is_the_swimmers_first_state(study):
    from swimkit.runtime import Controller, World
    rest = study.rest_state("five_link")
    ctrl = Controller.load(str(MODEL))
    world = World()
    sw = world.add_swimmer(ctrl, 0.0, 0.0, 0.0, state=rest)
    assert np.asarray(world.state(sw)) == pytest.approx(rest, abs=1e-6)
    world.close()
    ctrl.close()
