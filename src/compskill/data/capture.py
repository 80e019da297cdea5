"""Demonstrations from a mentor's recorded motion: a capture at a camera's rate and delay,
through the paper's predictive filter (Eq. (11)-(13)) to the task's control rate, mapped to the
task's state and control names and labelled from a small YAML file (``compskill data
from-capture``).

A capture is a CSV file as ``compskill filter`` reads it (:mod:`compskill.filtering.files`): a
column ``t`` of arrival times (seconds) and one column per channel, each sample measuring the
motion ``delay`` seconds before it arrived. The labels file says how the channels make the
task's variables and how the mentor judged each capture::

    states:                       # every state name of the task: an expression of a channel
      cart_pos: cart_x            # the channel's estimated position
      cart_vel: d(cart_x)         # its estimated velocity (the filter's first derivative)
      pole_cos: cos(pole_angle)   # cos / sin of a channel (an angle in radians)
      pole_sin: sin(pole_angle)
      pole_vel: d(pole_angle)
      effort: force
    controls:                     # every control name of the task's skill
      force: force
    meas_std:                     # optional: each channel's measurement noise (its units);
      cart_x: 0.01                # channels left out get the meas_std argument
      pole_angle: 0.03
    demos:                        # one entry per capture file (its file name)
      capture_000.csv:
        success: true
        score: 0.82               # in [0, 1]
        style: gentle             # optional (default "")
        seed: 7                   # optional (default 0)
        transition_scores: {t1: 0.9}    # optional
        start: 0.25               # optional: the demonstration's first and last moments on
        end: 4.4                  # the CSV's clock (default: all the capture covers)
        transitions:              # [name, start time] in order, on the CSV's clock; each is
          - [t0, 0.25]            # active until the next starts, the last until the end;
          - [t1, 1.1]             # the name ``null`` marks a stretch with none active
          - [t3, 2.65]

A recorded demonstration is filtered offline, so by default each row holds the RTS-smoothed
estimate (the filter of Eq. (11)-(13) forward, then backward, from all samples), its rows from
the first sample's measurement time to the last's; ``smooth=False`` keeps the causal,
delay-compensating estimate from the samples arrived by then, as the robot would have it live,
its rows from the first arrival. The demonstration's times start at 0 at its first row (at or
after ``start``). Record the mentor at rest for a moment before the motion and give ``start``:
the learned skill starts from rest, and the first moments matter (dropping the first 17 ms of
each of the pendulum mentor's own 20 demonstrations takes the skill learned from them from 98
to 73 of 100 fresh starts; ``experiments/capture_sources.py``). On the pendulum example (60 Hz,
one frame late, 1.5 px noise; ``examples/capture``) the smoothed pole velocity is off by
0.17 rad/s on average, the causal one by 0.9 rad/s (order 2, per-channel noise given).
"""

from __future__ import annotations

import itertools
import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from compskill.data.demos import MAX_DEMOS, Demonstration, DemoSet

__all__ = ["demos_from_capture", "load_capture_labels", "parse_expression"]

_EXPR = re.compile(r"^\s*(?:(?P<fn>d|cos|sin)\(\s*(?P<arg>[^()\s]+)\s*\)|(?P<name>[^()\s]+))\s*$")
_LABEL_KEYS = {
    "success",
    "score",
    "style",
    "seed",
    "transition_scores",
    "transitions",
    "start",
    "end",
}


def parse_expression(text: Any, where: str) -> tuple[str, str]:
    """``(function, channel)`` of a mapping expression: ``"ch"`` -> ``("", "ch")``,
    ``"d(ch)"`` -> ``("d", "ch")``, ``"cos(ch)"``, ``"sin(ch)"``.

    Raises
    ------
    ValueError
        Naming ``where`` for anything else.
    """
    m = _EXPR.match(text) if isinstance(text, str) else None
    if m is None:
        raise ValueError(
            f"{where}: expected a channel, d(channel), cos(channel) or sin(channel), got {text!r}"
        )
    return (m["fn"], m["arg"]) if m["fn"] else ("", m["name"])


