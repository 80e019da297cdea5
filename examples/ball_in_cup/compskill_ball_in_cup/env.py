"""``compskill/BallInCup-v0``: catch the ball in the cup, seeing it with a camera.

The world is DeepMind Control's ball-in-a-cup model (:mod:`compskill_ball_in_cup.model`). Each
episode starts with the ball hanging on its string and swinging a little (angle and rate drawn
from the seed); the robot moves the cup with the model's two motors and has to get the ball
into the cup and keep it there.

What the robot senses (the observation, in the order of :data:`OBSERVATION_NAMES`):

``cup_x, cup_z, cup_vx, cup_vz``
    the cup's joint positions (m, 0 at the spring's rest) and velocities (m/s): its own
    encoders, with a little Gaussian noise (``proprio_noise``);
``ball_x, ball_z``
    the ball's centre relative to the string's anchor on the cup (m), from the camera;
``ball_vx, ball_vz``
    the ball's velocity in the world (m/s), from the camera;
``ball_apex``
    the top of the ball's path were it flying free, over the anchor (m):
    ``ball_z + max(ball_vz, 0)^2 / 2g`` from the same estimate (a thrown ball that will not
    clear the rim, 0.116 m, tells itself by it before it gets there);
``ball_std``
    the uncertainty of that position (m): the root mean of the estimate's x and z variances
    (it grows while the ball is hidden or no frame arrives);
``cam_age``
    time (s) since the capture of the newest frame used.

The camera is compskill's commodity camera model (:class:`compskill.sensing.SegmentCamera`):
fixed, 1.6 m in front of the plane the ball moves in, 1280 x 960 px, 45 deg horizontal field
of view (1.0 mm a pixel at the plane); it sees the string as a segment from the cup's anchor to
the ball, at ``camera_rate`` (default 100 Hz) with a random phase, ``camera_delay_frames`` late
(default one frame), with ``camera_noise_px`` of Gaussian pixel noise (default 1.5 px) and
whole pixels; a point hidden by the cup is lost. :class:`compskill.sensing.SegmentTracker`
turns the frames into an estimate at the control rate with the dual-rate filter of the
paper's Section III-C (Eq. (11)-(13), Taylor order ``filter_order``, default 2);
``estimator="hold"`` holds the raw frames instead (the baseline). The simulation's true ball
state never enters the observation: it is in ``info`` (for the judge and the mentor only).

Before the first step the episode runs ``warmup`` seconds (default 0.15) with the motors off,
so that the filter has an estimate at ``t = 0`` (``r + 1`` complete frames).

``info``: ``time`` (s since the episode's start), ``in_cup`` (dm_control's ``catch``
criterion), ``ball_true`` and ``ball_vel_true`` (the true relative position and world
velocity), ``cup_true`` (the cup's true joint positions and velocities), ``string_slack`` (the
string shorter than its length), ``applied`` (the controls after the actuators' range),
``failure`` (None, or ``"unstable"`` if the simulation blew up).
The reward is dm_control's: 1 while the ball is in the cup, else 0. An episode is truncated
after ``max_episode_seconds``; it terminates only on a simulation failure.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from compskill.sensing import HeldFrames, PinholeCamera, Segment, SegmentCamera, SegmentTracker
from compskill_ball_in_cup.model import CupModel, load_model

__all__ = ["CONTROL_NAMES", "MAX_CTRL_LIMIT", "OBSERVATION_NAMES", "BallInCupEnv"]

OBSERVATION_NAMES: tuple[str, ...] = (
    "cup_x",
    "cup_z",
    "cup_vx",
    "cup_vz",
    "ball_x",
    "ball_z",
    "ball_vx",
    "ball_vz",
    "ball_apex",
    "ball_std",
    "cam_age",
)
CONTROL_NAMES: tuple[str, ...] = ("x", "z")

#: Gravity (m/s^2), the model's.
G = 9.81
#: The largest motor range (control units; gear 5, so 500 N) an environment accepts.
MAX_CTRL_LIMIT = 100.0

#: Default standard deviations of the cup's encoder readings (m, m, m/s, m/s).
DEFAULT_PROPRIO_NOISE: tuple[float, float, float, float] = (1e-4, 1e-4, 2e-3, 2e-3)


def _real(value: Any, name: str, low: float, high: float, *, low_open: bool = False) -> float:
    """``value`` as a float in ``[low, high]`` (``(low, high]`` with ``low_open``), or a
    TypeError / ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v > high or v < low or (low_open and v == low):
        bracket = "(" if low_open else "["
        raise ValueError(f"{name}: expected a number in {bracket}{low:g}, {high:g}], got {value!r}")
    return v


