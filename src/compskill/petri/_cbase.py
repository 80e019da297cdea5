"""The base class of firing conditions and the helpers its subclasses share."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

__all__ = ["CompiledCondition", "Condition", "fmt_value", "lookup", "var_index"]

CompiledCondition = Callable[[np.ndarray, float, float], bool]
"""A compiled condition: ``f(x, place_elapsed, skill_elapsed) -> bool``."""


def fmt_value(v: float) -> str:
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


def var_index(state_names: Sequence[str], var: str) -> int:
    try:
        return list(state_names).index(var)
    except ValueError:
        raise ValueError(
            f"condition reads state variable {var!r}, which is not among the state names "
            f"{list(state_names)!r}"
        ) from None


def lookup(state: Mapping[str, float], var: str) -> float:
    try:
        return float(state[var])
    except KeyError:
        raise KeyError(f"state: missing variable {var!r} read by a condition") from None