def load_capture_labels(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and check the structure of a labels file (module docstring).

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        Naming the file and the field.
    """
    from compskill.petri.definition import loads_yaml, read_utf8

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"labels file not found: {path}")
    doc = loads_yaml(read_utf8(path), str(path))
    try:
        return _check_labels(doc)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from exc


def _check_labels(doc: Any) -> dict[str, Any]:
    if not isinstance(doc, dict):
        raise ValueError(f"expected a mapping with states, controls and demos, got {doc!r}")
    unknown = set(doc) - {"states", "controls", "demos", "meas_std"}
    if unknown:
        raise ValueError(
            f"unknown keys {sorted(unknown)} (expected states, controls, demos, meas_std)"
        )
    noise = doc.get("meas_std", {})
    if not isinstance(noise, dict) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and v > 0 and math.isfinite(v)
        for v in noise.values()
    ):
        raise ValueError(f"meas_std: expected a mapping of channel to a number > 0, got {noise!r}")
    for key in ("states", "controls"):
        block = doc.get(key)
        if not isinstance(block, dict) or not block:
            raise ValueError(f"{key}: expected a mapping of name to expression, got {block!r}")
        for name, expr in block.items():
            parse_expression(expr, f"{key}.{name}")
    demos = doc.get("demos")
    if not isinstance(demos, dict) or not demos:
        raise ValueError(f"demos: expected a mapping of capture file name to labels, got {demos!r}")
    for file, labels in demos.items():
        where = f"demos.{file}"
        if not isinstance(labels, dict):
            raise ValueError(f"{where}: expected a mapping of labels, got {labels!r}")
        extra = set(labels) - _LABEL_KEYS
        if extra:
            raise ValueError(
                f"{where}: unknown keys {sorted(extra)} (expected {sorted(_LABEL_KEYS)})"
            )
        for key in ("success", "score", "transitions"):
            if key not in labels:
                raise ValueError(f"{where}: missing {key!r}")
        if not isinstance(labels["success"], bool):
            raise ValueError(f"{where}.success: expected true or false, got {labels['success']!r}")
        spans = labels["transitions"]
        if not isinstance(spans, list) or not spans:
            raise ValueError(
                f"{where}.transitions: expected a list of [name, start], got {spans!r}"
            )
        starts = []
        for i, span in enumerate(spans):
            ok = (
                isinstance(span, list)
                and len(span) == 2
                and (span[0] is None or isinstance(span[0], str))
                and isinstance(span[1], int | float)
                and not isinstance(span[1], bool)
                and math.isfinite(span[1])
            )
            if not ok:
                raise ValueError(
                    f"{where}.transitions[{i}]: expected [name or null, start time], got {span!r}"
                )
            starts.append(float(span[1]))
        if any(b <= a for a, b in itertools.pairwise(starts)):
            raise ValueError(f"{where}.transitions: start times must increase, got {starts}")
        for key in ("start", "end"):
            value = labels.get(key)
            if value is not None and (
                not isinstance(value, int | float)
                or isinstance(value, bool)
                or not math.isfinite(value)
            ):
                raise ValueError(f"{where}.{key}: expected a time in seconds, got {value!r}")
        if labels.get("start") is not None and labels.get("end") is not None:
            if labels["end"] <= labels["start"]:
                raise ValueError(
                    f"{where}.end: must be after start = {labels['start']}, got {labels['end']}"
                )
    return doc


def _evaluate(fn: str, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    if fn == "d":
        return v
    if fn == "cos":
        return np.cos(x)
    if fn == "sin":
        return np.sin(x)
    return x


def _columns(
    block: Mapping[str, Any], names: Sequence[str], channels: Sequence[str], key: str
) -> list[tuple[str, int]]:
    missing = [n for n in names if n not in block]
    extra = [n for n in block if n not in names]
    if missing or extra:
        raise ValueError(
            f"{key}: expected exactly the task's {list(names)}; missing {missing}, unknown {extra}"
        )
    out = []
    for name in names:
        fn, ch = parse_expression(block[name], f"{key}.{name}")
        if ch not in channels:
            raise ValueError(
                f"{key}.{name}: no channel {ch!r} in the capture (has {list(channels)})"
            )
        out.append((fn, list(channels).index(ch)))
    return out


def _transition_index(
    times: np.ndarray, spans: Sequence[Sequence[Any]], names: Sequence[str], where: str
) -> np.ndarray:
    index = np.full(len(times), -1, dtype=np.int16)
    for i, (name, start) in enumerate(spans):
        if name is not None and name not in names:
            raise ValueError(
                f"{where}.transitions[{i}]: no transition {name!r} (has {list(names)})"
            )
        stop = spans[i + 1][1] if i + 1 < len(spans) else math.inf
        rows = (times >= start - 1e-9) & (times < stop - 1e-9)
        index[rows] = -1 if name is None else list(names).index(name)
    return index


def demos_from_capture(
    captures: Sequence[str | os.PathLike[str]],
    labels: str | os.PathLike[str] | Mapping[str, Any],
    task: Any,
    *,
    rate_in: float,
    delay: float,
    smooth: bool = True,
    order: int = 3,
    meas_std: float = 1e-3,
) -> DemoSet:
    """A task's demonstration set from capture files (module docstring).

    Parameters
    ----------
    captures : sequence of path-like
        Capture CSV files; each one's file name must be a key of the labels' ``demos``.
    labels : path-like or mapping
        The labels file, or its parsed content.
    task : TaskSpec or str
        The task: its state names (the observation), its skill's control and transition
        names, its control rate (``1 / env.unwrapped.dt``), the output rate of the filter.
    rate_in, delay : float
        The capture's nominal rate (Hz) and measurement delay (s), as for ``compskill filter``.
    smooth : bool, default True
        RTS-smoothed estimates; False: the causal (delay-compensating) ones.
    order, meas_std
        The filter's Taylor order and the measurement noise of the channels the labels' own
        ``meas_std`` leaves out (:func:`compskill.filtering.filter_samples`).

    Returns
    -------
    DemoSet

    Raises
    ------
    FileNotFoundError
        A capture or the labels file is missing.
    ValueError
        Naming the file and the field: a malformed capture, a labels file that does not fit
        the task or the captures, an unusable rate or delay.
    """
    from compskill.data.exchange import task_period
    from compskill.filtering import filter_samples
    from compskill.filtering.files import read_samples_csv
    from compskill.learning.tasks import as_task
    from compskill.petri.definition import load_skill

    spec = as_task(task)
    doc = (
        _check_labels(dict(labels)) if isinstance(labels, Mapping) else load_capture_labels(labels)
    )
    captures = [Path(p) for p in captures]
    if not captures:
        raise ValueError("captures: expected at least one capture file, got none")
    if len(captures) > MAX_DEMOS:
        raise ValueError(f"captures: at most {MAX_DEMOS} captures (MAX_DEMOS), got {len(captures)}")
    names = [p.name for p in captures]
    if len(set(names)) != len(names):
        raise ValueError(f"captures: file names must be unique (the labels' keys), got {names}")
    unlabelled = [n for n in names if n not in doc["demos"]]
    if unlabelled:
        raise ValueError(
            f"demos: no labels for {unlabelled} (the labels file has {list(doc['demos'])})"
        )
    skill = load_skill(spec.skill)
    state_names = list(spec.observation_names)
    control_names = list(skill.control_names)
    transition_names = list(skill.net.transitions)
    rate_out = 1.0 / task_period(spec)
    out = []
    for path in captures:
        t, Y, channels = read_samples_csv(path)
        try:
            s_cols = _columns(doc["states"], state_names, channels, "states")
            c_cols = _columns(doc["controls"], control_names, channels, "controls")
            unknown = [c for c in doc.get("meas_std", {}) if c not in channels]
            if unknown:
                raise ValueError(f"meas_std: no channels {unknown} in the capture")
            noise = np.array([doc.get("meas_std", {}).get(c, meas_std) for c in channels], float)
            # Smoothed, every estimate uses every sample, so the rows may start at the first
            # sample's measurement time rather than its arrival (the delay's span of motion
            # more at the start); causal rows keep the arrival clock, as the robot would.
            est = filter_samples(
                t - delay if smooth else t,
                Y,
                rate_in=rate_in,
                delay=0.0 if smooth else delay,
                rate_out=rate_out,
                order=order,
                meas_std=noise,
                smooth=smooth,
            )
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: {exc}") from exc
        x, v = est.x[:, :, 0], est.x[:, :, min(1, est.x.shape[2] - 1)]
        if est.x.shape[2] < 2 and any(fn == "d" for fn, _ in s_cols + c_cols):
            raise ValueError(f"{path}: d(...) needs a filter order >= 1, got order {order}")
        lab = doc["demos"][path.name]
        where = f"demos.{path.name}"
        start = -math.inf if lab.get("start") is None else lab["start"] - 1e-9
        end = math.inf if lab.get("end") is None else lab["end"] + 1e-9
        rows = np.flatnonzero((est.t >= start) & (est.t <= end))
        if rows.size == 0:
            raise ValueError(
                f"{where}: no estimate between start and end (the capture's rows span "
                f"{est.t[0]:g} to {est.t[-1]:g} s)"
            )
        t_out, x, v = est.t[rows], x[rows], v[rows]
        try:
            demo = Demonstration(
                times=t_out - t_out[0],
                states=np.stack([_evaluate(fn, x[:, j], v[:, j]) for fn, j in s_cols], axis=1),
                controls=np.stack([_evaluate(fn, x[:, j], v[:, j]) for fn, j in c_cols], axis=1),
                transition=_transition_index(t_out, lab["transitions"], transition_names, where),
                success=lab["success"],
                score=lab["score"],
                style=lab.get("style", ""),
                seed=lab.get("seed", 0),
                transition_scores=lab.get("transition_scores") or {},
                metadata={
                    "source": "capture",
                    "capture": path.name,
                    "rate_in": float(rate_in),
                    "delay": float(delay),
                    "smooth": bool(smooth),
                    "t0": float(t_out[0]),
                    "start": None if lab.get("start") is None else float(lab["start"]),
                },
            )
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}: {exc}") from exc
        out.append(demo)
    return DemoSet(spec.name, state_names, control_names, transition_names, out)
