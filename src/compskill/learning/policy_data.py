"""Training sets for transition policies, from demonstrations and practice trials (step 3).

Each policy of a skill (a name in the skill file, possibly shared by several transitions) is a
regression from state to control (Section II-B). This module turns recorded data into its
training set, with one weight per row:

* **reactive** form: one row per recorded step of the transitions that use the policy, thinned
  to every ``stride``-th step (1 kHz data is highly redundant: consecutive states are nearly
  equal, which is what the RRQR conditioning of :mod:`compskill.gp` removes; thinning first
  keeps the candidate set within the selection's budget);
* **contextual** form: one row per *execution* of such a transition: the state at the moment it
  fired and the control at ``n_knots`` knots over the action's horizon, the motion that
  followed (held at its last value when the action ended earlier);
* **contextual** form with a motion primitive (:mod:`compskill.runtime.primitives`): one row per
  execution, the state at the moment it fired and the parameters the record's
  ``extras[key]`` holds at that step (executions without finite parameters there are left out).

A row's weight is its source's weight (the demonstration weight that learning from evaluation
adapts, times the mentor's score; or the critic's score of a successful trial), so that
low-scored data count less (Section II-C).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from compskill._validation import check_int, check_real

__all__ = [
    "PolicyData",
    "Segment",
    "contextual_rows",
    "primitive_rows",
    "reactive_rows",
    "segments",
]


@dataclass(frozen=True)
class Segment:
    """One execution of a transition in a record: steps ``[start, stop)``."""

    source: int
    start: int
    stop: int


def segments(transition: np.ndarray, indices: Sequence[int], source: int) -> list[Segment]:
    """Maximal runs of consecutive steps during which one of ``indices`` was active."""
    active = np.isin(np.asarray(transition), np.asarray(list(indices)))
    if not active.any():
        return []
    edges = np.diff(np.concatenate([[0], active.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    # a switch from one of the indices straight to another starts a new execution as well
    out = []
    tr = np.asarray(transition)
    for a, b in zip(starts, stops, strict=True):
        cuts = a + 1 + np.flatnonzero(np.diff(tr[a:b]) != 0)
        bounds = [a, *cuts.tolist(), b]
        out += [Segment(source, int(s), int(e)) for s, e in itertools.pairwise(bounds)]
    return out


@dataclass
class PolicyData:
    """A policy's training set.

    Attributes
    ----------
    X : ndarray of shape (n, m)
        Inputs (selected state columns).
    U : ndarray of shape (n, p)
        Targets: controls (reactive) or flattened knot controls (contextual).
    weight : ndarray of shape (n,)
        Per-row weights, > 0.
    source : ndarray of int, shape (n,)
        Index of the record each row came from (for attributing trials to demonstrations).
    """

    X: np.ndarray
    U: np.ndarray
    weight: np.ndarray
    source: np.ndarray

    def __len__(self) -> int:
        return len(self.X)

    @staticmethod
    def concat(parts: Sequence[PolicyData]) -> PolicyData:
        """Stack several training sets (rows keep their sources)."""
        parts = [p for p in parts if len(p)]
        if not parts:
            raise ValueError("parts: expected at least one non-empty training set")
        return PolicyData(
            *(
                np.concatenate([getattr(p, f) for p in parts])
                for f in ("X", "U", "weight", "source")
            )
        )


def reactive_rows(
    records: Sequence,
    weights: Sequence[float],
    indices: Sequence[int],
    input_index: np.ndarray,
    *,
    stride: int = 10,
    sources: Sequence[int] | None = None,
) -> PolicyData:
    """Rows ``(x_t, u_t)`` of every ``stride``-th step of the given transitions.

    Parameters
    ----------
    records : sequence of records (``states``, ``controls``, ``transition`` attributes)
    weights : sequence of float, one per record, > 0
    indices : sequence of int
        The transitions whose steps train the policy.
    input_index : ndarray of int
        State columns the policy reads.
    stride : int, default 10
        Keep every ``stride``-th step of each execution.
    sources : sequence of int, optional
        Source ids of the records (default ``range(len(records))``).
    """
    stride = check_int(stride, "stride", low=1)
    sources = list(range(len(records))) if sources is None else list(sources)
    X, U, W, S = [], [], [], []
    for rec, w, src in zip(records, weights, sources, strict=True):
        w = check_real(w, "weights", low=0.0, low_open=True)
        for seg in segments(rec.transition, indices, src):
            steps = np.arange(seg.start, seg.stop, stride)
            X.append(rec.states[steps][:, input_index])
            U.append(rec.controls[steps])
            W.append(np.full(len(steps), w))
            S.append(np.full(len(steps), src))
    return _stack(X, U, W, S, len(input_index))


def contextual_rows(
    records: Sequence,
    weights: Sequence[float],
    indices: Sequence[int],
    input_index: np.ndarray,
    knot_times: np.ndarray,
    *,
    sources: Sequence[int] | None = None,
) -> PolicyData:
    """Rows ``(x_fire, u(knot_times))``: one per execution of the given transitions."""
    sources = list(range(len(records))) if sources is None else list(sources)
    X, U, W, S = [], [], [], []
    for rec, w, src in zip(records, weights, sources, strict=True):
        w = check_real(w, "weights", low=0.0, low_open=True)
        times = np.asarray(rec.times)
        for seg in segments(rec.transition, indices, src):
            t = times[seg.start : seg.stop] - times[seg.start]
            u = rec.controls[seg.start : seg.stop]
            knots = np.stack([np.interp(knot_times, t, u[:, c]) for c in range(u.shape[1])], axis=1)
            X.append(rec.states[seg.start, input_index][None, :])
            U.append(knots.reshape(1, -1))
            W.append([w])
            S.append([src])
    return _stack(X, U, W, S, len(input_index))


def primitive_rows(
    records: Sequence,
    weights: Sequence[float],
    indices: Sequence[int],
    input_index: np.ndarray,
    key: str,
    n_params: int,
    *,
    sources: Sequence[int] | None = None,
) -> PolicyData:
    """Rows ``(x_fire, extras[key][fire])``: one per execution with finite parameters.

    Raises
    ------
    ValueError
        If a record that ran one of the transitions has no ``extras[key]`` of ``n_params``
        columns.
    """
    sources = list(range(len(records))) if sources is None else list(sources)
    X, U, W, S = [], [], [], []
    for rec, w, src in zip(records, weights, sources, strict=True):
        w = check_real(w, "weights", low=0.0, low_open=True)
        segs = segments(rec.transition, indices, src)
        if not segs:
            continue
        params = getattr(rec, "extras", {}).get(key)
        if params is None or params.ndim != 2 or params.shape[1] != n_params:
            shape = None if params is None else params.shape
            raise ValueError(
                f"extras[{key!r}]: expected an array of shape (T, {n_params}) in every record "
                f"that ran transitions {list(indices)}, got {shape} (record {src})"
            )
        for seg in segs:
            theta = params[seg.start]
            if not np.all(np.isfinite(theta)):
                continue
            X.append(rec.states[seg.start, input_index][None, :])
            U.append(theta[None, :])
            W.append([w])
            S.append([src])
    return _stack(X, U, W, S, len(input_index))


def _stack(X, U, W, S, m) -> PolicyData:
    if not X:
        return PolicyData(
            np.zeros((0, m)), np.zeros((0, 0)), np.zeros(0), np.zeros(0, dtype=np.int64)
        )
    return PolicyData(
        np.concatenate(X), np.concatenate(U), np.concatenate(W), np.concatenate(S).astype(np.int64)
    )
