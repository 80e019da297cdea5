"""Cart-pole swing-up and balance at 1 kHz: ``compskill/PendulumSwingUp-v0``.

The robot is a cart on a rail of limited travel, pushed by a force actuator with a limited
range, carrying a pole on a passive hinge. The pole starts hanging; the task is to swing it up
(several energy-pumping swings with the default force limit) and balance it upright, the
inverted-pendulum experiment of the composite-learning paper's predecessor (paper Section II-A).

Notation
--------
``theta`` is the pole angle, 0 upright and +-pi hanging, positive about the hinge axis +y (a
positive angle leans the pole towards +x); ``x`` the cart position along the rail (0 in the
middle). The pole energy in the cart frame is

    E = 1/2 J theta_dot^2 + m g l_c (cos theta - 1),

with ``J`` the pole's inertia about the hinge and ``l_c`` the hinge-to-centre-of-mass distance,
so E = 0 upright at rest and E = -2 m g l_c hanging at rest.

Structure (dm_control habit): :class:`PendulumPhysics` wraps the MuJoCo model and data and
offers named accessors (:meth:`~PendulumPhysics.pole_angle`, :meth:`~PendulumPhysics.cart_position`,
...); :class:`PendulumSwingUpEnv` holds the task (observation, reward, termination).

The model is built from ``pendulum.xml`` with :class:`mujoco.MjSpec`: the constructor's
body and physics arguments overwrite the nominal numbers of the file (masses, pole length,
damping, friction loss, rail range, actuator ``ctrlrange``, timestep) before compilation, so the
inertia follows the pole's geometry and mass.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from compskill._validation import as_float_array, check_choice, check_int, check_real

__all__ = ["OBSERVATION_NAMES", "PendulumPhysics", "PendulumSwingUpEnv", "PhysicsError"]

ASSET = Path(__file__).with_name("pendulum.xml")

OBSERVATION_NAMES: tuple[str, ...] = (
    "cart_pos",
    "cart_vel",
    "pole_cos",
    "pole_sin",
    "pole_vel",
    "effort",
)

#: Default per-component standard deviation of the sensor noise, in the order of
#: :data:`OBSERVATION_NAMES` (m, m/s, -, -, rad/s, N).
DEFAULT_OBS_NOISE: tuple[float, ...] = (1e-3, 1e-2, 2e-3, 2e-3, 2e-2, 0.05)


class PhysicsError(RuntimeError):
    """The simulation became numerically unstable (MuJoCo reported bad qpos, qvel, qacc or ctrl)."""


class PendulumPhysics:
    """MuJoCo model and data of the cart-pole with named accessors.

    Parameters
    ----------
    model : mujoco.MjModel
        A model compiled from ``pendulum.xml``.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self._slider = model.joint("slider")
        self._hinge = model.joint("hinge")
        self._qx = int(self._slider.qposadr[0])
        self._qt = int(self._hinge.qposadr[0])
        self._vx = int(self._slider.dofadr[0])
        self._vt = int(self._hinge.dofadr[0])
        pole = model.body("pole")
        self.pole_mass = float(pole.mass[0])
        self.pole_com = float(np.linalg.norm(pole.ipos))
        # Inertia about the hinge axis (y) by the parallel-axis theorem.
        self.pole_inertia = float(pole.inertia[1] + self.pole_mass * self.pole_com**2)
        self.gravity = float(-model.opt.gravity[2])
        self.rail_limit = float(self._slider.range[1])
        self.force_limit = float(model.actuator("force").ctrlrange[1])
        sensors = ("cart_pos", "cart_vel", "pole_angle", "pole_vel", "effort")
        self._sens = np.array([int(model.sensor(n).adr[0]) for n in sensors])
        # MuJoCo resets the state silently after these warnings; their counters reveal it.
        self._bad = [
            int(w)
            for w in (
                mujoco.mjtWarning.mjWARN_BADQPOS,
                mujoco.mjtWarning.mjWARN_BADQVEL,
                mujoco.mjtWarning.mjWARN_BADQACC,
                mujoco.mjtWarning.mjWARN_BADCTRL,
            )
        ]

    # -- state -------------------------------------------------------------------------------
    def set_state(
        self, cart_pos: float, pole_angle: float, cart_vel: float = 0.0, pole_vel: float = 0.0
    ) -> None:
        """Set the joint positions and velocities, zero the control, recompute derived data."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qx] = cart_pos
        self.data.qpos[self._qt] = pole_angle
        self.data.qvel[self._vx] = cart_vel
        self.data.qvel[self._vt] = pole_vel
        mujoco.mj_forward(self.model, self.data)

    def step(self, force: float, n_steps: int = 1) -> None:
        """Apply ``force`` (clipped by the actuator's ctrlrange) for ``n_steps`` physics steps.

        Raises
        ------
        PhysicsError
            If MuJoCo reports bad positions, velocities, accelerations or controls
            (``mjWARN_BADQPOS``, ``mjWARN_BADQVEL``, ``mjWARN_BADQACC``, ``mjWARN_BADCTRL``);
            it would reset the state silently.
        """
        self.data.ctrl[0] = force
        warning = self.data.warning
        before = sum(warning[w].number for w in self._bad)
        for _ in range(n_steps):
            mujoco.mj_step(self.model, self.data)
        if sum(warning[w].number for w in self._bad) != before:
            raise PhysicsError(
                "pendulum simulation unstable (MuJoCo reported bad qpos/qvel/qacc/ctrl, reset "
                "the state); reduce the timestep or the force limit, or increase the masses"
            )

    # -- named accessors ---------------------------------------------------------------------
    def time(self) -> float:
        """Simulated time in seconds."""
        return float(self.data.time)

    def cart_position(self) -> float:
        """Cart position along the rail in metres (0 in the middle)."""
        return float(self.data.qpos[self._qx])

    def cart_velocity(self) -> float:
        """Cart velocity in m/s."""
        return float(self.data.qvel[self._vx])

    def pole_angle(self) -> float:
        """Unwrapped pole angle in radians (0 upright, +-pi hanging)."""
        return float(self.data.qpos[self._qt])

    def pole_angle_wrapped(self) -> float:
        """Pole angle wrapped to [-pi, pi)."""
        return (self.pole_angle() + math.pi) % (2.0 * math.pi) - math.pi

    def pole_angular_velocity(self) -> float:
        """Pole angular velocity in rad/s."""
        return float(self.data.qvel[self._vt])

    def pole_vertical(self) -> float:
        """Cosine of the pole angle: 1 upright, -1 hanging."""
        return math.cos(self.pole_angle())

    def pole_energy(self) -> float:
        """Pole energy in the cart frame, 0 upright at rest (see the module docstring)."""
        w = self.pole_angular_velocity()
        return 0.5 * self.pole_inertia * w * w + self.pole_mass * self.gravity * self.pole_com * (
            self.pole_vertical() - 1.0
        )

    def applied_force(self) -> float:
        """The actuator force actually applied (after clipping to the ctrlrange), in N."""
        return float(self.data.actuator_force[0])

    def at_rail_end(self) -> bool:
        """Whether the cart touches a rail end (the slider's limit is reached)."""
        return abs(self.cart_position()) >= self.rail_limit

    def sensor_readings(self) -> np.ndarray:
        """Noise-free sensor readings: cart_pos, cart_vel, pole_angle, pole_vel, effort."""
        return self.data.sensordata[self._sens]


def _build_model(
    *,
    pole_mass: float,
    pole_length: float,
    cart_mass: float,
    cart_damping: float,
    cart_friction: float,
    pole_damping: float,
    force_limit: float,
    rail_limit: float,
    timestep: float,
    width: int,
    height: int,
) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(ASSET))
    spec.option.timestep = timestep
    spec.visual.global_.offwidth = max(width, 1)
    spec.visual.global_.offheight = max(height, 1)
    pole = spec.geom("pole")
    pole.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, pole_length]
    pole.mass = pole_mass
    spec.geom("cart").mass = cart_mass
    slider = spec.joint("slider")
    slider.range = [-rail_limit, rail_limit]
    slider.damping = [cart_damping, 0.0, 0.0]
    slider.frictionloss = cart_friction
    spec.joint("hinge").damping = [pole_damping, 0.0, 0.0]
    spec.actuator("force").ctrlrange = [-force_limit, force_limit]
    spec.geom("rail").fromto = [-rail_limit, 0.0, 0.0, rail_limit, 0.0, 0.0]
    spec.geom("stop_left").pos = [-rail_limit - 0.11, 0.0, 0.0]
    spec.geom("stop_right").pos = [rail_limit + 0.11, 0.0, 0.0]
    return spec.compile()