class BallInCupEnv(gym.Env):
    """Ball-in-a-cup on dm_control's model, the ball seen through a camera (module docstring).

    Parameters
    ----------
    control_rate : float, default 100
        Control ticks a second; the model's 2 ms step must divide the period (500, 250, 100,
        50 ... Hz). The camera's rate may not exceed it.
    max_episode_seconds : float, default 10
        Truncation time (s), in (0, 600].
    ctrl_limit : float, default 1
        The motors' control range ``[-ctrl_limit, ctrl_limit]`` (gear 5: 5 N at 1, the model's
        own range). A stronger body (a person's hand) has a larger one.
    camera_rate : float, default 100
        Frame rate (Hz), in [1, control_rate]. (At 60 Hz the mentor's own catch law, fed the
        estimate one frame late instead of the truth, catches 20 of 32 balls; at 100 Hz 28 of
        32, against 29 on the truth: ``docs/adding_a_skill.md``.)
    camera_delay_frames : float, default 1
        Processing delay in frames, >= 0.
    camera_noise_px : float, default 1.5
        Gaussian pixel noise (px), >= 0.
    camera_size : (int, int), default (1280, 960)
        The image's width and height (px, 16-8192 each); with the default 45 deg, 1.0 mm a
        pixel in the ball's plane.
    filter_order : int, default 2
        Taylor order of the dual-rate filter, in [0, 4].
    filter_q : float, optional
        The filter's initial input intensity (:class:`compskill.sensing.SegmentTracker`'s
        ``q``; default its scale-free one).
    filter_adaptive : bool, default True
        Adapt the filter's process noise on line.
    estimator : {"filter", "hold"}, default "filter"
        The filter's estimate, or the raw frames held.
    proprio_noise : sequence of 4 float, default :data:`DEFAULT_PROPRIO_NOISE`
        Standard deviations of the cup's readings (>= 0).
    start_angle, start_rate : float, default 0.35, 1.0
        The string's initial angle from hanging (rad) and its rate (rad/s) are drawn uniformly
        in ``[-start_angle, start_angle]`` and ``[-start_rate, start_rate]``.
    warmup : float, default 0.15
        Seconds simulated at reset before ``t = 0`` (motors off) so that the camera's estimate
        exists; in [0, 2].
    render_mode : {"rgb_array", None}
        ``"rgb_array"`` renders dm_control's ``cam0`` offscreen (``MUJOCO_GL=egl`` headless).

    Raises
    ------
    TypeError, ValueError
        If an argument is of the wrong type or out of range; the message names it.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 50}
    observation_names: ClassVar[tuple[str, ...]] = OBSERVATION_NAMES
    control_names: ClassVar[tuple[str, ...]] = CONTROL_NAMES

    def __init__(
        self,
        *,
        control_rate: float = 100.0,
        max_episode_seconds: float = 10.0,
        ctrl_limit: float = 1.0,
        camera_rate: float = 100.0,
        camera_delay_frames: float = 1.0,
        camera_noise_px: float = 1.5,
        camera_size: Sequence[int] = (1280, 960),
        filter_order: int = 2,
        filter_q: float | None = None,
        filter_adaptive: bool = True,
        estimator: str = "filter",
        proprio_noise: Sequence[float] = DEFAULT_PROPRIO_NOISE,
        start_angle: float = 0.35,
        start_rate: float = 1.0,
        warmup: float = 0.15,
        render_mode: str | None = None,
    ) -> None:
        self.model = load_model()
        self.cup = CupModel(self.model)
        step = float(self.model.opt.timestep)
        rate = _real(control_rate, "control_rate", 0.0, 1.0 / step, low_open=True)
        n_sub = round(1.0 / (rate * step))
        if abs(n_sub * step * rate - 1.0) > 1e-9:
            raise ValueError(
                f"control_rate: the model's {step * 1e3:g} ms step must divide the control "
                f"period, got {control_rate!r} Hz"
            )
        self.n_substeps = n_sub
        self.dt = n_sub * step
        self.max_episode_seconds = _real(
            max_episode_seconds, "max_episode_seconds", 0.0, 600.0, low_open=True
        )
        self.ctrl_limit = _real(ctrl_limit, "ctrl_limit", 0.0, MAX_CTRL_LIMIT, low_open=True)
        self.model.actuator_ctrlrange[:] = [-self.ctrl_limit, self.ctrl_limit]
        self.camera_rate = _real(camera_rate, "camera_rate", 1.0, 1.0 / self.dt)
        self.camera_delay_frames = _real(camera_delay_frames, "camera_delay_frames", 0.0, 100.0)
        self.camera_noise_px = _real(camera_noise_px, "camera_noise_px", 0.0, 1e3)
        size = tuple(camera_size) if isinstance(camera_size, Sequence) else ()
        if len(size) != 2 or not all(
            isinstance(n, int | np.integer) and not isinstance(n, bool) and 16 <= n <= 8192
            for n in size
        ):
            raise ValueError(
                f"camera_size: expected (width, height) in pixels, 16-8192 each, got "
                f"{camera_size!r}"
            )
        self.camera_size = (int(size[0]), int(size[1]))
        if isinstance(filter_order, bool) or not isinstance(filter_order, int | np.integer):
            raise TypeError(f"filter_order: expected an int, got {filter_order!r}")
        if not 0 <= int(filter_order) <= 4:
            raise ValueError(f"filter_order: expected an int in [0, 4], got {filter_order!r}")
        self.filter_order = int(filter_order)
        self.filter_q = (
            None if filter_q is None else _real(filter_q, "filter_q", 0.0, 1e12, low_open=True)
        )
        if not isinstance(filter_adaptive, bool):
            raise TypeError(f"filter_adaptive: expected a bool, got {filter_adaptive!r}")
        self.filter_adaptive = filter_adaptive
        if estimator not in ("filter", "hold"):
            raise ValueError(f"estimator: expected 'filter' or 'hold', got {estimator!r}")
        self.estimator = estimator
        noise = np.asarray(proprio_noise, dtype=float) if proprio_noise is not None else None
        if (
            noise is None
            or noise.shape != (4,)
            or not np.all(np.isfinite(noise))
            or np.any(noise < 0)
        ):
            raise ValueError(
                f"proprio_noise: expected 4 finite numbers >= 0, got {proprio_noise!r}"
            )
        self.proprio_noise = noise
        self.start_angle = _real(start_angle, "start_angle", 0.0, 1.5)
        self.start_rate = _real(start_rate, "start_rate", 0.0, 10.0)
        self.warmup = _real(warmup, "warmup", 0.0, 2.0)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: expected 'rgb_array' or None, got {render_mode!r}")
        self.render_mode = render_mode

        self.data = mujoco.MjData(self.model)
        # Views of the warnings MuJoCo raises when the simulation blows up (read every step).
        self._warnings = (
            self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC],
            self.data.warning[mujoco.mjtWarning.mjWARN_BADQPOS],
        )
        self._rest = self._rest_pose()
        self.camera = PinholeCamera.look_at(
            (0.0, -1.6, 0.55),
            (0.0, 0.0, 0.55),
            (0.0, 0.0, 1.0),
            fov_deg=45.0,
            width=self.camera_size[0],
            height=self.camera_size[1],
        )
        stream = SegmentCamera(
            self.model,
            self.camera,
            [Segment("string", sites=("cup", "ball"))],
            rate=self.camera_rate,
            delay_frames=self.camera_delay_frames,
            noise_px=self.camera_noise_px,
        )
        plane = {"plane_point": (0.0, 0.0, 0.0), "plane_normal": (0.0, 1.0, 0.0)}
        if estimator == "filter":
            self.tracker: SegmentTracker | HeldFrames = SegmentTracker(
                stream,
                period=self.dt,
                order=self.filter_order,
                q=self.filter_q,
                adaptive=self.filter_adaptive,
                **plane,
            )
        else:
            self.tracker = HeldFrames(stream, **plane)

        inf = np.inf
        self.observation_space = spaces.Box(
            -inf, inf, shape=(len(OBSERVATION_NAMES),), dtype=np.float64
        )
        lim = self.ctrl_limit
        self.action_space = spaces.Box(-lim, lim, shape=(2,), dtype=np.float64)
        self._renderer: mujoco.Renderer | None = None
        self._t0 = 0.0
        self._applied = np.zeros(2)

    # ------------------------------------------------------------------ set-up
    def _rest_pose(self) -> np.ndarray:
        """The joint positions at rest with the ball hanging (the springs loaded by it)."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        for _ in range(round(4.0 / self.model.opt.timestep)):
            mujoco.mj_step(self.model, d)
        return d.qpos.copy()

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new episode: the ball hanging with a small random swing (module docstring).

        ``options`` may give ``angle`` (rad) and ``rate`` (rad/s) of the string instead of
        the random draw.
        """
        super().reset(seed=seed)
        rng = self.np_random
        options = dict(options or {})
        unknown = set(options) - {"angle", "rate"}
        if unknown:
            raise ValueError(f"options: unknown keys {sorted(unknown)}, expected angle, rate")
        a = self.start_angle
        angle = _real(options.get("angle", rng.uniform(-a, a)), "options.angle", -3.2, 3.2)
        w = self.start_rate
        rate = _real(options.get("rate", rng.uniform(-w, w)), "options.rate", -50.0, 50.0)
        m, d, c = self.model, self.data, self.cup
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self._rest
        ax, az = c.anchor(d.qpos)
        r = c.string_length
        d.qpos[c.qbx] = ax + r * math.sin(angle)
        d.qpos[c.qbz] = az - r * math.cos(angle) - c.ball_height
        d.qvel[c.qbx] = r * rate * math.cos(angle)
        d.qvel[c.qbz] = r * rate * math.sin(angle)
        mujoco.mj_forward(m, d)
        self.tracker.reset(d, rng)
        d.ctrl[:] = 0.0
        for _ in range(max(1, round(self.warmup / self.dt))):
            if not self._advance():
                raise RuntimeError("BallInCupEnv.reset: the simulation blew up at rest")
        extra = 0
        while not self.tracker.ready:  # a lost frame at the start: wait for the next ones
            if not self._advance():
                raise RuntimeError("BallInCupEnv.reset: the simulation blew up at rest")
            extra += 1
            if extra * self.dt > 1.0:
                raise RuntimeError(
                    "BallInCupEnv.reset: the camera has no estimate of the ball after "
                    f"{self.warmup + 1:.2f} s (is it hidden?)"
                )
        self._t0 = float(d.time)
        self._applied = np.zeros(2)
        return self._observation(), self._info(None)

    def _advance(self) -> bool:
        """One control period of physics, then the camera; False (and no camera tick) if
        the simulation blew up (MuJoCo then resets its data)."""
        for _ in range(self.n_substeps):
            mujoco.mj_step(self.model, self.data)
        if self._warnings[0].number or self._warnings[1].number:
            return False
        self.tracker.tick(self.data)
        return True

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply ``action`` (the two motors' controls, clipped to their range) for one period."""
        u = np.asarray(action, dtype=np.float64).reshape(-1)
        if u.shape != (2,) or not np.all(np.isfinite(u)):
            raise ValueError(f"action: expected 2 finite numbers, got {action!r}")
        lim = self.ctrl_limit
        self._applied = np.clip(u, -lim, lim)
        self.data.ctrl[:] = self._applied
        failure = None if self._advance() else "unstable"
        info = self._info(failure)
        obs = self._observation() if failure is None else np.zeros(len(OBSERVATION_NAMES))
        terminated = failure is not None
        truncated = info["time"] >= self.max_episode_seconds - 1e-9
        return obs, float(info["in_cup"]), terminated, truncated, info

    # ------------------------------------------------------------------ what the robot senses
    def _observation(self) -> np.ndarray:
        d, c = self.data, self.cup
        noise = self.proprio_noise * self.np_random.standard_normal(4)
        cup = (
            np.array([d.qpos[c.qx], d.qpos[c.qz], d.qvel[c.qx], d.qvel[c.qz]], dtype=float) + noise
        )
        ax = cup[0]
        az = c.cup_height + cup[1] + c.anchor_offset
        pos = self.tracker.positions[0, 1]  # the string's end 1 is the ball
        vel = self.tracker.velocities[0, 1]
        var = self.tracker.position_variances[0, 1]
        age = float(d.time) - float(self.tracker.last_capture_time)
        bz = pos[2] - az
        rise = max(float(vel[2]), 0.0)
        return np.array(
            [
                *cup,
                pos[0] - ax,
                bz,
                vel[0],
                vel[2],
                bz + rise * rise / (2.0 * G),
                math.sqrt(0.5 * (var[0] + var[2])),
                age,
            ]
        )

    def _info(self, failure: str | None) -> dict[str, Any]:
        d, c = self.data, self.cup
        ax, az = c.anchor(d.qpos)
        bx, bz = c.ball(d.qpos)
        rx, rz = bx - ax, bz - az
        return {
            "time": float(d.time) - self._t0,
            "in_cup": c.in_cup(d),
            "ball_true": (rx, rz),
            "ball_vel_true": (float(d.qvel[c.qbx]), float(d.qvel[c.qbz])),
            "cup_true": (
                float(d.qpos[c.qx]),
                float(d.qpos[c.qz]),
                float(d.qvel[c.qx]),
                float(d.qvel[c.qz]),
            ),
            "string_slack": math.hypot(rx, rz) < c.string_length - 2e-3,
            "applied": self._applied.copy(),
            "failure": failure,
        }

    # ------------------------------------------------------------------ rendering
    def render(self) -> np.ndarray | None:
        """An RGB frame of dm_control's ``cam0`` (240 x 320) in ``"rgb_array"`` mode."""
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, 240, 320)
        self._renderer.update_scene(self.data, camera="cam0")
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
