"""compskill/NunchakuFlip-v1: the nunchaku with a camera on the sticks through the filter."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import compskill  # noqa: F401 - registers the ids
from compskill.tasks.nunchaku.env import (
    CAMERA_OBSERVATION_NAMES,
    OBSERVATION_NAMES,
    NunchakuFlipCameraEnv,
    NunchakuFlipEnv,
)

IDX = {n: i for i, n in enumerate((*OBSERVATION_NAMES, *CAMERA_OBSERVATION_NAMES))}
#: The fist 17 cm above the default start, so that the swinging sticks stay clear of the floor
#: (a point under it is hidden, as it should be).
HIGH = (0.45, 0.72, math.pi / 2)


def _swing(k):
    """Hold the stick and pump the arm: the free stick swings and the held one turns."""
    a = np.zeros(7)
    a[1] = 0.5 * math.sin(2 * math.pi * 1.2 * k * 1e-3)
    a[3] = 2.0 * math.sin(2 * math.pi * 1.2 * k * 1e-3 + 0.5)
    a[6] = 1.0
    return a


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def test_check_env_passes_and_v0_keeps_its_observation():
    env = gym.make("compskill/NunchakuFlip-v1")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.unwrapped.observation_names == (*OBSERVATION_NAMES, *CAMERA_OBSERVATION_NAMES)
    assert env.observation_space.shape == (len(OBSERVATION_NAMES) + 16,)
    env.close()
    assert gym.make("compskill/NunchakuFlip-v0").observation_space.shape == (29,)


def test_the_camera_state_follows_the_sticks():
    env = NunchakuFlipCameraEnv(start_pose=HIGH)
    obs, info = env.reset(seed=3)
    assert obs[IDX["cam_ready"]] == 0.0 and obs[IDX["stick1_std"]] == 1.0
    err1, err2, ready_at = [], [], None
    for k in range(1500):
        obs, _, term, trunc, info = env.step(_swing(k))
        assert np.isfinite(obs).all()
        if obs[IDX["cam_ready"]] and ready_at is None:
            ready_at = k
        if obs[IDX["cam_ready"]] and k > 200:
            pitch = info["hand_pose"][2]
            err1.append(_wrap(obs[IDX["stick1_angle"]] - (info["stick1_pose"][2] - pitch)))
            err2.append(_wrap(obs[IDX["stick2_angle"]] - (info["stick2_angle"] - pitch)))
        assert not (term or trunc)
    assert ready_at is not None and ready_at < 120  # 3 frames at 60 Hz, one late
    assert np.degrees(np.median(np.abs(err1))) < 3.0
    assert np.degrees(np.median(np.abs(err2))) < 5.0
    assert 0.0 < obs[IDX["cam_age"]] < 0.04  # 1 to 2 frame intervals at 60 Hz


def test_ground_truth_between_frames_does_not_reach_the_estimate():
    """Jolt the sticks' true state right after a frame: the estimate does not change until a
    frame taken after the jolt arrives."""
    envs = [NunchakuFlipCameraEnv(start_pose=HIGH) for _ in range(2)]
    for e in envs:
        e.reset(seed=5)
    k = 0
    for k in range(400):
        for e in envs:
            e.step(_swing(k))
    tracker = envs[0].vision.tracker
    used = tracker.frames_used
    while tracker.frames_used == used:
        k += 1
        for e in envs:
            e.step(_swing(k))
    ph = envs[1].physics
    ph.data.qvel[ph._s1v : ph._s1v + 3] += [2.0, -1.0, 30.0]  # the stick flies off
    same = []
    for _ in range(12):  # less than a frame interval (16.7 ms)
        k += 1
        for e in envs:
            e.step(_swing(k))
        same.append(
            np.array_equal(envs[0].vision.tracker.positions, envs[1].vision.tracker.positions)
        )
    assert all(same)
    assert not np.allclose(envs[0].physics.stick1_pose(), envs[1].physics.stick1_pose())


def test_same_seed_same_camera_and_held_frames_run():
    a, b = NunchakuFlipCameraEnv(start_pose=HIGH), NunchakuFlipCameraEnv(start_pose=HIGH)
    oa, _ = a.reset(seed=1)
    ob, _ = b.reset(seed=1)
    for k in range(300):
        oa = a.step(_swing(k))[0]
        ob = b.step(_swing(k))[0]
    np.testing.assert_array_equal(oa, ob)
    hold = NunchakuFlipCameraEnv(camera={"estimator": "hold", "rate": 120.0})
    hold.reset(seed=1)
    for k in range(300):
        oh = hold.step(_swing(k))[0]
    assert oh[IDX["cam_ready"]] == 1.0 and np.isfinite(oh).all()


@pytest.mark.parametrize(
    ("camera", "match"),
    [
        ({"rate": 0.0}, r"camera\.rate"),
        ({"delay_frames": -1.0}, r"camera\.delay_frames"),
        ({"estimator": "kalman"}, r"camera\.estimator"),
        ({"order": 7}, r"camera\.order"),
        ({"target": (1.0,)}, r"camera\.target"),
        ({"rate": 60.0, "colour": 1}, "colour"),
    ],
)
def test_bad_camera_settings_are_named(camera, match):
    with pytest.raises((TypeError, ValueError), match=match):
        NunchakuFlipCameraEnv(camera=camera)


def test_a_camera_that_sees_nothing_is_refused_at_reset():
    env = NunchakuFlipEnv(camera={"target": (25.0, 0.5)})
    with pytest.raises(ValueError, match="camera: sees none of the tracked points"):
        env.reset(seed=0)


def test_making_v0_does_not_warn_that_it_is_out_of_date():
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        import compskill._gym_ids as ids

        ids.register_envs()  # re-installs its filters after simplefilter
        gym.make("compskill/NunchakuFlip-v0").close()
    assert not [w for w in caught if "out of date" in str(w.message)]
