"""A simulated mentor that demonstrates the pendulum swing-up through the robot's body.

The mentor drives ``compskill/PendulumSwingUp-v0`` (the robot's own cart, rail and actuator)
the way a person at the controls would, and labels each demonstration as a person watching
would (paper Section II-C: success flag, overall score, per-subprocedure scores).

Skill net transitions (the names of ``skills/pendulum_swingup.yaml``): ``t0`` start (instant),
``t1`` swing, ``t2`` catch and balance, ``t3`` success, ``t4`` fall (stop motion to failure),
``t5`` timeout. Every recorded step has transition 1 (swinging) or 2 (balancing); the
demonstration ends when t3, t4 or t5 fires, recorded in ``metadata["outcome"]``.

Control law
-----------
Swing (t1), energy pumping with cart centring (Astrom and Furuta)::

    u = sat_{p F_plan}( -k_E (E_target - E) sign(theta_dot cos theta) ) - k_x x - k_v x_dot

with ``E`` the pole energy of :meth:`compskill.tasks.pendulum.env.PendulumPhysics.pole_energy`
(0 upright at rest). Catch (t2), once ``cos theta`` exceeds the mentor's catch threshold:
discrete LQR state feedback ``u = -K (x, theta, x_dot, theta_dot)`` designed on the model
linearised upright (finite differences, friction loss off). Commands are limited to the force
the mentor *plans with*, ``F_plan``; the robot's actuator clips them to its own limit.

Imperfection: the mentor acts on the true state seen with a reaction delay, adds a low-pass
"tremor" to its commands, and draws its gains, energy target, catch threshold, delay and tremor
at random for every demonstration. Styles (:data:`STYLES`):

* ``"gentle"`` plans with the robot's force limit, pumps moderately, catches early and softly.
* ``"forceful"`` plans with 1.5-2x the robot's force: it pumps at (clipped) full force without
  effective centring, overshoots the energy target and catches late and fast with stiff gains
  that saturate on the robot, so it often fails where it would succeed with its own arms.

Labels use ground truth (``info``); the recorded states are the robot's observations only.
"""

from __future__ import annotations

import copy
import math
from collections import deque
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import numpy as np
import scipy.linalg

from compskill._validation import check_choice, check_int
from compskill.data import Demonstration, DemoSet
from compskill.data.recording import check_env_kwargs, demo_seeds, run_jobs
from compskill.tasks.pendulum.env import OBSERVATION_NAMES, PendulumSwingUpEnv

__all__ = [
    "CONTROL_NAMES",
    "STYLES",
    "TRANSITION_NAMES",
    "MentorParams",
    "PendulumMentor",
    "StyleRanges",
    "demonstrate",
    "draw_params",
    "lqr_gain",
    "record_demos",
]

TASK = "pendulum"
TRANSITION_NAMES: tuple[str, ...] = ("t0", "t1", "t2", "t3", "t4", "t5")
CONTROL_NAMES: tuple[str, ...] = ("force",)
SWING, CATCH = 1, 2

#: Seconds the pole must stay upright (``info["upright"]``) after the catch for a success.
HOLD_SECONDS = 1.5
#: The mentor gives up (t5) after this long without a successful hold.
PATIENCE_SECONDS = 8.0
#: While balancing, ``cos theta`` below this means the pole has fallen (t4).
FALL_COS = 0.5


@dataclass(frozen=True)
class StyleRanges:
    """Uniform ranges ``(low, high)`` from which a style's parameters are drawn.

    See :class:`MentorParams` for the meaning of each field.
    """

    force_scale: tuple[float, float]
    pump_fraction: tuple[float, float]
    k_energy: tuple[float, float]
    energy_offset: tuple[float, float]
    catch_cos: tuple[float, float]
    k_centre: tuple[float, float]
    q_angle: tuple[float, float]
    r_force: tuple[float, float]
    delay_ms: tuple[float, float]
    tremor: tuple[float, float]


STYLES: dict[str, StyleRanges] = {
    "gentle": StyleRanges(
        force_scale=(1.0, 1.0),
        pump_fraction=(0.5, 0.7),
        k_energy=(30.0, 60.0),
        energy_offset=(0.02, 0.12),
        catch_cos=(0.8, 0.95),
        k_centre=(4.0, 8.0),
        q_angle=(20.0, 100.0),
        r_force=(0.02, 0.2),
        delay_ms=(5.0, 50.0),
        tremor=(0.1, 0.6),
    ),
    "forceful": StyleRanges(
        force_scale=(1.5, 2.0),
        pump_fraction=(0.45, 0.7),
        k_energy=(50.0, 100.0),
        energy_offset=(0.1, 0.3),
        catch_cos=(0.92, 0.99),
        k_centre=(5.0, 8.0),
        q_angle=(50.0, 200.0),
        r_force=(0.002, 0.01),
        delay_ms=(5.0, 30.0),
        tremor=(0.3, 1.0),
    ),
}


