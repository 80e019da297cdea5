"""The camera's late, sparse frames through the predictive filter: a control-rate estimate.

:class:`SegmentTracker` puts :class:`~compskill.filtering.DualRateKalmanFilter` (Section III-C,
Eq. (11)-(13)) behind a :class:`~compskill.sensing.SegmentCamera`: every frame that arrives is
back-projected onto a known plane (the motion's plane, e.g. a nunchaku's swing plane), and each
end point's three world coordinates are filtered as channels of one filter on the Taylor model
of order ``r``, at the control period ``T``. The frame measures the world ``delay`` before it
arrives; the filter fuses it ``L = floor(delay / T)`` steps behind the present with the rest of
the delay as the measurement's offset, and predicts ``L`` steps ahead, so the estimate is of
the present (the filter's module docstring).

Between frames the robot has nothing new, and the filter only predicts. To keep a control tick
cheap, the tracker computes at each frame the estimates of the next ticks at once
(:meth:`~compskill.filtering.DualRateKalmanFilter.present_table`): a tick then costs the
camera's check (under a microsecond) and a table look-up.

A point the camera lost in a frame (hidden, or out of the image) is not measured: its channels
only predict and their variance grows (the frame's other points are fused as usual). Until the
filter has ``r + 1`` frames in which every point was seen it has no estimate: positions and
velocities are NaN and :attr:`SegmentTracker.ready` is False.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from compskill._validation import as_float_array, check_int, check_real
from compskill.filtering import DualRateKalmanFilter, TaylorModel
from compskill.sensing.stream import SegmentCamera

__all__ = ["HeldFrames", "SegmentTracker"]

#: Variance of the rounding to whole pixels (uniform on a pixel), px^2.
_QUANT_VAR = 1.0 / 12.0


class _PlaneView:
    """What both estimators need of the camera and the plane: the checked plane, the
    measurement noise there, and the back-projection of a frame's pixels onto it
    (:meth:`PinholeCamera.unproject_to_plane` with its constants computed once: it runs at
    every frame; NaN pixels give NaN points)."""

    def __init__(
        self, camera: Any, plane_point: Any, plane_normal: Any, meas_std: float | None
    ) -> None:
        if not isinstance(camera, SegmentCamera):
            raise TypeError(f"camera: expected a SegmentCamera, got {type(camera).__name__}")
        point = as_float_array(plane_point, "plane_point", shape=(3,))
        normal = as_float_array(plane_normal, "plane_normal", shape=(3,))
        if not np.linalg.norm(normal) > 0:
            raise ValueError("plane_normal: must be non-zero, got [0, 0, 0]")
        normal = normal / np.linalg.norm(normal)
        cam = camera.camera
        depth = float((point - cam.position) @ cam.direction)
        if not depth > 0:
            raise ValueError(
                f"plane_point: the plane point {point.tolist()} is not in front of the camera"
            )
        if meas_std is None:
            px = math.sqrt(camera.noise_px**2 + (_QUANT_VAR if camera.quantise else 0.0))
            meas_std = max(px, 0.1) * cam.metres_per_pixel(depth)
        self.point, self.normal = point, normal
        self.meas_std = check_real(meas_std, "meas_std", low=0.0, low_open=True)
        self.shape = (len(camera.segments), 2, 3)
        self._c, self._f = cam._c, cam._f
        self._Rt = cam.rotation.T.copy()
        self._num = float((point - cam.position) @ normal)
        self._Rtn = cam.rotation.T @ normal
        self._pos = cam.position

    def __call__(self, pixels: np.ndarray) -> np.ndarray:
        d = np.empty((*pixels.shape[:-1], 3))
        d[..., :2] = (pixels - self._c) / self._f
        d[..., 2] = 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            s = self._num / (d @ self._Rtn)
        s[~(s > 0)] = np.nan  # parallel to the plane, or behind the camera
        return self._pos + (s[..., None] * d) @ self._Rt


class SegmentTracker:
    """Estimates of a camera's segment end points at the control rate (module docstring).

    Parameters
    ----------
    camera : SegmentCamera
        The camera; the tracker resets it and calls its :meth:`~SegmentCamera.tick`.
    plane_point, plane_normal : array-like of shape (3,)
        The plane the tracked points move in (m); pixels are back-projected onto it.
    period : float, default 0.001
        The control period ``T`` (s): :meth:`tick` is called once per period. At most one
        frame may arrive per period: ``camera.rate <= 1 / period``.
    order : int, default 2
        Taylor order ``r`` of the filter (a previous study of the project measured 2 better
        than 3 for the nunchaku at every camera rate).
    meas_std : float, optional
        Standard deviation of a measured coordinate (m). Default: the camera's pixel noise and
        quantisation at the plane's depth, ``sqrt(noise_px^2 + 1/12) * metres_per_pixel``.
    q : float, optional
        Initial intensity of the filter's unknown input (its ``(r + 1)``-th derivative, per
        period; :class:`~compskill.filtering.DualRateKalmanFilter`). Default: the filter's
        scale-free ``q_unit``, which suits fast motion (a flipping stick's ends accelerate by
        hundreds of m/s^2 within 0.1 s). At ``r = 2`` the input is a white jerk, so a motion
        whose acceleration changes by about ``da`` m/s^2 within ``tau`` s wants
        ``q ~ da^2 / (tau T)``; too large a ``q`` follows the pixel noise, and the adaptation
        takes many frames to correct it.
    adaptive : bool, default True
        Adapt the filter's process noise on line (innovation matching).

    Attributes
    ----------
    filter : DualRateKalmanFilter
        The filter: ``3 x 2 x n_segments`` channels (x, y, z of each end of each segment).
    frames_used : int
        Frames fused since :meth:`reset`.
    last_capture_time : float
        Capture time (s) of the last frame fused; NaN before the first.

    Raises
    ------
    TypeError, ValueError
        If an argument is of the wrong type or range, naming it.
    """

    def __init__(
        self,
        camera: SegmentCamera,
        *,
        plane_point: Any,
        plane_normal: Any,
        period: float = 0.001,
        order: int = 2,
        meas_std: float | None = None,
        q: float | None = None,
        adaptive: bool = True,
    ) -> None:
        self._project = _PlaneView(camera, plane_point, plane_normal, meas_std)
        self.camera = camera
        self.plane_point, self.plane_normal = self._project.point, self._project.normal
        self.meas_std = self._project.meas_std
        self.period = check_real(period, "period", low=1e-6, high=1.0)
        if camera.rate * self.period > 1.0 + 1e-9:
            raise ValueError(
                f"camera.rate: at most one frame a control period, i.e. <= {1 / self.period:g} "
                f"Hz at period {self.period:g} s, got {camera.rate:g} Hz"
            )
        self.order = check_int(order, "order", low=0, high=4)
        n_points = 2 * len(camera.segments)
        self._shape = self._project.shape
        self._L = math.floor(camera.delay / self.period + 1e-9)
        interval = max(1, round(1.0 / (camera.rate * self.period)))
        model = TaylorModel(self.order, self.period, self._L, interval)
        self.filter = DualRateKalmanFilter(
            model, self.meas_std**2, n_channels=3 * n_points, q=q, adaptive=adaptive
        )
        # Estimates for the ticks up to the next frame (and two more); should it not come
        # (a lost frame), the filter is advanced and the table rebuilt.
        self._n_ahead = interval + 2
        # A frame's update and the table, compiled: NumPy took 1.3 ms a frame for the
        # nunchaku's 12 channels on the development machine (5 us a small-array call), as
        # much as 80 us a tick at 60 Hz; loaded here, not at the first frame.
        from compskill.filtering import _compiled

        self._compiled = _compiled
        self._warm_up()
        self._ready = False
        self._reset_state()

    def _warm_up(self) -> None:
        """Load the compiled code (Numba's cache) with a throw-away initialised filter."""
        kf = DualRateKalmanFilter(self.filter.model, 1.0, n_channels=1)
        for _ in range(self.order + 1):
            kf.advance(1, [0.0])
        X = np.empty((1, 1, self.order + 1))
        self._compiled.fuse_frame(kf, 1, np.zeros(1), 0.0, np.ones(1, dtype=bool))
        self._compiled.present_rows(kf, X, X.copy())

    def _reset_state(self) -> None:
        self.filter.reset()
        self.frames_used = 0
        self.last_capture_time = math.nan
        self._tick = 0  # ticks since reset (the first tick() is tick 1, at t0 + T)
        self._filter_tick = 0  # the tick the filter's state belongs to
        nan = np.full((self._n_ahead, *self._shape, self.order + 1), np.nan)
        self._X, self._V = nan, nan.copy()
        self._row = 0
        self.version = 0

    @property
    def ready(self) -> bool:
        """Whether the filter has an estimate (``r + 1`` frames with every point seen)."""
        return self.filter.initialized

    def reset(self, data: mujoco.MjData, rng: np.random.Generator | int | None = None) -> None:
        """Start an episode at ``data.time``: reset the camera (phase, noise) and the filter.

        Raises
        ------
        ValueError
            As :meth:`SegmentCamera.reset` (e.g. a camera that sees none of the points).
        """
        self.camera.reset(data, rng)
        self._t0 = float(data.time)
        self._reset_state()
        self._ready = True

    def tick(self, data: mujoco.MjData) -> int:
        """One control period: pass the camera the state, fuse the frames that arrived.

        Call once per period after the physics step (``data.time`` advanced by ``period``).

        Returns
        -------
        int
            The number of frames fused in this tick (usually 0).

        Raises
        ------
        RuntimeError
            If called before :meth:`reset`.
        ValueError
            As :meth:`SegmentCamera.tick`.
        """
        if not self._ready:
            raise RuntimeError("SegmentTracker.tick: call reset(data) first")
        self._tick += 1
        frames = self.camera.tick(data)
        if not frames:
            self._row += 1
            if self._row >= self._n_ahead:  # a long stretch without frames: predict ahead
                self._rebuild(self._tick)
            return 0
        # At most one frame arrives a period (rate <= 1 / period, constant delay); should
        # rounding ever hand out two at once, the newer one is used.
        self._fuse(frames[-1])
        self._rebuild(self._tick)
        return 1

    def _fuse(self, frame: Any) -> None:
        world = self._project(frame.pixels)
        seen = np.repeat(frame.seen.reshape(-1), 3) & np.isfinite(world.reshape(-1))
        # The filter's state refers to L steps before its tick; the frame measured
        # ``offset`` before that (>= 0, as the frame arrived at least ``delay`` after it).
        lagged = self._t0 + (self._tick - self._L) * self.period
        offset = max(0.0, lagged - frame.capture_time)
        # >= 1: the filter's state is at most at the previous tick (see _rebuild).
        steps = self._tick - self._filter_tick
        kf = self.filter
        if kf.initialized:  # the same as kf.advance, compiled
            z = np.where(seen, world.reshape(-1), 0.0)
            self._compiled.fuse_frame(kf, steps, z, offset, seen)
        else:
            kf.advance(steps, world.reshape(-1), offset, mask=seen)
        self._filter_tick = self._tick
        self.frames_used += 1
        self.last_capture_time = frame.capture_time

    def _rebuild(self, tick: int) -> None:
        if tick > self._filter_tick:
            self.filter.advance(tick - self._filter_tick)
            self._filter_tick = tick
        if self.filter.initialized:
            kf = self.filter
            X = np.empty((self._n_ahead, kf.n_channels, self.order + 1))
            V = np.empty_like(X)
            self._compiled.present_rows(kf, X, V)  # kf.present_table, compiled
            shape = (self._n_ahead, *self._shape, self.order + 1)
            self._X, self._V = X.reshape(shape), V.reshape(shape)
            self.version += 1
        self._row = 0

    # ------------------------------------------------------------------ the estimate now
    @property
    def table(self) -> tuple[np.ndarray, np.ndarray]:
        """The estimates of the ticks from the last frame on: ``(X, V)`` of shape
        (n_rows, n_segments, 2, 3, r + 1), the states (position, velocity, ...) of each end
        point's coordinates and their variances; row :attr:`row` is now. A new table (a new
        :attr:`version`) comes with each frame. For a loop that derives its own state from
        the estimate once a frame, not once a tick."""
        return self._X, self._V

    @property
    def row(self) -> int:
        """The row of :attr:`table` that is the present tick."""
        return self._row

    @property
    def positions(self) -> np.ndarray:
        """Estimated end points now, shape (n_segments, 2, 3) (m); NaN until :attr:`ready`."""
        return self._X[self._row, ..., 0]

    @property
    def velocities(self) -> np.ndarray:
        """Their velocities now, shape (n_segments, 2, 3) (m/s); NaN until :attr:`ready`."""
        return self._X[self._row, ..., 1]

    @property
    def position_variances(self) -> np.ndarray:
        """The variances of :attr:`positions`, shape (n_segments, 2, 3) (m^2); they grow while
        a point is lost or no frame arrives; NaN until :attr:`ready`."""
        return self._V[self._row, ..., 0]

    @property
    def velocity_variances(self) -> np.ndarray:
        """The variances of :attr:`velocities`, shape (n_segments, 2, 3) ((m/s)^2)."""
        return self._V[self._row, ..., 1]


class HeldFrames:
    """The raw frames held: the baseline of :class:`SegmentTracker`, with its interface.

    Each end point is where the newest frame that saw it put it (back-projected onto the
    plane), held until a frame sees it again; its velocity is the difference of its last two
    sightings over their capture times. No model, no prediction: the frame's delay and the
    time since it are not compensated. The variances are the measurement's, ``meas_std^2``.

    Parameters
    ----------
    camera : SegmentCamera
    plane_point, plane_normal : array-like of shape (3,)
        As in :class:`SegmentTracker`.
    meas_std : float, optional
        As in :class:`SegmentTracker` (only reported, as the variances).
    """

    def __init__(
        self,
        camera: SegmentCamera,
        *,
        plane_point: Any,
        plane_normal: Any,
        meas_std: float | None = None,
    ) -> None:
        self._project = _PlaneView(camera, plane_point, plane_normal, meas_std)
        self.camera = camera
        self.plane_point, self.plane_normal = self._project.point, self._project.normal
        self.meas_std = self._project.meas_std
        self._shape = self._project.shape
        self._ready = False

    def reset(self, data: mujoco.MjData, rng: np.random.Generator | int | None = None) -> None:
        """Start an episode (as :meth:`SegmentTracker.reset`)."""
        self.camera.reset(data, rng)
        n = self._shape
        self._pos = np.full(n, np.nan)
        self._vel = np.full(n, np.nan)
        self._seen_at = np.full(n[:2], np.nan)
        self._var = np.full(n, np.nan)
        self.frames_used = 0
        self.last_capture_time = math.nan
        self.version = 0
        self.row = 0
        self._ready = True

    @property
    def ready(self) -> bool:
        """Whether every end point has been seen in two frames (a velocity for each)."""
        return self._ready and bool(np.isfinite(self._vel).all())

    def tick(self, data: mujoco.MjData) -> int:
        """One control period: hold the newest frame (as :meth:`SegmentTracker.tick`)."""
        if not self._ready:
            raise RuntimeError("HeldFrames.tick: call reset(data) first")
        frames = self.camera.tick(data)
        if not frames:
            return 0
        frame = frames[-1]
        world = self._project(frame.pixels)
        seen = frame.seen & np.isfinite(world).all(axis=-1)
        t = frame.capture_time
        with np.errstate(invalid="ignore"):
            dt = t - self._seen_at
            step = (world - self._pos) / dt[..., None]
        again = seen & np.isfinite(self._seen_at)
        self._vel[again] = step[again]
        self._pos[seen] = world[seen]
        self._seen_at[seen] = t
        self._var[seen] = self.meas_std**2
        self.frames_used += 1
        self.last_capture_time = t
        self.version += 1
        return 1

    @property
    def table(self) -> tuple[np.ndarray, np.ndarray]:
        """As :attr:`SegmentTracker.table`: one row, the held positions and velocities."""
        X = np.stack([self._pos, self._vel], axis=-1)[None]
        return X, np.stack([self._var, np.full_like(self._var, np.nan)], axis=-1)[None]

    @property
    def positions(self) -> np.ndarray:
        """The held end points, shape (n_segments, 2, 3) (m); NaN until seen."""
        return self._pos

    @property
    def velocities(self) -> np.ndarray:
        """Their last frame-to-frame velocities (m/s); NaN until seen twice."""
        return self._vel

    @property
    def position_variances(self) -> np.ndarray:
        """``meas_std^2`` for each point seen, NaN before."""
        return self._var
