import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import compskill  # noqa: F401 - registers the ids
from compskill.tasks.pendulum.env import (
    OBSERVATION_NAMES,
    PendulumPhysics,
    PendulumSwingUpEnv,
    PhysicsError,
)

ENV_ID = "compskill/PendulumSwingUp-v0"


def _rollout(env, seed, n=300):
    obs, _ = env.reset(seed=seed)
    actions = np.sin(np.arange(n) * 0.01)[:, None] * 8.0
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_check_env_passes():
    env = gym.make(ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_spaces_and_names():
    env = gym.make(ENV_ID)
    u = env.unwrapped
    assert u.observation_names == OBSERVATION_NAMES
    assert env.observation_space.shape == (6,) and env.observation_space.dtype == np.float64
    assert env.action_space.shape == (1,)
    np.testing.assert_allclose(env.action_space.high, [u.force_limit])
    assert u.dt == pytest.approx(1e-3)
    env.close()


def test_same_seed_same_rollout_and_other_seed_differs():
    a, ra = _rollout(PendulumSwingUpEnv(), 3)
    b, rb = _rollout(PendulumSwingUpEnv(), 3)
    c, _ = _rollout(PendulumSwingUpEnv(), 4)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ra, rb)
    assert not np.array_equal(a[:10], c[:10])


def test_observations_finite_and_rewards_bounded():
    obs, rewards = _rollout(PendulumSwingUpEnv(), 0, n=2000)
    assert np.all(np.isfinite(obs))
    assert np.all(rewards >= -0.1) and np.all(rewards <= 1.0)


def test_starts_hanging_and_observation_matches_truth_without_noise():
    env = PendulumSwingUpEnv(obs_noise=0.0)
    obs, info = env.reset(seed=1)
    assert obs[2] < -0.99  # pole_cos: hanging
    assert abs(info["pole_angle_wrapped"]) > math.pi - 0.1 - 1e-9
    assert obs[0] == pytest.approx(info["cart_position"])
    assert obs[2] == pytest.approx(math.cos(info["pole_angle"]))
    assert obs[3] == pytest.approx(math.sin(info["pole_angle"]))
    assert obs[4] == pytest.approx(info["pole_velocity"])


def test_noise_is_present_and_from_the_seed():
    noisy = PendulumSwingUpEnv()
    clean = PendulumSwingUpEnv(obs_noise=0.0)
    o1, _ = noisy.reset(seed=5)
    o2, _ = clean.reset(seed=5)
    assert not np.allclose(o1, o2)
    np.testing.assert_allclose(o1, o2, atol=0.3)


def test_action_is_clipped_to_the_force_limit_and_effort_reports_it():
    env = PendulumSwingUpEnv(obs_noise=0.0, force_limit=5.0)
    env.reset(seed=0)
    obs, _, _, _, info = env.step(np.array([50.0]))
    assert info["applied_force"] == pytest.approx(5.0)
    assert obs[5] == pytest.approx(5.0)
    obs, _, _, _, info = env.step(np.array([-2.0]))
    assert info["applied_force"] == pytest.approx(-2.0)


def test_leaving_the_rail_terminates_as_failure():
    env = PendulumSwingUpEnv(rail_limit=0.3)
    env.reset(seed=0)
    for _ in range(5000):
        _, _, term, trunc, info = env.step(np.array([12.0]))
        if term or trunc:
            break
    assert term and not trunc
    assert info["failure"] == "rail" and info["at_rail_end"]
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.array([0.0]))


def test_truncation_at_max_episode_seconds():
    env = PendulumSwingUpEnv(max_episode_seconds=0.05)
    env.reset(seed=0)
    flags = [env.step(np.zeros(1))[2:4] for _ in range(50)]
    assert flags[-1] == (False, True)
    assert all(f == (False, False) for f in flags[:-1])


def test_frame_skip_changes_the_control_period():
    env = PendulumSwingUpEnv(frame_skip=4, obs_noise=0.0)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(1))
    assert env.dt == pytest.approx(4e-3)
    assert info["time"] == pytest.approx(4e-3)


