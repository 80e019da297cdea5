"""The nunchaku flipping challenge (paper Section IV) as a Gymnasium environment.

``compskill/NunchakuFlip-v0``: a 6-DOF arm with the AUBO i5's link lengths, masses and joint
speed limits holds one stick of a nunchaku in a five-finger rounded fist. The trick: swing the
free stick up, release the held stick so that the chain rolls over the back of the hand and the
released stick flips around the fist, and catch it again (Fig. 4: swing-up, chain rolling,
regrasp). The model, its simplifications and the grasp rule are documented in
:mod:`compskill.tasks.nunchaku._model` and :mod:`compskill.tasks.nunchaku._physics`.

Control at 1 kHz (one 1 ms MuJoCo step per action)
    ``action = (dq1_cmd, ..., dq6_cmd, hand_cmd)``: joint velocity commands for velocity servos
    capped at the body's speed limits and torque limits, and the hand closure command in [0, 1]
    (tendon targets of the five fingers). J1 and J5 turn the hand out of the swing plane of the
    planar nunchaku, so they are held at their start angles and their commands are ignored.
Observation (float64, what the robot senses)
    ``q1..q6, dq1..dq6, tau1..tau6`` (joint angles, speeds, actuator torques), ``hand_closure``,
    ``touch_fingers, touch_palm, touch_back`` (N), the wrist's 6-axis load cell
    ``wrist_fx, wrist_fy, wrist_fz`` (N), ``wrist_tx, wrist_ty, wrist_tz`` (N m) in the hand
    frame, and ``wrist_force`` (its magnitude). ``sensor_noise`` scales Gaussian noise with
    standard deviations 1e-4 rad, 1e-3 rad/s, 0.05 N m, 0.005, 0.1 N, 0.05 N, 0.005 N m.
Observation of ``compskill/NunchakuFlip-v1`` (:class:`NunchakuFlipCameraEnv`)
    the same 29, then what a fixed 60 Hz camera, one frame late, gives through the dual-rate
    predictive filter at 1 kHz: each stick's pose and rates relative to the fist and their
    uncertainty, ``stick{s}_x, _z, _angle, _vx, _vz, _rate, _std`` for ``s`` = 1, 2, then
    ``cam_age`` and ``cam_ready`` (:mod:`compskill.tasks.nunchaku.vision`, whose
    :class:`~compskill.tasks.nunchaku.vision.CameraSettings` lists the camera's defaults:
    60 Hz, one frame of delay, 1.5 px noise, 3.4 mm a pixel, Taylor order 2). ``camera=...``
    gives any env of this class the camera (``-v0`` has none).
Reward
    1 on the step the trial succeeds, else 0 (the labels of the mentor and the learner's
    critic grade trials; the reward is for reinforcement-learning users).
Success (ground truth)
    after the release, stick 1 turns at least 300 deg relative to the fist, the chain (or a
    stick) rolls on the back of the fist (its touch sensor reads >= 1 N at some moment), the
    closing fingers catch stick 1 in the palm (:class:`CatchRule`) and hold it for 0.3 s.
Episode end
    ``terminated`` on success or on a named failure (``info["failure"]`` in ``dropped``,
    ``missed_catch``, ``unstable``); ``truncated`` at ``max_time`` with ``failure="timed_out"``.
``info`` (ground truth, never in the observation)
    ``time, phase, success, failure, is_success, held, flip`` (rad, stick 1 relative to the
    fist since the release), ``max_flip, back_peak`` (largest back-of-fist touch during the
    flight, N), ``t_release, t_catch, catch_point``: the trial's outcome so far; and, unless
    ``info_detail="outcome"``, the state: ``stick1_pose`` (x, z, angle),
    ``stick2_angle, stick2_tip, chain_angles, chain_rates`` (hinge angles and rates of the links
    and of stick 2, each relative to its parent), ``hand_pose`` (x, z, pitch) and ``contacts``
    (which parts of the nunchaku touch the fist or the fingers). The state part costs about an
    eighth of a step (``docs/benchmarks/executor.md``); the learner's tasks, whose judge reads
    the outcome only, leave it out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from compskill._validation import as_float_array, check_choice, check_int, check_real
from compskill.tasks.nunchaku._kinematics import PITCH0, hand_fk, hand_ik
from compskill.tasks.nunchaku._model import (
    AUBO_SPEED_LIMITS,
    AUBO_TORQUE_LIMITS,
    Y_PLANE,
    BodyLimits,
    NunchakuParams,
)
from compskill.tasks.nunchaku._names import ACTION_NAMES, OBSERVATION_NAMES
from compskill.tasks.nunchaku._physics import CatchRule, NunchakuPhysics, _span
from compskill.tasks.nunchaku.vision import CAMERA_OBSERVATION_NAMES, CameraSettings, StickVision

__all__ = [
    "ACTION_NAMES",
    "CAMERA_OBSERVATION_NAMES",
    "OBSERVATION_NAMES",
    "BodyLimits",
    "CameraSettings",
    "CatchRule",
    "NunchakuFlipCameraEnv",
    "NunchakuFlipEnv",
    "NunchakuParams",
]


_NOISE_STD = np.array(
    [1e-4] * 6 + [1e-3] * 6 + [0.05] * 6 + [0.005] + [0.1] * 3 + [0.05] * 3 + [0.005] * 3 + [0.05]
)


def _as_dataclass(value: Any, cls: type, name: str) -> Any:
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        unknown = set(value) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"{name}: unknown fields {sorted(unknown)}")
        return cls(**value)
    raise TypeError(f"{name}: expected {cls.__name__}, a mapping or None, got {value!r}")


class NunchakuFlipEnv(gym.Env):
    """The nunchaku flipping challenge at 1 kHz (see the module docstring).

    Parameters
    ----------
    render_mode : {None, "rgb_array"}
        ``"rgb_array"`` renders offscreen (set ``MUJOCO_GL=egl`` or ``osmesa`` when headless).
    nunchaku : NunchakuParams or mapping, optional
        Stick length/mass/radius, chain length/links/mass, friction, grasp offset.
    speed_limits : array-like of shape (6,), optional
        Joint speed limits (rad/s); default the AUBO i5's 150/150/150/180/180/180 deg/s.
    torque_limits : array-like of shape (6,), optional
        Joint torque limits (N m); default 150 (J1-J3) and 28 (J4-J6), see
        :data:`compskill.tasks.nunchaku._model.AUBO_TORQUE_LIMITS`.
    speed_scale : float, default 1.0
        Factor on the speed limits (a human mentor's body: about 3).
    catch_rule : CatchRule or mapping, optional
        Grasp rule and success thresholds.
    sensor_noise : float, default 0.0
        Scale of the observation noise (0: none; 1: the standard deviations above).
    max_time : float, default 5.0
        Episode length in seconds (truncation, ``failure="timed_out"``).
    start_pose : array-like of shape (3,), default (0.45, 0.55, pi/2)
        Nominal ``(x, z, pitch)`` of the fist at reset (palm down, the held stick forward).
    start_noise : float, default 0.01
        Spread of the reset: uniform ``+-start_noise`` m on the fist position and
        ``+-10 * start_noise`` rad on the chain's hang angles.
    width, height : int, default 320, 240
        Rendered frame size.
    camera : CameraSettings or mapping, optional
        A camera on the sticks (the ``-v1`` observation); default none (``-v0``).
    info_detail : {"full", "outcome"}, default "full"
        What ``info`` holds each step: the outcome and the ground-truth state, or the outcome
        only (the module docstring).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 50}
    dt = 0.001

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        nunchaku: NunchakuParams | Mapping[str, Any] | None = None,
        speed_limits: Any = None,
        torque_limits: Any = None,
        speed_scale: float = 1.0,
        catch_rule: CatchRule | Mapping[str, Any] | None = None,
        sensor_noise: float = 0.0,
        max_time: float = 5.0,
        start_pose: Any = (0.45, 0.55, PITCH0),
        start_noise: float = 0.01,
        width: int = 320,
        height: int = 240,
        camera: CameraSettings | Mapping[str, Any] | None = None,
        info_detail: str = "full",
    ) -> None:
        if render_mode is not None:
            check_choice(render_mode, "render_mode", self.metadata["render_modes"])
        self.render_mode = render_mode
        params = _as_dataclass(nunchaku, NunchakuParams, "nunchaku")
        rule = _as_dataclass(catch_rule, CatchRule, "catch_rule")
        limits = BodyLimits(
            speed_limits=tuple(AUBO_SPEED_LIMITS if speed_limits is None else speed_limits),
            torque_limits=tuple(AUBO_TORQUE_LIMITS if torque_limits is None else torque_limits),
            speed_scale=speed_scale,
        )
        self.info_detail = check_choice(info_detail, "info_detail", ("full", "outcome"))
        self.sensor_noise = check_real(sensor_noise, "sensor_noise", low=0.0)
        self.max_time = check_real(max_time, "max_time", low=0.0, low_open=True)
        self.start_pose = as_float_array(start_pose, "start_pose", shape=(3,))
        _, ok = hand_ik(self.start_pose)
        if not ok:
            raise ValueError(f"start_pose: {self.start_pose.tolist()} is out of the arm's reach")
        self.start_noise = check_real(start_noise, "start_noise", low=0.0, high=0.05)
        self.width = check_int(width, "width", low=16, high=4096)
        self.height = check_int(height, "height", low=16, high=4096)
        self.physics = NunchakuPhysics(params, limits, rule)
        self.vision: StickVision | None = None
        names = OBSERVATION_NAMES
        if camera is not None:
            settings = _as_dataclass(camera, CameraSettings, "camera")
            self.vision = StickVision(
                self.physics.model, settings, plane_y=Y_PLANE, n_links=params.n_links
            )
            names = (*OBSERVATION_NAMES, *CAMERA_OBSERVATION_NAMES)
        self.observation_names = names
        self.action_names = ACTION_NAMES
        caps = limits.velocity_caps
        self.action_space = spaces.Box(
            low=np.append(-caps, 0.0), high=np.append(caps, 1.0), dtype=np.float64
        )
        self._low, self._high = self.action_space.low.copy(), self.action_space.high.copy()
        self._action_shape = self.action_space.shape
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(len(names),), dtype=np.float64)
        self._renderer: Any = None
        self._obs = np.zeros(len(names))  # the camera's entries after the 29 of -v0
        sens = self.physics._sens
        # palm, back, wrist force and torque: observation entries 20-27
        self._touch_wrist = _span(
            np.r_[
                sens["palm"].start,
                sens["back"].start,
                np.arange(sens["wrist_force"].start, sens["wrist_force"].stop),
                np.arange(sens["wrist_torque"].start, sens["wrist_torque"].stop),
            ]
        )

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        rng = self.np_random
        pose = self.start_pose.copy()
        pose[:2] += rng.uniform(-self.start_noise, self.start_noise, size=2)
        q, _ = hand_ik(pose)
        chain = np.zeros(self.physics.params.n_links + 1)
        chain[0] = np.pi - pose[2]  # the chain hangs straight down from stick 1's end
        chain += rng.uniform(-10 * self.start_noise, 10 * self.start_noise, size=chain.shape)
        self.physics.reset(q, chain)
        if self.vision is not None:
            self.vision.reset(self.physics.data, np.random.default_rng(rng.integers(2**63)))
        return self._observe(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self._action_shape:
            raise ValueError(f"action: expected shape {self._action_shape}, got {a.shape}")
        if not math.isfinite(a.sum()):
            raise ValueError("action: expected finite values")
        a = np.minimum(np.maximum(a, self._low), self._high)
        ph = self.physics
        ph.step(a[:6], float(a[6]))
        if self.vision is not None:
            self.vision.tick(ph.data)
        terminated = ph.phase in ("success", "failed")
        truncated = (not terminated) and ph.time >= self.max_time - 1e-9
        info = self._info()
        if truncated:
            info["failure"] = "timed_out"
        reward = 1.0 if ph.phase == "success" else 0.0
        return self._observe(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        import mujoco

        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.physics.model, self.height, self.width)
        self._renderer.update_scene(self.physics.data, camera="side")
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ helpers
    def _observe(self) -> np.ndarray:
        ph = self.physics
        d = ph.data
        o = self._obs
        o[0:6] = d.qpos[ph._q_arm]
        o[6:12] = d.qvel[ph._v_arm]
        o[12:18] = d.qfrc_actuator[ph._v_arm]
        o[18] = ph.closure()
        sd = d.sensordata
        o[19] = sd[ph._s_touch].sum()
        o[20:28] = sd[self._touch_wrist]
        fx, fy, fz = o[22:25].tolist()
        o[28] = math.sqrt(fx * fx + fy * fy + fz * fz)
        if self.vision is not None:  # its own noise is the camera's
            o[29:] = self.vision.observed(ph.time, ph.hand_state)
        out = o.copy()
        if self.sensor_noise > 0:
            n = len(_NOISE_STD)
            out[:n] += self.sensor_noise * _NOISE_STD * self.np_random.standard_normal(n)
        return out

    def _info(self) -> dict[str, Any]:
        ph = self.physics
        info: dict[str, Any] = {"time": ph.time}
        info.update(ph.outcome())
        info["is_success"] = info["success"]
        if self.info_detail == "outcome":
            return info
        info["stick1_pose"] = ph.stick1_pose()
        info["stick2_angle"] = ph.stick2_angle()
        info["stick2_tip"] = ph.stick2_tip()
        info["chain_angles"] = ph.chain_angles()
        info["chain_rates"] = ph.chain_rates()
        info["hand_pose"] = np.array(ph.hand_state[:3])
        info["contacts"] = ph.contacts()
        return info

    def hand_pose_of(self, q: Any) -> np.ndarray:
        """``(x, z, pitch)`` of the fist for joint angles ``q`` of shape (..., 6)."""
        return hand_fk(as_float_array(q, "q"))


class NunchakuFlipCameraEnv(NunchakuFlipEnv):
    """``compskill/NunchakuFlip-v1``: :class:`NunchakuFlipEnv` with the camera on the sticks.

    The same parameters; ``camera`` defaults to :class:`CameraSettings` () (60 Hz, one frame
    late, the dual-rate filter at 1 kHz); the observation adds
    :data:`CAMERA_OBSERVATION_NAMES` (the module docstring).
    """

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        camera: CameraSettings | Mapping[str, Any] | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(
            render_mode, camera=CameraSettings() if camera is None else camera, **kwargs
        )
