"""Firing conditions C of an adaptive Petri net (paper Section II-A).

A condition c_i decides the boolean decision value d_i of transition i in Eq. (2). It reads

* the current state, a vector of named state variables (the skill file names them);
* ``place_elapsed``: seconds since the token that enables the transition entered its place
  (for a transition with several input places, since the last of them arrived);
* ``skill_elapsed``: seconds since the skill started.

Every condition has two evaluation paths that must agree (a test pins this):

* :meth:`Condition.evaluate` reads a ``Mapping[str, float]``: the plain reference;
* :meth:`Condition.compile` takes the ordered state names once and returns a closure
  ``f(x, place_elapsed, skill_elapsed) -> bool`` on a 1-D state vector ``x`` with the variable
  indices precomputed: the fast path for a 1 kHz control loop (termination conditions are
  checked every tick).

Conditions are immutable and compare by value; each serialises to a plain dict (for YAML and
PNML) with :meth:`Condition.to_dict` / :func:`condition_from_dict`, and prints a short
human-readable :meth:`Condition.describe` string such as ``pole_cos > 0.85``.

Comparisons are strict for ``above``/``below`` and inclusive for ``between`` and the
prototype tolerance; a NaN state value makes every comparison false. Time limits are met once
the elapsed time is greater than or equal to the limit.

:class:`PrototypeCondition` is the learned condition of Eq. (4): a prototype state c+ over
some variables and a per-variable tolerance, satisfied when ``|x_v - c+_v| <= tol_v`` for every
variable. :meth:`PrototypeCondition.from_states` builds it from recorded firing states.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from compskill._validation import as_float_array, check_real

__all__ = [
    "Above",
    "AllOf",
    "Always",
    "AnyOf",
    "Below",
    "Between",
    "CompiledCondition",
    "Condition",
    "Not",
    "PlaceElapsed",
    "PrototypeCondition",
    "SkillElapsed",
    "condition_from_dict",
]

CompiledCondition = Callable[[np.ndarray, float, float], bool]
"""A compiled condition: ``f(x, place_elapsed, skill_elapsed) -> bool``."""


def _fmt(v: float) -> str:
    return f"{v:g}"


class Condition:
    """Base class of firing conditions; see the module docstring for the two evaluation paths."""

    kind: ClassVar[str] = ""

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        """Evaluate the condition on a named state (reference implementation).

        Parameters
        ----------
        state : mapping of str to float
            Values of (at least) the variables the condition reads.
        place_elapsed : float
            Seconds since the enabling token entered its place.
        skill_elapsed : float
            Seconds since the skill started.

        Returns
        -------
        bool

        Raises
        ------
        KeyError
            If ``state`` lacks a variable the condition reads.
        """
        raise NotImplementedError

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        """Return a fast closure ``f(x, place_elapsed, skill_elapsed) -> bool``.

        Parameters
        ----------
        state_names : sequence of str
            Names of the components of the state vector ``x`` (shape ``(len(state_names),)``).

        Raises
        ------
        ValueError
            If the condition reads a variable that is not in ``state_names``.
        """
        raise NotImplementedError

    def variables(self) -> frozenset[str]:
        """Names of the state variables the condition reads."""
        return frozenset()

    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form (``{"kind": ..., ...}``) for YAML; inverse of `condition_from_dict`."""
        raise NotImplementedError

    def describe(self) -> str:
        """Short human-readable form, for example ``pole_cos > 0.85``."""
        raise NotImplementedError

    def __str__(self) -> str:
        return self.describe()


def _index(state_names: Sequence[str], var: str) -> int:
    try:
        return list(state_names).index(var)
    except ValueError:
        raise ValueError(
            f"condition reads state variable {var!r}, which is not among the state names "
            f"{list(state_names)!r}"
        ) from None


def _lookup(state: Mapping[str, float], var: str) -> float:
    try:
        return float(state[var])
    except KeyError:
        raise KeyError(f"state: missing variable {var!r} read by a condition") from None


@dataclass(frozen=True)
class Always(Condition):
    """The always-true condition (the default for a transition without a condition)."""

    kind: ClassVar[str] = "always"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return True

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        return lambda x, pe, se: True

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind}

    def describe(self) -> str:
        return "always"