def test_constructor_arguments_change_the_model():
    env = PendulumSwingUpEnv(pole_mass=0.3, pole_length=0.8, cart_mass=2.0, force_limit=7.0)
    p = env.physics
    assert p.pole_mass == pytest.approx(0.3)
    assert p.pole_com == pytest.approx(0.4)
    assert env.model.body("cart").mass[0] == pytest.approx(2.0)
    np.testing.assert_allclose(env.model.actuator("force").ctrlrange, [-7.0, 7.0])


def test_energy_is_zero_upright_and_conserved_without_friction():
    env = PendulumSwingUpEnv(obs_noise=0.0, cart_damping=0.0, cart_friction=0.0, pole_damping=0.0)
    env.reset(options={"state": [0.0, 0.0, 0.0, 0.0]})
    assert env.physics.pole_energy() == pytest.approx(0.0, abs=1e-12)
    _, info = env.reset(options={"state": [0.0, 2.0, 0.0, 0.0]})
    e0 = info["pole_energy"]
    for _ in range(300):
        _, _, _, _, info = env.step(np.zeros(1))
    # The cart moves freely, so only the total energy is conserved; the pole energy in the
    # cart frame stays close for a light pole on a heavy cart.
    assert info["pole_energy"] == pytest.approx(e0, abs=0.05 * abs(e0))


def test_upright_flag_and_reset_state_option():
    env = PendulumSwingUpEnv(obs_noise=0.0)
    _, info = env.reset(options={"state": [0.1, 0.05, 0.0, 0.0]})
    assert info["upright"] and info["cart_position"] == pytest.approx(0.1)
    with pytest.raises(ValueError, match=r"options\['state'\]: cart_pos must lie inside"):
        env.reset(options={"state": [2.0, 0.0, 0.0, 0.0]})


def test_instability_is_reported_not_hidden():
    env = PendulumSwingUpEnv(obs_noise=0.0)
    obs0, _ = env.reset(seed=0)
    # A near-massless robot under a large (but valid) force: MuJoCo flags the acceleration
    # (mjWARN_BADQACC) and resets the state.
    env.model.actuator_ctrlrange[:] = [-1e9, 1e9]
    env.model.body_mass[1:] = 1e-6
    env.model.body_inertia[1:] = 1e-9
    obs, reward, term, trunc, info = env.step(np.array([1e9]))
    assert term and not trunc and info["failure"] == "unstable" and reward == -0.1
    np.testing.assert_array_equal(obs, obs0)  # the last good observation
    assert env.physics.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0
    physics = PendulumPhysics(env.model)
    physics.data.qvel[:] = 1e12
    with pytest.raises(PhysicsError, match="unstable"):
        physics.step(0.0)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"pole_mass": 0.0}, ValueError, "pole_mass: must be in"),
        ({"pole_length": -1.0}, ValueError, "pole_length: must be in"),
        ({"force_limit": "big"}, TypeError, "force_limit: expected a real number"),
        ({"frame_skip": 0}, ValueError, "frame_skip: must be in"),
        ({"obs_noise": [0.1, 0.1]}, ValueError, r"obs_noise: expected shape \(6\)"),
        ({"obs_noise": -1.0}, ValueError, "obs_noise: must be in"),
        ({"init_cart_range": 2.0}, ValueError, "init_cart_range: must be in"),
        ({"render_mode": "human"}, ValueError, "render_mode: must be one of"),
        ({"max_episode_seconds": 0}, ValueError, "max_episode_seconds: must be in"),
    ],
)
def test_bad_constructor_arguments_name_the_field(kwargs, error, message):
    with pytest.raises(error, match=message):
        PendulumSwingUpEnv(**kwargs)


def test_bad_action_is_rejected():
    env = PendulumSwingUpEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: expected a finite force"):
        env.step(np.array([np.nan]))


def test_render_rgb_array():
    try:
        env = PendulumSwingUpEnv(render_mode="rgb_array", width=64, height=48)
        env.reset(seed=0)
        frame = env.render()
    except Exception as exc:  # pragma: no cover - depends on the machine's GL
        pytest.skip(f"no headless OpenGL here: {exc}")
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 0
    env.close()
    assert env._renderer is None
    assert PendulumSwingUpEnv().render() is None
