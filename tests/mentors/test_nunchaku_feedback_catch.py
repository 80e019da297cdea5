"""The feedback catch (issue 16, item 3): the tracking law and the mentor that catches by it."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill.tasks.nunchaku import mentor
from compskill.tasks.nunchaku._kinematics import hand_fk, hand_ik
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._tracking import (
    START_FLIP,
    CatchTracker,
    catch_pose,
    stick_state_from_view,
    stick_state_of,
    zone_depth,
)
from compskill.tasks.nunchaku.env import NunchakuFlipCameraEnv
from compskill.tasks.nunchaku.vision import CAMERA_OBSERVATION_NAMES

pytestmark = pytest.mark.xdist_group("nunchaku_demos")

_finite = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    stick=st.tuples(_finite, _finite, st.floats(-8.0, 8.0), _finite, _finite, st.floats(-40, 40)),
    target=st.floats(-8.0, 8.0),
    depth=st.floats(0.01, 0.2),
)
def test_catch_pose_holds_the_stick_in_the_zone_and_its_rate_is_its_derivative(
    stick, target, depth
):
    pose, rate = catch_pose(stick, target, depth)
    cx, cz, angle, vx, vz, w = stick
    # the stick's centre sits `depth` along the palm normal, its axis at `target` to the fist
    normal = np.array([math.cos(pose[2]), -math.sin(pose[2])])
    np.testing.assert_allclose(pose[:2] + depth * normal, [cx, cz], atol=1e-12)
    assert pose[2] + target == pytest.approx(angle)
    # the rate is the derivative along the stick's own motion
    h = 1e-6
    later, _ = catch_pose((cx + vx * h, cz + vz * h, angle + w * h, vx, vz, w), target, depth)
    np.testing.assert_allclose((later - pose) / h, rate, atol=1e-4 * (1 + abs(w)))


def test_tracker_validates_its_settings():
    caps = np.ones(6)
    with pytest.raises(ValueError, match="caps"):
        CatchTracker(np.ones(5), 0.05)
    with pytest.raises(ValueError, match="caps"):
        CatchTracker(np.zeros(6), 0.05)
    with pytest.raises(ValueError, match="depth"):
        CatchTracker(caps, float("nan"))
    with pytest.raises(ValueError, match="gain"):
        CatchTracker(caps, 0.05, gain=0.0)


def test_tracker_holds_still_on_a_still_stick_it_already_holds_and_corrects_an_offset():
    ph = NunchakuPhysics()
    caps = ph.limits.velocity_caps
    tracker = CatchTracker(caps, zone_depth(ph))
    x, z, pitch = 0.4, 0.5, 1.8  # inside the mentor's workspace
    (q,), (reachable,) = hand_ik(np.array([[x, z, pitch]]))
    assert reachable
    depth = tracker.depth
    target = -2.0 * math.pi
    # a still stick exactly where the catch pose of the fist at q would hold it
    stick = (x + depth * math.cos(pitch), z - depth * math.sin(pitch), pitch + target, 0, 0, 0)
    np.testing.assert_allclose(tracker.command(q, stick, target), 0.0, atol=1e-9)
    # a fist lower than that pose is driven up, within the caps, J1 and J5 never commanded
    q_low = q + np.array([0.0, 0.05, 0.05, 0.0, 0.0, 0.0])
    cmd = tracker.command(q_low, stick, target)
    assert cmd[0] == cmd[4] == 0.0
    assert np.all(np.abs(cmd) <= caps + 1e-12)
    z_next = hand_fk(q_low + cmd * 1e-3)[1]
    assert z_next > hand_fk(q_low)[1]


def test_the_view_gives_back_the_true_stick_state_through_a_perfect_camera():
    camera = {"rate": 1000.0, "delay_frames": 0.0, "noise_px": 0.0, "quantise": False}
    env = NunchakuFlipCameraEnv(camera=camera)
    obs, _ = env.reset(seed=3)
    ph = env.physics
    names = list(env.observation_names)
    view = [names.index(f"stick1_{k}") for k in ("x", "z", "angle", "vx", "vz", "rate")]
    cmd = np.zeros(7)
    cmd[6] = 1.0
    errors = []
    for k in range(400):  # the arm swings the held stick
        cmd[1:4] = 0.8 * math.sin(8.0 * k * 1e-3) * np.array([1.0, -1.0, 1.5])
        obs, *_ = env.step(cmd)
        if k >= 100:
            got = stick_state_from_view(obs[view], ph._hand_state())
            errors.append(np.abs(got - stick_state_of(ph)))
    err = np.max(errors, axis=0)
    assert np.all(err[:2] < 3e-3) and err[2] < 0.02  # m, rad
    assert np.all(err[3:5] < 0.1) and err[5] < 1.0  # m/s, rad/s


def test_feedback_demonstration_tracks_the_stick_and_records_the_camera_view():
    demo = mentor.demonstrate(2, "back_and_forth", budget=8, margin_check=False, catch="feedback")
    assert demo.metadata["catch"] == "feedback"
    assert demo.states.shape[1] == 29 + len(CAMERA_OBSERVATION_NAMES)
    trigger, close = demo.metadata["trigger_step"], demo.metadata["close_step"]
    assert close is not None and close > demo.metadata["release_step"] > trigger
    # the catch phase (t4) is the tracking, from a flip of 240 deg on to the catch
    t4 = np.flatnonzero(demo.transition == mentor.T4)
    assert t4[0] == close and np.all(demo.controls[t4, 6] == mentor.READY)
    names = [*mentor.OBSERVATION_NAMES, *CAMERA_OBSERVATION_NAMES]
    angle = demo.states[:, names.index("stick1_angle")]
    assert angle[close] == pytest.approx(-START_FLIP, abs=0.3)  # the camera saw the flip
    assert demo.states[close, names.index("cam_ready")] == 1.0
    assert demo.success, demo.metadata
    # a mistimed attempt is performed again: the same start and throw, the release moved,
    # and a catch by feedback on the changed flight
    late = mentor.mistimed(demo, 30)
    assert late.metadata["attempt_of"] == demo.seed and late.metadata["release_shift_ms"] == 30
    assert late.metadata["release_step"] == demo.metadata["release_step"] + 30
    n = demo.metadata["trigger_step"]
    np.testing.assert_array_equal(late.states[:n], demo.states[:n])
    assert late.extras["plan_params"][n, 0] == pytest.approx(
        demo.extras["plan_params"][n, 0] + 0.03
    )
    r = demo.metadata["release_step"] + 1
    assert late.states[r, 18] > demo.states[r, 18]  # still closed where the demo's hand opened


def test_feedback_options_are_checked():
    with pytest.raises(ValueError, match="catch"):
        mentor.demonstrate(0, "fast", catch="grab")
    with pytest.raises(ValueError, match="camera"):
        mentor.demonstrate(0, "fast", env_kwargs={"camera": {"rate": 30.0}})
    with pytest.raises(ValueError, match="catch"):
        mentor.record_demos(2, 0, catch="hold", progress=False)
