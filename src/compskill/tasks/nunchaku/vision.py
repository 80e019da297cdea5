"""The robot's eyes on the nunchaku: a fixed camera, the predictive filter, the sticks' state.

``compskill/NunchakuFlip-v1`` adds to the paper's senses (touch, the wrist's load cell, the
arm's joints) a commodity camera that sees the two sticks (issue 16): a
:class:`~compskill.sensing.SegmentCamera` looking square at the swing plane detects each
stick's two end points, late and at its frame rate, with pixel noise and the points the
fingers or the other stick hide lost; a :class:`~compskill.sensing.SegmentTracker` turns the
frames into a 1 kHz estimate of every end point through the dual-rate filter of Section III-C
(Eq. (11)-(13)); :class:`StickVision` then gives each stick's pose and rates relative to the
fist, from the fist's pose by the arm's own kinematics (its joint encoders). No marker or
sensor is on the nunchaku, and the simulation's true stick state never enters the observation.

Observation names (after the 29 of ``-v0``), for ``s`` in 1 (the held stick) and 2:

``stick{s}_x, stick{s}_z``
    the stick's centre in the fist frame (m): ``R(-pitch) (c - fist)``, the fist's own axes;
``stick{s}_angle``
    its axis (end 0 to end 1, stick 1 towards the chain) relative to the fist's pitch (rad),
    continuous over the episode (the ``-v0`` info's ``flip`` is stick 1's change of it after
    the release);
``stick{s}_vx, stick{s}_vz, stick{s}_rate``
    their rates of change (m/s, rad/s), as seen from the turning fist;
``stick{s}_std``
    the estimate's uncertainty (m): the root mean of the filter's position variances of the
    stick's two end points (it grows while a point is hidden or no frame arrives);
``cam_age``
    time (s) since the capture of the newest frame used;
``cam_ready``
    1 once the filter has an estimate (``r + 1`` frames with every end point seen, 50 ms at
    60 Hz), else 0; before that the stick entries are 0 and the ``std`` entries 1 m.

With ``estimator="hold"`` the sticks' state is the newest frame itself (the end points held
until the next frame, velocities from the last two frames), not the filter's estimate: the
baseline that shows what the filter gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from compskill._validation import check_choice, check_int, check_real
from compskill.sensing import HeldFrames, PinholeCamera, Segment, SegmentCamera, SegmentTracker
from compskill.tasks.nunchaku._names import CAMERA_OBSERVATION_NAMES

__all__ = ["CAMERA_OBSERVATION_NAMES", "CameraSettings", "StickVision"]


#: ``stick{s}_std`` before the filter has an estimate (m).
UNKNOWN_STD = 1.0


@dataclass(frozen=True)
class CameraSettings:
    """The camera of ``compskill/NunchakuFlip-v1`` and what turns its frames into the state.

    Parameters
    ----------
    rate : float, default 60
        Frame rate (Hz), in [1, 1000]; the project studies 30-240 Hz.
    delay_frames : float, default 1
        Processing delay in frames (>= 0; a fraction allowed).
    noise_px : float, default 1.5
        Gaussian pixel noise per image coordinate (px, >= 0).
    quantise : bool, default True
        Report whole pixels.
    estimator : {"filter", "hold"}, default "filter"
        The dual-rate Kalman filter at 1 kHz, or the raw frames held (the baseline).
    order : int, default 2
        Taylor order of the filter, in [0, 4] (a previous study: 2 beat 3 at every rate).
    q : float, optional
        Initial input intensity of the filter (default its scale-free ``q_unit``, which suits
        the fast flip; see :class:`~compskill.sensing.SegmentTracker`).
    distance : float, default 1.9
        The camera's distance from the swing plane (m), looking square at it: 2.19 m x 1.65 m
        in view, 3.4 mm a pixel with the default intrinsics. (The sticks' ends span x -0.22 to
        0.70 m and z -0.35 to 1.22 m in a ``fast`` demonstration; from 1.49 m, a previous
        study's 2.7 mm a pixel, the image's 1.29 m lose the lower stick's end below it.)
    target : tuple of float, default (0.25, 0.45)
        The ``(x, z)`` in the swing plane at the image centre (m).
    fov_deg : float, default 60
        Horizontal field of view (degrees), in (0, 180).
    width, height : int, default 640, 480
        Image size (px).

    Raises
    ------
    TypeError, ValueError
        If a field is of the wrong type or range; the message names ``camera.<field>``.
    """

    rate: float = 60.0
    delay_frames: float = 1.0
    noise_px: float = 1.5
    quantise: bool = True
    estimator: str = "filter"
    order: int = 2
    q: float | None = None
    distance: float = 1.9
    target: tuple[float, float] = (0.25, 0.45)
    fov_deg: float = 60.0
    width: int = 640
    height: int = 480

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "rate", check_real(self.rate, "camera.rate", low=1.0, high=1000.0))
        set_(
            self,
            "delay_frames",
            check_real(self.delay_frames, "camera.delay_frames", low=0.0, high=100.0),
        )
        set_(self, "noise_px", check_real(self.noise_px, "camera.noise_px", low=0.0, high=1e3))
        if not isinstance(self.quantise, bool):
            raise TypeError(f"camera.quantise: expected a bool, got {self.quantise!r}")
        check_choice(self.estimator, "camera.estimator", ("filter", "hold"))
        set_(self, "order", check_int(self.order, "camera.order", low=0, high=4))
        if self.q is not None:
            set_(self, "q", check_real(self.q, "camera.q", low=0.0, low_open=True))
        set_(
            self,
            "distance",
            check_real(self.distance, "camera.distance", low=0.0, high=100.0, low_open=True),
        )
        target = tuple(self.target) if isinstance(self.target, list | tuple) else None
        if target is None or len(target) != 2:
            raise ValueError(f"camera.target: expected (x, z), got {self.target!r}")
        set_(self, "target", tuple(check_real(v, "camera.target") for v in target))
        set_(
            self,
            "fov_deg",
            check_real(
                self.fov_deg, "camera.fov_deg", low=0.0, high=180.0, low_open=True, high_open=True
            ),
        )
        set_(self, "width", check_int(self.width, "camera.width", low=16, high=8192))
        set_(self, "height", check_int(self.height, "camera.height", low=16, high=8192))


class StickVision:
    """The sticks' state relative to the fist, from the camera (module docstring).

    Parameters
    ----------
    model : mujoco.MjModel
        The nunchaku's model (its geoms ``stick1``, ``stick2`` and chain ``link<i>``).
    settings : CameraSettings
        The camera and the estimator.
    plane_y : float
        The swing plane ``y = plane_y`` (m).
    n_links : int
        Chain links (their thin geoms never hide a stick's end: a previous study of the
        project found that treating them as occluders loses the chain ends in most frames).
    period : float, default 0.001
        The control period (s).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        settings: CameraSettings,
        *,
        plane_y: float,
        n_links: int,
        period: float = 0.001,
    ) -> None:
        if not isinstance(settings, CameraSettings):
            raise TypeError(f"camera: expected CameraSettings, got {type(settings).__name__}")
        self.settings = settings
        x, z = settings.target
        cam = PinholeCamera.look_at(
            [x, plane_y + settings.distance, z],
            [x, plane_y, z],
            fov_deg=settings.fov_deg,
            width=settings.width,
            height=settings.height,
        )
        links = tuple(f"link{i}" for i in range(n_links))
        segments = [
            Segment("stick1", geom="stick1", ignore=links),
            Segment("stick2", geom="stick2", ignore=links),
        ]
        eyes = SegmentCamera(
            model,
            cam,
            segments,
            rate=settings.rate,
            delay_frames=settings.delay_frames,
            noise_px=settings.noise_px,
            quantise=settings.quantise,
        )
        plane = {"plane_point": [x, plane_y, z], "plane_normal": [0.0, 1.0, 0.0]}
        if settings.estimator == "filter":
            self.tracker: SegmentTracker | HeldFrames = SegmentTracker(
                eyes, period=period, order=settings.order, q=settings.q, **plane
            )
        else:
            self.tracker = HeldFrames(eyes, **plane)
        self._angles = [math.nan, math.nan]
        self._version = -1
        self._rows: list[list[float]] = []

    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> None:
        """Start an episode (the camera's phase and noise from ``rng``)."""
        self.tracker.reset(data, rng)
        self._t0 = float(data.time)
        self._angles = [math.nan, math.nan]
        self._version = -1

    def tick(self, data: mujoco.MjData) -> None:
        """One control period (after the physics step)."""
        self.tracker.tick(data)

    def _stick_table(self) -> list[list[float]]:
        """Each row of the tracker's table as the sticks' world state, for both sticks:
        ``cx, cz, vx, vz, angle, rate, std`` (computed once a frame, looked up each tick)."""
        X, V = self.tracker.table  # (rows, stick, end, xyz, state)
        P, Vel = X[..., 0], X[..., 1]
        a, b = P[:, :, 0], P[:, :, 1]
        va, vb = Vel[:, :, 0], Vel[:, :, 1]
        d, dv = b - a, vb - va
        c, vc = 0.5 * (a + b), 0.5 * (va + vb)
        angle = np.unwrap(np.arctan2(d[..., 0], d[..., 2]), axis=0)
        n2 = d[..., 0] ** 2 + d[..., 2] ** 2
        with np.errstate(invalid="ignore", divide="ignore"):
            rate = np.where(n2 > 0, (d[..., 2] * dv[..., 0] - d[..., 0] * dv[..., 2]) / n2, 0.0)
        var = V[..., 0]
        std = np.sqrt(0.25 * (var[..., 0, 0] + var[..., 0, 2] + var[..., 1, 0] + var[..., 1, 2]))
        rows = np.stack([c[..., 0], c[..., 2], vc[..., 0], vc[..., 2], angle, rate, std], axis=-1)
        return rows.reshape(rows.shape[0], -1).tolist()

    def observe(
        self, time: float, hand: tuple[float, float, float, float, float, float]
    ) -> np.ndarray:
        """The camera's part of the observation (:data:`CAMERA_OBSERVATION_NAMES`).

        Parameters
        ----------
        time : float
            The simulation time now (s).
        hand : tuple of 6 float
            ``(x, z, pitch, vx, vz, pitch_rate)`` of the fist from the arm's joint state.
        """
        return np.array(self.observed(time, hand))

    def observed(
        self, time: float, hand: tuple[float, float, float, float, float, float]
    ) -> list[float]:
        """:meth:`observe` as a list of floats (the environment writes it into its buffer)."""
        tr = self.tracker
        last = tr.last_capture_time
        age = time - (self._t0 if math.isnan(last) else last)
        if not tr.ready:
            unknown = [0.0] * 6 + [UNKNOWN_STD]
            return [*unknown, *unknown, age, 0.0]
        if tr.version != self._version:
            self._rows = self._stick_table()
            self._version = tr.version
        row = self._rows[tr.row]
        hx, hz, pitch, hvx, hvz, hw = hand
        cp, sp = math.cos(pitch), math.sin(pitch)
        out: list[float] = []
        for s in (0, 1):
            cx, cz, vx, vz, angle, rate, std = row[7 * s : 7 * s + 7]
            rx, rz = cx - hx, cz - hz
            wx, wz = vx - hvx, vz - hvz
            x_rel = rx * cp - rz * sp
            z_rel = rx * sp + rz * cp
            angle -= pitch
            prev = self._angles[s]
            if not math.isnan(prev):  # continuous: the branch nearest the last one
                angle += 2.0 * math.pi * round((prev - angle) / (2.0 * math.pi))
            self._angles[s] = angle
            out += (
                x_rel,
                z_rel,
                angle,
                wx * cp - wz * sp - hw * z_rel,  # seen from the turning fist
                wx * sp + wz * cp + hw * x_rel,
                rate - hw,
                std,
            )
        out += (age, 1.0)
        return out
