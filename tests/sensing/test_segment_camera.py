"""Tests of the camera stream: frame times, delay, ground truth kept out, occlusion, settings."""

import itertools
import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill.sensing import PinholeCamera, Segment, SegmentCamera

DT = 1e-3
STICK = [Segment("stick", geom="stick")]
END0, END1 = np.array([0.0, 0.0, 0.2]), np.array([0.0, 0.0, -0.2])  # the stick at rest


def _run(cam, data, t_end, on_tick=None):
    """Tick at 1 kHz from 0 to ``t_end``; return [(tick time, frames returned, latest frame)]."""
    out = []
    for i in range(round(t_end / DT) + 1):
        data.time = i * DT
        if on_tick is not None:
            on_tick(data)
        got = cam.tick(data)
        out.append((data.time, got, cam.latest))
    return out


def _frames(ticks):
    return [f for _, frames, _ in ticks for f in frames]


def _place(data, body, point):
    data.mocap_pos[{"box": 0, "link": 1}[body]] = point


def _between(camera, point, fraction=0.5):
    return camera.position + fraction * (np.asarray(point) - camera.position)


def _one_frame(model, data, camera, segments=STICK, **kwargs):
    """The first frame of a fresh camera on ``data``'s state (noise off unless asked)."""
    kwargs.setdefault("noise_px", 0.0)
    cam = SegmentCamera(model, camera, segments, rate=1000.0, delay_frames=0.0, **kwargs)
    data.time = 0.0
    cam.reset(data, rng=0)
    (frame,) = _frames(_run(cam, data, 0.001))
    return frame


@settings(max_examples=25)
@given(
    rate=st.floats(20.0, 500.0),
    delay_frames=st.floats(0.0, 3.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_frames_are_captured_at_the_phase_and_arrive_after_the_delay(
    model, camera, rate, delay_frames, seed
):
    data = mujoco.MjData(model)
    cam = SegmentCamera(model, camera, STICK, rate=rate, delay_frames=delay_frames)
    cam.reset(data, rng=seed)
    assert 0.0 <= cam.phase_ < 1.0 / rate
    ticks = _run(cam, data, 0.25)
    frames = _frames(ticks)
    assert [f.index for f in frames] == list(range(len(frames)))
    assert len(frames) >= math.floor((0.25 - 1e-3 - cam.phase_) * rate - delay_frames) - 1
    delay = delay_frames / rate
    for f in frames:
        due = cam.phase_ + f.index / rate
        assert due - 1e-9 <= f.capture_time < due + DT  # the first tick at or after its time
        assert f.arrival_time == pytest.approx(f.capture_time + delay, abs=1e-12)
    # Each frame is handed out at the first tick at or after its arrival, and only then.
    latest = None
    for t, got, now in ticks:
        for f in got:
            assert f.arrival_time - 1e-9 <= t < f.arrival_time + DT
        if got:
            latest = got[-1]
        assert now is latest  # between arrivals nothing changes
    assert sum(1 for _, got, _ in ticks if not got) == len(ticks) - len(frames)


def test_the_defaults_are_60_hz_one_frame_late(model, data, camera):
    cam = SegmentCamera(model, camera, STICK)
    assert (cam.rate, cam.delay_frames, cam.noise_px, cam.quantise) == (60.0, 1.0, 1.5, True)
    assert cam.delay == pytest.approx(1 / 60)
    assert math.isnan(cam.next_capture_time)
    cam.reset(data, rng=3)
    assert cam.next_capture_time == cam.phase_
    frames = _frames(_run(cam, data, 1.0))
    assert len(frames) in (58, 59)  # 60 captured in the first second, the last ones still late
    assert np.diff([f.capture_time for f in frames]) == pytest.approx(1 / 60, abs=DT)


def test_ground_truth_moved_between_frames_does_not_reach_the_observation(model, camera):
    """Moving the stick right after a capture changes nothing until a later capture arrives."""

    def observe(move_at):
        d = mujoco.MjData(model)
        cam = SegmentCamera(model, camera, STICK, rate=60.0, delay_frames=1.0, noise_px=1.5)
        cam.reset(d, rng=11)

        def maybe_move(d):
            if d.time >= move_at:
                d.qpos[:3] = [0.15, 0.05, 0.6]

        ticks = _run(cam, d, 0.2, on_tick=maybe_move)
        return cam.phase_, [(t, None if f is None else f.pixels) for t, _, f in ticks]

    phase, still = observe(math.inf)
    # Move the stick one tick after frame 3 is captured (frame 3 still on its way).
    capture3 = math.ceil((phase + 3 / 60) / DT - 1e-9) * DT
    arrival3 = math.ceil((capture3 + 1 / 60) / DT - 1e-9) * DT
    capture4 = math.ceil((phase + 4 / 60) / DT - 1e-9) * DT
    arrival4 = math.ceil((capture4 + 1 / 60) / DT - 1e-9) * DT
    assert capture3 + DT < arrival3 < arrival4
    phase_moved, moved = observe(capture3 + DT)
    assert phase_moved == phase
    for (t, a), (_, b) in zip(still, moved, strict=True):
        if t < arrival4 - 1e-9:  # up to frame 3, captured before the move: the old stick
            assert (a is None and b is None) or np.array_equal(a, b, equal_nan=True), t
        else:  # frame 4 was captured after the move: the observation changes only now
            assert not np.array_equal(a, b, equal_nan=True), t
    # Whatever the stick does, the observation changes only when a frame arrives.
    changes = [
        t
        for (t, a), (_, b) in itertools.pairwise(moved)
        if a is not None and not np.array_equal(a, b, equal_nan=True)
    ]
    assert len(changes) >= 8 and np.all(np.diff(changes) > 1 / 60 - 2 * DT)


def test_same_seed_same_frames_other_seed_other_frames(model, camera):
    def frames(seed):
        d = mujoco.MjData(model)
        cam = SegmentCamera(model, camera, STICK, rate=120.0)
        cam.reset(d, rng=seed)
        return _frames(_run(cam, d, 0.3))

    a, b, c = frames(5), frames(5), frames(6)
    assert [f.capture_time for f in a] == [f.capture_time for f in b]
    assert all(np.array_equal(f.pixels, g.pixels) for f, g in zip(a, b, strict=True))
    assert [f.capture_time for f in a] != [f.capture_time for f in c]
    assert not all(np.array_equal(f.pixels, g.pixels) for f, g in zip(a, c, strict=False))


def test_pixel_noise_over_many_frames_has_the_set_spread(model, data, camera):
    cam = SegmentCamera(model, camera, STICK, rate=1000.0, noise_px=1.5, quantise=False)
    cam.reset(data, rng=2)
    frames = _frames(_run(cam, data, 1.0))
    exact, _ = camera.project(cam.true_points(data))
    err = np.array([f.pixels for f in frames]) - exact
    assert err.shape[0] >= 990
    assert np.std(err) == pytest.approx(1.5, rel=0.05)
    assert np.all(np.abs(err.mean(axis=0)) < 0.2)
    # Quantised: whole pixels, within half a pixel of the truth when there is no noise.
    q = _one_frame(camera=camera, model=model, data=data, quantise=True)
    np.testing.assert_array_equal(q.pixels, np.round(q.pixels))
    assert np.max(np.abs(q.pixels - exact)) <= 0.5


@settings(max_examples=30)
@given(
    seed=st.integers(0, 2**32 - 1),
    qpos=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.4, 0.4), st.floats(-3.2, 3.2)),
    quantise=st.booleans(),
)
def test_a_capture_agrees_with_the_vectorised_detector(model, camera, seed, qpos, quantise):
    """The frame's pixels are ``PinholeCamera.detect`` of the true points, with the same draws."""
    data = mujoco.MjData(model)
    data.qpos[:3] = qpos
    cam = SegmentCamera(
        model, camera, STICK, rate=1000.0, delay_frames=0.0, noise_px=1.5, quantise=quantise
    )
    cam.reset(data, rng=np.random.default_rng(seed))
    frame = _frames(_run(cam, data, 0.001))[0]
    reference = np.random.default_rng(seed)
    reference.uniform(0.0, 1 / 1000)  # the phase
    pixels, seen = camera.detect(
        cam.true_points(data), noise_px=1.5, quantise=quantise, rng=reference
    )
    np.testing.assert_array_equal(frame.seen, seen)
    np.testing.assert_allclose(frame.pixels, pixels, rtol=0, atol=1e-9)


