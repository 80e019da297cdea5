"""Petri nets PN = (P, T, A, M0) and the records that describe their places and transitions.

Notation (paper Section II-A). With ``n_p`` places and ``n_t`` transitions:

* ``pre[p, t]``: tokens transition t takes from place p; ``post[p, t]``: tokens it puts in p;
  both non-negative integer arrays of shape ``(n_p, n_t)``;
* ``A = post - pre``: the incidence matrix;
* a marking ``M``: an integer array of shape ``(n_p,)``, ``M0`` the initial one;
* a firing vector ``mu``: a boolean array of shape ``(n_t,)``.

Firing obeys the state equation Eq. (1), ``M' = M + A mu``. A transition is a *timed action*
(see docs/design.md): :meth:`PetriNet.start` takes the input tokens (``M - pre mu``) when the action
begins and :meth:`PetriNet.complete` puts the output tokens (``+ post mu``) when it ends; the
two together are exactly Eq. (1), which :meth:`PetriNet.fire` applies atomically.

Decisions (Eq. (2)), firing probabilities and conditions live in
:class:`compskill.petri.apn.AdaptivePetriNet`.

The marking is not held by the net: every method takes it explicitly and returns a new array,
so one net can drive many concurrent episodes. The runtime executor owns the marking.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from compskill._validation import check_choice, check_int, check_real
from compskill.petri.conditions import Condition

__all__ = [
    "FORMS",
    "ROLES",
    "PetriNet",
    "PlaceInfo",
    "TransitionInfo",
]

ROLES = ("normal", "success", "failure")
"""Place roles: ordinary, terminal success, terminal failure."""

FORMS = ("reactive", "contextual")
"""Transition policy forms (docs/design.md, "Policies: two forms")."""


@dataclass(frozen=True)
class PlaceInfo:
    """What a place means: its ``role`` (one of `ROLES`) and a ``description``."""

    role: str = "normal"
    description: str = ""

    def __post_init__(self) -> None:
        check_choice(self.role, "role", ROLES)


@dataclass(frozen=True)
class TransitionInfo:
    """Per-transition metadata the learner and the executor read.

    Parameters
    ----------
    policy : str
        Name of the control policy that drives the transition's action.
    form : {"reactive", "contextual"}
        Policy form.
    duration : float or None
        Duration of the action in seconds (the action completes after it), if fixed.
    termination : Condition or None
        Condition that completes the action early (checked every control tick; its
        ``place_elapsed`` is the time since the action started). With neither ``duration`` nor
        ``termination`` the action is instantaneous.
    priority : int
        Conflict priority (higher first), see the module docstring.
    description : str
        Free text.
    """

    policy: str
    form: str = "reactive"
    duration: float | None = None
    termination: Condition | None = None
    priority: int = 0
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.policy, str) or not self.policy:
            raise ValueError(f"policy: expected a non-empty name, got {self.policy!r}")
        check_choice(self.form, "form", FORMS)
        if self.duration is not None:
            object.__setattr__(
                self, "duration", check_real(self.duration, "duration", low=0.0, low_open=True)
            )
        if self.termination is not None and not isinstance(self.termination, Condition):
            raise TypeError(f"termination: expected a Condition, got {self.termination!r}")
        object.__setattr__(self, "priority", check_int(self.priority, "priority"))

    @property
    def instantaneous(self) -> bool:
        """True when the action has neither a duration nor a termination condition."""
        return self.duration is None and self.termination is None


def _names(values: Iterable[str], what: str) -> tuple[str, ...]:
    out = tuple(values)
    for v in out:
        if not isinstance(v, str) or not v:
            raise ValueError(f"{what}: expected non-empty strings, got {v!r}")
    seen: set[str] = set()
    dup = [v for v in out if v in seen or seen.add(v)]
    if dup:
        raise ValueError(f"{what}: names must be unique, got duplicates {sorted(set(dup))}")
    return out


def _int_matrix(value: Any, name: str, shape: tuple[int, int]) -> np.ndarray:
    arr = np.asarray(value)
    if arr.size == 0:
        arr = arr.reshape(shape)
    if arr.shape != shape:
        raise ValueError(f"{name}: expected shape {shape} (places, transitions), got {arr.shape}")
    if arr.dtype.kind not in "iub" and not (
        arr.dtype.kind == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr))
    ):
        raise ValueError(f"{name}: expected integer arc weights, got dtype {arr.dtype}")
    arr = arr.astype(np.int64)
    if np.any(arr < 0):
        raise ValueError(f"{name}: arc weights must be >= 0, got min {int(arr.min())}")
    arr.flags.writeable = False
    return arr


class PetriNet:
    """A place/transition net PN = (P, T, A, M0).

    Parameters
    ----------
    places : sequence of str, length n_p
        Unique place names.
    transitions : sequence of str, length n_t
        Unique transition names, disjoint from the place names.
    pre, post : array-like of int, shape (n_p, n_t)
        Input and output arc weights (>= 0).
    initial_marking : array-like of int, shape (n_p,)
        M0 (>= 0).

    Raises
    ------
    ValueError
        If names repeat, shapes disagree or weights/tokens are negative or not integers.
    """

    def __init__(
        self,
        places: Sequence[str],
        transitions: Sequence[str],
        pre: Any,
        post: Any,
        initial_marking: Any,
    ) -> None:
        self._places = _names(places, "places")
        self._transitions = _names(transitions, "transitions")
        both = set(self._places) & set(self._transitions)
        if both:
            raise ValueError(f"transitions: names already used by places: {sorted(both)}")
        shape = (len(self._places), len(self._transitions))
        self._pre = _int_matrix(pre, "pre", shape)
        self._post = _int_matrix(post, "post", shape)
        self._m0 = self.check_marking(initial_marking, "initial_marking")
        self._reindex()

    def _reindex(self) -> None:
        self._pindex = {p: i for i, p in enumerate(self._places)}
        self._tindex = {t: j for j, t in enumerate(self._transitions)}
        self._incidence = self._post - self._pre
        self._incidence.flags.writeable = False
        self._inputs = [
            tuple((int(i), int(self._pre[i, j])) for i in np.flatnonzero(self._pre[:, j]))
            for j in range(len(self._transitions))
        ]
        self._input_idx = [np.array([i for i, _ in ins], dtype=np.intp) for ins in self._inputs]
        self._entered_idx = [
            np.flatnonzero((self._post[:, j] > 0) & (self._pre[:, j] == 0))
            for j in range(len(self._transitions))
        ]

    # -- structure ------------------------------------------------------------------------
    @property
    def places(self) -> tuple[str, ...]:
        """Place names P, in matrix-row order."""
        return self._places

    @property
    def transitions(self) -> tuple[str, ...]:
        """Transition names T, in matrix-column order."""
        return self._transitions

    @property
    def n_places(self) -> int:
        """Number of places n_p."""
        return len(self._places)

    @property
    def n_transitions(self) -> int:
        """Number of transitions n_t."""
        return len(self._transitions)

    @property
    def pre(self) -> np.ndarray:
        """Input arc weights, read-only int array of shape (n_p, n_t)."""
        return self._pre

    @property
    def post(self) -> np.ndarray:
        """Output arc weights, read-only int array of shape (n_p, n_t)."""
        return self._post

    @property
    def incidence(self) -> np.ndarray:
        """The incidence matrix A = post - pre, read-only int array of shape (n_p, n_t)."""
        return self._incidence

    @property
    def initial_marking(self) -> np.ndarray:
        """M0, a fresh int array of shape (n_p,)."""
        return self._m0.copy()

    def place_index(self, place: str | int) -> int:
        """Row index of ``place`` (a name or an index).

        Raises
        ------
        KeyError
            If there is no such place.
        """
        return self._lookup(place, self._pindex, self._places, "place")

    def transition_index(self, transition: str | int) -> int:
        """Column index of ``transition`` (a name or an index).

        Raises
        ------
        KeyError
            If there is no such transition.
        """
        return self._lookup(transition, self._tindex, self._transitions, "transition")

    @staticmethod
    def _lookup(key: str | int, index: dict[str, int], names: tuple[str, ...], what: str) -> int:
        if isinstance(key, str):
            try:
                return index[key]
            except KeyError:
                raise KeyError(
                    f"{what}: unknown {what} {key!r}, expected one of {list(names)}"
                ) from None
        if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
            if 0 <= int(key) < len(names):
                return int(key)
            raise KeyError(f"{what}: index {key} out of range [0, {len(names)})")
        raise KeyError(f"{what}: expected a name or an index, got {key!r}")

    def inputs(self, transition: str | int) -> dict[str, int]:
        """Input places of ``transition`` with their arc weights."""
        j = self.transition_index(transition)
        return {self._places[i]: w for i, w in self._inputs[j]}

    def outputs(self, transition: str | int) -> dict[str, int]:
        """Output places of ``transition`` with their arc weights."""
        j = self.transition_index(transition)
        return {self._places[i]: int(self._post[i, j]) for i in np.flatnonzero(self._post[:, j])}

    def entered_places(self, transition: str | int) -> tuple[str, ...]:
        """Places whose clock restarts when ``transition`` completes.

        These are its output places that are not also input places: a self-loop such as a
        repeated swing (P1 -> P1) hands the token back to the place it came from, and the time
        spent in that place (``place_elapsed``) keeps counting.
        """
        j = self.transition_index(transition)
        return tuple(self._places[i] for i in self._entered_idx[j])

    def entered_place_indices(self, transition: str | int) -> np.ndarray:
        """Row indices of `entered_places` (an int array, for the executor's fast path)."""
        return self._entered_idx[self.transition_index(transition)].copy()

    # -- markings and firing --------------------------------------------------------------
    def check_marking(self, marking: Any, name: str = "marking") -> np.ndarray:
        """Return ``marking`` as a fresh int64 array of shape (n_p,).

        Raises
        ------
        ValueError
            If the shape is wrong or a count is negative or not an integer.
        """
        arr = np.asarray(marking)
        if arr.shape != (len(self._places),):
            raise ValueError(
                f"{name}: expected shape ({len(self._places)},) (one count per place), "
                f"got {arr.shape}"
            )
        if arr.dtype.kind not in "iu" and not (
            arr.dtype.kind in "fb" and np.all(arr == np.round(arr))
        ):
            raise ValueError(f"{name}: expected integer token counts, got dtype {arr.dtype}")
        arr = arr.astype(np.int64)
        if np.any(arr < 0):
            raise ValueError(f"{name}: token counts must be >= 0, got {arr.tolist()}")
        return arr

    def firing_vector(self, transitions: Any) -> np.ndarray:
        """Build mu, a bool array of shape (n_t,), from names/indices or a boolean vector.

        Raises
        ------
        ValueError, KeyError
            If a vector has the wrong shape or a name is unknown.
        """
        if isinstance(transitions, (list, tuple, np.ndarray)) and len(transitions):
            arr = np.asarray(transitions)
            if arr.dtype == bool:
                if arr.shape != (len(self._transitions),):
                    raise ValueError(
                        f"mu: expected shape ({len(self._transitions)},), got {arr.shape}"
                    )
                return arr.copy()
        if isinstance(transitions, (str, int, np.integer)):
            transitions = [transitions]
        mu = np.zeros(len(self._transitions), dtype=bool)
        for t in transitions:
            j = self.transition_index(t)
            if mu[j]:
                raise ValueError(f"mu: transition {self._transitions[j]!r} listed twice")
            mu[j] = True
        return mu

    def enabled(self, marking: Any) -> np.ndarray:
        """Which transitions are enabled in ``marking`` (``M >= pre[:, t]``).

        Returns
        -------
        numpy.ndarray of bool, shape (n_t,)
        """
        m = self.check_marking(marking)
        return np.all(m[:, None] >= self._pre, axis=0)

    def _check_enabled(self, m: np.ndarray, mu: np.ndarray) -> None:
        need = self._pre @ mu.astype(np.int64)
        if np.any(need > m):
            bad = [
                self._transitions[j] for j in np.flatnonzero(mu) if np.any(self._pre[:, j] > m)
            ] or [self._transitions[j] for j in np.flatnonzero(mu)]
            short = [self._places[i] for i in np.flatnonzero(need > m)]
            raise ValueError(
                f"mu: transitions {bad} cannot fire together in marking {m.tolist()}: "
                f"not enough tokens in {short}"
            )

    def fire(self, marking: Any, transitions: Any) -> np.ndarray:
        """Fire the transitions of ``mu`` atomically: Eq. (1), ``M' = M + A mu``.

        Parameters
        ----------
        marking : array-like of int, shape (n_p,)
        transitions : str, int, sequence of them, or bool array of shape (n_t,)
            The firing vector mu.

        Returns
        -------
        numpy.ndarray of int, shape (n_p,)
            The new marking.

        Raises
        ------
        ValueError
            If the transitions are not (jointly) enabled: ``pre @ mu > M`` somewhere.
        """
        m = self.check_marking(marking)
        mu = self.firing_vector(transitions)
        self._check_enabled(m, mu)
        return m + self._incidence @ mu.astype(np.int64)

    def start(self, marking: Any, transitions: Any) -> np.ndarray:
        """Start the actions of ``mu``: take their input tokens, ``M - pre mu``.

        Raises
        ------
        ValueError
            If the transitions are not (jointly) enabled.
        """
        m = self.check_marking(marking)
        mu = self.firing_vector(transitions)
        self._check_enabled(m, mu)
        return m - self._pre @ mu.astype(np.int64)

    def complete(self, marking: Any, transitions: Any) -> np.ndarray:
        """Complete the actions of ``mu``: put their output tokens, ``M + post mu``.

        ``complete(start(M, mu), mu) == fire(M, mu)``, which is Eq. (1).
        """
        m = self.check_marking(marking)
        mu = self.firing_vector(transitions)
        return m + self._post @ mu.astype(np.int64)

    # -- structural edits (used by compskill.petri.adapt, which logs them) -----------------
    def _insert_place(self, name: str, tokens: int) -> None:
        if name in self._tindex:
            raise ValueError(f"place: name {name!r} already used by a transition")
        self._places = _names((*self._places, name), "places")
        zeros = np.zeros((1, len(self._transitions)), dtype=np.int64)
        self._pre = _int_matrix(np.vstack([self._pre, zeros]), "pre", self._shape())
        self._post = _int_matrix(np.vstack([self._post, zeros]), "post", self._shape())
        self._m0 = np.append(self._m0, tokens).astype(np.int64)
        self._reindex()

    def _remove_place(self, name: str) -> None:
        i = self.place_index(name)
        self._places = self._places[:i] + self._places[i + 1 :]
        self._pre = _int_matrix(np.delete(self._pre, i, axis=0), "pre", self._shape())
        self._post = _int_matrix(np.delete(self._post, i, axis=0), "post", self._shape())
        self._m0 = np.delete(self._m0, i)
        self._reindex()

    def _insert_transition(self, name: str, pre_col: np.ndarray, post_col: np.ndarray) -> None:
        if name in self._pindex:
            raise ValueError(f"transition: name {name!r} already used by a place")
        self._transitions = _names((*self._transitions, name), "transitions")
        self._pre = _int_matrix(np.column_stack([self._pre, pre_col]), "pre", self._shape())
        self._post = _int_matrix(np.column_stack([self._post, post_col]), "post", self._shape())
        self._reindex()

    def _remove_transition(self, name: str) -> None:
        j = self.transition_index(name)
        self._transitions = self._transitions[:j] + self._transitions[j + 1 :]
        self._pre = _int_matrix(np.delete(self._pre, j, axis=1), "pre", self._shape())
        self._post = _int_matrix(np.delete(self._post, j, axis=1), "post", self._shape())
        self._reindex()

    def _shape(self) -> tuple[int, int]:
        return (len(self._places), len(self._transitions))

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(places={list(self._places)}, "
            f"transitions={list(self._transitions)})"
        )
