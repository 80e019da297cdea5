"""A simulated mentor for the nunchaku flipping challenge, and replays of its demonstrations.

The mentor demonstrates on its own body: the same simulated arm, hand and nunchaku as the
robot (:class:`compskill.tasks.nunchaku.env.NunchakuFlipEnv`) with joint speed limits
:data:`MENTOR_SPEED_SCALE` = 3 times the robot's (a human wrist is about three times faster
than the robot's joints). It has two styles (paper Section IV):

``"fast"``
    energy pumping at mentor speeds ended by a "jerk-up" of the fist, then a post-release
    motion at mentor speeds (well beyond the robot's limits): stick 2 goes over the top fast
    and the chain rolls stick 1 around the back of the fist.
``"back_and_forth"``
    energy pumping within the robot's limits (commands at most 0.8x, the post-release motion
    at most 0.95x the robot's joint speed limits).

Each demonstration swings up under closed-loop control on ground truth (with per-demonstration
random variation of the pumping gain, the trigger angle and the jerk), and at the trigger
(stick 2 rising past horizontal) searches, on a private copy of the model started from the
current state, for the release time and post-release fist motion that flip and catch stick 1
*with margin* (:mod:`compskill.tasks.nunchaku._search`): a candidate must also catch with the
release 5 ms earlier or later and under two draws of noise on its joint commands. The decision
therefore depends on the state, as it must: one fixed motion does not transfer between
swing-ups.

With ``catch="feedback"`` (issue 16) the mentor catches by feedback instead: from a flip of
240 deg it watches the stick (its own perception: the simulation's true stick state) and moves
its fist to meet it (:mod:`compskill.tasks.nunchaku._tracking`), within the style's speed
limits, and the search shapes the throw for that catch. Such a demonstration is recorded on
``compskill/NunchakuFlip-v1``: its states hold, beside the paper's senses, what the robot's
camera and predictive filter gave at each tick.

What is recorded is what the robot could learn from: the observations (robot-sensed), the
commands, the Fig. 5 transition active at each step (``t0`` start, ``t1`` swing, ``t2`` hand
release, ``t3`` back-palm contact control, ``t4`` regrasp, ``t5`` stop on success, ``t6``/``t7``/
``t8`` stops into failure), the mentor's labels (success, score, a score per subprocedure, style)
and, for a contextual policy, the chosen motion's parameters (``extras["plan_params"]``, from
the trigger on; names in ``metadata["plan_param_names"]``) with the trigger step in the
metadata.

Labels
------
``score``: successful demonstrations 0.6 + 0.4 x (fraction of the four perturbed rollouts of
the chosen motion that also caught); failed ones at most 0.5 (0.5 x the mean of the swing,
release and rolling scores). ``transition_scores``: ``t1`` the swing's energy at the trigger
relative to what reaches the top (capped at 1); ``t2`` the flip reached after the release over
90 deg (capped at 1); ``t3`` the flip reached over 300 deg (capped at 1); ``t4`` 0.7 + 0.075 per
perturbed catch for a success, else at most 0.5 from how close the stick came to the palm.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from compskill._validation import check_choice, check_int
from compskill.data import Demonstration, DemoSet
from compskill.data.recording import check_env_kwargs, demo_seeds, run_jobs
from compskill.tasks.nunchaku._library import PLAN_LIBRARY
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._plan import GRIP_DELAY, PLAN_NAMES, READY, Plan, rollout
from compskill.tasks.nunchaku._replay import (
    MENTOR_SPEED_SCALE,
    _shift_release,
    check_margin,
    mentor_env_kwargs,
    play_open_loop,
    replay,
    replay_on_robot,
)
from compskill.tasks.nunchaku._search import COMMAND_NOISE, SHIFT_MS, search_plan
from compskill.tasks.nunchaku._swing import SwingParams, SwingUp, natural_frequency2
from compskill.tasks.nunchaku._tracking import (
    START_FLIP,
    CatchTracker,
    stick_state_of,
    zone_depth,
)
from compskill.tasks.nunchaku.env import (
    ACTION_NAMES,
    OBSERVATION_NAMES,
    NunchakuFlipCameraEnv,
    NunchakuFlipEnv,
)
from compskill.tasks.nunchaku.vision import CAMERA_OBSERVATION_NAMES

__all__ = [
    "DEFAULT_BUDGET",
    "MENTOR_SPEED_SCALE",
    "STYLES",
    "TRANSITION_NAMES",
    "check_margin",
    "demonstrate",
    "mentor_env_kwargs",
    "mistimed",
    "mistimed_attempts",
    "record_demos",
    "record_feedback_demos",
    "replay",
    "replay_on_robot",
    "replay_trials",
]

STYLES: tuple[str, ...] = ("fast", "back_and_forth")
#: How the mentor catches (:func:`demonstrate`'s ``catch``).
CATCHES: tuple[str, ...] = ("plan", "feedback")
TRANSITION_NAMES: tuple[str, ...] = tuple(f"t{i}" for i in range(9))
T0, T1, T2, T3, T4, T5, T6, T7, T8 = range(9)


#: Candidates of the per-demonstration search after the library, per style.
DEFAULT_BUDGET: dict[str, int] = {"fast": 96, "back_and_forth": 64}
_SPREAD = np.r_[0.05, np.deg2rad(10.0), [0.06, 0.06, 0.8] * 4]


@dataclass(frozen=True)
class _Style:
    swing: SwingParams
    robot_limited: bool  # commands kept within the robot's limits


def _style(style: str, rng: np.random.Generator) -> _Style:
    """The style's controller with this demonstration's random variation."""
    common = {
        "gain": float(rng.uniform(3.5, 4.5)),
        "centring": float(rng.uniform(0.8, 1.2)),
    }
    if style == "fast":
        swing = SwingParams(
            jerk=True,
            jerk_angle=float(np.deg2rad(rng.uniform(55.0, 65.0))),
            jerk_speed=float(rng.uniform(1.8, 2.2)),
            jerk_time=0.08,
            **common,
        )
        return _Style(swing, robot_limited=False)
    swing = SwingParams(trigger_angle=float(np.deg2rad(rng.uniform(95.0, 110.0))), **common)
    return _Style(swing, robot_limited=True)


def _robot_caps(env: NunchakuFlipEnv) -> np.ndarray:
    return env.physics.limits.velocity_caps / MENTOR_SPEED_SCALE


def demonstrate(
    seed: int,
    style: str,
    *,
    env_kwargs: Mapping[str, Any] | None = None,
    budget: int | None = None,
    margin_check: bool = True,
    catch: str = "plan",
) -> Demonstration:
    """Record one demonstration on the mentor body.

    Parameters
    ----------
    seed : int
        Seeds the environment's reset, the style's variation and the search.
    style : {"fast", "back_and_forth"}
    env_kwargs : dict, optional
        The robot's environment arguments (the mentor body triples the speed limits).
    budget : int, optional
        Candidates of the post-trigger search after the library (default
        :data:`DEFAULT_BUDGET` of the style: the fast style's searches need more).
    margin_check : bool, default True
        Replay a success with the release shifted by +-5 ms and with command noise, and store
        the outcomes in ``metadata["margin"]``.
    catch : {"plan", "feedback"}, default "plan"
        ``"plan"``: the searched plan's fist motion to the end, the hand cupped at its flip
        angle. ``"feedback"``: the mentor watches the stick and catches it by feedback
        (:class:`~compskill.tasks.nunchaku._tracking.CatchTracker` on the true stick state,
        its own perception, from a flip of 240 deg, labelled ``t4``); the search then shapes
        the throw for that catch, and the demonstration is recorded on
        ``compskill/NunchakuFlip-v1`` (:class:`NunchakuFlipCameraEnv`, ``env_kwargs["camera"]``
        its camera), so that its states hold what the robot's camera and filter would have
        given at each tick. The margin check then replays the plan with the tracker.

    Returns
    -------
    Demonstration
    """
    seed = check_int(seed, "seed", low=0)
    check_choice(style, "style", STYLES)
    check_choice(catch, "catch", CATCHES)
    budget = DEFAULT_BUDGET[style] if budget is None else check_int(budget, "budget", low=1)
    return _perform(seed, style, env_kwargs, budget, margin_check, catch)


def _perform(
    seed: int,
    style: str,
    env_kwargs: Mapping[str, Any] | None,
    budget: int,
    margin_check: bool,
    catch: str,
    theta: np.ndarray | None = None,
    release_shift: int = 0,
) -> Demonstration:
    """:func:`demonstrate`'s recording; with ``theta`` the plan is given (no search) and its
    release moved by ``release_shift`` steps (a mistimed attempt of a feedback catch)."""
    t_start = time.perf_counter()
    rng = np.random.default_rng(np.random.SeedSequence([seed, STYLES.index(style)]))
    st = _style(style, rng)
    kw = mentor_env_kwargs(env_kwargs)
    feedback = catch == "feedback"
    if not feedback and "camera" in kw:
        raise ValueError('env_kwargs: "camera" is for catch="feedback" (the -v1 observation)')
    env = NunchakuFlipCameraEnv(**kw) if feedback else NunchakuFlipEnv(**kw)
    obs, info = env.reset(seed=seed)
    ph = env.physics
    mentor_caps = ph.limits.velocity_caps
    robot_caps = _robot_caps(env)
    swing = SwingUp(ph, st.swing, robot_caps if st.robot_limited else mentor_caps)
    plan_caps = robot_caps * 0.95 if st.robot_limited else mentor_caps
    tracker = CatchTracker(plan_caps, zone_depth(ph)) if feedback else None
    tracking: float | None = None  # the stick's relative angle to catch at, once tracking
    states, controls, labels = [], [], []
    plan: Plan | None = None
    found = None
    trigger_step = release_step = close_step = catch_step = None
    energy_ratio = 0.0
    hand = 1.0
    k = 0
    done = False
    while not done:
        step = len(controls)
        if plan is None:
            cmd = swing.act()
            if cmd is None:
                energy_ratio = min(
                    1.0,
                    0.5 * swing.rate**2 / (natural_frequency2(ph) * (np.cos(swing.psi) + 1.0)),
                )
                trigger_step = step
                state = trigger_state = ph.get_state()
                q0, dq0 = ph.arm_q(), ph.arm_dq()
                sph = NunchakuPhysics(ph.params, ph.limits, ph.rule)
                if theta is None:
                    found = search_plan(
                        sph,
                        state,
                        q0,
                        dq0,
                        plan_caps,
                        np.array(PLAN_LIBRARY),
                        _SPREAD,
                        rng,
                        budget=budget,
                        target=2.0,
                        tracker=tracker,
                    )
                plan = Plan(found.theta if theta is None else theta, q0, dq0)
                k = 0
        if plan is not None:
            if k == max(0, round(plan.release_delay / env.dt) + release_shift):
                hand = 0.0
            in_flight = close_step is None and ph.phase == "flight"
            if in_flight and abs(ph.flip()) >= (START_FLIP if feedback else plan.close_flip):
                close_step, hand = step, READY
                if feedback:
                    tracking = ph.rel0 + math.copysign(2.0 * math.pi, ph.flip())
            if catch_step is not None and step - catch_step >= GRIP_DELAY:
                hand = 1.0
            if tracker is not None and tracking is not None:
                cmd = tracker.command(ph.arm_q(), stick_state_of(ph), tracking)
            else:
                cmd = plan.command(ph, k, plan_caps)
            k += 1
        label = _label(step, plan is not None, ph.phase, close_step is not None)
        action = np.append(cmd, hand)
        states.append(obs)
        controls.append(action)
        labels.append(label)
        obs, _, terminated, truncated, info = env.step(action)
        if release_step is None and info["t_release"] is not None:
            release_step = step
        if catch_step is None and info["t_catch"] is not None:
            catch_step = step
        done = terminated or truncated
    failure = info["failure"]
    if failure is not None:
        labels[-1] = _stop_label(info)
    env.close()
    success = bool(info["success"])
    demo_meta: dict[str, Any] = {
        "mentor_speed_scale": MENTOR_SPEED_SCALE,
        "catch": catch,
        "env_kwargs": _jsonable(kw),
        "failure": failure,
        "trigger_step": trigger_step,
        "release_step": release_step,
        "close_step": close_step,
        "catch_step": catch_step,
        "max_flip_deg": float(np.rad2deg(info["max_flip"])),
        "swing": _jsonable(st.swing.__dict__),
        "plan_param_names": ["release_delay", "close_delay", *PLAN_NAMES[2:]],
    }
    n = len(controls)
    plan_params = np.full((n, len(PLAN_NAMES)), np.nan)
    perturbed_ok = 0
    if plan is not None and trigger_step is not None:
        chosen = plan.theta.copy()
        # the close rule (a flip angle) is ground truth; the robot learns its timing instead
        close_delay = (close_step - trigger_step) * env.dt if close_step is not None else np.nan
        theta_recorded = chosen.copy()
        theta_recorded[0] += release_shift * env.dt
        theta_recorded[1] = close_delay
        plan_params[trigger_step:] = theta_recorded
        demo_meta["plan"] = dict(zip(PLAN_NAMES, chosen.tolist(), strict=True))
    if found is not None:
        perturbed_ok = found.perturbed_successes
        demo_meta["search"] = {
            "candidates": found.n_candidates,
            "rollouts": found.n_rollouts,
            "robust_score": found.robust,
            "perturbed_successes": found.perturbed_successes,
        }
    scores = _scores(success, energy_ratio, info["max_flip"], found, perturbed_ok, ph)
    demo = Demonstration(
        times=np.arange(n) * env.dt,
        states=np.asarray(states),
        controls=np.asarray(controls),
        transition=np.asarray(labels, dtype=np.int16),
        success=success,
        score=scores.pop("score"),
        style=style,
        seed=seed,
        transition_scores=scores,
        extras={"plan_params": plan_params},
        metadata=demo_meta,
    )
    if margin_check and success:
        if feedback:
            demo.metadata["margin"] = _feedback_margin(
                NunchakuPhysics(ph.params, ph.limits, ph.rule),
                trigger_state,
                plan,
                plan_caps,
                tracker,
                rng,
            )
        else:
            demo.metadata["margin"] = check_margin(demo, env_kwargs)
    demo.metadata["record_seconds"] = time.perf_counter() - t_start
    return demo


def _feedback_margin(
    ph: NunchakuPhysics,
    state: tuple,
    plan: Plan,
    caps: np.ndarray,
    tracker: CatchTracker,
    rng: np.random.Generator,
) -> dict[str, bool]:
    """The feedback catch's margin, in :func:`check_margin`'s keys: the plan and the tracker
    again from the trigger snapshot ``state`` on the mentor body, with the release 5 ms
    earlier and later and with white noise on the joint commands (closed loop, as the mentor
    would catch them; :func:`check_margin` replays a plan's commands open loop)."""
    out = {
        f"release_{shift:+d}ms": rollout(
            ph, state, plan, caps, release_shift=shift, tracker=tracker, hold=True
        ).success
        for shift in (-SHIFT_MS, SHIFT_MS)
    }
    out["noise"] = rollout(
        ph, state, plan, caps, noise=COMMAND_NOISE, rng=rng, tracker=tracker, hold=True
    ).success
    out["all"] = all(out.values())
    return out


def mistimed(
    demo: Demonstration, shift_ms: int, *, env_kwargs: Mapping[str, Any] | None = None
) -> Demonstration:
    """The mentor's attempt of ``demo`` with the hand opened ``shift_ms`` later (earlier if
    negative), on its own body from the same start, recorded and labelled by its outcome.

    The swing-up, the fist motion and the cupping are the demonstration's own commands, open
    loop; only the release moves. A release 10 ms off keeps 6-8 of 16 catches
    (``docs/nunchaku_lfd.md``), so these attempts give the critic the failures that the
    mentor's searched demonstrations rarely show (1 in 32). Of a feedback catch
    (``catch="feedback"``), the mentor performs the demonstration's swing-up and plan again
    with the release moved, and catches by feedback as it would: its catch reacts to the
    changed flight. The plan parameters recorded are
    the demonstration's with the release delay moved.

    Parameters
    ----------
    demo : Demonstration
        A nunchaku demonstration with a trigger (``metadata["trigger_step"]``).
    shift_ms : int
        Milliseconds by which the release moves, within +-200 and not 0.
    env_kwargs : dict, optional
        The robot's environment arguments (the mentor body triples the speed limits).

    Returns
    -------
    Demonstration
        Labelled like :func:`demonstrate`'s, ``metadata["attempt_of"]`` the original's seed.

    Raises
    ------
    ValueError
        If the demonstration has no trigger or the shift is out of range.
    """
    if not isinstance(demo, Demonstration):
        raise TypeError(f"demo: expected a Demonstration, got {type(demo).__name__}")
    shift = check_int(shift_ms, "shift_ms", low=-200, high=200)
    if shift == 0:
        raise ValueError("shift_ms: expected a non-zero shift (0 is the demonstration itself)")
    if demo.metadata.get("catch") == "feedback":
        return _mistimed_feedback(demo, shift, env_kwargs)
    trigger = demo.metadata.get("trigger_step")
    if trigger is None or "plan_params" not in demo.extras:
        raise ValueError("demo: expected a demonstration with a trigger and plan parameters")
    trigger = int(trigger)
    close = demo.metadata.get("close_step")
    controls = demo.controls.copy()
    controls[:, 6] = _shift_release(controls[:, 6], shift)
    kw = mentor_env_kwargs(env_kwargs)
    env = NunchakuFlipEnv(**kw)
    obs, _ = env.reset(seed=demo.seed)
    ph = env.physics
    states, labels = [], []

    def record(step: int, obs: np.ndarray) -> None:
        states.append(obs)
        labels.append(_label(step, step >= trigger, ph.phase, close is not None and step >= close))

    info, _ = play_open_loop(env, controls, obs, record)
    env.close()
    n = len(states)
    if info["failure"] is not None:
        labels[-1] = _stop_label(info)
    success = bool(info["success"])
    params = np.array(demo.extras["plan_params"][:n], dtype=float)
    if len(params) < n:
        params = np.vstack([params, np.repeat(params[-1:], n - len(params), axis=0)])
    params[trigger:, 0] += shift * env.dt
    scores = _scores(success, demo.transition_scores.get("t1", 0.0), info["max_flip"], None, 0, ph)
    acts = np.vstack([controls, np.repeat(controls[-1:], max(0, n - len(controls)), axis=0)])
    return Demonstration(
        times=np.arange(n) * env.dt,
        states=np.asarray(states),
        controls=acts[:n],
        transition=np.asarray(labels, dtype=np.int16),
        success=success,
        score=scores.pop("score"),
        style=demo.style,
        seed=demo.seed,
        transition_scores=scores,
        extras={"plan_params": params},
        metadata={
            **{k: demo.metadata[k] for k in ("env_kwargs", "trigger_step") if k in demo.metadata},
            "attempt_of": demo.seed,
            "release_shift_ms": shift,
            "failure": info["failure"],
            "max_flip_deg": float(np.rad2deg(info["max_flip"])),
            "plan_param_names": demo.metadata.get("plan_param_names"),
        },
    )


def _mistimed_feedback(
    demo: Demonstration, shift: int, env_kwargs: Mapping[str, Any] | None
) -> Demonstration:
    """:func:`mistimed` of a feedback catch: performed again, the release moved."""
    plan = demo.metadata.get("plan")
    if not isinstance(plan, Mapping) or demo.style not in STYLES:
        raise ValueError("demo: expected a feedback demonstration with its plan and style")
    theta = np.array([plan[name] for name in PLAN_NAMES], dtype=float)
    attempt = _perform(
        demo.seed, demo.style, env_kwargs, 1, False, "feedback", theta=theta, release_shift=shift
    )
    attempt.metadata.update({"attempt_of": demo.seed, "release_shift_ms": shift})
    return attempt


def _stop_label(info: Mapping[str, Any]) -> int:
    """The stop transition into failure: t6 from P1 (never released), t7 from P2 (released, never
    caught), t8 from P3 (caught, but with too little flip or let go)."""
    if info["t_catch"] is not None:
        return T8
    if info["t_release"] is not None:
        return T7
    return T6


def _label(step: int, triggered: bool, phase: str, cupped: bool) -> int:
    if step == 0:
        return T0
    if phase == "held":
        return T2 if triggered else T1
    if phase == "flight":
        return T4 if cupped else T3
    return T5


def _scores(
    success: bool,
    energy_ratio: float,
    max_flip: float,
    found: Any,
    perturbed_ok: int,
    ph: NunchakuPhysics,
) -> dict[str, float]:
    t1 = float(np.clip(energy_ratio, 0.0, 1.0))
    t2 = float(min(1.0, max_flip / (np.pi / 2)))
    t3 = float(min(1.0, max_flip / ph.rule.min_flip))
    if success:
        t4 = 0.7 + 0.3 * perturbed_ok / 4.0
        score = 0.6 + 0.4 * perturbed_ok / 4.0
    else:
        slack = found.nominal.best_slack if found is not None else -1.0
        t4 = 0.5 * float(np.clip(1.0 + slack, 0.0, 1.0))
        score = 0.5 * (t1 + t2 + t3) / 3.0
    return {"score": float(score), "t1": t1, "t2": t2, "t3": t3, "t4": float(t4)}


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if hasattr(obj, "__dataclass_fields__"):
        return _jsonable(obj.__dict__)
    return obj


# ---------------------------------------------------------------------- recording
def _record_job(job: tuple[int, int, str, dict[str, Any], int | None, str]) -> Demonstration:
    _, seed, style, env_kwargs, budget, catch = job
    return demonstrate(seed, style, env_kwargs=env_kwargs, budget=budget, catch=catch)


def _mistimed_job(job: tuple[Demonstration, int, dict[str, Any]]) -> Demonstration:
    demo, shift, env_kwargs = job
    return mistimed(demo, shift, env_kwargs=env_kwargs)


def _replay_job(job: tuple[Demonstration, int, dict[str, Any]]) -> dict[str, Any]:
    demo, seed, env_kwargs = job
    return replay_on_robot(demo, env_kwargs, seed=seed)


def replay_trials(
    demos: Sequence[Demonstration],
    seeds: Sequence[int],
    *,
    workers: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    progress: Any = None,
) -> list[dict[str, Any]]:
    """The "replay" baseline on given trials: trial ``i`` (the robot's start from
    ``reset(seed=seeds[i])``) replays the ``i``-th successful demonstration (cycling) open loop
    on the robot, within its limits (:func:`replay_on_robot`).

    Parameters
    ----------
    demos : sequence of Demonstration
        The mentor's demonstrations; the successful ones are replayed in their order.
    seeds : sequence of int
        One environment seed per trial (the evaluation trials of the skills compared).
    workers : int, optional
        Processes (default: every core).
    env_kwargs : dict, optional
        The robot's ``NunchakuFlipEnv`` arguments (a changed nunchaku, for instance).
    progress : callable, optional
        ``progress(index, result)`` as each trial finishes.

    Returns
    -------
    list of dict
        Per trial (in ``seeds``' order): :func:`replay`'s dict plus ``seed``, ``demo_seed`` and
        ``style`` of the demonstration replayed.

    Raises
    ------
    ValueError
        If no demonstration is successful, or a seed is not an integer >= 0.
    """
    from compskill.parallel import map_jobs

    ok = [d for d in demos if isinstance(d, Demonstration) and d.success]
    if not ok:
        raise ValueError("demos: expected at least one successful demonstration to replay")
    seeds = [check_int(s, f"seeds[{i}]", low=0) for i, s in enumerate(seeds)]
    kw = check_env_kwargs(env_kwargs)
    kw.pop("render_mode", None)
    jobs = [(ok[i % len(ok)], s, kw) for i, s in enumerate(seeds)]
    out = map_jobs(_replay_job, jobs, workers=workers, progress=progress)
    return [
        {**r, "seed": s, "demo_seed": d.seed, "style": d.style}
        for r, (d, s, _) in zip(out, jobs, strict=True)
    ]


def record_feedback_demos(n_demos: int, seed: int, **kwargs: Any) -> DemoSet:
    """:func:`record_demos` with ``catch="feedback"`` (its other arguments as ``kwargs``): the
    demonstrations of the task ``nunchaku_vision`` (``compskill record nunchaku_vision``)."""
    if "catch" in kwargs:
        raise TypeError("catch: record_feedback_demos always records catch='feedback'")
    return record_demos(n_demos, seed, catch="feedback", **kwargs)


def _check_shifts(shifts_ms: Sequence[int]) -> list[int]:
    shifts = [check_int(v, "mistimed_ms", low=-200, high=200) for v in shifts_ms]
    if 0 in shifts:
        raise ValueError("mistimed_ms: expected non-zero shifts")
    return shifts


def mistimed_attempts(
    demos: Sequence[Demonstration],
    shifts_ms: Sequence[int],
    *,
    workers: int | None = None,
    progress: bool = False,
    env_kwargs: Mapping[str, Any] | None = None,
) -> list[Demonstration]:
    """:func:`mistimed` for every successful demonstration and every shift, in parallel
    (demonstration-major order)."""
    shifts = _check_shifts(shifts_ms)
    kw = check_env_kwargs(env_kwargs)
    kw.pop("render_mode", None)
    jobs = [(d, v, kw) for d in demos if d.success for v in shifts]
    if not jobs:
        return []
    return run_jobs(_mistimed_job, jobs, workers=workers, progress=progress, desc="mistimed")


def record_demos(
    n_demos: int,
    seed: int,
    *,
    workers: int | None = None,
    progress: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    budget: int | None = None,
    mistimed_ms: Sequence[int] = (),
    catch: str = "plan",
) -> DemoSet:
    """Record ``n_demos`` labelled nunchaku demonstrations in parallel.

    Styles alternate (``"fast"`` for even indices, ``"back_and_forth"`` for odd ones); each
    demonstration's seed comes from ``numpy.random.SeedSequence(seed).spawn(n_demos)``, so the
    set does not depend on ``workers``.

    Parameters
    ----------
    n_demos : int
        Number of demonstrations (>= 1).
    seed : int
        Seed of the whole set (>= 0).
    workers : int, optional
        Worker processes (default: all cores; 1 runs in-process).
    progress : bool, default True
        Show a progress bar.
    env_kwargs : dict, optional
        The robot's ``NunchakuFlipEnv`` arguments; the mentor body triples its speed limits.
    budget : int, optional
        Candidates of each post-trigger search (default: the style's :data:`DEFAULT_BUDGET`).
    mistimed_ms : sequence of int, default ()
        Also record, for each successful demonstration and each shift, the mentor's attempt
        with the release moved by that many milliseconds (:func:`mistimed`), after the
        demonstrations: labelled attempts, mostly failures, for the critic.
    catch : {"plan", "feedback"}, default "plan"
        How the mentor catches (:func:`demonstrate`); ``"feedback"`` records the
        ``compskill/NunchakuFlip-v1`` observation (the robot's camera view beside its other
        senses).

    Returns
    -------
    DemoSet
        Task ``"nunchaku"`` (``"nunchaku_vision"`` for ``catch="feedback"``, with the camera's
        observation names after the others), the environment's observation and action names,
        transitions ``t0``..``t8``.
    """
    n_demos = check_int(n_demos, "n_demos", low=1)
    kw = check_env_kwargs(env_kwargs)
    kw.pop("render_mode", None)
    if budget is not None:
        budget = check_int(budget, "budget", low=1)
    shifts = _check_shifts(mistimed_ms)
    check_choice(catch, "catch", CATCHES)
    seeds = demo_seeds(seed, n_demos)
    jobs = [(i, s, STYLES[i % 2], kw, budget, catch) for i, s in enumerate(seeds)]
    demos = run_jobs(_record_job, jobs, workers=workers, progress=progress, desc="nunchaku")
    demos += mistimed_attempts(
        demos, shifts, workers=workers, progress=progress, env_kwargs=env_kwargs
    )
    names = list(OBSERVATION_NAMES)
    if catch == "feedback":
        names += CAMERA_OBSERVATION_NAMES
    return DemoSet(
        task="nunchaku_vision" if catch == "feedback" else "nunchaku",
        state_names=names,
        control_names=list(ACTION_NAMES),
        transition_names=list(TRANSITION_NAMES),
        demos=demos,
    )
