"""A camera that delivers frames of tracked segments late and at its own rate (Section III-C).

The paper names what limits a commodity camera: its sampling rate, an image-processing delay of
up to a whole sampling period, and low accuracy. :class:`SegmentCamera` models each of them on a
MuJoCo simulation:

* **Frame times.** At :meth:`SegmentCamera.reset` a phase ``phi ~ U[0, 1/rate)`` is drawn from
  the seed; frame ``k`` is due at ``t0 + phi + k / rate`` (``t0`` the simulation time at reset)
  and is captured at the first :meth:`~SegmentCamera.tick` at or after that time, from the state
  the simulation holds then (its ``capture_time``). At most one frame is captured per tick;
  frames whose time passes between two ticks are folded into one (ticks at 1 kHz and a camera at
  up to 1000 Hz lose none).
* **Delay.** A frame arrives ``delay = delay_frames / rate`` seconds after its capture, at the
  first tick at or after ``capture_time + delay``; only then does ``tick`` return it and does it
  become :attr:`~SegmentCamera.latest`. Between arrivals the robot has nothing new.
* **Detection.** Each segment's two end points are projected by the :class:`PinholeCamera`,
  with Gaussian pixel noise ``noise_px`` (per coordinate) and rounded to whole pixels
  (``quantise``). A point is lost (pixels NaN, ``seen`` False) when it is out of the image or
  behind the camera, or when the ray ``mj_ray`` casts from the camera towards it hits another
  geom first: the geoms of the point's own body and the segment's ``ignore`` geoms do not hide
  it, nor do geoms MuJoCo's ray skips (fully transparent ones, groups outside
  ``occluder_groups``).

Ground truth never enters a frame beyond its noisy, quantised pixels: the state is read only at a
capture, copied into the camera's own ``MjData`` (``qpos``, mocap poses) whose kinematics it
computes, so the caller's ``data`` is never written and its derived quantities (which lag
``qpos`` by one step after ``mj_step``) are not used.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from compskill._validation import as_generator, check_int, check_real
from compskill.sensing.camera import PinholeCamera
from compskill.sensing.segments import Segment, resolve_segments

__all__ = ["Frame", "SegmentCamera"]

#: Slack (s) when comparing the simulation clock with frame and arrival times.
TIME_EPS = 1e-9
#: A ray hit this close to the target (as a fraction of the camera-point distance) does not hide.
_HIT_TOL = 1e-6
_EMPTY: tuple[Frame, ...] = ()


@dataclass(frozen=True, eq=False)
class Frame:
    """One camera frame as the robot receives it.

    Attributes
    ----------
    index : int
        The frame number ``k`` since reset (due at ``t0 + phase + k / rate``).
    capture_time : float
        Simulation time (s) of the state the pixels show.
    arrival_time : float
        ``capture_time + delay`` (s): when the frame reaches the robot (it is handed out at the
        first tick at or after this time).
    pixels : numpy.ndarray of shape (n_segments, 2, 2)
        Reported ``(u, v)`` of each segment's end 0 and end 1, in pixels; NaN where lost.
        Read-only.
    seen : numpy.ndarray of bool, shape (n_segments, 2)
        Which end points were detected. Read-only.
    """

    index: int
    capture_time: float
    arrival_time: float
    pixels: np.ndarray
    seen: np.ndarray


def _check_data(data: Any, model: mujoco.MjModel) -> None:
    if not isinstance(data, mujoco.MjData):
        raise TypeError(f"data: expected a mujoco.MjData, got {type(data).__name__}")
    m = data.model
    got = (m.nq, m.nmocap, m.ngeom, m.nsite)
    want = (model.nq, model.nmocap, model.ngeom, model.nsite)
    if got != want:
        raise ValueError(
            "data: expected an MjData of the camera's model (nq, nmocap, ngeom, nsite) = "
            f"{want}, got {got}"
        )


def _check_groups(groups: Any) -> np.ndarray | None:
    if groups is None:
        return None
    if isinstance(groups, str) or not isinstance(groups, Sequence):
        raise TypeError(f"occluder_groups: expected a sequence of geom groups, got {groups!r}")
    mask = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
    for g in groups:
        mask[check_int(g, "occluder_groups", low=0, high=mujoco.mjNGROUP - 1)] = 1
    return mask


class SegmentCamera:
    """A fixed camera that detects segments in a MuJoCo simulation, at its rate and late.

    Told the simulation's state at every control tick (:meth:`tick`), it captures a frame when
    one is due and hands each frame out when it arrives (module docstring).

    Parameters
    ----------
    model : mujoco.MjModel
        The simulated model; the segments' geoms and sites are looked up in it.
    camera : PinholeCamera
        The camera's pose and intrinsics.
    segments : sequence of Segment
        What it tracks, in the order of the frames' first axis.
    rate : float, default 60
        Frame rate in Hz, in [1, 1000]; the project studies 30-240 Hz.
    delay_frames : float, default 1
        Processing delay in frames (a fraction allowed), >= 0; ``delay = delay_frames / rate``.
    noise_px : float, default 1.5
        Standard deviation of the Gaussian pixel noise per image coordinate (px), >= 0.
    quantise : bool, default True
        Report whole pixels.
    occluder_groups : sequence of int, optional
        Geom groups (0-5) that can hide a point; default all.

    Attributes
    ----------
    phase_ : float
        The phase drawn at :meth:`reset` (s), in [0, 1 / rate).
    latest : Frame or None
        The last frame to arrive (None before the first).

    Raises
    ------
    TypeError, ValueError
        If an argument is of the wrong type or range, or a segment names a geom or site the
        model lacks (the message names the field).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera: PinholeCamera,
        segments: Sequence[Segment],
        *,
        rate: float = 60.0,
        delay_frames: float = 1.0,
        noise_px: float = 1.5,
        quantise: bool = True,
        occluder_groups: Sequence[int] | None = None,
    ) -> None:
        if not isinstance(model, mujoco.MjModel):
            raise TypeError(f"model: expected a mujoco.MjModel, got {type(model).__name__}")
        if not isinstance(camera, PinholeCamera):
            raise TypeError(f"camera: expected a PinholeCamera, got {type(camera).__name__}")
        self.rate = check_real(rate, "rate", low=1.0, high=1000.0)
        self.delay_frames = check_real(
            delay_frames, "delay_frames", low=0.0, high=math.inf, high_open=True
        )
        self.noise_px = check_real(noise_px, "noise_px", low=0.0, high=math.inf, high_open=True)
        if not isinstance(quantise, bool | np.bool_):
            raise TypeError(f"quantise: expected a bool, got {quantise!r}")
        self.quantise = bool(quantise)
        self._groups = _check_groups(occluder_groups)
        self.model = model
        self.camera = camera
        self.segments = tuple(segments) if isinstance(segments, Sequence) else segments
        self._res = resolve_segments(model, self.segments)
        self._scratch = mujoco.MjData(model)
        self._gid = np.zeros(1, dtype=np.int32)
        self._max_casts = [2 * len(ig) + 2 for ig in self._res.ignore]
        self.phase_: float = math.nan
        self.latest: Frame | None = None
        self._ready = False
        self._data: mujoco.MjData | None = None
        self._last_t = math.inf  # the fast path of tick() fails until reset
        self._horizon = -math.inf

    @property
    def delay(self) -> float:
        """The processing delay in seconds, ``delay_frames / rate``."""
        return self.delay_frames / self.rate

    @property
    def segment_names(self) -> tuple[str, ...]:
        """The segments' names, in the frames' order."""
        return tuple(s.name for s in self.segments)

    @property
    def next_capture_time(self) -> float:
        """When the next frame is due (s); NaN before :meth:`reset`."""
        return self._due(self._k) if self._ready else math.nan

    def _due(self, k: int) -> float:
        return self._t0 + self.phase_ + k / self.rate

    def true_points(self, data: mujoco.MjData) -> np.ndarray:
        """The tracked end points of ``data``'s state, the ground truth (never in a frame).

        Parameters
        ----------
        data : mujoco.MjData
            A state of the camera's model (``qpos`` and mocap poses are read).

        Returns
        -------
        numpy.ndarray of shape (n_segments, 2, 3)
            World coordinates (m) of each segment's end 0 and end 1.

        Raises
        ------
        TypeError, ValueError
            If ``data`` is not an ``MjData`` of the camera's model.
        """
        _check_data(data, self.model)
        return np.array(self._points(data)).reshape(-1, 2, 3)

    def _points(self, data: mujoco.MjData) -> list[tuple[float, float, float]]:
        sc = self._scratch
        sc.qpos[:] = data.qpos
        if self.model.nmocap:
            sc.mocap_pos[:] = data.mocap_pos
            sc.mocap_quat[:] = data.mocap_quat
        mujoco.mj_kinematics(self.model, sc)
        return self._res.points(sc)

    def reset(self, data: mujoco.MjData, rng: np.random.Generator | int | None = None) -> None:
        """Start a new episode at ``data.time``: draw the phase, empty the queue, check the view.

        Parameters
        ----------
        data : mujoco.MjData
            The simulation's state at the start of the episode.
        rng : numpy.random.Generator, int or None
            Source of the phase and of the pixel noise of the episode.

        Raises
        ------
        ValueError
            If the camera sees none of the tracked points (all out of the image or behind it),
            naming them; if ``data`` is not of the camera's model or its time is not finite.
        """
        _check_data(data, self.model)
        t0 = float(data.time)
        if not math.isfinite(t0):
            raise ValueError(f"data.time: expected a finite time, got {t0}")
        self._rng = as_generator(rng)
        self.phase_ = float(self._rng.uniform(0.0, 1.0 / self.rate))
        _, in_view = self.camera._project(np.array(self._points(data)))
        if not in_view.any():
            names = ", ".join(f"{s.name}[{e}]" for s in self.segments for e in (0, 1))
            raise ValueError(
                f"camera: sees none of the tracked points at reset ({names}): each is outside "
                f"the {self.camera.width}x{self.camera.height} image or behind the camera; "
                f"point it at them ({self.camera!r})"
            )
        self._data = data
        self._t0 = t0
        self._k = 0
        self._queue: deque[Frame] = deque()
        self.latest = None
        self._last_t = t0
        self._horizon = self._due(0) - TIME_EPS
        self._ready = True

    def tick(self, data: mujoco.MjData) -> tuple[Frame, ...]:
        """Advance the camera to ``data.time``: capture a due frame, hand out arrived ones.

        Call once per control tick, after the physics step, with the simulation's ``data``;
        ``data.time`` must not decrease (call :meth:`reset` when the simulation restarts).
        Most ticks capture nothing and return at once.

        Parameters
        ----------
        data : mujoco.MjData
            The simulation's current state (read only when a frame is captured).

        Returns
        -------
        tuple of Frame
            The frames that arrived since the previous tick, oldest first (usually empty).

        Raises
        ------
        RuntimeError
            If called before :meth:`reset`.
        ValueError
            If ``data.time`` went back or is not finite, or ``data`` is not of the camera's
            model.
        """
        t = data.time
        if self._last_t <= t < self._horizon:  # the fast path: nothing due, nothing arriving
            self._last_t = t
            return _EMPTY
        return self._advance(data, t)

    def _advance(self, data: mujoco.MjData, t: float) -> tuple[Frame, ...]:
        if not self._ready:
            raise RuntimeError("SegmentCamera: call reset(data, rng) before tick(data)")
        if data is not self._data:  # checked once per MjData object
            _check_data(data, self.model)
            self._data = data
        if not math.isfinite(t):
            raise ValueError(f"data.time: expected a finite time, got {t}")
        if t < self._last_t:
            raise ValueError(
                f"data.time: went back from {self._last_t!r} to {t!r}; call reset(data, rng) "
                "when the simulation restarts"
            )
        self._last_t = t
        if t >= self._due(self._k) - TIME_EPS:
            k = self._k
            while t >= self._due(k + 1) - TIME_EPS:  # frames due between two ticks: fold them
                k += 1
            self._queue.append(self._capture(data, k, t))
            self._k = k + 1
        arrived = []
        while self._queue and self._queue[0].arrival_time <= t + TIME_EPS:
            arrived.append(self._queue.popleft())
        if arrived:
            self.latest = arrived[-1]
        nxt = self._due(self._k)
        if self._queue:
            nxt = min(nxt, self._queue[0].arrival_time)
        self._horizon = nxt - TIME_EPS
        return tuple(arrived)

    def _capture(self, data: mujoco.MjData, k: int, t: float) -> Frame:
        """Take frame ``k`` of ``data``'s state at time ``t``.

        A frame holds a few points, so they go one by one in plain floats
        (:meth:`PinholeCamera._pixel`, ``_measure_one``): a tenth of the cost of the vectorised
        :meth:`PinholeCamera.detect`, which a test checks it agrees with.
        """
        cam = self.camera
        points = self._points(data)
        noise = None
        if self.noise_px > 0:  # drawn for every point, so the draws do not depend on what is seen
            noise = self._rng.normal(0.0, self.noise_px, size=2 * len(points)).tolist()
        pixels, seen = [], []
        for n, (x, y, z) in enumerate(points):
            u, v, ok = cam._pixel(x, y, z)
            if ok:
                ok = self._unoccluded(x, y, z, n)
            if ok:
                if noise is not None:
                    u, v = u + noise[2 * n], v + noise[2 * n + 1]
                u, v = cam._measure_one(u, v, self.quantise)
            else:
                u = v = math.nan
            pixels += (u, v)
            seen.append(ok)
        px = np.array(pixels).reshape(-1, 2, 2)
        mask = np.array(seen).reshape(-1, 2)
        px.flags.writeable = False
        mask.flags.writeable = False
        return Frame(k, float(t), float(t) + self.delay, px, mask)

    def _unoccluded(self, x: float, y: float, z: float, n: int) -> bool:
        """Cast from the camera towards point ``n`` at ``(x, y, z)``: False if a geom hides it."""
        cam = self.camera.position
        cx, cy, cz = self.camera._pos
        vec = np.array((x - cx, y - cy, z - cz))  # mj_ray's distance: the fraction of the way
        i, j = divmod(n, 2)
        body = self._res.body[i][j]
        ignore = self._res.ignore[i]
        start, f = cam, 0.0
        for _ in range(self._max_casts[i]):
            hit = mujoco.mj_ray(
                self.model, self._scratch, start, vec, self._groups, 1, body, self._gid
            )
            if hit < 0 or f + hit >= 1.0 - _HIT_TOL:
                return True
            if int(self._gid[0]) not in ignore:
                return False
            f += hit + _HIT_TOL  # through an ignored geom: cast again from just past the hit
            start = cam + f * vec
        return True