def test_frames_are_read_only(model, data, camera):
    frame = _one_frame(model, data, camera)
    with pytest.raises(ValueError, match="read-only"):
        frame.pixels[0, 0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        frame.seen[0, 0] = False


def test_a_box_between_camera_and_point_hides_it(model, data, camera):
    assert _one_frame(model, data, camera).seen.tolist() == [[True, True]]
    _place(data, "box", _between(camera, END0))
    frame = _one_frame(model, data, camera)
    assert frame.seen.tolist() == [[False, True]]
    assert np.all(np.isnan(frame.pixels[0, 0])) and np.all(np.isfinite(frame.pixels[0, 1]))
    # Beside the line of sight, or behind the point, the box hides nothing.
    _place(data, "box", _between(camera, END0) + np.array([0.2, 0.0, 0.0]))
    assert _one_frame(model, data, camera).seen.tolist() == [[True, True]]
    _place(data, "box", END0 - np.array([0.0, 0.2, 0.0]))
    assert _one_frame(model, data, camera).seen.tolist() == [[True, True]]


def test_the_points_own_geoms_do_not_hide_it(model, data, camera):
    """End 0 lies inside the stick's capsule and its knob: geoms of its own body."""
    for segs in (STICK, [Segment("stick", sites=("tip", "butt"))]):
        assert _one_frame(model, data, camera, segs).seen.tolist() == [[True, True]]
    # A geom of another body around the point does hide it.
    other = mujoco.MjModel.from_xml_string(
        """<mujoco><worldbody><site name="a" pos="0 0 0.2"/><site name="b" pos="0 0 -0.5"/>
        <body name="other"><geom type="capsule" fromto="0 0 0.25 0 0 0.15" size="0.03"/></body>
        </worldbody></mujoco>"""
    )
    frame = _one_frame(other, mujoco.MjData(other), camera, [Segment("s", sites=("a", "b"))])
    assert frame.seen.tolist() == [[False, True]]


def test_ignored_geoms_and_other_groups_do_not_hide(model, data, camera):
    _place(data, "link", _between(camera, END1, 0.9))
    assert _one_frame(model, data, camera).seen.tolist() == [[True, False]]
    ignoring = [Segment("stick", geom="stick", ignore=("link",))]
    assert _one_frame(model, data, camera, ignoring).seen.tolist() == [[True, True]]
    groups = dict(occluder_groups=(0, 1, 2))  # the link is in group 3
    assert _one_frame(model, data, camera, **groups).seen.tolist() == [[True, True]]
    # An ignored geom in front does not unmask a box behind it.
    _place(data, "box", _between(camera, END1, 0.5))
    assert _one_frame(model, data, camera, ignoring).seen.tolist() == [[True, False]]


def test_a_point_out_of_the_image_is_lost(model, data, camera):
    data.qpos[1] = 0.65  # end 0 at z = 0.85: above the top of the image (0.64 m at 1.5 m)
    frame = _one_frame(model, data, camera)
    assert frame.seen.tolist() == [[False, True]]
    assert np.all(np.isnan(frame.pixels[0, 0]))


def test_a_camera_that_sees_nothing_is_an_error_naming_the_points(model, data):
    away = PinholeCamera.look_at([0.0, 1.5, 0.0], [0.0, 3.0, 0.0])
    cam = SegmentCamera(model, away, [*STICK, Segment("other", sites=("tip", "butt"))])
    names = r"at reset \(stick\[0\], stick\[1\], other\[0\], other\[1\]\)"
    with pytest.raises(ValueError, match=r"camera: sees none of the tracked points " + names):
        cam.reset(data, rng=0)
    narrow = PinholeCamera.look_at([2.0, 1.5, 0.0], [2.0, 0.0, 0.0], fov_deg=10.0)
    with pytest.raises(ValueError, match="sees none of the tracked points"):
        SegmentCamera(model, narrow, STICK).reset(data, rng=0)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (dict(rate=0.0), ValueError, r"rate: must be in \[1, 1000\], got 0.0"),
        (dict(rate=-60), ValueError, r"rate: must be in \[1, 1000\], got -60"),
        (dict(rate=1001.0), ValueError, r"rate: must be in \[1, 1000\]"),
        (dict(rate="60"), TypeError, "rate: expected a real number"),
        (dict(delay_frames=-1.0), ValueError, r"delay_frames: must be in \[0, inf\), got -1.0"),
        (dict(delay_frames=math.inf), ValueError, "delay_frames: must be in"),
        (dict(noise_px=-0.5), ValueError, r"noise_px: must be in \[0, inf\)"),
        (dict(quantise=1), TypeError, "quantise: expected a bool"),
        (dict(occluder_groups=(0, 6)), ValueError, r"occluder_groups: must be in \[0, 5\]"),
        (dict(occluder_groups=3), TypeError, "occluder_groups: expected a sequence"),
    ],
)
def test_bad_camera_settings_are_clear_errors(model, camera, kwargs, error, match):
    with pytest.raises(error, match=match):
        SegmentCamera(model, camera, STICK, **kwargs)


