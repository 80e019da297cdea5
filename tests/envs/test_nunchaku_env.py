import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import compskill  # noqa: F401 - registers the ids
from compskill.tasks.nunchaku._kinematics import hand_fk, hand_ik
from compskill.tasks.nunchaku.env import (
    ACTION_NAMES,
    OBSERVATION_NAMES,
    NunchakuFlipEnv,
    NunchakuParams,
)

ENV_ID = "compskill/NunchakuFlip-v0"
HOLD = np.r_[np.zeros(6), 1.0]
OPEN = np.r_[np.zeros(6), 0.0]
IDX = {n: i for i, n in enumerate(OBSERVATION_NAMES)}


def test_check_env_passes():
    env = gym.make(ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_names_match_the_skill_file_contract():
    env = NunchakuFlipEnv()
    assert env.observation_names == (
        *(f"q{j}" for j in range(1, 7)),
        *(f"dq{j}" for j in range(1, 7)),
        *(f"tau{j}" for j in range(1, 7)),
        "hand_closure",
        "touch_fingers",
        "touch_palm",
        "touch_back",
        "wrist_fx",
        "wrist_fy",
        "wrist_fz",
        "wrist_tx",
        "wrist_ty",
        "wrist_tz",
        "wrist_force",
    )
    assert env.action_names == ACTION_NAMES == (*(f"dq{j}_cmd" for j in range(1, 7)), "hand_cmd")
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float64 and obs.shape == (len(OBSERVATION_NAMES),)
    assert env.action_space.shape == (7,)
    ground_truth = {
        "phase",
        "success",
        "failure",
        "held",
        "flip",
        "stick1_pose",
        "stick2_angle",
        "chain_angles",
        "chain_rates",
        "hand_pose",
        "contacts",
        "t_release",
        "t_catch",
    }
    assert ground_truth <= set(info)
    assert info["phase"] == "held" and info["held"] and info["failure"] is None


def _rollout(env, seed, n=300):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for k in range(n):
        a = np.r_[0.0, 0.8 * np.sin(0.02 * k), -0.5 * np.sin(0.02 * k), 0.0, 0.0, 0.0, 1.0]
        obs, *_ = env.step(a)
        out.append(obs)
    return np.array(out)


def test_same_seed_same_rollout_and_seeds_differ():
    a = _rollout(NunchakuFlipEnv(), 3)
    b = _rollout(NunchakuFlipEnv(), 3)
    c = _rollout(NunchakuFlipEnv(), 4)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_holding_still_keeps_the_grip_and_weighs_the_load():
    env = NunchakuFlipEnv(start_noise=0.0)
    env.reset(seed=0)
    rel0 = env.physics.relative_angle()
    for _ in range(500):
        obs, _, term, trunc, info = env.step(HOLD)
    assert not (term or trunc)
    assert info["held"] and info["phase"] == "held"
    assert abs(env.physics.relative_angle() - rel0) < 0.01
    assert obs[IDX["hand_closure"]] > 0.95
    assert obs[IDX["touch_fingers"]] > 1.0
    assert obs[IDX["touch_back"]] == 0.0
    # a wrist load cell carries the hand (0.51 kg with fingers) and the nunchaku (0.46 kg)
    assert 8.0 < obs[IDX["wrist_force"]] < 11.0
    # the velocity servos with gravity compensation hold the arm
    assert np.abs(obs[IDX["dq2"] : IDX["dq6"] + 1]).max() < 0.05


def test_opening_the_hand_releases_the_stick_and_it_falls():
    env = NunchakuFlipEnv()
    env.reset(seed=1)
    z0 = env.physics.stick1_pose()[1]
    phases = []
    for _ in range(200):
        _, _, term, _, info = env.step(OPEN)
        phases.append(info["phase"])
        if term:
            break
    assert "flight" in phases[:60]
    assert info["t_release"] is not None and not info["held"]
    assert env.physics.stick1_pose()[1] < z0 - 0.05


@pytest.mark.parametrize("grasp_offset", [0.06, 0.12])
def test_closing_fingers_catch_the_stick_where_it_lies_without_a_jump(grasp_offset):
    """Re-closing at once catches the stick at the point of it inside the hand; with no flip
    that is a failed regrasp (missed_catch)."""
    env = NunchakuFlipEnv(nunchaku=NunchakuParams(grasp_offset=grasp_offset), start_noise=0.0)
    env.reset(seed=0)
    ph = env.physics
    while ph.phase == "held":
        env.step(OPEN)
    for _ in range(5):
        env.step(OPEN)
    before = ph.stick1_pose()
    _, _, term, _, info = env.step(HOLD)
    while not term:
        _, _, term, _, info = env.step(HOLD)
    assert info["failure"] == "missed_catch"
    assert info["held"]
    expected = ph.params.stick_length / 2 - grasp_offset  # from the stick centre
    assert info["catch_point"] == pytest.approx(expected, abs=0.02)
    assert np.abs(ph.stick1_pose()[:2] - before[:2]).max() < 0.01


def test_action_is_capped_at_the_speed_limits():
    env = NunchakuFlipEnv(speed_scale=2.0)
    env.reset(seed=0)
    caps = env.physics.limits.velocity_caps
    np.testing.assert_allclose(env.action_space.high[:6], caps)
    np.testing.assert_allclose(caps, 2.0 * np.deg2rad([150, 150, 150, 180, 180, 180]))
    env.step(np.r_[np.full(6, 100.0), 1.0])
    ctrl = env.physics.data.ctrl[:6]
    assert np.all(np.abs(ctrl[[1, 2, 3, 5]]) <= caps[[1, 2, 3, 5]] + 1e-12)
    assert np.all(np.abs(env.physics.model.actuator_forcerange[:6, 1]) > 0)


def test_time_limit_truncates_as_timed_out():
    env = NunchakuFlipEnv(max_time=0.02)
    env.reset(seed=0)
    for _ in range(20):
        _, _, term, trunc, info = env.step(HOLD)
    assert trunc and not term and info["failure"] == "timed_out"


def test_bad_acceleration_warning_ends_the_episode_as_unstable():
    env = NunchakuFlipEnv()
    env.reset(seed=0)
    env.physics.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number += 1
    _, _, term, _, info = env.step(HOLD)
    assert term and info["failure"] == "unstable" and not info["success"]


def test_sensor_noise_is_seeded():
    a, b = NunchakuFlipEnv(sensor_noise=1.0), NunchakuFlipEnv(sensor_noise=1.0)
    oa, _ = a.reset(seed=5)
    ob, _ = b.reset(seed=5)
    np.testing.assert_array_equal(oa, ob)
    clean, _ = NunchakuFlipEnv().reset(seed=5)
    assert not np.array_equal(oa, clean)


def test_invalid_arguments_name_the_field():
    with pytest.raises(ValueError, match="nunchaku: unknown fields"):
        NunchakuFlipEnv(nunchaku={"stick_lenght": 0.3})
    with pytest.raises(ValueError, match="stick_length"):
        NunchakuFlipEnv(nunchaku={"stick_length": 5.0})
    with pytest.raises(ValueError, match="speed_limits"):
        NunchakuFlipEnv(speed_limits=[1.0, 2.0])
    with pytest.raises(ValueError, match="torque_limits"):
        NunchakuFlipEnv(torque_limits=[1.0, 2.0, 3.0, 4.0, 5.0, -1.0])
    with pytest.raises(ValueError, match="start_pose"):
        NunchakuFlipEnv(start_pose=(3.0, 0.5, 0.0))
    env = NunchakuFlipEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(6))


