"""Running a skill: the adaptive Petri net and the active policy against an environment.

Execution semantics (docs/design.md, "Execution semantics of the net"):

* At a **decision epoch** the executor asks the net which transition to start
  (:meth:`~compskill.petri.AdaptivePetriNet.decide_indices`: Eq. (2) and the conflict rule).
  Epochs are the moment an action completes and, while the skill waits in a place, every
  ``decision_period`` seconds, never every control tick.
* Starting a transition takes the tokens of its input places (``M - Pre mu``) and hands the
  robot to the transition's policy (:mod:`compskill.runtime.policy`); the action runs until its
  ``termination`` condition holds or its ``duration`` has passed, then the tokens enter its
  output places (``+ Post mu``): together Eq. (1). An action with neither completes at once.
* The robot runs **one action at a time**: if the conflict rule accepts several transitions at
  one epoch, the first is started and the others stay enabled for the next epoch. While no
  action runs, the robot receives ``idle_control`` (default zeros: hold still), or with
  ``continue_motion`` the last action's policy goes on.
* Every control tick (``env.dt``, 1 ms in compskill's environments), the control passes the
  :class:`~compskill.runtime.safety.SafetyLayer`; a sensed state outside its bounds stops the
  trial (``stop_reason = "unsafe: ..."``), as does the environment's own termination.
* A token reaching a terminal place (role ``success`` or ``failure``) ends the trial with the
  net's ``outcome``. The net's outcome is what the *robot* believes; the ground truth comes from
  an :class:`OutcomeJudge` reading the environment's ``info`` and is used for metrics only.

The trial's record (sensed states, controls, active transition per tick) has the attributes of
a :class:`~compskill.data.Demonstration`, so the critic grades trials and demonstrations alike.
"""

from __future__ import annotations

import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from compskill._validation import as_generator, check_real
from compskill.petri.trace import FiringTrace
from compskill.runtime.policy import HoldPolicy, TransitionPolicy
from compskill.runtime.safety import SafetyLayer

__all__ = ["OutcomeJudge", "SkillExecutor", "TrialResult"]

_MAX_INSTANT_CHAIN = 32  # instantaneous transitions started at one tick, at most


class OutcomeJudge(Protocol):
    """Ground truth of a trial, from the environment's ``info`` (never shown to the robot)."""

    def reset(self) -> None:
        """Start a new trial."""

    def update(self, info: Mapping[str, Any], t: float) -> None:
        """Read the ``info`` of the tick that ended at time ``t``."""

    def result(self) -> dict[str, Any]:
        """At least ``{"success": bool, "failure": str | None}``."""


@dataclass
class TrialResult:
    """What one trial produced.

    Attributes
    ----------
    times : ndarray of shape (T,)
    states : ndarray of shape (T, d)
        The sensed state (the net's state variables) at each tick, before the control.
    controls : ndarray of shape (T, k)
        The control sent at each tick (after the safety layer).
    transition : ndarray of int16, shape (T,)
        The running transition at each tick (-1 while none runs).
    trace : FiringTrace
        Start and complete events with marking and state.
    outcome : {"success", "failure"} or None
        The terminal place the net reached, if any.
    stop_reason : str or None
        Why the trial stopped other than by reaching a terminal place ("unsafe: ...",
        "env terminated: ...", "time limit").
    truth : dict
        The judge's ground truth (``success``, ``failure``, ...).
    seed : int
    overhead_s : ndarray of shape (T,) or None
        Executor time per tick excluding the environment step (when profiled).
    frames : list of ndarray
        Rendered frames (when asked for).
    extras : dict of str to ndarray
        Parameters that motion-primitive policies chose (:mod:`compskill.runtime.primitives`),
        by the primitive's ``extras_key``: shape (T, p), the parameters at the tick where the
        policy started and NaN elsewhere (the layout of ``Demonstration.extras``); an exploring
        policy's drawn exemplar under its ``exemplar_key`` (shape (T, 1)).
    """

    times: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    transition: np.ndarray
    trace: FiringTrace
    outcome: str | None
    stop_reason: str | None
    truth: dict[str, Any]
    seed: int
    overhead_s: np.ndarray | None = None
    frames: list[np.ndarray] = field(default_factory=list)
    extras: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """Ground-truth success (for metrics; the learner grades with its critic)."""
        return bool(self.truth.get("success", False))

    @property
    def duration(self) -> float:
        """Length of the trial in seconds."""
        return float(self.times[-1]) if len(self.times) else 0.0