def test_bad_calls_are_clear_errors(model, data, camera):
    with pytest.raises(TypeError, match=r"model: expected a mujoco\.MjModel"):
        SegmentCamera("model", camera, STICK)
    with pytest.raises(TypeError, match="camera: expected a PinholeCamera"):
        SegmentCamera(model, None, STICK)
    cam = SegmentCamera(model, camera, STICK)
    with pytest.raises(RuntimeError, match=r"call reset\(data, rng\) before tick"):
        cam.tick(data)
    other = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    with pytest.raises(ValueError, match="data: expected an MjData of the camera's model"):
        cam.reset(mujoco.MjData(other))
    with pytest.raises(TypeError, match=r"data: expected a mujoco\.MjData"):
        cam.true_points(None)
    cam.reset(data, rng=0)
    _run(cam, data, 0.05)
    data.time = 0.01
    with pytest.raises(ValueError, match=r"data.time: went back from 0.05 to 0.01; call reset"):
        cam.tick(data)
    cam.reset(data, rng=0)  # a reset starts the clock again at data.time
    assert cam.next_capture_time == pytest.approx(0.01 + cam.phase_)
    assert cam.tick(data) == ()


def test_frames_due_between_two_ticks_are_folded_into_one(model, data, camera):
    cam = SegmentCamera(model, camera, STICK, rate=240.0, delay_frames=0.0)
    cam.reset(data, rng=1)
    got = []
    for i in range(1, 11):  # ticks 10 ms apart: 2-3 frames due between two ticks
        data.time = i * 0.01
        got += cam.tick(data)
    assert len(got) == 10  # one frame per tick
    assert all(b.index - a.index in (2, 3) for a, b in itertools.pairwise(got))
