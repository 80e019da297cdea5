"""The firing trace of one episode: what the net did, when, and in which state.

docs/design.md: "the runtime keeps a trace of (time, marking, fired transition, state) that the
evaluation and the adaptation read". One :class:`TraceEvent` is recorded when an action starts
(its input tokens leave) and one when it completes (its output tokens arrive); ``marking`` is
the marking right *after* the event. The states at which a transition fired (its ``start``
events) are the s_i^j that Eq. (4) averages.

A trace saves to and loads from JSON Lines (one event per line, after a header line with the
names), written atomically.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from compskill._io import atomic_write_text, json_lines, read_text
from compskill._validation import as_float_array, check_choice, check_real

__all__ = ["EVENTS", "FiringTrace", "TraceEvent"]

EVENTS = ("start", "complete")
TRACE_FORMAT = "compskill-trace"


@dataclass(frozen=True)
class TraceEvent:
    """One event of a firing trace.

    Attributes
    ----------
    time : float
        Seconds since the skill started.
    event : {"start", "complete"}
    transition : str
    marking : tuple of int, length n_p
        The marking right after the event.
    state : numpy.ndarray of shape (d,)
        The state at the event.
    """

    time: float
    event: str
    transition: str
    marking: tuple[int, ...]
    state: np.ndarray

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, TraceEvent)
            and (self.time, self.event, self.transition, self.marking)
            == (other.time, other.event, other.transition, other.marking)
            and np.array_equal(self.state, other.state)
        )

    __hash__ = None  # type: ignore[assignment]


class FiringTrace:
    """The ordered events of one episode.

    Parameters
    ----------
    places : sequence of str
        Place names (the order of each marking).
    transitions : sequence of str
        Transition names.
    state_names : sequence of str
        Names of the state components.
    """

    def __init__(
        self, places: Sequence[str], transitions: Sequence[str], state_names: Sequence[str]
    ) -> None:
        self.places = tuple(places)
        self.transitions = tuple(transitions)
        self.state_names = tuple(state_names)
        self._events: list[TraceEvent] = []

    @classmethod
    def for_net(cls, net: Any) -> FiringTrace:
        """An empty trace with the names of ``net`` (an `AdaptivePetriNet`)."""
        return cls(net.places, net.transitions, net.state_names)

    def record(
        self, time: float, event: str, transition: str, marking: Any, state: Any
    ) -> TraceEvent:
        """Append an event and return it.

        Parameters
        ----------
        time : float
            Seconds since the skill started; not earlier than the previous event.
        event : {"start", "complete"}
        transition : str
            One of ``transitions``.
        marking : array-like of int, shape (n_p,)
            The marking after the event.
        state : array-like of shape (d,)
            The state at the event (copied).

        Raises
        ------
        ValueError
            If a field is invalid or time goes backwards.
        """
        time = check_real(time, "time", low=0.0)
        if self._events and time < self._events[-1].time:
            raise ValueError(
                f"time: events must not go back in time, got {time:g} after "
                f"{self._events[-1].time:g}"
            )
        check_choice(event, "event", EVENTS)
        check_choice(transition, "transition", self.transitions)
        m = tuple(int(v) for v in np.asarray(marking).tolist())
        if len(m) != len(self.places) or min(m, default=0) < 0:
            raise ValueError(
                f"marking: expected {len(self.places)} non-negative counts, got {list(m)}"
            )
        x = as_float_array(state, "state", shape=(len(self.state_names),), finite=False, copy=True)
        x.flags.writeable = False
        ev = TraceEvent(time, event, transition, m, x)
        self._events.append(ev)
        return ev

    @property
    def events(self) -> tuple[TraceEvent, ...]:
        """All events, in order."""
        return tuple(self._events)

    def __len__(self) -> int:
        return len(self._events)

    def __iter__(self) -> Iterator[TraceEvent]:
        return iter(self._events)

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, FiringTrace)
            and (self.places, self.transitions, self.state_names)
            == (other.places, other.transitions, other.state_names)
            and self._events == other._events
        )

    __hash__ = None  # type: ignore[assignment]

    def fired(self) -> list[str]:
        """Names of the transitions in the order they started."""
        return [e.transition for e in self._events if e.event == "start"]

    def times_at(self, transition: str, event: str = "start") -> np.ndarray:
        """Times of ``transition``'s ``event`` events, shape (k,)."""
        check_choice(transition, "transition", self.transitions)
        check_choice(event, "event", EVENTS)
        return np.array(
            [e.time for e in self._events if e.transition == transition and e.event == event]
        )

    def states_at(self, transition: str, event: str = "start") -> np.ndarray:
        """States at which ``transition`` fired (``event="start"``) or completed.

        Returns
        -------
        numpy.ndarray of shape (k, d)
            One row per event; ``k = 0`` if it never did.
        """
        check_choice(transition, "transition", self.transitions)
        check_choice(event, "event", EVENTS)
        rows = [e.state for e in self._events if e.transition == transition and e.event == event]
        if not rows:
            return np.empty((0, len(self.state_names)))
        return np.vstack(rows)

    def final_marking(self) -> tuple[int, ...] | None:
        """The marking after the last event, or None for an empty trace."""
        return self._events[-1].marking if self._events else None

    # -- JSON Lines -----------------------------------------------------------------------
    def to_jsonl(self) -> str:
        """The trace as JSON Lines: a header line, then one line per event."""
        header = {
            "format": TRACE_FORMAT,
            "places": list(self.places),
            "transitions": list(self.transitions),
            "state_names": list(self.state_names),
        }
        lines = [json.dumps(header)]
        for e in self._events:
            lines.append(
                json.dumps(
                    {
                        "time": e.time,
                        "event": e.event,
                        "transition": e.transition,
                        "marking": list(e.marking),
                        "state": [None if not np.isfinite(v) else v for v in e.state.tolist()],
                    }
                )
            )
        return "\n".join(lines) + "\n"

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write `to_jsonl` to ``path`` atomically; return the path."""
        atomic_write_text(path, self.to_jsonl())
        return Path(path)

    @classmethod
    def from_jsonl(cls, text: str, *, source: str = "trace") -> FiringTrace:
        """Parse `to_jsonl` output.

        Parameters
        ----------
        text : str
            The JSON Lines: a header line, then one line per event.
        source : str, default "trace"
            What ``text`` is (a file name), named in error messages.

        Raises
        ------
        TypeError
            If ``text`` is not a string.
        ValueError
            Naming ``source`` and the line of a malformed header or event (not JSON, nested
            past the JSON reader, or without the fields of a trace).
        """
        rows = json_lines(text, source)
        if not rows:
            raise ValueError(f"{source}: empty, expected a header line")
        number, head = rows[0]
        if not isinstance(head, dict) or head.get("format") != TRACE_FORMAT:
            raise ValueError(
                f"{source}: line {number}: expected a header with format {TRACE_FORMAT!r}"
            )
        for key in ("places", "transitions", "state_names"):
            names = head.get(key)
            if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
                raise ValueError(f"{source}: line {number}: {key}: expected a list of names")
        trace = cls(head["places"], head["transitions"], head["state_names"])
        for number, e in rows[1:]:
            if not isinstance(e, dict):
                raise ValueError(
                    f"{source}: line {number}: expected a JSON object, got {type(e).__name__}"
                )
            try:
                state = [np.nan if v is None else v for v in e["state"]]
                trace.record(e["time"], e["event"], e["transition"], e["marking"], state)
            except KeyError as exc:
                raise ValueError(f"{source}: line {number}: missing {exc}") from None
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{source}: line {number}: {exc}") from exc
        return trace

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> FiringTrace:
        """Read a trace written by `save`.

        Raises
        ------
        FileNotFoundError
            If there is no such file.
        ValueError
            If the file is not UTF-8 or not a trace (:meth:`from_jsonl`); the message names
            the file and the line.
        """
        return cls.from_jsonl(read_text(path), source=str(path))