@dataclass(frozen=True)
class MentorParams:
    """The parameters of one demonstration.

    Attributes
    ----------
    style : str
        Style name (a key of :data:`STYLES`).
    force_scale : float
        Force the mentor plans with, as a multiple of the robot's force limit.
    pump_fraction : float
        Fraction of the planned force used for energy pumping (the rest is left for centring).
    k_energy : float
        Energy-pumping gain, N/J.
    energy_offset : float
        Energy target above the upright-at-rest energy, J.
    catch_cos : float
        The mentor switches from swing to catch when ``cos theta`` exceeds this.
    k_centre : float
        Cart-centring gain during the swing (N/m and N s/m).
    q_angle, r_force : float
        LQR weights on the pole angle and on the force (cart position weight 10, velocity
        weights 1).
    delay_ms : float
        Reaction delay in milliseconds.
    tremor : float
        Standard deviation of the low-pass (50 ms) command noise, N.
    """

    style: str
    force_scale: float
    pump_fraction: float
    k_energy: float
    energy_offset: float
    catch_cos: float
    k_centre: float
    q_angle: float
    r_force: float
    delay_ms: float
    tremor: float


def draw_params(style: str, rng: np.random.Generator) -> MentorParams:
    """Draw one demonstration's parameters for ``style`` from its :class:`StyleRanges`.

    Raises
    ------
    ValueError
        If ``style`` is not a key of :data:`STYLES`.
    """
    ranges = STYLES[check_choice(style, "style", list(STYLES))]
    values = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in asdict(ranges).items()}
    return MentorParams(style=style, **values)


def lqr_gain(model: mujoco.MjModel, q: np.ndarray, r: float, frame_skip: int = 1) -> np.ndarray:
    """Discrete LQR gain for the cart-pole linearised upright at rest.

    Parameters
    ----------
    model : mujoco.MjModel
        The cart-pole model.
    q : ndarray of shape (4,)
        Diagonal state weights on ``(x, theta, x_dot, theta_dot)``.
    r : float
        Weight on the force.
    frame_skip : int, default 1
        Physics steps per control period (the force is held over them).

    Returns
    -------
    ndarray of shape (4,)
        ``K`` such that ``u = -K @ (x, theta, x_dot, theta_dot)``.
    """
    m = copy.deepcopy(model)
    # Dry friction makes the finite-difference force derivative vanish at rest: linearise
    # the model without it.
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    a = np.zeros((2 * m.nv, 2 * m.nv))
    b = np.zeros((2 * m.nv, m.nu))
    mujoco.mjd_transitionFD(m, d, 1e-6, True, a, b, None, None)
    a_step, b_hold = a, b
    for _ in range(check_int(frame_skip, "frame_skip", low=1) - 1):
        a, b = a_step @ a, a_step @ b + b_hold
    qm = np.diag(np.asarray(q, dtype=float))
    rm = np.array([[float(r)]])
    p = scipy.linalg.solve_discrete_are(a, b, qm, rm)
    k = np.linalg.solve(b.T @ p @ b + rm, b.T @ p @ a)
    return k[0]


class PendulumMentor:
    """The mentor's controller for one demonstration.

    Parameters
    ----------
    params : MentorParams
        The demonstration's parameters.
    env : PendulumSwingUpEnv
        The robot (its model gives the LQR design and its force limit the planned force).
    rng : numpy.random.Generator
        Source of the tremor.
    """

    def __init__(
        self, params: MentorParams, env: PendulumSwingUpEnv, rng: np.random.Generator
    ) -> None:
        self.params = params
        self.rng = rng
        self.f_plan = params.force_scale * env.force_limit
        q = np.array([10.0, params.q_angle, 1.0, 1.0])
        self.gain = lqr_gain(env.model, q, params.r_force, env.frame_skip)
        self.delay = max(0, round(params.delay_ms * 1e-3 / env.dt))
        self._alpha = min(1.0, env.dt / 0.05)
        self._tremor_scale = params.tremor * math.sqrt((2.0 - self._alpha) / self._alpha)
        self.reset()

    def reset(self) -> None:
        """Forget the seen states; start in the swing phase."""
        self.phase = SWING
        self._seen: deque[tuple[float, float, float, float, float]] = deque(maxlen=self.delay + 1)
        self._tremor = 0.0

    def act(self, info: Mapping[str, Any]) -> float:
        """Return the force command for the current true state ``info`` (seen with delay)."""
        self._seen.append(
            (
                info["cart_position"],
                info["pole_angle_wrapped"],
                info["cart_velocity"],
                info["pole_velocity"],
                info["pole_energy"],
            )
        )
        x, th, xd, thd, energy = self._seen[0]
        p = self.params
        if self.phase == SWING and math.cos(th) > p.catch_cos:
            self.phase = CATCH
        if self.phase == SWING:
            pump = -p.k_energy * (p.energy_offset - energy) * math.copysign(1.0, thd * math.cos(th))
            lim = p.pump_fraction * self.f_plan
            u = min(max(pump, -lim), lim) - p.k_centre * (x + xd)
        else:
            g = self.gain
            u = -(g[0] * x + g[1] * th + g[2] * xd + g[3] * thd)
        # Stationary std of this first-order filter is params.tremor.
        self._tremor += self._alpha * (
            self._tremor_scale * self.rng.standard_normal() - self._tremor
        )
        u += self._tremor
        return min(max(u, -self.f_plan), self.f_plan)


