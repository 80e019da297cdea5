"""The learned firing condition of Eq. (4): a prototype state with a tolerance."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from compskill._validation import as_float_array, check_real
from compskill.petri._cbase import CompiledCondition, Condition, fmt_value, lookup, var_index

__all__ = ["PrototypeCondition"]

_LOOP_MAX = 8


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
            abs(lookup(state, v) - c) <= t
            for v, c, t in zip(self.vars, self.center, self.tolerance, strict=True)
        )

    def compile(self, state_names: Sequence[str]) -> CompiledCondition:
        idx = np.array([var_index(state_names, v) for v in self.vars], dtype=np.intp)
        c = np.array(self.center)
        t = np.array(self.tolerance)
        if len(idx) == 1:
            i0, c0, t0 = int(idx[0]), float(c[0]), float(t[0])
            return lambda x, pe, se: bool(abs(x[i0] - c0) <= t0)
        if len(idx) <= _LOOP_MAX:  # a Python loop beats numpy's call overhead on a few values
            triples = tuple(zip(idx.tolist(), self.center, self.tolerance, strict=True))

            def few(x: np.ndarray, pe: float, se: float) -> bool:
                for i, ci, ti in triples:
                    if not abs(x[i] - ci) <= ti:
                        return False
                return True

            return few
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
            f"|{v} - {fmt_value(c)}| <= {fmt_value(t)}"
            for v, c, t in zip(self.vars, self.center, self.tolerance, strict=True)
        ]
        if len(parts) > 3:
            parts = [*parts[:2], f"... ({len(parts)} vars)"]
        return "prototype: " + ", ".join(parts)