@dataclass(frozen=True)
class Above(Condition):
    """``state[var] > value``."""

    var: str
    value: float
    kind: ClassVar[str] = "above"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return _lookup(state, self.var) > self.value

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        i, v = _index(state_names, self.var), self.value
        return lambda x, pe, se: bool(x[i] > v)

    def variables(self) -> frozenset[str]:
        return frozenset((self.var,))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "var": self.var, "value": self.value}

    def describe(self) -> str:
        return f"{self.var} > {_fmt(self.value)}"


@dataclass(frozen=True)
class Below(Condition):
    """``state[var] < value``."""

    var: str
    value: float
    kind: ClassVar[str] = "below"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return _lookup(state, self.var) < self.value

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        i, v = _index(state_names, self.var), self.value
        return lambda x, pe, se: bool(x[i] < v)

    def variables(self) -> frozenset[str]:
        return frozenset((self.var,))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "var": self.var, "value": self.value}

    def describe(self) -> str:
        return f"{self.var} < {_fmt(self.value)}"


@dataclass(frozen=True)
class Between(Condition):
    """``low <= state[var] <= high``."""

    var: str
    low: float
    high: float
    kind: ClassVar[str] = "between"

    def __post_init__(self) -> None:
        if not self.low <= self.high:
            raise ValueError(f"between: expected low <= high, got low={self.low}, high={self.high}")

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return self.low <= _lookup(state, self.var) <= self.high

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        i, lo, hi = _index(state_names, self.var), self.low, self.high
        return lambda x, pe, se: bool(lo <= x[i] <= hi)

    def variables(self) -> frozenset[str]:
        return frozenset((self.var,))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "var": self.var, "low": self.low, "high": self.high}

    def describe(self) -> str:
        return f"{_fmt(self.low)} <= {self.var} <= {_fmt(self.high)}"


@dataclass(frozen=True)
class PlaceElapsed(Condition):
    """Time since the enabling token entered its place is at least ``seconds``."""

    seconds: float
    kind: ClassVar[str] = "place_elapsed"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return place_elapsed >= self.seconds

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        s = self.seconds
        return lambda x, pe, se: pe >= s

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "seconds": self.seconds}

    def describe(self) -> str:
        return f"place time >= {_fmt(self.seconds)} s"


@dataclass(frozen=True)
class SkillElapsed(Condition):
    """Time since the skill started is at least ``seconds``."""

    seconds: float
    kind: ClassVar[str] = "skill_elapsed"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return skill_elapsed >= self.seconds

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        s = self.seconds
        return lambda x, pe, se: se >= s

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "seconds": self.seconds}

    def describe(self) -> str:
        return f"skill time >= {_fmt(self.seconds)} s"


@dataclass(frozen=True)
class AllOf(Condition):
    """Logical AND of ``conditions`` (true when empty)."""

    conditions: tuple[Condition, ...]
    kind: ClassVar[str] = "all"

    def __post_init__(self) -> None:
        object.__setattr__(self, "conditions", tuple(self.conditions))

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return all(c.evaluate(state, place_elapsed, skill_elapsed) for c in self.conditions)

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        fs = tuple(c.compile(state_names) for c in self.conditions)

        def f(x: np.ndarray, pe: float, se: float) -> bool:
            for g in fs:
                if not g(x, pe, se):
                    return False
            return True

        return f

    def variables(self) -> frozenset[str]:
        return frozenset().union(*(c.variables() for c in self.conditions))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "of": [c.to_dict() for c in self.conditions]}

    def describe(self) -> str:
        if not self.conditions:
            return "always"
        return " and ".join(f"({c.describe()})" for c in self.conditions)


@dataclass(frozen=True)
class AnyOf(Condition):
    """Logical OR of ``conditions`` (false when empty)."""

    conditions: tuple[Condition, ...]
    kind: ClassVar[str] = "any"

    def __post_init__(self) -> None:
        object.__setattr__(self, "conditions", tuple(self.conditions))

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return any(c.evaluate(state, place_elapsed, skill_elapsed) for c in self.conditions)

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        fs = tuple(c.compile(state_names) for c in self.conditions)

        def f(x: np.ndarray, pe: float, se: float) -> bool:
            for g in fs:
                if g(x, pe, se):
                    return True
            return False

        return f

    def variables(self) -> frozenset[str]:
        return frozenset().union(*(c.variables() for c in self.conditions))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "of": [c.to_dict() for c in self.conditions]}

    def describe(self) -> str:
        if not self.conditions:
            return "never"
        return " or ".join(f"({c.describe()})" for c in self.conditions)


