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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Real
from typing import Any, ClassVar

import numpy as np

from compskill.petri._cbase import CompiledCondition, Condition, fmt_value, lookup, var_index
from compskill.petri._prototype import PrototypeCondition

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


def _check_var(var: object, kind: str) -> None:
    if not isinstance(var, str) or not var:
        raise ValueError(f"{kind}.var: expected a state variable name, got {var!r}")


def _check_number(value: object, name: str, *, low: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    if low is not None and value < low:
        raise ValueError(f"{name}: must be >= {low:g}, got {value!r}")
    return float(value)


def _check_conditions(items: object, kind: str) -> tuple[Condition, ...]:
    out = tuple(items) if not isinstance(items, Condition) else (items,)
    for i, c in enumerate(out):
        if not isinstance(c, Condition):
            raise TypeError(f"{kind}.of[{i}]: expected a Condition, got {c!r}")
    return out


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

    def __post_init__(self) -> None:
        _check_var(self.var, self.kind)
        object.__setattr__(self, "value", _check_number(self.value, f"{self.kind}.value"))

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return lookup(state, self.var) > self.value

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        i, v = var_index(state_names, self.var), self.value
        return lambda x, pe, se: bool(x[i] > v)

    def variables(self) -> frozenset[str]:
        return frozenset((self.var,))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "var": self.var, "value": self.value}

    def describe(self) -> str:
        return f"{self.var} > {fmt_value(self.value)}"


@dataclass(frozen=True)
class Below(Condition):
    """``state[var] < value``."""

    var: str
    value: float
    kind: ClassVar[str] = "below"

    def __post_init__(self) -> None:
        _check_var(self.var, self.kind)
        object.__setattr__(self, "value", _check_number(self.value, f"{self.kind}.value"))

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return lookup(state, self.var) < self.value

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        i, v = var_index(state_names, self.var), self.value
        return lambda x, pe, se: bool(x[i] < v)

    def variables(self) -> frozenset[str]:
        return frozenset((self.var,))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "var": self.var, "value": self.value}

    def describe(self) -> str:
        return f"{self.var} < {fmt_value(self.value)}"


@dataclass(frozen=True)
class Between(Condition):
    """``low <= state[var] <= high``."""

    var: str
    low: float
    high: float
    kind: ClassVar[str] = "between"

    def __post_init__(self) -> None:
        _check_var(self.var, self.kind)
        object.__setattr__(self, "low", _check_number(self.low, "between.low"))
        object.__setattr__(self, "high", _check_number(self.high, "between.high"))
        if not self.low <= self.high:
            raise ValueError(f"between: expected low <= high, got low={self.low}, high={self.high}")

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return self.low <= lookup(state, self.var) <= self.high

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        i, lo, hi = var_index(state_names, self.var), self.low, self.high
        return lambda x, pe, se: bool(lo <= x[i] <= hi)

    def variables(self) -> frozenset[str]:
        return frozenset((self.var,))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "var": self.var, "low": self.low, "high": self.high}

    def describe(self) -> str:
        return f"{fmt_value(self.low)} <= {self.var} <= {fmt_value(self.high)}"


@dataclass(frozen=True)
class _TimeLimit(Condition):
    """Shared part of the time-limit conditions: a limit of ``seconds`` >= 0."""

    seconds: float

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "seconds", _check_number(self.seconds, f"{self.kind}.seconds", low=0.0)
        )

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "seconds": self.seconds}


@dataclass(frozen=True)
class PlaceElapsed(_TimeLimit):
    """Time since the enabling token entered its place is at least ``seconds``."""

    kind: ClassVar[str] = "place_elapsed"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return place_elapsed >= self.seconds

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        s = self.seconds
        return lambda x, pe, se: pe >= s

    def describe(self) -> str:
        return f"place time >= {fmt_value(self.seconds)} s"


@dataclass(frozen=True)
class SkillElapsed(_TimeLimit):
    """Time since the skill started is at least ``seconds``."""

    kind: ClassVar[str] = "skill_elapsed"

    def evaluate(
        self, state: Mapping[str, float], place_elapsed: float = 0.0, skill_elapsed: float = 0.0
    ) -> bool:
        return skill_elapsed >= self.seconds

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        s = self.seconds
        return lambda x, pe, se: se >= s

    def describe(self) -> str:
        return f"skill time >= {fmt_value(self.seconds)} s"


@dataclass(frozen=True)
class AllOf(Condition):
    """Logical AND of ``conditions`` (true when empty)."""

    conditions: tuple[Condition, ...]
    kind: ClassVar[str] = "all"

    def __post_init__(self) -> None:
        object.__setattr__(self, "conditions", _check_conditions(self.conditions, self.kind))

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
        object.__setattr__(self, "conditions", _check_conditions(self.conditions, self.kind))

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

    def __post_init__(self) -> None:
        _check_conditions((self.condition,), "not")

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
