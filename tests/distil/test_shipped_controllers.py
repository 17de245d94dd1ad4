"""The shipped direct-distillation controllers (models/<swimmer>/direct_distillation.*): each conforms to
the contract for both importer profiles, matches its swimmer's current config and the dataset its card
names, and the runtime library loads it and swims it toward a goal without NaN or resets."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import onnx
import pytest

from swimkit import layouts as L
from swimkit.export import contract as C
from swimkit.export.checker import check_controller
from swimkit.simulate.swimmer_config import load_swimmer

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
SWIMMERS = ["five_link", "four_link", "goldfish", "alien", "four_legged"]
LIB = ROOT / "build" / "runtime" / "libswimkit.so"


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_shipped_controller_conforms_and_fits_its_swimmer(swimmer):
    path = MODELS / swimmer / "direct_distillation.onnx"
    model = onnx.load(path)
    for profile in ("barracuda", "sentis"):
        assert check_controller(model, profile) == [], profile
    meta = {p.key: p.value for p in model.metadata_props}
    spec = load_swimmer(swimmer)
    assert meta[C.META_KIND] == C.KIND_DIRECT_DISTILLATION and meta[C.META_SWIMMER] == swimmer
    assert meta[C.META_STATE_LAYOUT] == L.body_state_layout(spec).to_metadata()
    assert meta[C.META_JOINTS] == C.joints_format(C.geometry_from_spec(spec).joints)
    assert (MODELS / swimmer / meta[C.META_DOMAIN_FILE]).is_file()
    card = json.loads((MODELS / swimmer / "direct_distillation.json").read_text())
    assert card["swimmer"] == swimmer and len(card["dataset"]["manifest_sha256"]) == 64
    assert card["onnx"]["max_abs_diff_vs_torch_300_steps"] <= 1e-5
    # Its teacher is shipped beside it: the current gait policy or, after a fluid policy replaced that,
    # the simplified-hydrodynamics one kept as gait_policy_simplified.pt (docs/distillation.md).
    import hashlib
    shipped = {hashlib.sha256(p.read_bytes()).hexdigest(): p.name for p in (MODELS / swimmer).glob("gait_policy*.pt")}
    assert card["dataset"]["policy_sha256"] in shipped, \
        "the gait policy this controller was distilled from is no longer shipped: make distil-" + swimmer


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_runtime_swims_the_shipped_controller_to_a_goal(swimmer):
    from swimkit.runtime import Controller, World
    ctrl = Controller.load(str(MODELS / swimmer / "direct_distillation.onnx"))
    world = World()
    fish = world.add_swimmer(ctrl, 0.0, 0.0, 0.0)
    goal = np.array([3.0, 1.0])
    world.set_goal(fish, *goal, speed=0.3)
    start = np.linalg.norm(goal)
    for _ in range(300):
        world.step(1.0 / 30.0)
        assert np.all(np.isfinite(world.state(fish)))
    stats = world.stats()
    assert stats["nonfinite_resets"] == 0 and stats["bound_resets"] == 0
    # at least 40 % of the way its teacher swims in 10 s (in the fluid, per the card), capped by the
    # distance to the arrival radius (0.25 m): a controller as good as its gait policy passes easily
    card = json.loads((MODELS / swimmer / "direct_distillation.json").read_text())
    want = min(0.4 * card["evaluation"]["policy_speed_mean"] * 10.0, start - 0.25 - 0.1)
    gained = start - np.linalg.norm(world.root(fish)[:2] - goal)
    assert gained >= want, f"{swimmer} got {gained:.2f} m closer to the goal in 10 s, want {want:.2f}"
    world.close()
    ctrl.close()


@pytest.mark.skipif(not LIB.is_file(), reason="the runtime library is built by make runtime-build (make test does)")
@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_shipped_controller_swims_dead_ahead_instead_of_gliding(swimmer):
    """From the runtime's start state (its domain's mean, joints near straight) with the goal straight
    ahead, the controller must beat: a controller distilled earlier sat on a symmetric fixed point there
    and glided with its joints still (docs/distillation.md)."""
    from swimkit.evaluate.controller import JOINT_BEAT_MIN_RAD, joint_beat
    beat = joint_beat(str(MODELS / swimmer / "direct_distillation.onnx"))
    assert beat >= JOINT_BEAT_MIN_RAD, f"joints still over seconds 5-10 (largest std {beat:.3f} rad): a glide, not a gait"
