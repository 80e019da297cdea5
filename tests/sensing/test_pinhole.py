"""Tests of the pinhole camera: projection, back-projection, quantisation, noise, validation."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from compskill.sensing import PinholeCamera

#: Looking along +z of the world: camera axes = world axes (x right, y down, z forward).
AXIS_CAMERA = dict(position=[0.0, 0.0, 0.0], rotation=np.eye(3))


def test_projection_of_a_hand_computed_point():
    cam = PinholeCamera(**AXIS_CAMERA, fx=500.0, fy=400.0, cx=320.0, cy=240.0)
    px, in_view = cam.project([[0.2, -0.1, 2.0]])
    # u = 500 * 0.2 / 2 + 320, v = 400 * (-0.1) / 2 + 240
    np.testing.assert_allclose(px, [[370.0, 220.0]])
    assert in_view.tolist() == [True]


def test_look_at_with_the_default_intrinsics():
    """The project's camera: 60 deg horizontal view of 640 px, 1.5 m from the origin."""
    cam = PinholeCamera.look_at([0.0, 1.5, 0.0], [0.0, 0.0, 0.0])
    f = 320.0 / math.tan(math.radians(30.0))
    assert cam.fx == pytest.approx(f) and cam.fy == pytest.approx(f)
    assert (cam.cx, cam.cy) == (319.5, 239.5)
    np.testing.assert_allclose(cam.direction, [0.0, -1.0, 0.0], atol=1e-15)
    # Seen from +y looking at the origin with z up, world -x is to the right and z is up.
    px, _ = cam.project([[0.1, 0.0, 0.2]])
    np.testing.assert_allclose(px, [[319.5 - f * 0.1 / 1.5, 239.5 - f * 0.2 / 1.5]])
    # 2.7 mm per pixel on a plane 1.49 m away (the study's set-up).
    assert cam.metres_per_pixel(1.49) == pytest.approx(1.49 * math.tan(math.radians(30)) / 320)
    assert 2.68e-3 < cam.metres_per_pixel(1.49) < 2.70e-3


def test_in_view_is_the_image_and_the_front():
    cam = PinholeCamera(**AXIS_CAMERA, width=640, height=480, fx=100.0)  # cx 319.5, cy 239.5
    z = 1.0
    pts = np.array(
        [
            [(-0.5 - 319.5) / 100, 0.0, z],  # u = -0.5: the left edge, inside
            [(639.5 - 319.5) / 100, 0.0, z],  # u = 639.5: just past the right edge
            [0.0, (479.4 - 239.5) / 100, z],  # v = 479.4: inside
            [0.0, 0.0, -1.0],  # behind
            [0.0, 0.0, 0.0],  # at the centre
        ]
    )
    px, in_view = cam.project(pts)
    assert in_view.tolist() == [True, False, True, False, False]
    assert np.all(np.isnan(px[3:])) and np.all(np.isfinite(px[:3]))
    assert px.shape == (5, 2)
    # Any leading shape.
    px2, iv2 = cam.project(pts.reshape(5, 1, 3))
    assert px2.shape == (5, 1, 2) and iv2.shape == (5, 1)


def _cameras():
    vec = st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3)
    return st.tuples(vec, vec, st.floats(20.0, 120.0))


@given(cam=_cameras(), uv=st.tuples(st.floats(0, 639), st.floats(0, 479)), tilt=st.floats(-1, 1))
def test_unproject_then_project_is_the_identity(cam, uv, tilt):
    position, target, fov = (np.array(c) if i < 2 else c for i, c in enumerate(cam))
    assume(np.linalg.norm(target - position) > 0.1)
    assume(np.linalg.norm(np.cross(target - position, [0, 0, 1])) > 0.05)
    camera = PinholeCamera.look_at(position, target, fov_deg=fov)
    # A plane through the target facing the camera within about 45 deg.
    normal = camera.direction + tilt * camera.rotation[:, 0]
    point = camera.unproject_to_plane(np.array(uv), target, normal)
    assert point.shape == (3,)
    assert abs(np.dot(point - target, normal)) < 1e-9 * (1 + np.linalg.norm(point))
    back, in_view = camera.project(point)
    np.testing.assert_allclose(back, uv, atol=1e-6)
    assert bool(in_view)