def demonstrate(
    seed: int, *, style: str | None = None, env_kwargs: Mapping[str, Any] | None = None
) -> Demonstration:
    """Record and label one demonstration.

    Parameters
    ----------
    seed : int
        Seeds the environment (initial state, sensor noise), the style draw, the parameters
        and the tremor: the same seed gives the same demonstration.
    style : str, optional
        A key of :data:`STYLES`; drawn with equal probability from the seed when omitted.
    env_kwargs : dict, optional
        Arguments of :class:`~compskill.tasks.pendulum.env.PendulumSwingUpEnv`.

    Returns
    -------
    Demonstration
        States are observations, controls the commands sent; ``extras["applied_force"]``
        holds the force after the actuator's clipping.
    """
    seed = check_int(seed, "seed", low=0)
    env_seed, mentor_seed = np.random.SeedSequence(seed).generate_state(2, dtype=np.uint32)
    rng = np.random.default_rng(int(mentor_seed))
    style_name = str(rng.choice(sorted(STYLES))) if style is None else style
    params = draw_params(style_name, rng)
    env = PendulumSwingUpEnv(**check_env_kwargs(env_kwargs))
    try:
        return _rollout(env, params, rng, seed, int(env_seed))
    finally:
        env.close()


def _rollout(
    env: PendulumSwingUpEnv,
    params: MentorParams,
    rng: np.random.Generator,
    seed: int,
    env_seed: int,
) -> Demonstration:
    mentor = PendulumMentor(params, env, rng)
    obs, info = env.reset(seed=env_seed)
    hold_steps = max(1, round(HOLD_SECONDS / env.dt))
    patience = min(PATIENCE_SECONDS, env.max_episode_seconds)
    states, controls, applied, phases, angles, carts = [], [], [], [], [], []
    outcome, failure = "t5", None
    held, catch_step, catch_info = 0, None, None
    max_cos = -1.0
    while True:
        u = mentor.act(info)
        if mentor.phase == CATCH and catch_step is None:
            catch_step, catch_info = len(states), dict(info)
        states.append(obs)
        controls.append(u)
        phases.append(mentor.phase)
        obs, _reward, terminated, truncated, info = env.step(np.array([u]))
        applied.append(info["applied_force"])
        angles.append(info["pole_angle_wrapped"])
        carts.append(info["cart_position"])
        max_cos = max(max_cos, math.cos(info["pole_angle"]))
        if terminated:
            outcome, failure = "t4", info["failure"]
            break
        if mentor.phase == CATCH:
            held = held + 1 if info["upright"] else 0
            if held >= hold_steps:
                outcome = "t3"
                break
            if math.cos(info["pole_angle"]) < FALL_COS:
                outcome, failure = "t4", "fall"
                break
        if truncated or info["time"] >= patience:
            outcome, failure = "t5", "timeout"
            break
    n = len(states)
    labels = _labels(
        env,
        outcome=outcome,
        catch_step=catch_step,
        catch_info=catch_info,
        held=held,
        hold_steps=hold_steps,
        angles=np.asarray(angles),
        carts=np.asarray(carts),
        max_cos=max_cos,
        rng=rng,
    )
    metadata = {
        "outcome": outcome,
        "failure": failure,
        "params": asdict(params),
        "planned_force_limit": mentor.f_plan,
        "robot_force_limit": env.force_limit,
        "saturated_fraction": float(np.mean(np.abs(np.asarray(controls)) > env.force_limit)),
        "catch_time": None if catch_step is None else catch_step * env.dt,
        "duration": n * env.dt,
        "max_cart_travel": float(np.max(np.abs(carts))),
        "hold_seconds": HOLD_SECONDS,
        "dt": env.dt,
    }
    return Demonstration(
        times=np.arange(n) * env.dt,
        states=np.asarray(states),
        controls=np.asarray(controls)[:, None],
        transition=np.asarray(phases, dtype=np.int16),
        success=labels["success"],
        score=labels["score"],
        style=params.style,
        seed=seed,
        transition_scores=labels["transition_scores"],
        extras={"applied_force": np.asarray(applied)},
        metadata=metadata,
    )


