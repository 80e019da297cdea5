"""Adaptation of the net on a graded failure (steps 7-9).

* :func:`switching_transitions` and :func:`policy_transitions`: which transitions the learner
  adapts (those that move the token between two different non-terminal places) and which
  transitions each policy drives.
* :func:`weakest_transition`: the switching transition a failure is blamed on (step 7-8).
* :func:`firing_states`: the states ``s_i^j`` at which a transition fired, with weights
  ``w_j``, that Eq. (4) rebuilds its condition from.
* :func:`adapt_on_failure`: Eq. (3) lowers the weakest transition's firing probability
  ``lambda <- kappa * lambda``; once it falls below the floor, Eq. (4) rebuilds its condition
  and resets lambda.
* :func:`add_recovery`: when failures keep leaving through the same stop motion out of a
  place that was entered from another one, a recovery transition back to that earlier place.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from compskill.data import DemoSet
from compskill.evaluation import Evaluation
from compskill.learning.config import AdaptationConfig
from compskill.learning.policy_data import segments
from compskill.learning.state import PracticeState
from compskill.petri import adapt_transition, add_transition, prototype_variables
from compskill.runtime.executor import TrialResult

__all__ = [
    "adapt_on_failure",
    "add_recovery",
    "firing_states",
    "policy_transitions",
    "switching_transitions",
    "weakest_transition",
]


def policy_transitions(net: Any) -> dict[str, list[int]]:
    """Transitions with an action (not instantaneous), grouped by policy name."""
    out: dict[str, list[int]] = {}
    for j in range(net.n_transitions):
        info = net.transition_info(j)
        if not info.instantaneous:
            out.setdefault(info.policy, []).append(j)
    return out


def switching_transitions(net: Any) -> list[int]:
    """Transitions that move the token between two different non-terminal places."""
    out = []
    for j in range(net.n_transitions):
        ins, outs = set(net.inputs(j)), set(net.outputs(j))
        if ins == outs or not outs:
            continue
        if any(net.place_info(p).role != "normal" for p in outs):
            continue
        out.append(j)
    return out


def add_recovery(
    net: Any,
    index: int,
    trial: TrialResult,
    dead_ends: dict[str, list[int]],
    recovery_after: int,
) -> tuple[str, str, str] | None:
    """Count a dead end; at the ``recovery_after``-th through one stop motion, add a recovery.

    A dead end is a failed trial whose last transition is a stop motion from a place ``P``
    (one input place, every output a failure place, a condition on the state: time limits are
    deliberate stops) where ``P`` was entered by a switching transition from another place
    ``Q`` that has an action to go back to. The recovery transition ``r_P_Q`` (``P -> Q``) takes
    the stop motion's condition and a priority one above it, runs a policy of its own
    (``recover_P``) for the duration and termination of ``Q``'s own loop transition (or of
    the transition into ``P``), and is logged with the trials that motivated it.

    Returns
    -------
    (name, policy, source_policy) or None
        The added transition, its policy and the policy whose data first train it.
    """
    fired = trial.trace.fired()
    if trial.outcome != "failure" or not fired:
        return None
    stop = fired[-1]
    j = net.transition_index(stop)
    if len(net.inputs(j)) != 1 or any(net.place_info(p).role != "failure" for p in net.outputs(j)):
        return None
    place = next(iter(net.inputs(j)))
    before = [
        net.transitions[k]
        for k in switching_transitions(net)
        if place in net.outputs(k) and place not in net.inputs(k)
    ]
    if not before:
        return None
    dead_ends.setdefault(stop, []).append(index)
    if len(dead_ends[stop]) != recovery_after:
        return None
    entry = before[0]
    back_to = next(iter(net.inputs(entry)))
    loop = [
        k
        for k in range(net.n_transitions)
        if set(net.inputs(k)) == {back_to} == set(net.outputs(k))
    ]
    model = net.transition_info(loop[0] if loop else entry)
    if model.instantaneous:
        return None  # nothing to drive the way back
    name, policy = f"r_{place}_{back_to}", f"recover_{place}"
    trials = ", ".join(str(t) for t in dead_ends[stop])
    add_transition(
        net,
        name,
        inputs=[place],
        outputs=[back_to],
        condition=net.condition(j),
        fire_prob=1.0,
        policy=policy,
        form="reactive",
        duration=model.duration,
        termination=model.termination,
        priority=net.transition_info(j).priority + 1,
        description=f"recovery from {place} back to {back_to}",
        reason=f"trials {trials} ended through {stop} ({place} -> failure): the net had no "
        f"way out of {place}; added a way back to {back_to}",
        trial=index,
    )
    return name, policy, model.policy


def weakest_transition(
    net: Any,
    trial: TrialResult,
    ev: Evaluation,
    labelled: Sequence[str] | None = None,
) -> str | None:
    """The switching transition that ran in ``trial`` with the lowest graded score.

    Parameters
    ----------
    net : PetriNet
        The net being practised.
    trial : TrialResult
        The failed trial.
    ev : Evaluation
        Its grade, with per-transition scores.
    labelled : sequence of str, optional
        Only these transitions can be blamed (the ones the mentor's labels score).

    Returns
    -------
    str or None
        The transition's name, or None if no scored switching transition ran.
    """
    switching = {net.transitions[j] for j in switching_transitions(net)}
    ran = set(trial.trace.fired())
    if labelled is not None:
        switching &= set(labelled)
    scored = {t: s for t, s in ev.transition_scores.items() if t in switching and t in ran}
    return min(scored, key=scored.__getitem__) if scored else None


def firing_states(
    transition: str,
    trial_data: Sequence[tuple[int, TrialResult, float]],
    definition_net: Any,
    demos: DemoSet,
    demo_weights: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Recorded states ``s_i^j`` at which ``transition`` fired, with weights ``w_j`` (Eq. (4)).

    From the successful trials (weights: their graded scores); while fewer than three such
    states exist, from the successful demonstrations (weights: score times demonstration
    weight), so that a condition can be rebuilt early in practice.

    Parameters
    ----------
    transition : str
        The transition's name.
    trial_data : sequence of (int, TrialResult, float)
        The successful trials with their graded scores.
    definition_net : PetriNet
        The mentor's net, which indexes the demonstrations' transitions.
    demos : DemoSet
        The demonstrations.
    demo_weights : ndarray of shape (n_demos,)
        Their weights.

    Returns
    -------
    states : ndarray of shape (n, n_states)
    weights : ndarray of shape (n,)
    """
    states, weights = [], []
    for _, trial, w in trial_data:
        s = trial.trace.states_at(transition)
        if len(s):
            states.append(s)
            weights += [w] * len(s)
    if sum(len(s) for s in states) < 3:
        j = (
            definition_net.transition_index(transition)
            if transition in definition_net.transitions
            else None
        )
        states, weights = [], []
        for i, demo in enumerate(demos):
            if not demo.success or j is None:
                continue
            for seg in segments(demo.transition, [j], i):
                states.append(demo.states[seg.start][None, :])
                weights.append(demo.score * demo_weights[i])
    if not states:
        return np.zeros((0, len(definition_net.state_names))), np.zeros(0)
    return np.concatenate(states), np.array(weights, dtype=float)


def adapt_on_failure(
    state: PracticeState,
    index: int,
    trial: TrialResult,
    ev: Evaluation,
    config: AdaptationConfig,
    *,
    definition_net: Any,
    demos: DemoSet,
    condition_vars: Callable[[Any, int], tuple[str, ...] | None],
) -> list[str]:
    """Steps 7-9 on failed trial ``index``: Eq. (3)/(4) on the weakest transition, and a
    recovery transition after ``config.recovery_after`` dead ends through one stop motion.

    Eq. (3) multiplies the weakest transition's lambda by ``config.kappa``; below
    ``config.floor`` (0 while fewer than three firing states are known) Eq. (4) rebuilds its
    condition at ``config.condition_n_std`` weighted standard deviations, with
    ``condition_spread="all_trials"`` at least that many of every practice trial's firing
    states (``state.fired_states``).

    Parameters
    ----------
    state : PracticeState
        Its skill's net, dead ends and recovery policies' data sources are updated.
    index : int
        The trial's index.
    trial : TrialResult
        The failed trial.
    ev : Evaluation
        Its grade.
    config : AdaptationConfig
        Eq. (3)/(4)'s settings, the blame and the recovery rule.
    definition_net : PetriNet
        The mentor's net (:func:`firing_states`).
    demos : DemoSet
        The demonstrations.
    condition_vars : callable
        ``condition_vars(net, j)``: the variables of transition ``j``'s learned condition.

    Returns
    -------
    list of str
        What was changed, one line per change.

    Raises
    ------
    TypeError
        If ``config`` is not an AdaptationConfig.
    """
    if not isinstance(config, AdaptationConfig):
        raise TypeError(f"config: expected an AdaptationConfig, got {type(config).__name__}")
    n_std = config.condition_n_std
    net = state.skill.net
    done = []
    labelled = state.skill.critic.labelled_transitions_ if config.blame == "labelled" else None
    weakest = weakest_transition(net, trial, ev, labelled)
    if weakest is not None:
        states, weights = firing_states(
            weakest, state.trial_data, definition_net, demos, state.demo_weights
        )
        extra = {}
        fired = np.array(state.fired_states.get(weakest, []))
        if config.condition_spread == "all_trials" and len(fired) >= 3:
            j = net.transition_index(weakest)
            names = prototype_variables(net, j, condition_vars(net, j))
            cols = [list(net.state_names).index(v) for v in names]
            extra["min_tolerance"] = np.maximum(n_std * fired[:, cols].std(axis=0), 1e-3)
        out = adapt_transition(
            net,
            weakest,
            kappa=config.kappa,
            floor=config.floor if len(states) >= 3 else 0.0,
            states=states,
            weights=weights,
            vars=condition_vars(net, net.transition_index(weakest)),
            n_std=n_std,
            **extra,
            reason=f"trial {index} graded a failure (p={ev.success_prob:.2f}); {weakest} "
            f"scored lowest ({ev.transition_scores[weakest]:.2f})",
            trial=index,
        )
        lam = net.fire_prob(weakest)
        if out.condition_updated:
            done.append(f"{weakest}: condition rebuilt (Eq. 4), lambda reset to {lam:.2f}")
        else:
            done.append(f"{weakest}: lambda -> {lam:.3f} (Eq. 3)")
    added = add_recovery(net, index, trial, state.dead_ends, config.recovery_after)
    if added is not None:
        name, policy, source = added
        state.data_policies[policy] = [source, policy]
        done.append(f"added {name} (policy {policy}, first trained on {source}'s data)")
    return done