def test_inverse_kinematics_inverts_forward_kinematics():
    rng = np.random.default_rng(0)
    poses = np.column_stack(
        [rng.uniform(0.25, 0.7, 50), rng.uniform(0.3, 0.8, 50), rng.uniform(-1.0, 4.0, 50)]
    )
    q, ok = hand_ik(poses)
    assert ok.mean() > 0.8
    np.testing.assert_allclose(hand_fk(q[ok]), poses[ok], atol=1e-9)
    _, ok_far = hand_ik(np.array([2.0, 0.5, 0.0]))
    assert not ok_far


def test_kinematics_match_the_mujoco_model():
    env = NunchakuFlipEnv()
    env.reset(seed=0)
    ph = env.physics
    q, _ = hand_ik(np.array([0.5, 0.6, 2.2]))
    ph.data.qpos[ph._arm_qpos] = q
    mujoco.mj_kinematics(ph.model, ph.data)
    p = ph.data.xpos[ph.hand_body]
    np.testing.assert_allclose([p[0], p[2]], [0.5, 0.6], atol=1e-9)
    z_axis = ph.data.xmat[ph.hand_body].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(z_axis, [np.sin(2.2), 0.0, np.cos(2.2)], atol=1e-9)


def test_rgb_array_render():
    env = NunchakuFlipEnv(render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    try:
        frame = env.render()
    except Exception as exc:  # no OpenGL platform on this machine
        pytest.skip(f"offscreen rendering unavailable: {exc}")
    finally:
        pass
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 0
    env.close()
    assert env._renderer is None


def test_outcome_info_is_the_full_info_without_the_state():
    """``info_detail="outcome"`` leaves the same episode, observations and outcome entries,
    without the ground-truth state; a bad value is a named error."""
    full, short = NunchakuFlipEnv(), NunchakuFlipEnv(info_detail="outcome")
    of, inf_f = full.reset(seed=3)
    os_, inf_s = short.reset(seed=3)
    state_keys = {"stick1_pose", "stick2_angle", "stick2_tip", "chain_angles", "chain_rates"}
    state_keys |= {"hand_pose", "contacts"}
    for n in range(400):
        a = HOLD if n < 200 else OPEN  # held, then released: the flight's entries move
        of, _, _, _, inf_f = full.step(a)
        os_, _, _, _, inf_s = short.step(a)
        np.testing.assert_array_equal(of, os_)
        assert set(inf_f) - set(inf_s) == state_keys
        assert {k: inf_f[k] for k in inf_s} == inf_s
    assert inf_s["phase"] in ("flight", "failed")
    with pytest.raises(ValueError, match="info_detail"):
        NunchakuFlipEnv(info_detail="some")


def test_contacts_name_every_pair_and_the_hand_state_is_the_steps():
    env = NunchakuFlipEnv()
    _, info = env.reset(seed=0)
    keys = ("stick1_hand", "chain_hand", "stick2_hand", "stick1_fingers", "stick2_fingers")
    assert tuple(info["contacts"]) == (*keys, "sticks")
    ph = env.physics
    for _ in range(50):
        _, _, _, _, info = env.step(HOLD)
        assert ph.hand_state == ph._hand_state()
    assert info["contacts"]["stick1_fingers"]  # the closed hand holds stick 1
    np.testing.assert_array_equal(info["hand_pose"], ph.hand_pose())