@given(
    xy=st.lists(st.tuples(st.floats(-0.5, 0.5), st.floats(-0.4, 0.4)), min_size=1, max_size=8),
    depth=st.floats(0.5, 3.0),
)
def test_project_then_unproject_recovers_points_of_the_plane(xy, depth):
    camera = PinholeCamera.look_at([0.3, depth, 0.1], [0.3, 0.0, 0.1])
    pts = np.array([[0.3 + x, 0.0, 0.1 + z] for x, z in xy])  # on the plane y = 0
    px, in_view = camera.project(pts)
    assume(np.all(in_view))
    back = camera.unproject_to_plane(px, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(back, pts, atol=1e-9)


def test_unproject_gives_nan_for_lost_pixels_and_rays_that_miss():
    camera = PinholeCamera(**AXIS_CAMERA)
    px = np.array([[np.nan, np.nan], [319.5, 239.5], [319.5, 239.5]])
    out = camera.unproject_to_plane(px, [0.0, 0.0, 2.0], [0.0, 0.0, 1.0])
    assert np.all(np.isnan(out[0]))
    np.testing.assert_allclose(out[1], [0.0, 0.0, 2.0])
    behind = camera.unproject_to_plane(px[1], [0.0, 0.0, -2.0], [0.0, 0.0, 1.0])
    parallel = camera.unproject_to_plane(px[1], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0])
    assert np.all(np.isnan(behind)) and np.all(np.isnan(parallel))


def _grid_points(n=200, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-0.5, 0.5, n), rng.uniform(-0.4, 0.4, n), np.ones(n)])


def test_quantised_pixels_are_whole_and_within_half_a_pixel():
    camera = PinholeCamera(**AXIS_CAMERA)
    pts = _grid_points()
    exact, in_view = camera.project(pts)
    assert np.all(in_view)
    q, seen = camera.detect(pts, noise_px=0.0, quantise=True)
    assert np.all(seen)
    np.testing.assert_array_equal(q, np.round(q))
    assert np.max(np.abs(q - exact)) <= 0.5
    assert np.max(np.abs(q - exact)) > 0.3  # the grid is not on pixel centres: rounding happened
    raw, _ = camera.detect(pts, noise_px=0.0, quantise=False)
    np.testing.assert_array_equal(raw, exact)


def test_detected_pixels_stay_in_the_image_and_lost_ones_are_nan():
    camera = PinholeCamera(**AXIS_CAMERA, fx=100.0)
    edge = [[(-0.5 - 319.5) / 100, (-0.5 - 239.5) / 100, 1.0]]  # the image's top-left corner
    out, seen = camera.detect(np.repeat(edge, 50, axis=0), noise_px=3.0, rng=0)
    assert np.all(seen) and out.min() >= 0.0
    out, seen = camera.detect([[0.0, 0.0, -1.0]], noise_px=1.0, rng=0)
    assert not seen[0] and np.all(np.isnan(out))


