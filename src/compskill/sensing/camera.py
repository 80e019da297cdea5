"""A fixed pinhole camera: projection, back-projection onto a plane, pixel noise and quantisation.

Notation (the computer-vision convention): the camera frame has its origin at the optical centre
``c`` (``position``), ``x`` to the right of the image, ``y`` down the image and ``z`` forward
along the optical axis. ``rotation`` is the camera-to-world rotation ``R`` (its columns are those
three axes in world coordinates), so a world point ``p`` has camera coordinates
``p_c = R^T (p - c)`` and, when ``p_c[2] > 0``, pixel coordinates

    u = fx * p_c[0] / p_c[2] + cx,        v = fy * p_c[1] / p_c[2] + cy.

Pixel ``(i, j)`` is the square ``[i - 0.5, i + 0.5) x [j - 0.5, j + 0.5)``: its centre has whole
coordinates, the image spans ``u in [-0.5, width - 0.5)``, ``v in [-0.5, height - 0.5)``, and
the default principal point is its centre, ``((width - 1) / 2, (height - 1) / 2)``.

The defaults are the commodity camera of the project's camera study (paper Section III-C
names the properties; ``docs/sensing.md``): 640 x 480 pixels, 60 deg horizontal field of view,
square pixels, hence ``fx = fy = 320 / tan(30 deg) = 554.3`` px, 2.7 mm per pixel at 1.49 m.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from compskill._validation import as_float_array, as_generator, check_int, check_real

__all__ = ["PinholeCamera"]

_OPEN = {"low_open": True, "high_open": True}
#: Points closer to the camera plane than this (m) are not in view (and have no pixel).
MIN_DEPTH = 1e-9


def _look_at_rotation(position: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    forward = target - position
    norm = np.linalg.norm(forward)
    if norm < 1e-12:
        raise ValueError(f"target: must differ from position, got {target.tolist()} for both")
    z = forward / norm
    x = np.cross(z, up)
    nx = np.linalg.norm(x)
    if nx < 1e-9 * max(np.linalg.norm(up), 1e-300):
        raise ValueError(
            f"up: must not be parallel to the viewing direction {z.tolist()}, got {up.tolist()}"
        )
    x /= nx
    y = np.cross(z, x)  # image down: -up projected on the image plane
    return np.column_stack([x, y, z])


class PinholeCamera:
    """A fixed pinhole camera with its pose and intrinsics.

    Parameters
    ----------
    position : array-like of shape (3,)
        The optical centre in world coordinates (m).
    rotation : array-like of shape (3, 3)
        Camera-to-world rotation; its columns are the camera's right, down and forward axes in
        world coordinates. Must be orthonormal with determinant +1 (to 1e-6).
    width, height : int, default 640, 480
        Image size in pixels.
    fov_deg : float, optional
        Horizontal field of view in degrees, in (0, 180); gives ``fx = (width / 2) /
        tan(fov_deg / 2)``. Default 60 when ``fx`` is not given; give one or the other.
    fx, fy : float, optional
        Focal lengths in pixels, > 0; ``fy`` defaults to ``fx`` (square pixels).
    cx, cy : float, optional
        Principal point in pixels; default the image centre ``(width - 1) / 2``,
        ``(height - 1) / 2``.

    Raises
    ------
    TypeError, ValueError
        If an argument is of the wrong type, shape or range (the message names it).

    See Also
    --------
    PinholeCamera.look_at : the pose from a target point and an up direction.
    """

    def __init__(
        self,
        position: Any,
        rotation: Any,
        *,
        width: int = 640,
        height: int = 480,
        fov_deg: float | None = None,
        fx: float | None = None,
        fy: float | None = None,
        cx: float | None = None,
        cy: float | None = None,
    ) -> None:
        self.position = as_float_array(position, "position", shape=(3,), copy=True)
        R = as_float_array(rotation, "rotation", shape=(3, 3), copy=True)
        err = float(np.max(np.abs(R.T @ R - np.eye(3))))
        if err > 1e-6 or np.linalg.det(R) < 0:
            raise ValueError(
                "rotation: expected a rotation matrix (orthonormal, determinant +1), got "
                f"max |R^T R - I| = {err:.3g} and determinant {np.linalg.det(R):.3g}"
            )
        self.rotation = R
        self.width = check_int(width, "width", low=1)
        self.height = check_int(height, "height", low=1)
        if fx is None:
            fov = 60.0 if fov_deg is None else fov_deg
            fov = check_real(fov, "fov_deg", low=0.0, high=180.0, **_OPEN)
            fx = 0.5 * self.width / math.tan(math.radians(fov) / 2)
        elif fov_deg is not None:
            raise ValueError(f"fov_deg: give fov_deg or fx, not both, got {fov_deg!r} and {fx!r}")
        self.fx = check_real(fx, "fx", low=0.0, high=math.inf, **_OPEN)
        self.fy = check_real(self.fx if fy is None else fy, "fy", low=0.0, high=math.inf, **_OPEN)
        cx = (self.width - 1) / 2 if cx is None else cx
        cy = (self.height - 1) / 2 if cy is None else cy
        self.cx = check_real(cx, "cx", low=-math.inf, high=math.inf, **_OPEN)
        self.cy = check_real(cy, "cy", low=-math.inf, high=math.inf, **_OPEN)
        self._f = np.array([self.fx, self.fy])
        self._c = np.array([self.cx, self.cy])
        self._size = np.array([float(self.width), float(self.height)])
        self._pos = tuple(self.position.tolist())
        self._axes = tuple(tuple(row) for row in self.rotation.T.tolist())  # x, y, z in world

    @classmethod
    def look_at(
        cls, position: Any, target: Any, up: Any = (0.0, 0.0, 1.0), **intrinsics: Any
    ) -> PinholeCamera:
        """A camera at ``position`` whose optical axis passes through ``target``.

        Parameters
        ----------
        position, target : array-like of shape (3,)
            The optical centre and a point on the optical axis (m), distinct.
        up : array-like of shape (3,), default (0, 0, 1)
            A world direction that appears upward in the image; not parallel to the axis.
        **intrinsics
            ``width``, ``height``, ``fov_deg``, ``fx``, ``fy``, ``cx``, ``cy`` as in the class.

        Returns
        -------
        PinholeCamera

        Raises
        ------
        ValueError
            If ``target`` equals ``position`` or ``up`` is parallel to the optical axis.
        """
        position = as_float_array(position, "position", shape=(3,))
        target = as_float_array(target, "target", shape=(3,))
        up = as_float_array(up, "up", shape=(3,))
        return cls(position, _look_at_rotation(position, target, up), **intrinsics)

    @property
    def direction(self) -> np.ndarray:
        """The optical axis (unit vector, world coordinates), shape (3,)."""
        return self.rotation[:, 2].copy()

    def metres_per_pixel(self, depth: float) -> float:
        """Width in metres of one pixel at ``depth`` metres along the axis: ``depth / fx``."""
        depth = check_real(depth, "depth", low=0.0, high=math.inf, **_OPEN)
        return depth / self.fx

    def __repr__(self) -> str:
        return (
            f"PinholeCamera(position={self.position.tolist()}, direction="
            f"{np.round(self.direction, 6).tolist()}, width={self.width}, height={self.height}, "
            f"fx={self.fx:.6g}, fy={self.fy:.6g}, cx={self.cx:.6g}, cy={self.cy:.6g})"
        )

    # -- the unchecked kernels: arrays (project, detect, SegmentCamera.reset), and one point in
    # -- plain floats (SegmentCamera's captures; a test checks the two agree) -------------------

    def _project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pc = (points - self.position) @ self.rotation  # (..., 3): R^T (p - c)
        z = pc[..., 2:]
        front = z[..., 0] > MIN_DEPTH
        pixels = pc[..., :2] / np.maximum(z, MIN_DEPTH) * self._f + self._c
        in_view = front & ((pixels >= -0.5) & (pixels < self._size - 0.5)).all(axis=-1)
        pixels[~front] = np.nan
        return pixels, in_view

    def _measure(self, pixels: np.ndarray, noise: np.ndarray | None, quantise: bool) -> np.ndarray:
        """Noise, rounding and clipping into the image of finite ``pixels`` (a new array)."""
        out = pixels if noise is None else pixels + noise
        if quantise:
            return np.minimum(np.maximum(np.rint(out), 0.0), self._size - 1.0)
        return np.minimum(np.maximum(out, -0.5), self._size - 0.5)

    def _pixel(self, x: float, y: float, z: float) -> tuple[float, float, bool]:
        """:meth:`_project` of one point in plain floats (a capture's few points): u, v, in view."""
        px, py, pz = self._pos
        dx, dy, dz = x - px, y - py, z - pz
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = self._axes
        depth = cx * dx + cy * dy + cz * dz
        if not depth > MIN_DEPTH:
            return math.nan, math.nan, False
        u = self.fx * (ax * dx + ay * dy + az * dz) / depth + self.cx
        v = self.fy * (bx * dx + by * dy + bz * dz) / depth + self.cy
        return u, v, -0.5 <= u < self.width - 0.5 and -0.5 <= v < self.height - 0.5

    def _measure_one(self, u: float, v: float, quantise: bool) -> tuple[float, float]:
        """:meth:`_measure` of one noisy pixel in plain floats."""
        if quantise:  # round() rounds half to even, as numpy.rint
            return (
                float(min(max(round(u), 0), self.width - 1)),
                float(min(max(round(v), 0), self.height - 1)),
            )
        return (
            min(max(u, -0.5), self.width - 0.5),
            min(max(v, -0.5), self.height - 0.5),
        )

    # -- the public, validated API -----------------------------------------------------------

    def project(self, points_world: Any) -> tuple[np.ndarray, np.ndarray]:
        """Project world points to pixel coordinates (noiseless, not quantised).

        Parameters
        ----------
        points_world : array-like of shape (..., 3)
            Points in world coordinates (m).

        Returns
        -------
        pixels : numpy.ndarray of shape (..., 2)
            ``(u, v)`` in pixels by the pinhole equation of the module docstring; NaN for points
            on or behind the camera plane (depth <= 1e-9 m). Points in front but outside the
            image keep their (out-of-range) coordinates.
        in_view : numpy.ndarray of bool, shape (...)
            In front of the camera and inside the image (``-0.5 <= u < width - 0.5``, likewise
            ``v``). Occlusion is not tested here (see ``SegmentCamera``).

        Raises
        ------
        ValueError
            If ``points_world`` is not of shape (..., 3) or holds NaN or infinite values.
        """
        points = as_float_array(points_world, "points_world")
        if points.ndim == 0 or points.shape[-1] != 3:
            raise ValueError(f"points_world: expected shape (..., 3), got shape {points.shape}")
        return self._project(points)

    def detect(
        self,
        points_world: Any,
        *,
        noise_px: float = 0.0,
        quantise: bool = True,
        rng: np.random.Generator | int | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The pixels a detector reports for world points: noise, quantisation, lost if unseen.

        ``pixels = clip(round(project(p) + e))`` with ``e ~ N(0, noise_px^2 I_2)`` per point,
        rounded to the nearest pixel centre when ``quantise`` and clipped to the image (the
        detector reports positions inside it); NaN where the point is not in view. The noise is
        drawn for every point, seen or not, so the stream of draws does not depend on what is
        seen.

        Parameters
        ----------
        points_world : array-like of shape (..., 3)
            Points in world coordinates (m).
        noise_px : float, default 0
            Standard deviation of the Gaussian pixel noise per coordinate, >= 0.
        quantise : bool, default True
            Round to whole pixels.
        rng : numpy.random.Generator, int or None
            Source of the noise (used only when ``noise_px > 0``).

        Returns
        -------
        pixels : numpy.ndarray of shape (..., 2)
            Reported ``(u, v)``; NaN where lost.
        seen : numpy.ndarray of bool, shape (...)
            The points in view (here: ``in_view`` of :meth:`project`).

        Raises
        ------
        TypeError, ValueError
            If an argument is of the wrong type, shape or range.
        """
        pixels, in_view = self.project(points_world)
        noise_px = check_real(noise_px, "noise_px", low=0.0, high=math.inf, high_open=True)
        if not isinstance(quantise, bool | np.bool_):
            raise TypeError(f"quantise: expected a bool, got {quantise!r}")
        noise = None
        if noise_px > 0:
            noise = as_generator(rng).normal(0.0, noise_px, size=pixels.shape)
        out = self._measure(np.nan_to_num(pixels), noise, bool(quantise))
        out[~in_view] = np.nan
        return out, in_view

    def unproject_to_plane(self, pixels: Any, plane_point: Any, plane_normal: Any) -> np.ndarray:
        """Back-project pixels onto a known plane (e.g. the swing plane): the inverse of projection.

        The ray through pixel ``(u, v)`` is ``c + s d`` with ``d = R ((u - cx) / fx,
        (v - cy) / fy, 1)``; it meets the plane ``n . (p - p0) = 0`` at
        ``s = n . (p0 - c) / n . d``.

        Parameters
        ----------
        pixels : array-like of shape (..., 2)
            ``(u, v)`` in pixels; NaN rows (lost detections) are allowed and give NaN.
        plane_point : array-like of shape (3,)
            A point ``p0`` of the plane (m).
        plane_normal : array-like of shape (3,)
            The plane's normal ``n`` (any non-zero length).

        Returns
        -------
        numpy.ndarray of shape (..., 3)
            The world points (m); NaN where the pixel is NaN, or its ray is parallel to the plane
            or meets it behind the camera.

        Raises
        ------
        ValueError
            If a shape is wrong, ``plane_normal`` is zero, or an entry of ``pixels`` is infinite.
        """
        px = as_float_array(pixels, "pixels", finite=False)
        if px.ndim == 0 or px.shape[-1] != 2:
            raise ValueError(f"pixels: expected shape (..., 2), got shape {px.shape}")
        if np.any(np.isinf(px)):
            raise ValueError("pixels: expected finite values or NaN, got an infinite entry")
        p0 = as_float_array(plane_point, "plane_point", shape=(3,))
        n = as_float_array(plane_normal, "plane_normal", shape=(3,))
        norm = np.linalg.norm(n)
        if norm == 0:
            raise ValueError("plane_normal: must be non-zero, got [0, 0, 0]")
        n = n / norm
        ones = np.ones((*px.shape[:-1], 1))
        d = np.concatenate([(px - self._c) / self._f, ones], axis=-1) @ self.rotation.T
        denom = d @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(np.abs(denom) > 1e-12, ((p0 - self.position) @ n) / denom, np.nan)
        s = np.where(s > 0, s, np.nan)
        return self.position + s[..., None] * d
