"""A reference discrete-event run of an APN against a state signal (no robot, no policies).

This is the net's execution semantics (docs/design.md) in its plainest form, for tests, the demo
and for checking a skill file before a robot runs it; the runtime executor does the same while
also running policies. Per control tick of ``dt`` seconds:

1. read the state ``x = state_fn(t, running)`` (``running``: names of the active actions);
2. complete every running action whose ``duration`` has elapsed or whose ``termination``
   condition holds (its ``place_elapsed`` is the time since the action started);
   instantaneous actions complete in the tick they start. Completing puts the output tokens
   and restarts the clocks of the places entered (`PetriNet.entered_places`);
3. at a decision epoch (an action completed this tick, or ``decision_period`` has passed since
   the last decision), call `AdaptivePetriNet.decide` and start what it returns.

The run ends when a terminal place holds a token and no action is running, or at ``max_time``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from compskill._validation import as_generator, check_real
from compskill.petri.apn import AdaptivePetriNet
from compskill.petri.trace import FiringTrace

__all__ = ["simulate"]

StateFn = Callable[[float, Sequence[str]], Any]


def simulate(
    net: AdaptivePetriNet,
    state_fn: StateFn,
    *,
    rng: np.random.Generator | int | None = None,
    dt: float = 1e-3,
    decision_period: float = 1e-2,
    max_time: float = 20.0,
    marking: Any = None,
    max_instant_chain: int = 100,
) -> FiringTrace:
    """Run ``net`` against ``state_fn`` and return the firing trace.

    Parameters
    ----------
    net : AdaptivePetriNet
    state_fn : callable ``(t, running) -> array of shape (len(net.state_names),)``
        The state at time ``t`` given the names of the running actions.
    rng : numpy.random.Generator, int or None
        Source of the Bernoulli draws of Eq. (2).
    dt : float, default 1e-3
        Control period (s).
    decision_period : float, default 1e-2
        Time between decisions while tokens wait (s).
    max_time : float, default 20.0
        Time limit (s).
    marking : array-like of int, shape (n_p,), optional
        Start marking; default M0.
    max_instant_chain : int, default 100
        Most instantaneous firings within one tick (guards against a loop of always-true
        instantaneous transitions).

    Returns
    -------
    FiringTrace

    Raises
    ------
    RuntimeError
        If instantaneous transitions keep firing within one tick.
    ValueError
        If a setting is out of range or ``state_fn`` returns the wrong shape.
    """
    if not isinstance(net, AdaptivePetriNet):
        raise TypeError(f"net: expected an AdaptivePetriNet, got {type(net).__name__}")
    rng = as_generator(rng)
    dt = check_real(dt, "dt", low=0.0, low_open=True)
    decision_period = check_real(decision_period, "decision_period", low=dt)
    max_time = check_real(max_time, "max_time", low=0.0)
    m = net.initial_marking if marking is None else net.check_marking(marking)
    d = len(net.state_names)
    trace = FiringTrace.for_net(net)
    entry = np.zeros(net.n_places)
    running: list[tuple[int, float]] = []
    info = [net.transition_info(j) for j in range(net.n_transitions)]
    term = [net.compiled_termination(j) for j in range(net.n_transitions)]
    entered = [net.entered_place_indices(j) for j in range(net.n_transitions)]
    names = net.transitions
    next_decision = 0.0
    n_steps = round(max_time / dt)
    for k in range(n_steps + 1):
        t = k * dt
        x = np.asarray(state_fn(t, tuple(names[j] for j, _ in running)), dtype=float)
        if x.shape != (d,):
            raise ValueError(f"state_fn: expected a state of shape ({d},), got {x.shape}")
        epoch = t >= next_decision - 1e-12
        for _ in range(max_instant_chain):
            done = [
                (j, ts)
                for j, ts in running
                if info[j].instantaneous
                or (info[j].duration is not None and t - ts >= info[j].duration - 1e-12)
                or (term[j] is not None and term[j](x, t - ts, t))
            ]
            for j, ts in done:
                running.remove((j, ts))
                m = net.complete(m, j)
                entry[entered[j]] = t
                trace.record(t, "complete", names[j], m, x)
            if not (done or epoch):
                break
            epoch = False
            started = net.decide_indices(m, x, t - entry, t, rng)
            for j in started:
                m = net.start(m, j)
                running.append((j, t))
                trace.record(t, "start", names[j], m, x)
            next_decision = t + decision_period
            if not any(info[j].instantaneous for j, _ in running):
                break
        else:
            raise RuntimeError(
                f"simulate: more than {max_instant_chain} instantaneous firings at t={t:g}; "
                "give a looping transition a duration or a condition"
            )
        if not running and net.outcome(m) is not None:
            break
    return trace
