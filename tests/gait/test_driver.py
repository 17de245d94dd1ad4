import numpy as np
import pytest

from gait_helpers import ToySwimVecEnv
from swimkit.gait.aids import AidConfig
from swimkit.gait.drivers import SwimDriver
from swimkit.gait.ppo import PPO, PPOConfig


def make(aids, **kw):
    env = ToySwimVecEnv(**kw)
    return env, SwimDriver("toy", env.num_envs, aids, vec_env=env, seed=0, max_episode_steps=env.max_episode_steps)


def test_curriculum_aid_is_applied_along_forward_axis_only_when_enabled():
    env, drv = make(AidConfig(init_variation=False, retry=False))
    drv.reset(seed=1)
    drv.step(np.full((4, 3), 0.5))
    # swimmer at rest, v_eps = 0.2: aid = kp * v_eps * dt (no derivative term at rest)
    np.testing.assert_allclose(env.aid_calls[-1], 0.2 / 30, rtol=1e-6)
    env2, drv2 = make(AidConfig(curriculum=False, init_variation=False, retry=False))
    drv2.reset(seed=1)
    drv2.step(np.full((4, 3), 0.5))
    np.testing.assert_allclose(env2.aid_calls[-1], 0.0)


def test_targets_are_eased_from_heading_to_goal():
    env, drv = make(AidConfig(curriculum=False, retry=False, slerp_alpha=0.2))
    drv.reset(seed=3)
    starts = [o for (_, o) in env.reset_calls if "heading" in o][-4:]
    for o in starts:
        np.testing.assert_allclose(o["target_direction"], [np.cos(o["heading"]), np.sin(o["heading"])], atol=1e-9)
    for _ in range(10):
        drv.step(np.full((4, 3), 0.5))
    d0 = np.abs(np.arccos(np.clip((env.target_calls[0] * drv.easing.goal).sum(1), -1, 1)))
    d9 = np.abs(np.arccos(np.clip((env.target_calls[-1] * drv.easing.goal).sum(1), -1, 1)))
    assert np.all(d9 <= d0 + 1e-9)


def test_initial_headings_vary_only_with_init_variation():
    env, drv = make(AidConfig(curriculum=False, retry=False))
    drv.reset(seed=0)
    hs = [o["heading"] for (_, o) in env.reset_calls if "heading" in o]
    assert np.std(hs) > 0.1
    env2, drv2 = make(AidConfig(curriculum=False, retry=False, init_variation=False))
    drv2.reset(seed=0)
    assert all(o["heading"] == 0.0 for (_, o) in env2.reset_calls if "heading" in o)


def test_goal_spread_bounds_the_goal_around_the_initial_heading():
    def goal_offsets(spread):
        env, drv = make(AidConfig(curriculum=False, retry=False, goal_spread=spread))
        drv.reset(seed=0)
        hs = np.array([o["heading"] for (_, o) in env.reset_calls if "heading" in o][-4:])
        g = drv.easing.goal
        return np.abs(np.angle(np.exp(1j * (np.arctan2(g[:, 1], g[:, 0]) - hs))))
    np.testing.assert_allclose(goal_offsets(0.0), 0.0, atol=1e-9)  # straight ahead
    assert np.all(goal_offsets(0.3) <= 0.3 + 1e-9)
    with pytest.raises(ValueError, match="goal_spread"):
        make(AidConfig(goal_spread=-0.1))


def test_retry_restarts_from_an_earlier_state_with_fresh_fluid():
    env, drv = make(AidConfig(curriculum=False, retry_prob=1.0), max_episode_steps=8)
    drv.retry.recent.extend([1e9] * 10)   # every episode is below this average
    drv.reset(seed=0)
    for _ in range(8):
        drv.step(np.random.default_rng(0).uniform(0, 1, (4, 3)))
    drv.reset(seed=1)
    retried = [o for (_, o) in env.reset_calls if "body_state" in o]
    assert len(retried) == 4 and all(o["reset_fluid"] for o in retried)
    assert drv.retry.retries == 4


def test_gait_priors_reduce_policy_dims():
    env, drv = make(AidConfig(), priors={"sync": [["j0", "j1"]]})
    assert drv.action_map.policy_dim == 2 and drv.action_map.env_dim == 3
    env2, drv2 = make(AidConfig(gait_priors=False), priors={"sync": [["j0", "j1"]]})
    assert drv2.action_map.policy_dim == 3


