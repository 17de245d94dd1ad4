"""swimkit.gait.symmetry: the swimmers' left-right mirror, and PPO's mirror loss that pulls a policy toward it."""
import dataclasses

import numpy as np
import pytest
import torch

from swimkit import layouts as L
from swimkit.gait.config import RunConfig
from swimkit.gait.drivers import rest_start, task_settings_for
from swimkit.body_mirror import joint_mirror
from swimkit.gait.train import build_learner
from swimkit.simulate.swimmer_config import load_swimmer


def test_joints_pair_with_their_reflection():
    assert joint_mirror(load_swimmer("four_link")) == [0, 1, 2]                 # a chain on the midline
    assert joint_mirror(load_swimmer("goldfish")) == [0, 1, 2, 4, 3]            # the fins swap
    assert joint_mirror(load_swimmer("alien")) == [2, 3, 0, 1, 4, 5]            # arms swap, the tail stays
    assert joint_mirror(load_swimmer("four_legged")) == [2, 3, 0, 1, 4, 7, 8, 5, 6, 9]   # spine, tail stay


def test_a_lopsided_body_is_refused_by_name():
    fish = load_swimmer("goldfish")
    moved = list(fish.joints)
    moved[3] = dataclasses.replace(moved[3], anchor=(0.01, 0.08))               # the left fin slides forward
    with pytest.raises(ValueError, match="fin_left_root has no mirror image"):
        joint_mirror(dataclasses.replace(fish, joints=tuple(moved)))
    bent = list(fish.joints)
    bent[1] = dataclasses.replace(bent[1], lower=-0.5)                         # j2 bends further one way
    with pytest.raises(ValueError, match="j2's limits"):
        joint_mirror(dataclasses.replace(fish, joints=tuple(bent)))


def _config(swimmer):
    return RunConfig(swimmer=swimmer, hydro="simplified", clock_hz=1.0, sim_threads=1, speed_range=(0.1, 0.3)).resolved()


def _learner(rc, mirror_coef=0.0):
    return build_learner(rc.replace(ppo=rc.ppo.replace(num_envs=4, num_steps=32, mirror_coef=mirror_coef),
                                    max_episode_steps=32))


@pytest.mark.parametrize("swimmer", ["four_link", "four_legged"])
def test_the_mirrored_swimmer_sees_the_mirrored_observation(swimmer):
    """Two swimmers from rest, one with a goal to the left and the policy's random actions, the other with the
    goal mirrored and the mirrored actions: every step, the second sees the mirror of what the first sees
    (all but the clock, which both share: the mirror moves it half a beat)."""
    rc = _config(swimmer)
    lr = _learner(rc)
    drv, mirror = lr.driver, lr.driver.mirror()
    import swimkit.simulate as sim
    env = sim.SwimVecEnv(2, swimmer=swimmer, hydro="simplified", threads=1, seed=0, max_episode_steps=64,
                         task_settings=task_settings_for(rc))
    env.reset(seed=0)
    goal = np.array([np.cos(2.0), np.sin(2.0)])
    obs = np.stack([env.reset_env(i, {"heading": 0.0, **rest_start(drv.spec), "target_direction": tuple(g),
                                      "desired_speed": 0.2})
                    for i, g in enumerate((goal, goal * [1, -1]))])
    lay = drv.obs_layout
    clock = lay[L.GAIT_CLOCK]
    keep = np.ones(lay.total, bool)
    keep[clock.start:clock.stop] = False
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(40):
        a = rng.uniform(-1, 1, lr.act_map.policy_dim)
        obs, *_ = env.step(np.stack([lr.act_map(a), lr.act_map(mirror.act(a))]))
        worst = max(worst, float(np.abs(mirror.obs(obs[0]) - obs[1])[keep].max()))
    assert worst < 1e-4, worst
    assert np.abs(obs[0] - obs[1])[keep].max() > 0.05          # and the two swimmers did differ
    np.testing.assert_allclose(mirror.obs(mirror.obs(obs[0])), obs[0], atol=1e-6)   # an involution
    env.close()


def _asymmetry(lr, obs):
    """Mean |pi(s) - M pi(M s)|^2 of the policy's mean action over ``obs``."""
    mirror = lr.driver.mirror()
    o, om = (torch.from_numpy(lr.normalise(x)) for x in (obs, mirror.obs(obs)))
    with torch.no_grad():
        return float(((lr.model.actor(o) - mirror.torch_act()(lr.model.actor(om))) ** 2).mean())


def _trained_asymmetry(mirror_coef):
    torch.manual_seed(0)
    rc = _config("four_link")
    lr = _learner(rc.replace(ppo=rc.ppo.replace(learning_rate=2e-3)), mirror_coef=mirror_coef)
    with torch.no_grad():                          # start lopsided: a bias toward one side on every joint
        lr.model.actor[-1].bias.copy_(torch.full_like(lr.model.actor[-1].bias, 0.4))
    obs = lr.driver.reset(seed=5)
    before = _asymmetry(lr, obs)
    stats = [lr.train_batch() for _ in range(3)]
    return before, _asymmetry(lr, obs), stats[-1]


def test_the_mirror_loss_makes_the_policy_more_symmetric():
    before, after, stats = _trained_asymmetry(10.0)
    assert stats["mirror_loss"] > 0
    before0, after0, stats0 = _trained_asymmetry(0.0)   # the same updates without it
    assert "mirror_loss" not in stats0
    assert before == before0 > 0.3
    assert after < 0.25 * after0, (after, after0)       # measured: 0.056 against 0.36


def test_a_mirror_loss_needs_a_swimmer():
    rc = RunConfig(env_id="Pendulum-v1").resolved()
    with pytest.raises(ValueError, match="mirror_coef > 0 needs a swimmer env"):
        build_learner(rc.replace(ppo=rc.ppo.replace(num_envs=2, num_steps=8, mirror_coef=1.0)))
