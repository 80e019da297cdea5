"""A simulated mentor that demonstrates ball-in-a-cup, and labels its demonstrations.

The mentor moves the cup the way a person does: it watches the ball (its own perception: the
true state, seen with a reaction delay), swings it up, and moves the cup under it as it comes
down. Each demonstration records, at every control tick, what the robot's own senses would have
given (the observation of :class:`~compskill_ball_in_cup.env.BallInCupEnv`, camera and filter
included) beside the mentor's commands, and the labels a person watching would give: success,
an overall score, per-transition scores and the style.

Transitions (the names of ``ball_in_cup.yaml``, in its order): ``t0`` start, ``t1`` catch (the
ball flies above the cup), ``t2`` hold a ball that fell into the cup while swinging, ``t3``
swing, ``t4`` hold the caught ball, ``t5`` missed, ``t6`` timeout, ``t7`` success (held for
:data:`HOLD_PHASE_SECONDS`), ``t8`` dropped. Every recorded step is in ``t1``-``t4``;
``metadata["outcome"]`` is the transition that ended the demonstration.

Control laws (the mentor's; compskill never sees them, only their commands)
----------------------------------------------------------------------------
The ball's angle ``phi`` is that of the string from hanging (positive towards +x); ``E`` is the
ball's energy per unit mass, ``|v|^2 / 2 + g z`` with ``z`` its height over the anchor. The cup
is driven through its springs: ``F = k q + c q_dot + m a_ref`` for a wanted acceleration.

* ``pump`` (swing, t3): the cup's velocity follows ``-K sin(phi) clip(k_E (E* - E), -1, 1)``
  with a light pull back to the middle, and the cup rises while the ball passes under it and
  drops while it is out to a side (``A_z cos 2 phi``): two pumps a swing, as on a playground
  swing. The ball climbs over two or three swings until its string goes slack above the cup.
* ``jerk`` (swing, t3): one hard pull straight up at up to :data:`JERK_FORCE_SCALE` times the
  robot's motor range, so that the string throws the ball up, then the cup brakes and steps
  aside to let the ball fly past it: a toss a person's wrist makes, which the robot's motors
  cannot.
* catch (t1), once the ball flies free on a path whose top is above
  :attr:`MentorParams.go_height`: the cup's x goes a little ahead of the ball's
  (``lead`` seconds of its horizontal velocity) and moves with it, so that the ball drops into
  the cup from above: ``a = kp (x_ball + lead v_ball - x) + kd (v_ball - v)``; the cup's
  height is held. Now and then (:data:`BLUNDER_RATE`) the mentor blunders and aims the catch
  :data:`WIDE_AIM` off the ball: a demonstration set then holds failures to learn from.
* hold (t4, or t2 for a ball that fell in while swinging): the catch's law goes on for
  :data:`HOLD_PHASE_SECONDS` once the ball is in the cup.

Imperfection: the reaction delay, a low-pass tremor on the commands and every gain drawn at
random for each demonstration (:data:`STYLES`).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from compskill.data import Demonstration, DemoSet
from compskill.data.recording import check_env_kwargs, demo_seeds, run_jobs
from compskill_ball_in_cup.env import (
    CONTROL_NAMES,
    MAX_CTRL_LIMIT,
    OBSERVATION_NAMES,
    BallInCupEnv,
    _real,
)

__all__ = [
    "BLUNDER_RATE",
    "CATCH_SECONDS",
    "HOLD_PHASE_SECONDS",
    "HOLD_SECONDS",
    "IN_CUP_HALF_WIDTH",
    "IN_CUP_TOP",
    "JERK_FORCE_SCALE",
    "JERK_SHARE",
    "STYLES",
    "TASK",
    "TRANSITION_NAMES",
    "WIDE_AIM",
    "CupMentor",
    "MentorParams",
    "demonstrate",
    "draw_params",
    "mentor_env_kwargs",
    "record_demos",
]

TASK = "ball_in_cup"
TRANSITION_NAMES: tuple[str, ...] = ("t0", "t1", "t2", "t3", "t4", "t5", "t6", "t7", "t8")
#: The mentor's phases, as indices of :data:`TRANSITION_NAMES`: the catch of a flying ball, the
#: hold of one that fell into the cup while swinging, the swing, the hold after a catch.
CATCH, FELL_IN, SWING, HOLD = 1, 2, 3, 4
#: The ball "in the cup" as the mentor and the skill file's conditions see it: its centre
#: within ``IN_CUP_HALF_WIDTH`` of the cup's axis and between the anchor and ``IN_CUP_TOP``
#: over it (m; the rim is at 0.116).
IN_CUP_HALF_WIDTH = 0.03
IN_CUP_TOP = 0.1
#: The judge's success: the ball in dm_control's target over the last this many seconds.
HOLD_SECONDS = 0.5
#: The mentor holds the ball in the cup this long after it fell in (t2, t4): the judge's half
#: second after the ball has settled from the rim to the bottom (at most 0.2 s).
HOLD_PHASE_SECONDS = 0.7
#: A catch (t1) that has not put the ball into the cup after this long has missed (t5).
CATCH_SECONDS = 1.2
#: The mentor gives up (t6) after this long without a catch.
PATIENCE_SECONDS = 6.0
#: The ball this far below the anchor during the catch has fallen past the cup (t5), m.
FALL_Z = -0.15
#: The ``jerk`` style's motor range, in multiples of the robot's.
JERK_FORCE_SCALE = 3.0
G = 9.81


@dataclass(frozen=True)
class MentorParams:
    """One demonstration's parameters (drawn by :func:`draw_params`).

    Attributes
    ----------
    style : str
        ``"pump"`` or ``"jerk"``.
    force_scale : float
        The motor range the mentor plans with, in multiples of the robot's.
    k_swing : float
        ``K`` of the pumping law (m/s), or the jerk's strength (fraction of its range).
    k_energy : float
        ``k_E`` (kg/J): how sharply the pumping stops at ``E*``.
    energy : float
        ``E*`` (J/kg), the ball's energy the swing aims at.
    lift : float
        ``A_z`` (m), the cup's rise and fall while pumping.
    go_height : float
        The catch starts when the ball flies free (its string slack) above the anchor on a path
        that rises to at least this height over the anchor (m).
    lead : float
        How far ahead of the ball the catch aims (s of the ball's horizontal velocity).
    kp, kd : float
        The catch's position (1/s^2) and velocity (1/s) gains.
    delay_ms : float
        Reaction delay (ms).
    tremor : float
        Standard deviation of the tremor on the commands (control units).
    aim : float
        The catch's aim off the ball (m): 0, or :data:`WIDE_AIM` in a blunder (drawn for a
        demonstration with probability :data:`BLUNDER_RATE`), so that a demonstration set
        holds the failures the critic learns from.
    """

    style: str
    force_scale: float
    k_swing: float
    k_energy: float
    energy: float
    lift: float
    go_height: float
    lead: float
    kp: float
    kd: float
    delay_ms: float
    tremor: float
    aim: float = 0.0


# What the two styles share: the energy aimed at, the catch, the reaction and the tremor.
_SHARED: dict[str, tuple[float, float]] = {
    "k_energy": (2.5, 3.5),
    "energy": (2.8, 3.2),
    "lift": (0.03, 0.06),
    "go_height": (0.17, 0.2),
    "lead": (0.02, 0.04),
    "kp": (800.0, 1200.0),
    "kd": (30.0, 50.0),
    "delay_ms": (0.0, 20.0),
    "tremor": (0.0, 0.03),
}

#: Uniform ranges ``(low, high)`` of the parameters, by style; ``force_scale`` is fixed.
STYLES: dict[str, dict[str, tuple[float, float]]] = {
    "pump": {"force_scale": (1.0, 1.0), "k_swing": (1.2, 1.8), **_SHARED},
    "jerk": {"force_scale": (JERK_FORCE_SCALE, JERK_FORCE_SCALE), "k_swing": (0.8, 1.0), **_SHARED},
}


#: The chance that a demonstration's catch is a blunder, aimed :data:`WIDE_AIM` off the ball.
BLUNDER_RATE = 0.15
#: How far off the ball a blundered catch aims (m): past the cup's half width.
WIDE_AIM = 0.07


def draw_params(style: str, rng: np.random.Generator) -> MentorParams:
    """One demonstration's parameters for ``style``, drawn from :data:`STYLES` (and, with
    probability :data:`BLUNDER_RATE`, a catch aimed :data:`WIDE_AIM` to a random side).

    Raises
    ------
    TypeError
        If ``style`` is not a string or ``rng`` not a ``numpy.random.Generator``.
    ValueError
        If ``style`` is not a key of :data:`STYLES`.
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
    if not isinstance(style, str):
        raise TypeError(f"style: expected one of {sorted(STYLES)}, got {style!r}")
    if style not in STYLES:
        raise ValueError(f"style: expected one of {sorted(STYLES)}, got {style!r}")
    values = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in STYLES[style].items()}
    blunder = rng.uniform() < BLUNDER_RATE
    side = 1.0 if rng.uniform() < 0.5 else -1.0
    return MentorParams(style=style, aim=side * WIDE_AIM if blunder else 0.0, **values)