class PendulumSwingUpEnv(gym.Env):
    """Swing a cart-pole up from hanging and balance it, at a 1 kHz control rate.

    Parameters
    ----------
    pole_mass : float, default 0.15
        Pole mass in kg (a uniform capsule).
    pole_length : float, default 0.5
        Pole length in m (hinge to tip).
    cart_mass : float, default 1.0
        Cart mass in kg.
    cart_damping : float, default 0.1
        Viscous friction of the cart on the rail, N s/m (slider joint damping).
    cart_friction : float, default 0.05
        Dry (Coulomb) friction of the cart, N (slider joint ``frictionloss``).
    pole_damping : float, default 5e-4
        Viscous friction of the hinge, N m s/rad.
    force_limit : float, default 12.0
        The robot's actuator limit in N: the action space is ``[-force_limit, force_limit]``
        and commands beyond it are clipped by the actuator's ``ctrlrange``.
    rail_limit : float, default 1.0
        Half the rail travel in m; reaching an end stop ends the episode as a failure.
    obs_noise : float or sequence of 6 floats, default :data:`DEFAULT_OBS_NOISE`
        Standard deviation of the Gaussian sensor noise per observation component (a scalar
        applies to all); 0 gives noise-free observations.
    max_episode_seconds : float, default 10.0
        Simulated time after which the episode is truncated.
    frame_skip : int, default 1
        Physics steps per environment step (the control period is ``frame_skip`` ms).
    init_angle_range, init_velocity_range, init_cart_range : float, default 0.1, 0.2, 0.05
        Half-widths of the uniform initial offsets of the pole angle from hanging (rad), the
        pole angular velocity (rad/s) and the cart position (m).
    upright_threshold : float, default 0.2
        ``info["upright"]`` is true when ``|theta| <`` this (rad, wrapped).
    render_mode : {None, "rgb_array"}
        ``"rgb_array"`` renders the ``side`` camera with :class:`mujoco.Renderer` (set
        ``MUJOCO_GL=egl`` for headless use).
    width, height : int, default 480, 360
        Size of rendered frames.

    Notes
    -----
    Observation: float64 vector named by :attr:`observation_names`, ``("cart_pos",
    "cart_vel", "pole_cos", "pole_sin", "pole_vel", "effort")``, read from MuJoCo
    ``jointpos``/``jointvel``/``actuatorfrc`` sensors plus noise drawn from ``self.np_random``;
    ``effort`` is the force actually applied. Action: the commanded cart force in N.

    Reward per step, in [-0.1, 1]: ``(1 + cos theta) / 2 - 0.05 (u / force_limit)^2
    - 0.05 (x / rail_limit)^2`` with ``u`` the applied force.

    Termination: the cart reaches a rail end (``info["failure"] = "rail"``) or MuJoCo reports
    bad positions, velocities, accelerations or controls (``data.warning`` counters of
    ``mjWARN_BADQPOS``, ``mjWARN_BADQVEL``, ``mjWARN_BADQACC``, ``mjWARN_BADCTRL``;
    ``info["failure"] = "unstable"``, reward -0.1, and the observation is the last good one,
    since MuJoCo has reset the state). Truncation: ``max_episode_seconds`` elapsed.

    ``info`` carries ground truth for labels and metrics (never for policies): ``time``,
    ``pole_angle`` (unwrapped), ``pole_angle_wrapped``, ``pole_velocity``, ``cart_position``,
    ``cart_velocity``, ``pole_energy``, ``applied_force``, ``upright``, ``at_rail_end`` and
    ``failure`` (``None``, ``"rail"`` or ``"unstable"``).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        *,
        pole_mass: float = 0.15,
        pole_length: float = 0.5,
        cart_mass: float = 1.0,
        cart_damping: float = 0.1,
        cart_friction: float = 0.05,
        pole_damping: float = 5e-4,
        force_limit: float = 12.0,
        rail_limit: float = 1.0,
        obs_noise: float | Sequence[float] = DEFAULT_OBS_NOISE,
        max_episode_seconds: float = 10.0,
        frame_skip: int = 1,
        init_angle_range: float = 0.1,
        init_velocity_range: float = 0.2,
        init_cart_range: float = 0.05,
        upright_threshold: float = 0.2,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
    ) -> None:
        pos = {"low": 0.0, "low_open": True}
        nonneg = {"low": 0.0}
        self.model = _build_model(
            pole_mass=check_real(pole_mass, "pole_mass", **pos),
            pole_length=check_real(pole_length, "pole_length", **pos),
            cart_mass=check_real(cart_mass, "cart_mass", **pos),
            cart_damping=check_real(cart_damping, "cart_damping", **nonneg),
            cart_friction=check_real(cart_friction, "cart_friction", **nonneg),
            pole_damping=check_real(pole_damping, "pole_damping", **nonneg),
            force_limit=check_real(force_limit, "force_limit", **pos),
            rail_limit=check_real(rail_limit, "rail_limit", **pos),
            timestep=0.001,
            width=check_int(width, "width", low=1),
            height=check_int(height, "height", low=1),
        )
        self.frame_skip = check_int(frame_skip, "frame_skip", low=1)
        if np.ndim(obs_noise) == 0:
            noise = np.full(6, check_real(obs_noise, "obs_noise", **nonneg))
        else:
            noise = as_float_array(obs_noise, "obs_noise", shape=(6,))
            if np.any(noise < 0):
                raise ValueError(f"obs_noise: expected standard deviations >= 0, got {noise}")
        self.obs_noise = noise
        self.max_episode_seconds = check_real(max_episode_seconds, "max_episode_seconds", **pos)
        self.init_angle_range = check_real(init_angle_range, "init_angle_range", **nonneg)
        self.init_velocity_range = check_real(init_velocity_range, "init_velocity_range", **nonneg)
        self.init_cart_range = check_real(
            init_cart_range, "init_cart_range", low=0.0, high=float(rail_limit), high_open=True
        )
        self.upright_threshold = check_real(
            upright_threshold, "upright_threshold", low=0.0, high=math.pi, low_open=True
        )
        if render_mode is not None:
            check_choice(render_mode, "render_mode", self.metadata["render_modes"])
        self.render_mode = render_mode
        self.width = int(width)
        self.height = int(height)

        self.physics = PendulumPhysics(self.model)
        self.dt = self.model.opt.timestep * self.frame_skip
        self.max_steps = max(1, round(self.max_episode_seconds / self.dt))
        self.observation_names = OBSERVATION_NAMES
        self.force_limit = self.physics.force_limit
        self.rail_limit = self.physics.rail_limit
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(6,), dtype=np.float64)
        self.action_space = spaces.Box(
            -self.force_limit, self.force_limit, shape=(1,), dtype=np.float64
        )
        self._renderer: mujoco.Renderer | None = None
        self._steps = 0
        self._failed = False
        self._last_obs = np.zeros(6)

    # -- task --------------------------------------------------------------------------------
    def _observation(self) -> np.ndarray:
        x, xd, th, thd, f = self.physics.sensor_readings()
        obs = np.array([x, xd, math.cos(th), math.sin(th), thd, f])
        if self.obs_noise.any():
            obs += self.obs_noise * self.np_random.standard_normal(6)
        return obs

    def _reward(self) -> float:
        p = self.physics
        u = p.applied_force() / self.force_limit
        x = min(abs(p.cart_position()) / self.rail_limit, 1.0)
        return 0.5 * (1.0 + p.pole_vertical()) - 0.05 * u * u - 0.05 * x * x

    def _info(self, failure: str | None) -> dict[str, Any]:
        p = self.physics
        wrapped = p.pole_angle_wrapped()
        return {
            "time": p.time(),
            "pole_angle": p.pole_angle(),
            "pole_angle_wrapped": wrapped,
            "pole_velocity": p.pole_angular_velocity(),
            "cart_position": p.cart_position(),
            "cart_velocity": p.cart_velocity(),
            "pole_energy": p.pole_energy(),
            "applied_force": p.applied_force(),
            "upright": abs(wrapped) < self.upright_threshold,
            "at_rail_end": p.at_rail_end(),
            "failure": failure,
        }

    # -- Gymnasium API -----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode with the pole hanging near the bottom.

        ``options`` may hold ``"state"``: ``(cart_pos, pole_angle, cart_vel, pole_vel)`` to
        start from a given state instead of the random one.
        """
        super().reset(seed=seed)
        rng = self.np_random
        state = None if options is None else options.get("state")
        if state is not None:
            x, th, xd, thd = as_float_array(state, "options['state']", shape=(4,))
            if abs(x) >= self.rail_limit:
                raise ValueError(
                    f"options['state']: cart_pos must lie inside the rail "
                    f"(|x| < {self.rail_limit:g}), got {x:g}"
                )
        else:
            x = rng.uniform(-self.init_cart_range, self.init_cart_range)
            th = math.pi + rng.uniform(-self.init_angle_range, self.init_angle_range)
            xd = 0.0
            thd = rng.uniform(-self.init_velocity_range, self.init_velocity_range)
        self.physics.set_state(x, th, xd, thd)
        self._steps = 0
        self._failed = False
        self._last_obs = self._observation()
        return self._last_obs.copy(), self._info(None)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply the cart force ``action`` (shape (1,) or scalar, N) for one control period."""
        if self._failed:
            raise RuntimeError("step: the episode has ended in failure; call reset() first")
        force = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        if not math.isfinite(force):
            raise ValueError(f"action: expected a finite force, got {force}")
        failure = None
        try:
            self.physics.step(force, self.frame_skip)
        except PhysicsError:
            failure = "unstable"
        self._steps += 1
        if failure is None:
            self._last_obs = self._observation()
            if self.physics.at_rail_end():
                failure = "rail"
        terminated = failure is not None
        self._failed = terminated
        truncated = not terminated and self._steps >= self.max_steps
        reward = -0.1 if failure == "unstable" else self._reward()
        return self._last_obs.copy(), reward, terminated, truncated, self._info(failure)

    def render(self) -> np.ndarray | None:
        """Return an RGB frame of shape (height, width, 3) from the ``side`` camera."""
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, self.height, self.width)
        self._renderer.update_scene(self.physics.data, camera="side")
        return self._renderer.render()

    def close(self) -> None:
        """Release the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()