def test_noise_is_seeded_and_has_the_set_spread():
    camera = PinholeCamera(**AXIS_CAMERA)
    pts = np.repeat(_grid_points(1), 20000, axis=0)
    exact, _ = camera.project(pts)
    a, _ = camera.detect(pts, noise_px=1.5, quantise=False, rng=7)
    b, _ = camera.detect(pts, noise_px=1.5, quantise=False, rng=7)
    c, _ = camera.detect(pts, noise_px=1.5, quantise=False, rng=8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    err = a - exact
    assert np.std(err) == pytest.approx(1.5, rel=0.03)
    assert abs(np.mean(err)) < 0.05
    # Rounding adds the variance of a uniform error on one pixel, 1/12.
    q, _ = camera.detect(pts, noise_px=1.5, quantise=True, rng=7)
    assert np.std(q - exact) == pytest.approx(math.sqrt(1.5**2 + 1 / 12), rel=0.03)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (dict(fov_deg=0.0), ValueError, r"fov_deg: must be in \(0, 180\), got 0.0"),
        (dict(fov_deg=180.0), ValueError, r"fov_deg: must be in \(0, 180\)"),
        (dict(fov_deg=-5), ValueError, "fov_deg"),
        (dict(width=0), ValueError, r"width: must be in \[1, inf\], got 0"),
        (dict(height=480.0), TypeError, "height: expected an integer"),
        (dict(fx=-1.0), ValueError, r"fx: must be in \(0, inf\)"),
        (dict(fx=500.0, fy=0.0), ValueError, "fy: must be in"),
        (dict(fx=500.0, fov_deg=60.0), ValueError, "fov_deg: give fov_deg or fx, not both"),
        (dict(cx=float("nan")), ValueError, "cx"),
        (dict(rotation=np.diag([1.0, 1.0, 2.0])), ValueError, "rotation: expected a rotation"),
        (dict(rotation=np.diag([1.0, 1.0, -1.0])), ValueError, "determinant"),
        (dict(rotation=np.eye(2)), ValueError, r"rotation: expected shape \(3, 3\)"),
        (dict(position=[0.0, 0.0]), ValueError, r"position: expected shape \(3\), got shape \(2,"),
    ],
)
def test_bad_camera_settings_are_clear_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        PinholeCamera(**{**AXIS_CAMERA, **kwargs})


def test_bad_arguments_of_the_methods_are_clear_errors():
    camera = PinholeCamera(**AXIS_CAMERA)
    with pytest.raises(ValueError, match="target: must differ from position"):
        PinholeCamera.look_at([1.0, 0.0, 0.0], [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="up: must not be parallel"):
        PinholeCamera.look_at([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"points_world: expected shape \(..., 3\)"):
        camera.project([[1.0, 2.0]])
    with pytest.raises(ValueError, match="points_world: expected finite"):
        camera.project([[np.nan, 0.0, 1.0]])
    with pytest.raises(ValueError, match=r"noise_px: must be in \[0, inf\)"):
        camera.detect([[0.0, 0.0, 1.0]], noise_px=-0.1)
    with pytest.raises(TypeError, match="quantise: expected a bool"):
        camera.detect([[0.0, 0.0, 1.0]], quantise="yes")
    with pytest.raises(ValueError, match="plane_normal: must be non-zero"):
        camera.unproject_to_plane([1.0, 2.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"pixels: expected shape \(..., 2\)"):
        camera.unproject_to_plane([1.0, 2.0, 3.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="pixels: expected finite values or NaN"):
        camera.unproject_to_plane([np.inf, 2.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match=r"depth: must be in \(0, inf\)"):
        camera.metres_per_pixel(0.0)


@given(
    cam=_cameras(),
    pts=st.lists(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3), min_size=1, max_size=6),
    noise=st.tuples(st.floats(-4, 4), st.floats(-4, 4)),
    quantise=st.booleans(),
)
def test_the_one_point_path_agrees_with_the_vectorised_one(cam, pts, noise, quantise):
    """A capture projects its few points one by one in plain floats: the same numbers."""
    position, target, fov = (np.array(c) if i < 2 else c for i, c in enumerate(cam))
    assume(np.linalg.norm(target - position) > 0.1)
    assume(np.linalg.norm(np.cross(target - position, [0, 0, 1])) > 0.05)
    camera = PinholeCamera.look_at(position, target, fov_deg=fov)
    pixels, in_view = camera.project(pts)
    measured = camera._measure(np.nan_to_num(pixels), np.array(noise), quantise)
    for p, px, ok, meas in zip(pts, pixels, in_view, measured, strict=True):
        u, v, ok1 = camera._pixel(*p)
        assert ok1 == ok
        np.testing.assert_allclose([u, v], px, rtol=1e-12, atol=1e-9)
        near_half = any(abs((c + n) % 1.0 - 0.5) < 1e-9 for c, n in zip((u, v), noise, strict=True))
        if ok and not (quantise and near_half):  # on a rounding boundary either side is right
            np.testing.assert_allclose(
                camera._measure_one(u + noise[0], v + noise[1], quantise), meas, atol=1e-9
            )