def test_ppo_runs_on_swim_driver_and_curriculum_stage_advances():
    env, drv = make(AidConfig(stage_steps=64), num_envs=4, max_episode_steps=16)
    cfg = PPOConfig(num_envs=4, num_steps=16, minibatch_size=16, update_epochs=1, total_steps=64 * 3)
    p = PPO(cfg, drv)
    for _ in range(3):
        st = p.train_batch()
    assert st["curriculum_stage"] >= 1
    assert st["v_eps"] < 0.2
    assert np.isfinite(st["mean_episode_return"])


def test_rest_starts_are_straight_and_still_at_the_asked_rate():
    env, drv = make(AidConfig(curriculum=False, retry=False, rest_start_prob=1.0, init_speed_frac=0.5), num_envs=8)
    drv.reset(seed=2)
    starts = [o for (_, o) in env.reset_calls][-8:]
    for o in starts:
        np.testing.assert_array_equal(o["joint_angles"], np.zeros(3))  # mid-range of [-0.6, 0.6]
        np.testing.assert_array_equal(o["velocity"], np.zeros(3 + 3))   # root (vx, vy, w) + 3 joint rates
    drv.step(np.full((8, 3), 0.5))
    np.testing.assert_allclose(env.aid_calls[-1], 0.0)  # no initial kick on a rest start
    env2, drv2 = make(AidConfig(curriculum=False, retry=False, rest_start_prob=0.0), num_envs=8)
    drv2.reset(seed=2)
    assert not any("joint_angles" in o for (_, o) in env2.reset_calls)
    env3, drv3 = make(AidConfig(curriculum=False, retry=False, rest_start_prob=0.5), num_envs=64)
    drv3.reset(seed=2)
    rest = sum("joint_angles" in o for (_, o) in env3.reset_calls[-64:])
    assert 16 <= rest <= 48
    with pytest.raises(ValueError, match="rest_start_prob"):
        AidConfig(rest_start_prob=1.5)


def test_behind_goals_are_drawn_behind_the_start_heading_at_the_asked_rate():
    env, drv = make(AidConfig(curriculum=False, retry=False, slerp=False, behind_goal_prob=1.0), num_envs=32)
    drv.reset(seed=4)
    for o in [o for (_, o) in env.reset_calls][-32:]:
        goal = np.arctan2(o["target_direction"][1], o["target_direction"][0])
        off = np.angle(np.exp(1j * (goal - o["heading"] - np.pi)))  # angle from straight behind
        assert abs(off) <= np.pi / 8 + 1e-9
    env2, drv2 = make(AidConfig(curriculum=False, retry=False, slerp=False, behind_goal_prob=0.0), num_envs=64)
    drv2.reset(seed=4)
    offs = [abs(np.angle(np.exp(1j * (np.arctan2(o["target_direction"][1], o["target_direction"][0]) - o["heading"]))))
            for (_, o) in env2.reset_calls[-64:]]
    assert max(offs) > np.pi / 2 and min(offs) < np.pi / 2  # uniform: ahead and behind
    with pytest.raises(ValueError, match="behind_goal_prob"):
        AidConfig(behind_goal_prob=-0.1)


def test_slow_requests_come_from_the_lowest_quarter_at_the_asked_rate():
    def draws(prob, n=64):
        env = ToySwimVecEnv(num_envs=n, speed_range=(0.03, 0.15))
        drv = SwimDriver("toy", n, AidConfig(curriculum=False, retry=False, slow_speed_prob=prob), vec_env=env,
                         seed=0, max_episode_steps=env.max_episode_steps)
        drv.reset(seed=5)
        return [o.get("desired_speed") for (_, o) in env.reset_calls[-n:]]
    every = draws(1.0)
    assert all(0.03 <= v <= 0.06 for v in every) and max(every) - min(every) > 0.01  # drawn, not fixed
    some = [v for v in draws(0.5) if v is not None]
    assert 16 <= len(some) <= 48 and all(0.03 <= v <= 0.06 for v in some)
    assert all(v is None for v in draws(0.0))  # the task draws over the whole range itself
    with pytest.raises(ValueError, match="speed range"):
        SwimDriver("toy", 4, AidConfig(slow_speed_prob=0.5), vec_env=ToySwimVecEnv(), seed=0, max_episode_steps=16)
    with pytest.raises(ValueError, match="slow_speed_prob"):
        AidConfig(slow_speed_prob=2.0)