@dataclass(frozen=True)
class Not(Condition):
    """Logical negation of ``condition``."""

    condition: Condition
    kind: ClassVar[str] = "not"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return not self.condition.evaluate(state, place_elapsed, skill_elapsed)

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        g = self.condition.compile(state_names)
        return lambda x, pe, se: not g(x, pe, se)

    def variables(self) -> frozenset[str]:
        return self.condition.variables()

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "of": self.condition.to_dict()}

    def describe(self) -> str:
        return f"not ({self.condition.describe()})"


@dataclass(frozen=True)
class PrototypeCondition(Condition):
    """Learned condition of Eq. (4): the state lies within ``tolerance`` of a prototype.

    True when ``|state[v] - center[v]| <= tolerance[v]`` for every variable ``v``.

    Parameters
    ----------
    vars : tuple of str, length m
        The variables the prototype is defined over.
    center : tuple of float, length m
        The prototype state c+.
    tolerance : tuple of float, length m
        Non-negative half-widths, one per variable.
    n_samples : int
        Number of recorded states the prototype was built from (0 if set by hand).
    """

    vars: tuple[str, ...]
    center: tuple[float, ...]
    tolerance: tuple[float, ...]
    n_samples: int = 0
    kind: ClassVar[str] = "prototype"

    def __post_init__(self) -> None:
        object.__setattr__(self, "vars", tuple(str(v) for v in self.vars))
        object.__setattr__(self, "center", tuple(float(v) for v in self.center))
        object.__setattr__(self, "tolerance", tuple(float(v) for v in self.tolerance))
        m = len(self.vars)
        if m == 0:
            raise ValueError("prototype.vars: expected at least one variable, got 0")
        if len(set(self.vars)) != m:
            raise ValueError(f"prototype.vars: names must be unique, got {list(self.vars)}")
        for name in ("center", "tolerance"):
            got = len(getattr(self, name))
            if got != m:
                raise ValueError(f"prototype.{name}: expected {m} values (one per var), got {got}")
        if not all(math.isfinite(c) for c in self.center):
            raise ValueError(f"prototype.center: expected finite values, got {self.center}")
        if not all(math.isfinite(t) and t >= 0 for t in self.tolerance):
            raise ValueError(
                f"prototype.tolerance: expected finite values >= 0, got {self.tolerance}"
            )

    @classmethod
    def from_states(
        cls,
        states: Any,
        weights: Any,
        vars: Sequence[str],
        *,
        n_std: float = 2.0,
        min_tolerance: float | Sequence[float] = 1e-3,
        rel_tolerance: float = 0.05,
    ) -> PrototypeCondition:
        """Build the prototype from weighted recorded firing states, Eq. (4).

        The paper writes c+ = [w_1 ... w_k][s^1 ... s^k]^T. We normalise the weights so that
        the prototype is a weighted *mean* and stays in the units of the state whatever the
        scale of the evaluation scores::

            c+ = sum_j w_j s^j / sum_j w_j

        The tolerance is ``n_std`` weighted standard deviations per variable,
        ``std_v = sqrt(sum_j w_j (s^j_v - c+_v)^2 / sum_j w_j)``, floored at
        ``max(min_tolerance_v, rel_tolerance * |c+_v|)`` so that a single trial (zero spread)
        still gives a satisfiable condition.

        Parameters
        ----------
        states : array-like of shape (k, m)
            ``states[j]`` is the recorded state s^j (the values of ``vars``) at which the
            transition fired in trial j.
        weights : array-like of shape (k,)
            Non-negative weights w_j from the evaluation of each trial; at least one > 0.
        vars : sequence of str, length m
            Names of the state components in the columns of ``states``.
        n_std : float, default 2.0
            Tolerance in weighted standard deviations (>= 0).
        min_tolerance : float or sequence of float (length m), default 1e-3
            Absolute floor of the tolerance per variable (>= 0).
        rel_tolerance : float, default 0.05
            Floor relative to ``|c+_v|`` (>= 0).

        Returns
        -------
        PrototypeCondition

        Raises
        ------
        ValueError
            If shapes disagree, there is no state, a weight is negative or all are zero.
        """
        vars = tuple(vars)
        m = len(vars)
        s = as_float_array(states, "states", ndim=2)
        if s.shape[1] != m:
            raise ValueError(f"states: expected {m} columns (one per var), got {s.shape[1]}")
        k = s.shape[0]
        if k == 0:
            raise ValueError("states: expected at least one recorded firing state, got 0")
        w = as_float_array(weights, "weights", shape=(k,))
        if np.any(w < 0):
            raise ValueError(f"weights: expected values >= 0, got min {w.min():g}")
        total = w.sum()
        if total <= 0:
            raise ValueError("weights: expected at least one positive weight, got all zero")
        n_std = check_real(n_std, "n_std", low=0.0)
        rel_tolerance = check_real(rel_tolerance, "rel_tolerance", low=0.0)
        floor = np.broadcast_to(as_float_array(min_tolerance, "min_tolerance", ndim=(0, 1)), (m,))
        if np.any(floor < 0):
            raise ValueError(f"min_tolerance: expected values >= 0, got {floor.tolist()}")
        center = (w @ s) / total
        std = np.sqrt((w @ (s - center) ** 2) / total)
        tol = np.maximum(n_std * std, np.maximum(floor, rel_tolerance * np.abs(center)))
        return cls(vars, tuple(center.tolist()), tuple(tol.tolist()), n_samples=k)

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return all(
            abs(_lookup(state, v) - c) <= t
            for v, c, t in zip(self.vars, self.center, self.tolerance, strict=True)
        )

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        idx = np.array([_index(state_names, v) for v in self.vars], dtype=np.intp)
        c = np.array(self.center)
        t = np.array(self.tolerance)
        if len(idx) == 1:
            i0, c0, t0 = int(idx[0]), float(c[0]), float(t[0])
            return lambda x, pe, se: bool(abs(x[i0] - c0) <= t0)
        return lambda x, pe, se: bool(np.all(np.abs(x[idx] - c) <= t))

    def variables(self) -> frozenset[str]:
        return frozenset(self.vars)

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "vars": list(self.vars),
            "center": list(self.center),
            "tolerance": list(self.tolerance),
            "n_samples": self.n_samples,
        }

    def describe(self) -> str:
        parts = [
            f"|{v} - {_fmt(c)}| <= {_fmt(t)}"
            for v, c, t in zip(self.vars, self.center, self.tolerance, strict=True)
        ]
        if len(parts) > 3:
            parts = [*parts[:2], f"... ({len(parts)} vars)"]
        return "prototype: " + ", ".join(parts)