_POLICY_STREAM = 0x5EED  # SeedSequence key of the exploring policies' stream


def _record(extras: dict[str, np.ndarray], key: str, n: int, n_max: int, values: Any) -> None:
    """Write ``values`` at tick ``n`` of ``extras[key]`` (NaN rows elsewhere)."""
    values = np.asarray(values, dtype=float)
    rows = extras.get(key)
    if rows is None:
        rows = extras[key] = np.full((n_max, len(values)), np.nan)
    rows[n] = values


class SkillExecutor:
    """Steps an adaptive Petri net and its transition policies against a Gymnasium env.

    Parameters
    ----------
    net : AdaptivePetriNet
        The skill's net; its ``state_names`` must be among ``observation_names``.
    policies : mapping of str to TransitionPolicy
        One policy per policy name used by the net's transitions (``transition_info(t).policy``);
        a transition whose policy is missing holds ``idle_control`` while it runs.
    env : gymnasium.Env
        The environment, stepped with the control.
    observation_names : sequence of str
        Names of the environment observation's components.
    safety : SafetyLayer, optional
        Clips controls and watches states; none by default.
    judge : OutcomeJudge, optional
        Ground truth; without one, ``truth`` holds only the env's final ``failure``.
    decision_period : float, default 0.01
        Seconds between decision epochs while the skill waits in a place.
    max_seconds : float, default 30.0
        The trial stops after this long (``stop_reason = "time limit"``).
    idle_control : array-like of shape (k,), optional
        The control while no action runs (default zeros).
    continue_motion : bool or collection of str, default False
        While the net waits after an action completed, keep running that action's policy
        (its time since start going on) instead of ``idle_control``: a robot in mid-swing
        keeps swinging until the next transition fires, rather than freezing its joints.
        True for every policy, or the names of the policies whose motion goes on.
    reset_options : mapping, optional
        The ``env.reset(options=...)`` of every trial that :meth:`run` is not given others.

    Raises
    ------
    ValueError
        If a state variable of the net is not an observation component, or a policy's number
        of controls differs from the environment's action size.
    """

    def __init__(
        self,
        net: Any,
        policies: Mapping[str, TransitionPolicy],
        env: Any,
        observation_names: Sequence[str],
        *,
        safety: SafetyLayer | None = None,
        judge: OutcomeJudge | None = None,
        decision_period: float = 0.01,
        max_seconds: float = 30.0,
        idle_control: Sequence[float] | None = None,
        continue_motion: bool | Collection[str] = False,
        reset_options: Mapping[str, Any] | None = None,
    ) -> None:
        obs_names = list(observation_names)
        missing = [s for s in net.state_names if s not in obs_names]
        if missing:
            raise ValueError(
                f"observation_names: the net's state variables {missing} are not observed; "
                f"the environment observes {obs_names}"
            )
        if reset_options is not None and not isinstance(reset_options, Mapping):
            raise TypeError(f"reset_options: expected a mapping or None, got {reset_options!r}")
        self.reset_options = dict(reset_options or {})
        self.net = net
        self.env = env
        self.safety = safety
        self.judge = judge
        self.decision_period = check_real(
            decision_period, "decision_period", low=0.0, low_open=True
        )
        self.max_seconds = check_real(max_seconds, "max_seconds", low=0.0, low_open=True)
        self._state_idx = np.array([obs_names.index(s) for s in net.state_names], dtype=np.intp)
        k = int(np.prod(env.action_space.shape))
        self.n_controls = k
        idle = np.zeros(k) if idle_control is None else np.asarray(idle_control, dtype=float)
        if idle.shape != (k,):
            raise ValueError(f"idle_control: expected shape ({k},), got {idle.shape}")
        self._idle = HoldPolicy(idle)
        if isinstance(continue_motion, bool):
            goes_on = set(policies) if continue_motion else set()
        elif isinstance(continue_motion, (list, tuple, set, frozenset)) and all(
            isinstance(p, str) for p in continue_motion
        ):
            goes_on = set(continue_motion)
        else:
            raise TypeError(
                f"continue_motion: expected a bool or policy names, got {continue_motion!r}"
            )
        self._continue_policies = goes_on
        self.policies = dict(policies)
        for name, pol in self.policies.items():
            if getattr(pol, "n_controls", k) != k:
                raise ValueError(
                    f"policies.{name}: produces {pol.n_controls} controls, the environment "
                    f"takes {k}"
                )
        self.dt = float(getattr(env.unwrapped, "dt", 1e-3))

    @property
    def idle_control(self) -> np.ndarray:
        """The control the robot receives while no action runs (a copy)."""
        return self._idle(np.empty(0), 0.0).copy()

    def _policy_of(self, j: int) -> TransitionPolicy:
        return self.policies.get(self.net.transition_info(j).policy, self._idle)

    def run(
        self,
        seed: int,
        *,
        rng: np.random.Generator | int | None = None,
        profile: bool = False,
        render_every: int = 0,
        reset_options: Mapping[str, Any] | None = None,
    ) -> TrialResult:
        """Run one trial.

        Parameters
        ----------
        seed : int
            Seeds the environment's reset; the net's Bernoulli draws use ``rng`` if given,
            else a generator seeded with ``seed`` (same seed, same trial).
        rng : numpy.random.Generator or int, optional
        profile : bool, default False
            Record the executor's own time per tick (physics excluded).
        render_every : int, default 0
            Keep ``env.render()`` every this many ticks (0: no frames).
        reset_options : mapping, optional
            Passed to ``env.reset(options=...)`` (default: the executor's ``reset_options``).

        Policies with a ``reset(rng)`` method (those that explore in practice) get, at the
        start, a generator of their own seeded from ``seed``; those with a ``choose(seed)``
        method are told the trial's seed (the weights practice chose for it).
        """
        net, env, dt = self.net, self.env, self.dt
        gen = as_generator(seed if rng is None else rng)
        options = self.reset_options if reset_options is None else dict(reset_options)
        obs, info = env.reset(seed=int(seed), options=options or None)
        # exploring policies draw from their own generator of the trial's seed (the net's
        # Bernoulli draws stay those of ``rng``)
        policy_rng = np.random.default_rng(np.random.SeedSequence([int(seed), _POLICY_STREAM]))
        for pol in self.policies.values():
            if hasattr(pol, "reset"):
                pol.reset(policy_rng)
            if hasattr(pol, "choose"):  # a policy that runs the weights chosen for this seed
                pol.choose(int(seed))
        if self.judge is not None:
            self.judge.reset()
        if self.safety is not None:
            self.safety.reset()
        n_max = round(self.max_seconds / dt)
        d = len(self._state_idx)
        states = np.empty((n_max, d))
        controls = np.empty((n_max, self.n_controls))
        active_tr = np.full(n_max, -1, dtype=np.int16)
        overhead = np.empty(n_max) if profile else None
        frames: list[np.ndarray] = []
        chosen_params: dict[str, np.ndarray] = {}
        trace = FiringTrace.for_net(net)
        marking = np.array(net.initial_marking, dtype=np.int64)
        entered = np.zeros(net.n_places)
        # places whose clock restarts when a transition completes (a self-loop keeps its own)
        entering = [net.entered_place_indices(j) for j in range(net.n_transitions)]
        infos = [net.transition_info(j) for j in range(net.n_transitions)]
        goes_on = [info.policy in self._continue_policies for info in infos]
        terms = [net.compiled_termination(j) for j in range(net.n_transitions)]
        names = net.transitions
        active, policy, t_start = -1, self._idle, 0.0
        next_decision = 0.0
        outcome = net.outcome(marking)
        stop_reason: str | None = None
        perf = time.perf_counter
        n = 0
        for n in range(n_max):
            t0 = perf() if profile else 0.0
            t = n * dt
            x = obs[self._state_idx]
            if active >= 0:
                tau = t - t_start
                info_j = infos[active]
                done = (info_j.duration is not None and tau >= info_j.duration) or (
                    terms[active] is not None and terms[active](x, tau, t)
                )
                if done:
                    marking = net.complete(marking, [active])
                    entered[entering[active]] = t
                    trace.record(t, "complete", names[active], marking, x)
                    if not goes_on[active]:  # else the completed motion goes on
                        policy = self._idle
                    active = -1
                    next_decision = t
                    outcome = net.outcome(marking)
            chain = 0
            while active < 0 and outcome is None and t >= next_decision:
                chosen = net.decide_indices(marking, x, t - entered, t, gen)
                next_decision = t + self.decision_period
                if not chosen:
                    break
                j = chosen[0]
                marking = net.start(marking, [j])
                trace.record(t, "start", names[j], marking, x)
                if infos[j].instantaneous:
                    marking = net.complete(marking, [j])
                    entered[entering[j]] = t
                    trace.record(t, "complete", names[j], marking, x)
                    outcome = net.outcome(marking)
                    next_decision = t
                    chain += 1
                    if chain >= _MAX_INSTANT_CHAIN:
                        recent = ", ".join(trace.fired()[-6:])
                        raise RuntimeError(
                            f"net: {chain} instantaneous transitions fired at t={t:g} s without "
                            f"an action (last: {recent}); give a transition of that cycle a "
                            "duration or a termination condition"
                        )
                    continue
                active, t_start = j, t
                policy = self._policy_of(j)
                policy.start(x, t)
                key = getattr(policy, "extras_key", None)
                if key is not None:
                    _record(chosen_params, key, n, n_max, policy.params)
                    if getattr(policy, "exemplar", None) is not None:
                        _record(chosen_params, policy.exemplar_key, n, n_max, [policy.exemplar])
            if outcome is not None:
                break
            if self.safety is not None:
                unsafe = self.safety.check(x)
                if unsafe is not None:
                    stop_reason = f"unsafe: {unsafe}"
                    break
            u = policy(x, t - t_start)
            if self.safety is not None:
                u = self.safety.filter(u)
            states[n] = x
            controls[n] = u
            active_tr[n] = active
            if profile:
                overhead[n] = perf() - t0
            obs, _, terminated, truncated, info = env.step(u)
            if self.judge is not None:
                self.judge.update(info, t + dt)
            if render_every and n % render_every == 0:
                frames.append(env.render())
            if terminated or truncated:
                n += 1
                why = info.get("failure") or ("truncated" if truncated else "terminated")
                stop_reason = f"env {'terminated' if terminated else 'truncated'}: {why}"
                break
        else:
            n = n_max
            stop_reason = "time limit"
        if self.judge is not None:
            truth = self.judge.result()
        else:
            truth = {
                "success": outcome == "success" and stop_reason is None,
                "failure": info.get("failure"),
            }
        return TrialResult(
            times=np.arange(n) * dt,
            states=states[:n].copy(),
            controls=controls[:n].copy(),
            transition=active_tr[:n].copy(),
            trace=trace,
            outcome=outcome,
            stop_reason=stop_reason,
            truth=truth,
            seed=int(seed),
            overhead_s=None if overhead is None else overhead[:n].copy(),
            frames=frames,
            extras={key: rows[:n].copy() for key, rows in chosen_params.items()},
        )
