"""SegmentTracker: camera frames through the dual-rate filter to a 1 kHz estimate."""

import math

import mujoco
import numpy as np
import pytest

from compskill.sensing import Segment, SegmentCamera, SegmentTracker


def _tracker(model, camera, **kw):
    cam_kw = {k: kw.pop(k) for k in ("rate", "delay_frames", "noise_px") if k in kw}
    eyes = SegmentCamera(model, camera, [Segment("stick", geom="stick")], **cam_kw)
    kw = {"plane_point": [0, 0, 0], "plane_normal": [0, 1, 0], **kw}
    return SegmentTracker(eyes, **kw)


def _swing(data, t):
    """The stick moving in its plane: x, z sinusoids, a steady turn."""
    data.qpos[:] = [0.1 * math.sin(2.0 * t), 0.05 * math.cos(3.0 * t), 2.0 * t]
    data.qvel[:] = [0.2 * math.cos(2.0 * t), -0.15 * math.sin(3.0 * t), 2.0]


def _run(model, data, tracker, seconds, seed=0, each=None):
    _swing(data, 0.0)
    mujoco.mj_kinematics(model, data)
    tracker.reset(data, rng=seed)
    for k in range(1, round(seconds / 0.001) + 1):
        data.time = k * 0.001
        _swing(data, data.time)
        mujoco.mj_kinematics(model, data)
        tracker.tick(data)
        if each is not None:
            each(k)


def test_the_estimate_follows_the_moving_points_at_the_control_rate(model, data, camera):
    # Its acceleration changes by about 1 m/s^2 in 0.5 s: q = da^2 / (tau T) (the docstring).
    tr = _tracker(model, camera, rate=60.0, noise_px=0.5, q=1.0**2 / (0.5 * 1e-3))
    errs, verrs = [], []

    def check(k):
        if k > 300:
            true = tr.camera.true_points(data)
            errs.append(np.abs(tr.positions - true).max())
            # end-point velocity of the turning stick: analytic from the motion
            h = 1e-6
            saved = data.qpos.copy()
            _swing(data, data.time + h)
            mujoco.mj_kinematics(model, data)
            ahead = tr.camera.true_points(data)
            data.qpos[:] = saved
            mujoco.mj_kinematics(model, data)
            verrs.append(np.abs(tr.velocities - (ahead - true) / h).max())

    _run(model, data, tr, 1.5, each=check)
    assert tr.ready and tr.frames_used > 80
    assert np.median(errs) < 0.005  # 5 mm (1.6 mm per frame), the frames 17 ms late at 60 Hz
    # m/s, on end points moving at 0.3-0.6 m/s; two frames' difference would give 0.14
    assert np.median(verrs) < 0.08


def test_nothing_is_known_before_the_first_frames(model, data, camera):
    tr = _tracker(model, camera)
    _run(model, data, tr, 0.02)
    assert not tr.ready
    assert np.isnan(tr.positions).all() and np.isnan(tr.position_variances).all()


def test_the_observation_changes_only_when_a_frame_arrives(model, data, camera):
    """Ground truth never leaks: moving the stick between frames changes nothing observed."""
    tr = _tracker(model, camera, rate=30.0)
    _run(model, data, tr, 0.5)
    assert tr.ready
    # Tick until a frame has just been fused, then perturb the world between frames.
    seen_before = tr.frames_used
    while tr.frames_used == seen_before:
        data.time += 0.001
        _swing(data, data.time)
        mujoco.mj_kinematics(model, data)
        tr.tick(data)
    rows = []
    twin = []
    for j in range(10):  # fewer ticks than a frame interval (33 ms)
        data.time += 0.001
        _swing(data, data.time)
        data.qpos[:] += [0.3, -0.2, 1.0] if j % 2 else [0.0, 0.0, 0.0]  # a jolt of the truth
        mujoco.mj_kinematics(model, data)
        n = tr.tick(data)
        rows.append(n)
        twin.append(tr.positions.copy())
    assert sum(rows) == 0
    # Between frames the estimate is the filter's prediction: smooth in time, no jolt.
    second = np.diff(np.stack(twin), n=2, axis=0)
    assert np.abs(second).max() < 1e-4