_KINDS: dict[str, type[Condition]] = {
    c.kind: c
    for c in (
        Always,
        Above,
        Below,
        Between,
        PlaceElapsed,
        SkillElapsed,
        AllOf,
        AnyOf,
        Not,
        PrototypeCondition,
    )
}


def condition_from_dict(
    obj: Any, path: str = "condition", state_names: Sequence[str] | None = None
) -> Condition:
    """Build a condition from its plain-dict form (inverse of `Condition.to_dict`).

    Parameters
    ----------
    obj : dict
        For example ``{"kind": "above", "var": "pole_cos", "value": 0.85}``. ``None`` means
        `Always`.
    path : str
        Where the dict sits in its file, used in error messages.
    state_names : sequence of str, optional
        If given, every variable the condition reads must be one of these.

    Returns
    -------
    Condition

    Raises
    ------
    ValueError
        Listing every problem found, one per line, each prefixed by the path of the bad field.
    """
    from compskill.petri._parse import parse_condition

    errors: list[str] = []
    cond = parse_condition(obj, path, errors, state_names)
    if errors or cond is None:
        raise ValueError("\n".join(errors))
    return cond


def condition_kinds() -> dict[str, type[Condition]]:
    """The registered condition kinds, by ``kind`` name."""
    return dict(_KINDS)