def _labels(
    env: PendulumSwingUpEnv,
    *,
    outcome: str,
    catch_step: int | None,
    catch_info: Mapping[str, Any] | None,
    held: int,
    hold_steps: int,
    angles: np.ndarray,
    carts: np.ndarray,
    max_cos: float,
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The mentor's judgement, from ground truth, with a little rating noise."""

    def noisy(v: float) -> float:
        return float(np.clip(v + 0.02 * rng.standard_normal(), 0.0, 1.0))

    success = outcome == "t3"
    travel = 1.0 - min(float(np.max(np.abs(carts))) / env.rail_limit, 1.0)
    scores: dict[str, float] = {}
    if catch_step is None or catch_info is None:
        # Never got the pole up: the swing gets credit for the height reached.
        scores["t1"] = noisy(0.3 * 0.5 * (1.0 + max_cos))
        return {
            "success": False,
            "score": noisy(0.25 * 0.5 * (1.0 + max_cos)),
            **{"transition_scores": scores},
        }
    t_swing = catch_step * env.dt
    speed = float(np.clip((6.0 - t_swing) / 4.0, 0.0, 1.0))
    # A good swing arrives slowly: little excess energy left to absorb at the catch.
    gentle = math.exp(-abs(catch_info["pole_energy"]) / 0.1)
    scores["t1"] = noisy(0.4 + 0.6 * (0.5 * speed + 0.5 * gentle))
    balance = angles[catch_step:]
    if success:
        wobble = math.exp(-float(np.sqrt(np.mean(balance[-hold_steps:] ** 2))) / 0.05)
        settle = min(1.0, hold_steps / max(len(balance), 1))
        scores["t2"] = noisy(0.5 + 0.5 * (wobble + settle + travel) / 3.0)
        score = 0.5 + 0.5 * (speed + wobble + settle + travel) / 4.0
    else:
        scores["t2"] = noisy(0.3 * held / hold_steps)
        score = 0.1 + 0.2 * (0.5 * scores["t1"] + 0.5 * held / hold_steps)
    return {"success": success, "score": noisy(score), "transition_scores": scores}


def record_demos(
    n_demos: int,
    seed: int,
    *,
    workers: int | None = None,
    progress: bool = True,
    env_kwargs: dict[str, Any] | None = None,
) -> DemoSet:
    """Record ``n_demos`` labelled demonstrations of the swing-up in parallel.

    Parameters
    ----------
    n_demos : int
        Number of demonstrations (>= 1).
    seed : int
        Experiment seed; demonstration ``i`` uses the ``i``-th child of
        ``numpy.random.SeedSequence(seed).spawn(n_demos)``, so the set does not depend on
        ``workers``.
    workers : int, optional
        Worker processes (``None``: every usable core; 1: in this process).
    progress : bool, default True
        Show a tqdm progress bar.
    env_kwargs : dict, optional
        Arguments of :class:`~compskill.tasks.pendulum.env.PendulumSwingUpEnv`.

    Returns
    -------
    DemoSet
        ``task="pendulum"``, state names :data:`~compskill.tasks.pendulum.env.OBSERVATION_NAMES`,
        control names ``("force",)``, transition names ``t0``-``t5``.

    Raises
    ------
    TypeError, ValueError
        On a bad ``n_demos``, ``seed``, ``workers`` or ``env_kwargs`` (the environment's own
        check names a bad argument before any worker starts).
    """
    seeds = demo_seeds(seed, n_demos)
    kwargs = check_env_kwargs(env_kwargs)
    if workers is not None:
        check_int(workers, "workers", low=1)
    PendulumSwingUpEnv(**kwargs).close()  # validates env_kwargs here, with a clear message
    jobs = [(s, kwargs) for s in seeds]
    demos = run_jobs(_job, jobs, workers=workers, progress=progress, desc="pendulum demos")
    return DemoSet(
        task=TASK,
        state_names=list(OBSERVATION_NAMES),
        control_names=list(CONTROL_NAMES),
        transition_names=list(TRANSITION_NAMES),
        demos=demos,
    )


def _job(job: tuple[int, dict[str, Any]]) -> Demonstration:
    seed, kwargs = job
    return demonstrate(seed, env_kwargs=kwargs)