def test_a_lost_point_widens_its_variance_and_does_not_stop_the_loop(model, data, camera):
    tr = _tracker(model, camera, rate=60.0)
    _run(model, data, tr, 0.4)
    var0 = tr.position_variances[0, 0].copy()
    # Hide end 0 behind the box (on the line from it to the camera) for 0.2 s.
    hidden = []

    def hide(k):
        end0 = tr.camera.true_points(data)[0, 0]
        data.mocap_pos[0] = end0 + 0.3 * (tr.camera.camera.position - end0)
        mujoco.mj_kinematics(model, data)
        hidden.append(tr.position_variances[0, 0, 0])

    t_start = data.time
    for k in range(1, 201):
        data.time = t_start + k * 0.001
        _swing(data, data.time)
        mujoco.mj_kinematics(model, data)
        hide(k)
        tr.tick(data)
    assert tr.camera.latest is not None and not tr.camera.latest.seen[0, 0]
    assert tr.camera.latest.seen[0, 1]
    assert np.isfinite(tr.positions).all()
    assert np.all(np.diff(hidden[20:]) > 0)  # the hidden end: its variance only grows
    assert tr.position_variances[0, 0, 0] > 2 * var0[0]
    assert tr.position_variances[0, 1, 0] < var0[0]  # the seen end: kept small


def test_same_seed_same_estimates(model, camera):
    out = []
    for _ in range(2):
        d = mujoco.MjData(model)
        tr = _tracker(model, camera)
        _run(model, d, tr, 0.3, seed=7)
        out.append(tr.positions.copy())
    np.testing.assert_array_equal(out[0], out[1])


def test_bad_settings_are_named(model, camera):
    with pytest.raises(TypeError, match="camera: expected a SegmentCamera"):
        SegmentTracker(camera, plane_point=[0, 0, 0], plane_normal=[0, 1, 0])
    with pytest.raises(ValueError, match="plane_normal: must be non-zero"):
        _tracker(model, camera, plane_normal=[0, 0, 0])
    with pytest.raises(ValueError, match=r"camera\.rate: at most one frame a control period"):
        _tracker(model, camera, rate=240.0, period=0.01)
    with pytest.raises(ValueError, match=r"plane_point: .* not in front of the camera"):
        _tracker(model, camera, plane_point=[0, 3, 0])
    with pytest.raises(ValueError, match="order"):
        _tracker(model, camera, order=9)
    tr = _tracker(model, camera)
    with pytest.raises(RuntimeError, match="call reset"):
        tr.tick(mujoco.MjData(model))


@pytest.mark.parametrize(("rate", "delay_frames"), [(60.0, 1.0), (120.0, 0.0), (240.0, 2.5)])
def test_a_noise_free_ramp_is_estimated_exactly_at_the_present_tick(
    model, data, camera, rate, delay_frames
):
    """Order 1 is exact for a constant velocity: any error is a misplaced time (a tick off
    would be 1 mm at 1 m/s)."""
    tr = _tracker(model, camera, rate=rate, delay_frames=delay_frames, noise_px=0.0, order=1)
    tr.camera.quantise = False
    data.qpos[:] = [-0.2, 0.0, 0.3]
    mujoco.mj_kinematics(model, data)
    tr.reset(data, rng=0)
    errs = []
    for k in range(1, 301):
        data.time = k * 0.001
        data.qpos[:] = [-0.2 + 1.0 * data.time, 0.5 * data.time, 0.3]  # 1 m/s, 0.5 m/s
        mujoco.mj_kinematics(model, data)
        tr.tick(data)
        if tr.ready:
            errs.append(np.abs(tr.positions - tr.camera.true_points(data)).max())
            np.testing.assert_allclose(tr.velocities[0, 0], [1.0, 0.0, 0.5], atol=1e-6)
    assert errs and max(errs) < 1e-6
