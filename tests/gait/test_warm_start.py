"""The warm start (``gait/warm_start.py``) into a run that unties a source's gait priors
(``--no-gait-priors``): each freed joint gets its own action, started where the tie sent it."""
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from swimkit.gait.config import RunConfig
from swimkit.gait.export import FrozenPolicy
from swimkit.gait.options import ConfigError
from swimkit.gait.train import build_learner
from swimkit.gait.warm_start import _action_names

ROOT = Path(__file__).resolve().parents[2]


def _config(swimmer: str, source: Path, gait_priors: bool) -> RunConfig:
    src_rc = json.loads(source.with_name("gait_policy.json").read_text())["run_config"]
    rc = RunConfig(swimmer=swimmer, hydro="simplified", clock_hz=src_rc["clock_hz"],
                   action_smoothing=src_rc["action_smoothing"], speed_range=tuple(src_rc["speed_range"]),
                   init_from=str(source)).resolved()
    rc = rc.replace(aids=dataclasses.replace(rc.aids, gait_priors=gait_priors))
    return rc.replace(ppo=rc.ppo.replace(num_envs=4, num_steps=32), max_episode_steps=32)


@pytest.mark.parametrize("swimmer, freed", [("alien", {"elbow_right": "elbow_left"}),
                                            ("four_legged", {k: "front_left_knee" for k in
                                                             ("front_right_knee", "back_left_knee", "back_right_knee")})])
def test_untied_joints_start_where_the_tie_sent_them(swimmer, freed):
    source = ROOT / "models" / swimmer / "gait_policy.pt"
    lr = build_learner(_config(swimmer, source, gait_priors=False))
    assert lr.act_map.policy_dim == len(lr.driver.spec.joint_names)        # one action per joint now
    assert sorted(lr.warm_start_info["untied_actions"]) == sorted(freed)
    src = FrozenPolicy.load(source)
    obs = lr.driver.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(5):                     # the env actions agree along a short random walk of states
        got, want = FrozenPolicy.from_learner(lr).act(obs), src.act(obs)
        np.testing.assert_allclose(got, want, atol=1e-5)
        obs = lr.driver.step(np.clip(want + rng.normal(0, 0.2, want.shape), 0, 1).astype(np.float32)).obs
    sigma = lr.model.log_std.detach().numpy()            # and a freed joint explores as its group did
    src_sigma = torch.load(source, map_location="cpu", weights_only=False)["learner"]["model"]["log_std"].numpy()
    names, tied = _action_names(lr.driver.spec, gait_priors=False), _action_names(lr.driver.spec)
    for joint, leader in freed.items():
        assert sigma[names.index(joint)] == pytest.approx(src_sigma[tied.index(leader)])


def test_a_run_that_ties_what_the_source_moved_alone_is_refused(tmp_path):
    source = ROOT / "models" / "alien" / "gait_policy.pt"
    rc = _config("alien", source, gait_priors=False)
    path = tmp_path / "untied.pt"
    torch.save({"run_config": rc.to_dict(), "learner": build_learner(rc).state_dict()}, path)
    with pytest.raises(ConfigError, match=r"ties joints .*elbow_right.*--no-gait-priors"):
        build_learner(_config("alien", source, gait_priors=True).replace(init_from=str(path)))
