"""Adapting an APN: Eq. (3) decay, Eq. (4) condition update, adding and dropping nodes.

Paper Section II-A: when a transition is found problematic, its firing probability decays,

    lambda_i* = kappa lambda_i,   kappa < 1                                       (3)

and once lambda_i drops below a floor its condition is rebuilt from the states s_i^j recorded
when the transition fired in trials j, weighted by the evaluation w_j of each trial,

    c_i+ = [w_1 ... w_k] [s_i^1 ... s_i^k]^T                                       (4)

(normalised here to a weighted mean, with a tolerance from the weighted spread, see
:meth:`~compskill.petri.conditions.PrototypeCondition.from_states`); lambda_i then resets to the
mentor's value (or a given one). Places and transitions are added and dropped with the
incidence matrix kept consistent.

Every function here mutates ``net`` in place and appends one
:class:`~compskill.petri._audit.AdaptationRecord` per change to ``net.audit``, with the
caller's ``reason`` and optional ``trial`` index. Input is validated before anything changes,
so a failed call leaves the net as it was.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from compskill._validation import as_float_array, check_int, check_real
from compskill.petri._audit import AdaptationRecord
from compskill.petri._serial import place_to_dict, transition_to_dict
from compskill.petri.apn import AdaptivePetriNet
from compskill.petri.conditions import AllOf, Always, Condition, PrototypeCondition, _TimeLimit
from compskill.petri.net import PlaceInfo, TransitionInfo

__all__ = [
    "AdaptationOutcome",
    "adapt_transition",
    "add_place",
    "add_transition",
    "decay_fire_prob",
    "drop_place",
    "drop_transition",
    "prototype_variables",
    "set_condition",
    "set_duration",
    "set_fire_prob",
    "update_condition",
]


def _check_net(net: Any) -> AdaptivePetriNet:
    if not isinstance(net, AdaptivePetriNet):
        raise TypeError(f"net: expected an AdaptivePetriNet, got {type(net).__name__}")
    return net


def _trial(trial: Any) -> int | None:
    return None if trial is None else check_int(trial, "trial", low=0)


def _reason(reason: Any) -> str:
    if not isinstance(reason, str) or not reason.strip():
        raise ValueError(f"reason: expected a non-empty string saying why, got {reason!r}")
    return reason


def decay_fire_prob(
    net: AdaptivePetriNet, transition: str, kappa: float, *, reason: str, trial: int | None = None
) -> float:
    """Decay the firing probability of ``transition``: Eq. (3), lambda <- kappa lambda.

    Parameters
    ----------
    net : AdaptivePetriNet
    transition : str
    kappa : float
        Decay factor in (0, 1).
    reason : str
        Why (recorded in the audit log).
    trial : int, optional
        Index of the trial that caused it.

    Returns
    -------
    float
        The new lambda.

    Raises
    ------
    KeyError
        If ``transition`` is unknown.
    ValueError
        If ``kappa`` is not in (0, 1) or ``reason`` is empty.
    """
    net = _check_net(net)
    j = net.transition_index(transition)
    kappa = check_real(kappa, "kappa", low=0.0, high=1.0, low_open=True, high_open=True)
    reason, trial = _reason(reason), _trial(trial)
    old = net.fire_prob(j)
    new = kappa * old
    net._edit_transition(j, prob=new)
    net._log(AdaptationRecord("decay", net.transitions[j], reason, old, new, trial))
    return new


def prototype_variables(
    net: AdaptivePetriNet, transition: str | int, vars: Sequence[str] | None = None
) -> tuple[str, ...]:
    """The variables an Eq. (4) prototype of ``transition`` is built on, in its order: ``vars``
    if given, else those its current condition reads (all state variables if it reads none).

    Raises
    ------
    ValueError
        If ``vars`` is empty or names a variable the net does not declare.
    """
    net = _check_net(net)
    j = net.transition_index(transition) if isinstance(transition, str) else int(transition)
    if vars is not None:
        vars = tuple(vars)
        unknown = [v for v in vars if v not in net.state_names]
        if unknown or not vars:
            raise ValueError(
                f"vars: expected state variables among {list(net.state_names)}, got {list(vars)}"
            )
        return vars
    read = net.condition(j).variables()
    return tuple(v for v in net.state_names if v in read) or net.state_names


def update_condition(
    net: AdaptivePetriNet,
    transition: str,
    states: Any,
    weights: Any,
    *,
    reason: str,
    trial: int | None = None,
    vars: Sequence[str] | None = None,
    n_std: float = 2.0,
    min_tolerance: float | Sequence[float] = 1e-3,
    rel_tolerance: float = 0.05,
    reset_to: float | None = None,
    keep_time_limits: bool = True,
) -> PrototypeCondition:
    """Rebuild the condition of ``transition`` from recorded firing states, Eq. (4).

    The new condition is a `PrototypeCondition` (weighted mean and weighted spread, see
    `PrototypeCondition.from_states`); lambda then resets to its initial value (the mentor's)
    or to ``reset_to``. Two audit records are appended (``update_condition``,
    ``reset_fire_prob``).

    Eq. (4) learns where in state space a transition fires; it says nothing about timers. A
    condition that is a conjunction (``all``) of time limits (``place_elapsed``,
    ``skill_elapsed``) and state tests keeps its time limits by default: the net receives
    ``all(time limits..., prototype)``, so a "wait at least 0.3 s in the place" rule survives the
    rebuild (the firing states cannot express it: they were all recorded after the wait).

    Parameters
    ----------
    net : AdaptivePetriNet
    transition : str
    states : array-like of shape (k, len(net.state_names))
        Full state vectors at which the transition fired, one per trial (for instance from
        `FiringTrace.states_at`).
    weights : array-like of shape (k,)
        Evaluation weights w_j >= 0, at least one positive.
    reason : str
        Why (recorded in the audit log).
    trial : int, optional
    vars : sequence of str, optional
        Variables of the prototype; default those the current condition reads, or every state
        variable if it reads none (for example a time limit or `Always`).
    n_std, min_tolerance, rel_tolerance
        Tolerance settings, see `PrototypeCondition.from_states`.
    reset_to : float in [0, 1], optional
        Reset value of lambda; default the initial value.
    keep_time_limits : bool, default True
        Keep the time limits of a conjunctive condition (see above); False replaces the whole
        condition by the prototype.

    Returns
    -------
    PrototypeCondition
        The new prototype (the net's condition is it, or it joined to the kept time limits).

    Raises
    ------
    ValueError
        On shapes, weights or settings, naming the argument.
    """
    net = _check_net(net)
    j = net.transition_index(transition)
    reason, trial = _reason(reason), _trial(trial)
    keep = _check_keep(keep_time_limits)
    cond = _build_prototype(net, j, states, weights, vars, n_std, min_tolerance, rel_tolerance)
    new_lam = _reset_value(net, j, reset_to)
    _apply_prototype(net, j, cond, new_lam, reason, trial, keep)
    return cond


def _check_keep(keep_time_limits: Any) -> bool:
    if not isinstance(keep_time_limits, bool):
        raise TypeError(f"keep_time_limits: expected a bool, got {keep_time_limits!r}")
    return keep_time_limits


def _time_limits(cond: Condition) -> tuple[Condition, ...]:
    """The time limits joined by a top-level ``all`` (none for any other condition)."""
    if isinstance(cond, AllOf):
        return tuple(c for c in cond.conditions if isinstance(c, _TimeLimit))
    return ()


def _build_prototype(
    net: AdaptivePetriNet,
    j: int,
    states: Any,
    weights: Any,
    vars: Sequence[str] | None,
    n_std: float,
    min_tolerance: float | Sequence[float],
    rel_tolerance: float,
) -> PrototypeCondition:
    d = len(net.state_names)
    s = as_float_array(states, "states", ndim=2)
    if s.shape[1] != d:
        raise ValueError(
            f"states: expected {d} columns (one per state variable of the net), got {s.shape[1]}"
        )
    vars_ = prototype_variables(net, j, vars)
    cols = [net.state_names.index(v) for v in vars_]
    return PrototypeCondition.from_states(
        s[:, cols],
        weights,
        vars_,
        n_std=n_std,
        min_tolerance=min_tolerance,
        rel_tolerance=rel_tolerance,
    )


def _reset_value(net: AdaptivePetriNet, j: int, reset_to: float | None) -> float:
    if reset_to is None:
        return float(net.initial_fire_probs[j])
    return check_real(reset_to, "reset_to", low=0.0, high=1.0)


def _apply_prototype(
    net: AdaptivePetriNet,
    j: int,
    cond: PrototypeCondition,
    new_lam: float,
    reason: str,
    trial: int | None,
    keep_time_limits: bool,
) -> None:
    """Install the prototype (joined to the old condition's time limits when kept)."""
    name = net.transitions[j]
    timers = _time_limits(net.condition(j)) if keep_time_limits else ()
    if timers:
        cond = AllOf((*timers, cond))
    old_cond, old_lam = net.condition(j).to_dict(), net.fire_prob(j)
    net._edit_transition(j, condition=cond, prob=new_lam)
    net._log(AdaptationRecord("update_condition", name, reason, old_cond, cond.to_dict(), trial))
    net._log(AdaptationRecord("reset_fire_prob", name, reason, old_lam, new_lam, trial))


@dataclass(frozen=True)
class AdaptationOutcome:
    """What `adapt_transition` did: the new lambda and whether the condition was rebuilt."""

    fire_prob: float
    condition_updated: bool
    condition: Condition


def adapt_transition(
    net: AdaptivePetriNet,
    transition: str,
    *,
    kappa: float,
    floor: float,
    states: Any,
    weights: Any,
    reason: str,
    trial: int | None = None,
    **prototype: Any,
) -> AdaptationOutcome:
    """Eq. (3) then, if lambda fell below ``floor``, Eq. (4): the paper's adaptation step.

    Parameters
    ----------
    net, transition, kappa, reason, trial
        As for `decay_fire_prob`.
    floor : float in [0, 1]
        The level below which the condition is rebuilt.
    states, weights
        As for `update_condition`; only used (and then required to be non-empty) when the
        condition is rebuilt.
    **prototype
        ``vars``, ``n_std``, ``min_tolerance``, ``rel_tolerance``, ``reset_to``,
        ``keep_time_limits`` for `update_condition`.

    Returns
    -------
    AdaptationOutcome

    Raises
    ------
    ValueError
        If the condition must be rebuilt but ``states`` is empty, before anything changes.
    """
    net = _check_net(net)
    j = net.transition_index(transition)
    floor = check_real(floor, "floor", low=0.0, high=1.0)
    kappa = check_real(kappa, "kappa", low=0.0, high=1.0, low_open=True, high_open=True)
    reason, trial = _reason(reason), _trial(trial)
    unknown = sorted(set(prototype) - _PROTOTYPE_KW)
    if unknown:
        raise TypeError(f"adapt_transition: unexpected keyword arguments {unknown}")
    keep = _check_keep(prototype.get("keep_time_limits", True))
    rebuild = kappa * net.fire_prob(j) < floor
    cond = new_lam = None
    if rebuild:
        s = np.asarray(states, dtype=float)
        if s.ndim != 2 or s.shape[0] == 0:
            raise ValueError(
                f"states: lambda of {net.transitions[j]!r} falls below floor={floor:g}, so its "
                f"condition is rebuilt (Eq. (4)); that needs at least one recorded firing state, "
                f"got shape {s.shape}"
            )
        cond = _build_prototype(
            net,
            j,
            s,
            weights,
            prototype.get("vars"),
            prototype.get("n_std", 2.0),
            prototype.get("min_tolerance", 1e-3),
            prototype.get("rel_tolerance", 0.05),
        )
        new_lam = _reset_value(net, j, prototype.get("reset_to"))
    decay_fire_prob(net, transition, kappa, reason=reason, trial=trial)
    if cond is not None:
        _apply_prototype(net, j, cond, new_lam, reason, trial, keep)
    return AdaptationOutcome(net.fire_prob(j), rebuild, net.condition(j))


_PROTOTYPE_KW = frozenset(
    {"vars", "n_std", "min_tolerance", "rel_tolerance", "reset_to", "keep_time_limits"}
)


def set_fire_prob(
    net: AdaptivePetriNet, transition: str, value: float, *, reason: str, trial: int | None = None
) -> None:
    """Set lambda of ``transition`` to ``value`` in [0, 1] (logged as ``set_fire_prob``)."""
    net = _check_net(net)
    j = net.transition_index(transition)
    value = check_real(value, "value", low=0.0, high=1.0)
    reason, trial = _reason(reason), _trial(trial)
    old = net.fire_prob(j)
    net._edit_transition(j, prob=value)
    net._log(AdaptationRecord("set_fire_prob", net.transitions[j], reason, old, value, trial))


def set_duration(
    net: AdaptivePetriNet,
    transition: str,
    seconds: float,
    *,
    reason: str,
    trial: int | None = None,
) -> None:
    """Set the action duration of ``transition`` to ``seconds`` > 0 (logged as
    ``set_duration``)."""
    net = _check_net(net)
    j = net.transition_index(transition)
    seconds = check_real(seconds, "seconds", low=0.0, low_open=True)
    reason, trial = _reason(reason), _trial(trial)
    old = net.transition_info(j).duration
    net._edit_transition(j, duration=seconds)
    net._log(AdaptationRecord("set_duration", net.transitions[j], reason, old, seconds, trial))


def set_condition(
    net: AdaptivePetriNet,
    transition: str,
    condition: Condition,
    *,
    reason: str,
    trial: int | None = None,
) -> None:
    """Replace the condition of ``transition`` (logged as ``set_condition``).

    Raises
    ------
    ValueError
        If the condition reads variables the net does not declare.
    """
    net = _check_net(net)
    j = net.transition_index(transition)
    reason, trial = _reason(reason), _trial(trial)
    old = net.condition(j).to_dict()
    net._edit_transition(j, condition=condition)
    rec = AdaptationRecord(
        "set_condition", net.transitions[j], reason, old, condition.to_dict(), trial
    )
    net._log(rec)


def add_place(
    net: AdaptivePetriNet,
    name: str,
    *,
    reason: str,
    tokens: int = 0,
    role: str = "normal",
    description: str = "",
    trial: int | None = None,
) -> None:
    """Add a place (a new row of pre/post, no arcs yet).

    Raises
    ------
    ValueError
        If the name is taken or invalid, ``tokens < 0`` or ``role`` unknown.
    """
    net = _check_net(net)
    reason, trial = _reason(reason), _trial(trial)
    tokens = check_int(tokens, "tokens", low=0)
    info = PlaceInfo(role, description)
    net._edit_add_place(name, tokens, info)
    net._log(AdaptationRecord("add_place", name, reason, None, place_to_dict(net, name), trial))


def drop_place(net: AdaptivePetriNet, name: str, *, reason: str, trial: int | None = None) -> None:
    """Drop a place that no transition uses.

    Raises
    ------
    KeyError
        If there is no such place.
    ValueError
        If transitions still use it (the message names them and how).
    """
    net = _check_net(net)
    i = net.place_index(name)
    reason, trial = _reason(reason), _trial(trial)
    users = [
        f"{t} ({'input' if net.pre[i, j] else ''}{'/' if net.pre[i, j] and net.post[i, j] else ''}"
        f"{'output' if net.post[i, j] else ''})"
        for j, t in enumerate(net.transitions)
        if net.pre[i, j] or net.post[i, j]
    ]
    if users:
        raise ValueError(
            f"place: cannot drop {name!r}, used by transitions {', '.join(users)}; "
            "drop or rewire those first"
        )
    old = place_to_dict(net, name)
    net._edit_drop_place(name)
    net._log(AdaptationRecord("drop_place", name, reason, old, None, trial))


def _arc_column(net: AdaptivePetriNet, arcs: Any, what: str) -> np.ndarray:
    col = np.zeros(net.n_places, dtype=np.int64)
    if isinstance(arcs, str):
        arcs = [arcs]
    items = arcs.items() if isinstance(arcs, Mapping) else ((p, 1) for p in arcs)
    for p, w in items:
        if p not in net.places:
            raise ValueError(f"{what}: unknown place {p!r}, expected one of {list(net.places)}")
        col[net.place_index(p)] += check_int(w, f"{what}.{p}", low=1)
    return col


def add_transition(
    net: AdaptivePetriNet,
    name: str,
    *,
    inputs: Mapping[str, int] | Sequence[str],
    outputs: Mapping[str, int] | Sequence[str],
    reason: str,
    condition: Condition | None = None,
    fire_prob: float = 1.0,
    policy: str | None = None,
    form: str = "reactive",
    duration: float | None = None,
    termination: Condition | None = None,
    priority: int = 0,
    description: str = "",
    trial: int | None = None,
) -> None:
    """Add a transition (a new column of pre/post), for instance a recovery transition.

    Parameters
    ----------
    net : AdaptivePetriNet
    name : str
    inputs, outputs : sequence of place names or mapping place -> weight (>= 1)
        ``inputs`` must not be empty.
    reason : str
    condition : Condition, optional
        Default `Always`.
    fire_prob : float in [0, 1], default 1.0
        Also the transition's initial (reset) lambda.
    policy : str, optional
        Default ``name``.
    form, duration, termination, priority, description
        As for `TransitionInfo`.
    trial : int, optional

    Raises
    ------
    ValueError, TypeError
        If the name is taken, a place is unknown, a weight or probability is out of range, or a
        condition reads undeclared variables; the net is then unchanged.
    """
    net = _check_net(net)
    reason, trial = _reason(reason), _trial(trial)
    pre_col = _arc_column(net, inputs, "inputs")
    if not pre_col.any():
        raise ValueError("inputs: a transition needs at least one input place, got none")
    post_col = _arc_column(net, outputs, "outputs")
    fire_prob = check_real(fire_prob, "fire_prob", low=0.0, high=1.0)
    condition = Always() if condition is None else condition
    info = TransitionInfo(
        policy=name if policy is None else policy,
        form=form,
        duration=duration,
        termination=termination,
        priority=priority,
        description=description,
    )
    net._edit_add_transition(name, pre_col, post_col, fire_prob, fire_prob, condition, info)
    new = transition_to_dict(net, name)
    net._log(AdaptationRecord("add_transition", name, reason, None, new, trial))


def drop_transition(
    net: AdaptivePetriNet, name: str, *, reason: str, trial: int | None = None
) -> None:
    """Drop a transition and its arcs.

    Raises
    ------
    KeyError
        If there is no such transition.
    """
    net = _check_net(net)
    net.transition_index(name)
    reason, trial = _reason(reason), _trial(trial)
    old = transition_to_dict(net, name)
    net._edit_drop_transition(name)
    net._log(AdaptationRecord("drop_transition", name, reason, old, None, trial))
