"""Learning from evaluation on the net and the demonstrations (steps 8 and 11).

* :func:`switching_transitions` and :func:`policy_transitions`: which transitions the learner
  adapts (those that move the token between two different non-terminal places) and which
  transitions each policy drives.
* :func:`attribute` and :func:`update_demo_weights`: every trial is attributed to the
  demonstrations that shaped it, by the share of each demonstration's conditioned points in
  the GP kernel weights along the trial's states; the weights then move against a baseline.
* :func:`add_recovery`: when failures keep leaving through the same stop motion out of a
  place that was entered from another one, a recovery transition back to that earlier place.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from compskill.learning.policy_data import segments
from compskill.learning.skill import LearnedSkill
from compskill.petri import add_transition
from compskill.runtime.executor import TrialResult
from compskill.runtime.primitives import get_primitive

__all__ = [
    "add_recovery",
    "attribute",
    "policy_transitions",
    "switching_transitions",
    "update_demo_weights",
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


def attribute(
    skill: LearnedSkill,
    trial: TrialResult,
    n_demos: int,
    input_index: Callable[[str, Sequence[str]], np.ndarray],
    *,
    exploration: dict[str, dict[str, np.ndarray]] | None = None,
) -> np.ndarray:
    """Share of each demonstration in shaping ``trial``, shape (n_demos,).

    The share is that of each demonstration's conditioned points in the GP kernel weights at
    up to about 50 states of each policy's executions (for a contextual policy: the states at
    which it started), each state counting once. A policy that explored by drawing exemplars
    (``exploration``, see ``LearnerConfig.explore``) credits each of its starts to the
    demonstration whose parameters it drew (nothing when it drew a trial's). Sums to 1, or is
    all zeros when no policy ran.
    """
    net = skill.net
    total = np.zeros(n_demos)
    by_policy = policy_transitions(net)
    for name, pm in skill.policies.items():
        steps = np.flatnonzero(np.isin(trial.transition, by_policy.get(name, [])))
        if len(steps) == 0:
            continue
        if pm.form == "contextual":
            steps = np.array([s.start for s in segments(trial.transition, by_policy[name], 0)])
        ex = (exploration or {}).get(name)
        if ex is not None and pm.primitive is not None:
            drawn = trial.extras.get(get_primitive(pm.primitive).exemplar_key)
            if drawn is not None:
                for j in drawn[steps, 0]:
                    src = int(ex["sources"][int(j)]) if np.isfinite(j) else n_demos
                    if src < n_demos:
                        total[src] += 1.0
                continue
        steps = steps[:: max(1, len(steps) // 50)]
        idx = input_index(name, net.state_names)
        total += pm.shares(trial.states[steps][:, idx], n_demos) * len(steps)
    s = total.sum()
    return total / s if s > 0 else total


def update_demo_weights(
    weights: np.ndarray,
    used: np.ndarray,
    share: np.ndarray,
    advantage: float,
    lr: float,
    bounds: tuple[float, float],
    groups: np.ndarray | None = None,
) -> np.ndarray:
    """Credit assignment: ``w_g <- w_g exp(lr * advantage * G * share_g)`` for the used ones.

    ``advantage`` is the trial's grade minus a running baseline and ``share_g`` the trial's
    attribution to group ``g``: to each demonstration, or (``groups`` given) summed over the
    demonstrations of each group, the mentor's style tags; ``G`` is the number of used
    groups, so an even share moves nothing after the renormalisation. Against a baseline, a
    group gains weight only when the trials that lean on it do better than trials do on
    average; without one, the groups with the most conditioned points would gain from every
    success. Grouping by style pools the evidence of every demonstration of a style, where a
    weight per demonstration would random-walk on the noise of single trials. The used weights
    keep a mean of 1 and stay within ``bounds``; the others are left alone.

    Returns
    -------
    ndarray of shape (n_demos,)
        The new weights (a new array).
    """
    out = np.array(weights, dtype=float)
    if not share[used].any():
        return out
    if groups is None:
        groups = np.arange(len(out))
    labels = np.unique(groups[used])
    factor = np.ones(len(out))
    for g in labels:
        members = used & (groups == g)
        factor[members] = np.exp(lr * advantage * len(labels) * share[members].sum())
    w = out[used] * factor[used]
    w /= w.mean()
    out[used] = np.clip(w, *bounds)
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
