import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import swimkit.simulate  # noqa: F401  (registers swimkit/Swim-v0)
from swimkit.layouts import GAIT_CLOCK, LAST_ACTION, TARGET_DIRECTION
from swimkit.simulate import SwimVecEnv, TaskSettings


@pytest.mark.parametrize("hydro", ["simplified", "cfd"])
def test_env_passes_gymnasium_checker(hydro):
    env = gym.make("swimkit/Swim-v0", swimmer="five_link", hydro=hydro, grid=40)
    check_env(env.unwrapped, skip_render_check=True)


def test_observation_layout_and_info():
    env = gym.make("swimkit/Swim-v0", swimmer="four_link", hydro="simplified").unwrapped
    obs, info = env.reset(seed=1, options={"heading": np.pi / 2, "target_direction": [0.0, 1.0]})
    n = env.swimmer_spec.num_joints
    assert obs.shape == (5 + 3 * n + 2,) == (env.observation_layout.total,)
    # Facing +y with a +y target: the local target is straight ahead.
    np.testing.assert_allclose(env.observation_layout.get(obs, TARGET_DIRECTION), [1.0, 0.0], atol=1e-6)
    assert info["root_heading"] == pytest.approx(np.pi / 2)
    obs, r, term, trunc, info = env.step(np.full(n, 0.5, np.float32))
    for key in ("root_position", "root_heading", "com_position", "aid_velocity"):
        assert key in info
    assert np.isfinite(r)


def test_gait_clock_observation_is_opt_in_and_restarts_each_episode():
    hz = 1.5
    env = SwimVecEnv(2, swimmer="four_link", hydro="simplified", threads=1, seed=0, max_episode_steps=4,
                     task_settings=TaskSettings(clock_hz=hz))
    n = env.swimmer_spec.num_joints
    clock = env.observation_layout[GAIT_CLOCK].slice
    obs, _ = env.reset(seed=0)
    assert obs.shape == (2, 5 + 3 * n + 2 + 2)
    np.testing.assert_allclose(obs[:, clock], [[0.0, 1.0]] * 2, atol=1e-6)  # (sin, cos) at t = 0
    for k in range(1, 4):
        obs, *_ = env.step(np.full((2, n), 0.5, np.float32))
        phase = 2 * np.pi * hz * env.dt * k
        np.testing.assert_allclose(obs[:, clock], [[np.sin(phase), np.cos(phase)]] * 2, atol=1e-5)
    obs, _, term, trunc, _ = env.step(np.full((2, n), 0.5, np.float32))  # 4th step: time limit, autoreset
    assert trunc.all()
    np.testing.assert_allclose(obs[:, clock], [[0.0, 1.0]] * 2, atol=1e-6)  # the new episode's clock
    with pytest.raises(ValueError, match="clock_hz"):
        SwimVecEnv(1, swimmer="four_link", hydro="simplified", task_settings=TaskSettings(clock_hz=-1.0))


def test_action_smoothing_filters_the_control_and_observes_it():
    b = 0.25
    env = SwimVecEnv(1, swimmer="four_link", hydro="simplified", threads=1, seed=0,
                     task_settings=TaskSettings(action_smoothing=b))
    n = env.swimmer_spec.num_joints
    sl = env.observation_layout[LAST_ACTION].slice  # "last action" = the control sent to the servos
    obs, _ = env.reset(seed=0)
    u = obs[0, sl].astype(float)
    for _ in range(3):
        obs, *_ = env.step(np.ones((1, n), np.float32))
        u = u + b * (1.0 - u)
        np.testing.assert_allclose(obs[0, sl], u, atol=1e-6)
    with pytest.raises(ValueError, match="action_smoothing"):
        SwimVecEnv(1, swimmer="four_link", hydro="simplified", task_settings=TaskSettings(action_smoothing=0.0))


def test_seeded_resets_are_reproducible():
    a = gym.make("swimkit/Swim-v0", swimmer="goldfish", hydro="simplified").unwrapped
    b = gym.make("swimkit/Swim-v0", swimmer="goldfish", hydro="simplified").unwrapped
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=7)
    np.testing.assert_array_equal(oa, ob)
    act = np.linspace(0, 1, a.action_space.shape[0]).astype(np.float32)
    for _ in range(5):
        ra = a.step(act)
        rb = b.step(act)
    np.testing.assert_array_equal(ra[0], rb[0])
    assert ra[1] == rb[1]


def test_actions_are_clipped_and_nan_rejected():
    env = gym.make("swimkit/Swim-v0", swimmer="four_link", hydro="simplified").unwrapped
    env.reset(seed=0)
    n = env.action_space.shape[0]
    obs, *_ = env.step(np.full(n, 7.0))
    assert np.allclose(env.observation_layout.get(obs, LAST_ACTION), 1.0)  # the recorded last action is the clipped one
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.full(n, np.nan))


def test_aid_velocity_pushes_forward_for_one_step():
    env = gym.make("swimkit/Swim-v0", swimmer="five_link", hydro="simplified").unwrapped
    hold = np.full(env.action_space.shape[0], 0.5)
    env.reset(seed=3, options={"heading": 0.0})
    env.step(hold)
    env.set_aid_velocity(0.5)
    _, _, _, _, info = env.step(hold)
    assert info["aid_velocity"] == 0.5 and info["forward_speed"] > 0.2
    _, _, _, _, info = env.step(hold)
    assert info["aid_velocity"] == 0.0


def test_divergence_ends_episode_without_nan():
    env = gym.make("swimkit/Swim-v0", swimmer="five_link", hydro="simplified").unwrapped
    env.reset(seed=0)
    # The divergence limit is fixed at construction, so provoke it with an absurd aid velocity.
    env.set_aid_velocity(1e6)
    obs, r, term, trunc, info = env.step(np.full(4, 0.5))
    assert term and info["diverged"]
    assert np.isfinite(obs).all() and np.isfinite(r)


def test_vector_env_same_step_autoreset_and_retry_state():
    venv = SwimVecEnv(4, swimmer="four_link", hydro="simplified", threads=2, seed=0, max_episode_steps=5)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (4, venv.single_observation_space.shape[0])
    for k in range(5):
        obs, rew, term, trunc, info = venv.step(np.full((4, 3), 0.5))
    assert trunc.all() and "final_obs" in info
    state = info["final_body_state"][0]
    first = venv.reset_env(0, {"body_state": state, "target_direction": [1.0, 0.0]})
    np.testing.assert_allclose(venv.get_body_state(0)["q"], state["q"])
    assert np.isfinite(first).all()


def test_reset_with_given_joint_angles_and_velocity():
    venv = SwimVecEnv(2, swimmer="four_link", hydro="simplified", threads=1, seed=0)
    venv.reset(seed=0)
    vel = np.zeros(6)
    vel[0] = 0.2
    venv.reset_env(1, {"heading": 0.0, "joint_angles": [0.1, -0.2, 0.3], "velocity": vel})
    state = venv.get_body_state(1)
    np.testing.assert_allclose(state["q"][4:], [0.1, -0.2, 0.3])
    assert state["v"][0] == 0.2 and venv.dt == 1.0 / 30.0
    assert venv.simulation(1).spec.name == "four_link"
    with pytest.raises(ValueError, match="joint_angles"):
        venv.reset_env(0, {"joint_angles": [0.0]})