def mentor_env_kwargs(style: str, env_kwargs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The body the mentor demonstrates ``style`` with: the robot's (``env_kwargs``) with the
    motor range the style plans with (the ``jerk`` style's hand is stronger).

    Raises
    ------
    TypeError
        If ``style`` is not a string or ``env_kwargs["ctrl_limit"]`` not a number.
    ValueError
        If ``style`` is not a key of :data:`STYLES`, or the style's motor range (``ctrl_limit``
        times its ``force_scale``) is beyond the environment's (100).
    """
    if not isinstance(style, str):
        raise TypeError(f"style: expected one of {sorted(STYLES)}, got {style!r}")
    if style not in STYLES:
        raise ValueError(f"style: expected one of {sorted(STYLES)}, got {style!r}")
    kw = dict(env_kwargs or {})
    scale = STYLES[style]["force_scale"][0]
    name = f"env_kwargs['ctrl_limit'] (the {style} style plans with {scale:g} times it)"
    robot = _real(kw.get("ctrl_limit", 1.0), name, 0.0, MAX_CTRL_LIMIT / scale, low_open=True)
    kw["ctrl_limit"] = robot * scale
    return kw


class CupMentor:
    """The mentor's controller for one demonstration (module docstring).

    Parameters
    ----------
    params : MentorParams
    env : BallInCupEnv
        The body it moves (its model's springs, its control period).
    robot_limit : float
        The robot's motor range; the mentor plans with ``force_scale`` times it.
    rng : numpy.random.Generator
        Source of the tremor.
    """

    def __init__(
        self,
        params: MentorParams,
        env: BallInCupEnv,
        robot_limit: float,
        rng: np.random.Generator,
    ) -> None:
        self.params = params
        self.cup = env.cup
        self.dt = env.dt
        self.limit = params.force_scale * robot_limit
        self.mass = float(env.model.body_mass[env.cup.cup_body])
        self.delay = max(0, round(params.delay_ms * 1e-3 / env.dt))
        self._alpha = min(1.0, env.dt / 0.05)
        self._tremor_scale = params.tremor * math.sqrt((2.0 - self._alpha) / self._alpha)
        self.rng = rng
        self.reset()

    def reset(self) -> None:
        """Start a demonstration: swinging, nothing seen yet."""
        self.phase = SWING
        self.t = 0.0
        self.phase_t = 0.0
        self._seen: deque[tuple[float, ...]] = deque(maxlen=self.delay + 1)
        self._tremor = np.zeros(2)
        self._jerk_started: float | None = None
        self._rest_z: float | None = None

    def _force(self, q: float, v: float, accel: float) -> float:
        """The motor command (control units) that gives the cup ``accel`` on its spring."""
        c = self.cup
        return (c.stiffness * q + c.damping * v + self.mass * accel) / c.gear

    def _hold(self, q: float, v: float, target: float, kp: float, kd: float) -> float:
        """The command that holds the cup's joint at ``target`` against its spring, with a
        stiffness ``kp`` (N/m) and damping ``kd`` (N s/m) of the mentor's arm."""
        c = self.cup
        return (c.stiffness * q + kp * (target - q) - kd * v) / c.gear

    def act(self, info: Mapping[str, Any]) -> np.ndarray:
        """The command for the true state in ``info``, seen ``delay_ms`` late."""
        x, z, vx, vz = info["cup_true"]
        rx, rz = info["ball_true"]
        bvx, bvz = info["ball_vel_true"]
        self._seen.append((x, z, vx, vz, rx, rz, bvx, bvz, float(info["string_slack"])))
        x, z, vx, vz, rx, rz, bvx, bvz, slack = self._seen[0]
        if self._rest_z is None:
            self._rest_z = z
        p = self.params
        c = self.cup
        apex = rz + max(bvz, 0.0) ** 2 / (2.0 * G)
        # A tossed ball flies up past the cup's side: it is caught once it is above the rim.
        low = c.rim_offset + c.ball_radius if p.style == "jerk" else 0.05
        phase = self.phase
        in_cup = abs(rx) < IN_CUP_HALF_WIDTH and 0.0 < rz < IN_CUP_TOP
        if self.phase == SWING and slack and in_cup:
            self.phase = FELL_IN  # it fell into the cup on its own: keep it there
        elif self.phase == SWING and slack and rz > low and apex > p.go_height:
            self.phase = CATCH
        elif self.phase == CATCH and in_cup:
            self.phase = HOLD
        if self.phase != phase:
            self.phase_t = 0.0
        if self.phase == SWING:
            u = self._swing(x, z, vx, vz, rx, rz, bvx, bvz)
        else:
            u = self._catch(x, z, vx, vz, rx, rz, bvx, bvz)
        self._tremor += self._alpha * (
            self._tremor_scale * self.rng.standard_normal(2) - self._tremor
        )
        self.t += self.dt
        self.phase_t += self.dt
        return np.clip(u + self._tremor, -self.limit, self.limit)

    def _swing(self, x, z, vx, vz, rx, rz, bvx, bvz) -> np.ndarray:
        p = self.params
        phi = math.atan2(rx, -rz)
        energy = 0.5 * (bvx * bvx + bvz * bvz) + G * rz
        gain = min(max(p.k_energy * (p.energy - energy), -1.0), 1.0)
        rest = self._rest_z if self._rest_z is not None else z
        if p.style == "jerk":
            return self._jerk(x, z, vx, vz, rx, rest)
        vref = -p.k_swing * math.sin(phi) * gain - 0.3 * x
        # velocity tracking through the spring: 5 N per m/s of error
        ux = self._force(x, vx, 0.0) + 5.0 * (vref - vx) / self.cup.gear
        zref = rest + p.lift * math.cos(2.0 * min(abs(phi), math.pi / 2)) * max(gain, 0.0)
        uz = self._hold(z, vz, zref, 100.0, 4.0)
        return np.array([ux, uz])

    def _jerk(self, x, z, vx, vz, rx, rest) -> np.ndarray:
        """One hard pull up, then the cup steps aside and lets the ball fly past it (the energy
        is not aimed at: one pull gives what it gives)."""
        p = self.params
        lim = self.limit
        if self._jerk_started is None:
            self._jerk_started = self.t
            self._side = 1.0 if rx <= 0 else -1.0  # away from the ball's side
            self._aside = x + rx + self._side * 0.11  # the cup's x beside the ball's path
        s = self.t - self._jerk_started
        if s < 0.07:  # the pull: straight up, hard, so the string throws the ball up
            return np.array([self._force(x, vx, 0.0), p.k_swing * lim])
        if s < 0.11:  # brake (the string goes slack, the ball flies on) and step aside
            return np.array([self._side * p.k_swing * lim, -p.k_swing * lim])
        # hold the cup aside and low until the ball is above it
        ux = self._force(x, vx, 400.0 * (self._aside - x) - 40.0 * vx)
        uz = self._hold(z, vz, rest - 0.03, 100.0, 4.0)
        return np.array([ux, uz])

    def _catch(self, x, z, vx, vz, rx, rz, bvx, bvz) -> np.ndarray:
        p = self.params
        # the cup's x a little ahead of the ball's, moving with it: the ball drops in from above
        ux = self._force(x, vx, p.kp * (rx + p.lead * bvx + p.aim) + p.kd * (bvx - vx))
        rest = self._rest_z if self._rest_z is not None else z
        uz = self._hold(z, vz, rest, 40.0, 3.0)
        return np.array([ux, uz])


#: The share of demonstrations in the ``jerk`` style when the style is drawn.
JERK_SHARE = 0.25


def demonstrate(
    seed: int,
    *,
    style: str | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    jerk_share: float = JERK_SHARE,
    perceive: Callable[[np.ndarray, Mapping[str, Any]], Mapping[str, Any]] | None = None,
) -> Demonstration:
    """Record and label one demonstration.

    Parameters
    ----------
    seed : int
        Seeds the start, the camera, the style draw, the parameters and the tremor: the same
        seed gives the same demonstration.
    style : str, optional
        A key of :data:`STYLES`; drawn from the seed when omitted, ``jerk`` with probability
        ``jerk_share``.
    env_kwargs : dict, optional
        Arguments of the robot's :class:`~compskill_ball_in_cup.env.BallInCupEnv`; the mentor's
        body is the same but for the style's motor range (:func:`mentor_env_kwargs`).
    jerk_share : float, default :data:`JERK_SHARE`
        In [0, 1].
    perceive : callable, optional
        What the mentor sees, ``perceive(obs, info) -> info``-like mapping (``cup_true``,
        ``ball_true``, ``ball_vel_true``, ``string_slack``): default the true state in
        ``info``. A study may hand it the robot's own observation instead
        (``experiments/ball_in_cup_camera.py``); the labels are the truth's either way.

    Returns
    -------
    Demonstration
        States are the robot's observations, controls the mentor's commands (beyond the
        robot's range in the ``jerk`` style); ``extras["applied"]`` holds them after the
        mentor's own motors' range.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed: expected an int >= 0, got {seed!r}")
    env_seed, mentor_seed = np.random.SeedSequence(int(seed)).generate_state(2, dtype=np.uint32)
    rng = np.random.default_rng(int(mentor_seed))
    share = _share(jerk_share)
    if style is None:
        style = "jerk" if rng.uniform() < share else "pump"
    params = draw_params(style, rng)
    robot_kwargs = check_env_kwargs(env_kwargs)
    mentor_kwargs = mentor_env_kwargs(style, robot_kwargs)  # names a bad ctrl_limit
    robot_limit = float(robot_kwargs.get("ctrl_limit", 1.0))
    env = BallInCupEnv(**mentor_kwargs)
    try:
        return _rollout(env, params, robot_limit, rng, int(seed), int(env_seed), perceive)
    finally:
        env.close()


def _share(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"jerk_share: expected a number in [0, 1], got {value!r}")
    if not 0.0 <= float(value) <= 1.0:
        raise ValueError(f"jerk_share: expected a number in [0, 1], got {value!r}")
    return float(value)


def _rollout(
    env: BallInCupEnv,
    params: MentorParams,
    robot_limit: float,
    rng: np.random.Generator,
    seed: int,
    env_seed: int,
    perceive: Callable[[np.ndarray, Mapping[str, Any]], Mapping[str, Any]] | None = None,
) -> Demonstration:
    mentor = CupMentor(params, env, robot_limit, rng)
    obs, info = env.reset(seed=env_seed)
    hold_steps = max(1, round(HOLD_SECONDS / env.dt))
    patience = min(PATIENCE_SECONDS, env.max_episode_seconds)
    states, controls, applied, phases, heights = [], [], [], [], []
    outcome, failure = "t6", "timeout"
    held, catch_step, catch_info, landed = 0, None, None, None
    while True:
        u = mentor.act(info if perceive is None else perceive(obs, info))
        if mentor.phase != SWING and catch_step is None:
            catch_step, catch_info = len(states), dict(info)
        states.append(obs)
        controls.append(u)
        phases.append(mentor.phase)
        obs, _reward, terminated, truncated, info = env.step(u)
        applied.append(info["applied"])
        heights.append(info["ball_true"][1])
        if terminated:
            outcome, failure = "t5", info["failure"]
            break
        if mentor.phase == CATCH:
            if info["ball_true"][1] < FALL_Z:
                outcome, failure = "t5", "missed"
                break
            if mentor.phase_t >= CATCH_SECONDS - 1e-9:
                outcome, failure = "t5", "not_in_cup"
                break
        elif mentor.phase in (HOLD, FELL_IN):
            if landed is None:
                landed = len(states) - catch_step
            held = held + 1 if info["in_cup"] else 0
            rx, rz = info["ball_true"]
            if not (abs(rx) < IN_CUP_HALF_WIDTH and 0.0 < rz < IN_CUP_TOP):
                outcome, failure = "t8", "dropped"
                break
            if mentor.phase_t >= HOLD_PHASE_SECONDS - 1e-9:
                ok = held >= hold_steps  # dm_control's target over the judge's last 0.5 s
                outcome, failure = ("t7", None) if ok else ("t8", "not_in_target")
                break
        if truncated or info["time"] >= patience:
            break
    n = len(states)
    labels = _labels(
        outcome=outcome,
        catch=TRANSITION_NAMES[phases[catch_step]] if catch_step is not None else "t1",
        hold="t2" if FELL_IN in phases else "t4",
        swing_s=(catch_step if catch_step is not None else n) * env.dt,
        catch_info=catch_info,
        landed_s=None if landed is None else landed * env.dt,
        held=held,
        hold_steps=hold_steps,
        max_height=float(np.max(heights)) if heights else -1.0,
        cup=env.cup,
        rng=rng,
    )
    ctrl = np.asarray(controls)
    metadata = {
        "outcome": outcome,
        "failure": failure,
        "params": asdict(params),
        "mentor_ctrl_limit": env.ctrl_limit,
        "robot_ctrl_limit": robot_limit,
        "beyond_robot_fraction": float(np.mean(np.any(np.abs(ctrl) > robot_limit + 1e-9, axis=1))),
        "catch_time": None if catch_step is None else catch_step * env.dt,
        "duration": n * env.dt,
        "max_height": float(np.max(heights)) if heights else None,
        "dt": env.dt,
    }
    return Demonstration(
        times=np.arange(n) * env.dt,
        states=np.asarray(states),
        controls=ctrl,
        transition=np.asarray(phases, dtype=np.int16),
        success=labels["success"],
        score=labels["score"],
        style=params.style,
        seed=seed,
        transition_scores=labels["transition_scores"],
        extras={"applied": np.asarray(applied)},
        metadata=metadata,
    )


def _labels(
    *,
    outcome: str,
    catch: str,
    hold: str,
    swing_s: float,
    catch_info: Mapping[str, Any] | None,
    landed_s: float | None,
    held: int,
    hold_steps: int,
    max_height: float,
    cup: Any,
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The mentor's judgement, from the ground truth, with a little rating noise: the swing's
    (``t3``), the catch's (``t1``, for a caught throw) and the hold's (``hold``: ``t4`` after a
    catch, ``t2`` for a ball that fell in) scores."""

    def noisy(v: float) -> float:
        return float(np.clip(v + 0.02 * rng.standard_normal(), 0.0, 1.0))

    rim = cup.rim_offset
    scores: dict[str, float] = {}
    if catch_info is None:  # never got the ball over the cup: credit for the height reached
        reach = float(
            np.clip((max_height + cup.string_length) / (rim + cup.string_length), 0.0, 1.0)
        )
        scores["t3"] = noisy(0.3 * reach)
        return {"success": False, "score": noisy(0.2 * reach), "transition_scores": scores}
    quick = float(np.clip((PATIENCE_SECONDS - swing_s) / (PATIENCE_SECONDS - 1.0), 0.0, 1.0))
    # A good swing throws the ball just over the rim: little height to lose in the cup.
    over = catch_info["ball_true"][1] - rim
    soft = math.exp(-max(over, 0.0) / 0.15)
    scores["t3"] = noisy(0.5 + 0.5 * (0.5 * quick + 0.5 * soft))
    success = outcome == "t7"
    fast_catch = 0.0 if landed_s is None else math.exp(-landed_s / 0.6)
    if catch == "t1":  # a caught throw: the catch is judged by how soon the ball was in
        scores["t1"] = noisy(0.6 + 0.4 * fast_catch if landed_s is not None else 0.1)
    if landed_s is not None:  # the hold, by how long the ball stayed in
        scores[hold] = noisy(0.6 + 0.4 * held / hold_steps if success else 0.3 * held / hold_steps)
    if success:
        score = 0.5 + 0.5 * (quick + soft + fast_catch) / 3.0
    else:
        score = 0.1 + 0.2 * (0.5 * scores["t3"] + 0.5 * held / hold_steps)
    return {"success": success, "score": noisy(score), "transition_scores": scores}


def record_demos(
    n_demos: int,
    seed: int,
    *,
    workers: int | None = None,
    progress: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    jerk_share: float | None = None,
) -> DemoSet:
    """Record ``n_demos`` labelled demonstrations in parallel (``compskill record``).

    Parameters
    ----------
    n_demos : int
        Number of demonstrations (>= 1).
    seed : int
        Experiment seed; demonstration ``i`` uses the ``i``-th of
        :func:`compskill.data.recording.demo_seeds`, so the set does not depend on ``workers``.
    workers : int, optional
        Worker processes (None: every usable core; 1: in this process).
    progress : bool, default True
        Show a progress bar.
    env_kwargs : dict, optional
        Arguments of the robot's :class:`~compskill_ball_in_cup.env.BallInCupEnv`.
    jerk_share : float, optional
        The chance of the ``jerk`` style for each demonstration (default :data:`JERK_SHARE`).

    Returns
    -------
    DemoSet
        ``task="ball_in_cup"``, the env's observation and control names, ``t0``-``t8``.

    Raises
    ------
    TypeError, ValueError
        On a bad argument (the environment's own check names a bad ``env_kwargs`` entry
        before any worker starts).
    """
    if isinstance(workers, bool) or (
        workers is not None and (not isinstance(workers, int) or workers < 1)
    ):
        raise ValueError(f"workers: expected None or an int >= 1, got {workers!r}")
    share = _share(JERK_SHARE if jerk_share is None else jerk_share)
    seeds = demo_seeds(seed, n_demos)
    kwargs = check_env_kwargs(env_kwargs)
    BallInCupEnv(**kwargs).close()  # a bad argument is named here, before any worker starts
    for style in [s for s, p in (("pump", 1.0 - share), ("jerk", share)) if p > 0.0]:
        mentor_env_kwargs(style, kwargs)  # and a motor range the mentor's body cannot have
    jobs = [(s, kwargs, share) for s in seeds]
    demos = run_jobs(_job, jobs, workers=workers, progress=progress, desc="ball-in-cup demos")
    return DemoSet(
        task=TASK,
        state_names=list(OBSERVATION_NAMES),
        control_names=list(CONTROL_NAMES),
        transition_names=list(TRANSITION_NAMES),
        demos=demos,
    )


def _job(job: tuple[int, dict[str, Any], float]) -> Demonstration:
    seed, kwargs, share = job
    return demonstrate(seed, env_kwargs=kwargs, jerk_share=share)
