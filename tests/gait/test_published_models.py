"""The committed gait policies (models/<swimmer>/) load, match the shipped swimmer configs, and swim."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from swimkit.gait.cli import build_parser, config_from_args
from swimkit.gait.config import read_config
from swimkit.gait.drivers import gait_prior_expansion
from swimkit.evaluate.gait_rollouts import target_rollouts
from swimkit.gait.export import FrozenPolicy
from swimkit.evaluate.gait_publish import shipped_body_change
from swimkit.simulate.swimmer_config import load_swimmer

MODELS = Path(__file__).resolve().parents[2] / "models"
SWIMMERS = sorted(p.name for p in MODELS.iterdir() if (p / "gait_policy.pt").is_file())


def test_every_thesis_swimmer_has_a_published_gait():
    assert set(SWIMMERS) == {"four_link", "five_link", "goldfish", "alien", "four_legged", "four_legged_rigid"}


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_published_gait_matches_the_shipped_config(swimmer):
    # A config edit (joints, limits, gait priors) that the committed policy was not trained for
    # must show up here, not as a swimmer that silently moves the wrong joints.
    pol = FrozenPolicy.load(MODELS / swimmer / "gait_policy.pt")
    spec = load_swimmer(swimmer)
    assert pol.act_map.env_dim == len(spec.joint_names)
    if pol.run_config["aids"]["gait_priors"] and spec.gait_priors:
        expand, offset = gait_prior_expansion(spec)
        np.testing.assert_allclose(pol.act_map.expand, expand)
        np.testing.assert_allclose(pol.act_map.offset, offset)
    meta = json.loads((MODELS / swimmer / "gait_policy.json").read_text())
    assert meta["swimmer"] == swimmer and meta["env_steps"] == pol.cfg.total_steps
    # The body itself (anchors, rest angles, capsules), as the exported file carries it: a redrawn limb
    # (four_legged's and alien's were, 2026-12-15) means the policy must be trained again.
    assert (MODELS / swimmer / "gait_policy.onnx").is_file()
    assert shipped_body_change(MODELS / swimmer, swimmer) is None


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_published_run_config_still_loads_and_retrains_from_the_file(swimmer):
    # Recorded before options were removed (their kept values are dropped on load).
    pt = MODELS / swimmer / "gait_policy.pt"
    rc = read_config(pt)
    assert rc.swimmer == swimmer and rc.ppo.total_steps == FrozenPolicy.load(pt).cfg.total_steps
    a = build_parser().parse_args(["train-gait", "--config", str(pt)])
    assert config_from_args(a) == rc


@pytest.mark.parametrize("swimmer", SWIMMERS)
def test_published_gait_swims_toward_a_target_ahead(swimmer):
    pol = FrozenPolicy.load(MODELS / swimmer / "gait_policy.pt")
    rc = dict(pol.run_config, sim_threads=1)
    ro = target_rollouts(pol.act, rc, n_dirs=1, steps=120)
    assert not any(ro["diverged"])
    assert ro["speed_toward_target"][0] > 0.03, ro["speed_toward_target"]
