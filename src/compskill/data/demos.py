"""Demonstration datasets in HDF5: one group per demonstration.

Layout (``format = "compskill-demos"``, ``format_version = 1``)::

    /                         attrs: format, format_version, task,
                                     state_names, control_names, transition_names (JSON lists)
    /demo_00000/              attrs: success (bool), score (float in [0, 1]), style (str),
                                     seed (int), transition_scores (JSON object name -> score),
                                     metadata (JSON object)
        times       (T,)      float64, seconds, strictly increasing
        states      (T, d)    float64, what the robot senses (never ground truth)
        controls    (T, k)    float64, the commands sent to the robot
        transition  (T,)      int16, index into ``transition_names`` of the transition active
                              at each step, -1 where none is
        extras/<name>         optional arrays whose first axis has length T (for instance the
                              context of a contextual policy)

A demonstration is what the mentor did and how it judged it: ``success`` and ``score`` are its
labels (paper Section II-C), ``style`` a tag that lets reports group demonstrations.
:func:`load_demos` validates everything and names the bad field; :meth:`DemoSet.save` writes
atomically, so a failed save never leaves a corrupt file.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from compskill._io import atomic_path
from compskill._validation import as_float_array, check_int, check_real

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "MAX_DEMOS",
    "MAX_DEMO_BYTES",
    "DemoSet",
    "Demonstration",
    "concat_steps",
    "load_demos",
]

FORMAT = "compskill-demos"
FORMAT_VERSION = 1
#: The most demonstrations one file holds. The paper learns from tens (the project's largest
#: set is 48); h5py takes 5-8 ms to read one and the learner about as long again (measured on
#: a busy 2-core machine), so that 256 are read and learned from within 10 s, where 10 MB of
#: tiny ones make a thousand (docs/benchmarks/hostile_input.md).
MAX_DEMOS = 256


@dataclass
class Demonstration:
    """One labelled demonstration.

    Parameters
    ----------
    times : array-like of shape (T,)
        Time of each step in seconds, strictly increasing.
    states : array-like of shape (T, d)
        Sensed state at each step.
    controls : array-like of shape (T, k)
        Control sent at each step.
    transition : array-like of int, shape (T,)
        Index of the active transition at each step (-1 for none).
    success : bool
        The mentor's success label.
    score : float
        The mentor's overall score in [0, 1].
    style : str
        The style tag of the demonstration.
    seed : int
        The seed the demonstration was recorded with.
    transition_scores : dict of str to float
        Optional per-transition (subprocedure) scores in [0, 1].
    extras : dict of str to ndarray
        Optional arrays with first axis of length T.
    metadata : dict
        Optional JSON-serialisable information.
    """

    times: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    transition: np.ndarray
    success: bool
    score: float
    style: str = ""
    seed: int = 0
    transition_scores: dict[str, float] = field(default_factory=dict)
    extras: dict[str, np.ndarray] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.times = as_float_array(self.times, "times", ndim=1)
        n = len(self.times)
        if n == 0:
            raise ValueError("times: a demonstration needs at least one step, got 0")
        if n > 1 and not np.all(np.diff(self.times) > 0):
            raise ValueError("times: must be strictly increasing")
        self.states = as_float_array(self.states, "states", ndim=2)
        self.controls = as_float_array(self.controls, "controls", ndim=2)
        for name, arr in (("states", self.states), ("controls", self.controls)):
            if arr.shape[0] != n:
                raise ValueError(f"{name}: expected {n} rows (one per time), got {arr.shape[0]}")
        tr = np.asarray(self.transition)
        if tr.shape != (n,) or not np.issubdtype(tr.dtype, np.integer):
            raise ValueError(
                f"transition: expected an integer array of shape ({n},), "
                f"got dtype {tr.dtype} and shape {tr.shape}"
            )
        if n and tr.min() < -1:
            raise ValueError(f"transition: indices must be >= -1, got {int(tr.min())}")
        if n and tr.max() > np.iinfo(np.int16).max:  # int16 below would wrap it round
            raise ValueError(f"transition: indices must be <= 32767, got {int(tr.max())}")
        self.transition = tr.astype(np.int16)
        self.success = bool(self.success)
        self.score = check_real(self.score, "score", low=0.0, high=1.0)
        self.style = str(self.style)
        self.seed = int(self.seed)
        self.transition_scores = {
            str(k): check_real(v, f"transition_scores.{k}", low=0.0, high=1.0)
            for k, v in dict(self.transition_scores).items()
        }
        extras = {}
        for key, value in dict(self.extras).items():
            arr = np.asarray(value)
            if arr.ndim == 0 or arr.shape[0] != n:
                raise ValueError(
                    f"extras.{key}: expected first axis of length {n}, got {arr.shape}"
                )
            extras[str(key)] = arr
        self.extras = extras
        json.dumps(self.metadata)  # fails early (TypeError) on values HDF5 could not store

    @property
    def n_steps(self) -> int:
        """Number of recorded steps T."""
        return len(self.times)

    def steps_of(self, transition_index: int) -> np.ndarray:
        """Indices of the steps during which transition ``transition_index`` was active."""
        return np.flatnonzero(self.transition == transition_index)


@dataclass
class DemoSet:
    """A task's demonstrations with the names of their state, control and transition components.

    Parameters
    ----------
    task : str
        Name of the task (for example ``"pendulum"``).
    state_names, control_names, transition_names : sequence of str
        Names of the state and control components and of the net's transitions.
    demos : list of Demonstration
    """

    task: str
    state_names: list[str]
    control_names: list[str]
    transition_names: list[str]
    demos: list[Demonstration] = field(default_factory=list)

    def __post_init__(self) -> None:
        for name in ("state_names", "control_names", "transition_names"):
            values = [str(v) for v in getattr(self, name)]
            if len(set(values)) != len(values):
                raise ValueError(f"{name}: names must be unique, got {values}")
            setattr(self, name, values)
        self.demos = list(self.demos)
        for i, demo in enumerate(self.demos):
            self._check_demo(demo, f"demos[{i}]")

    def _check_demo(self, demo: Demonstration, where: str) -> None:
        if not isinstance(demo, Demonstration):
            raise TypeError(f"{where}: expected a Demonstration, got {type(demo).__name__}")
        d, k, nt = len(self.state_names), len(self.control_names), len(self.transition_names)
        if demo.states.shape[1] != d:
            raise ValueError(f"{where}.states: expected {d} columns, got {demo.states.shape[1]}")
        if demo.controls.shape[1] != k:
            raise ValueError(
                f"{where}.controls: expected {k} columns, got {demo.controls.shape[1]}"
            )
        if demo.n_steps and demo.transition.max() >= nt:
            raise ValueError(
                f"{where}.transition: index {int(demo.transition.max())} is out of range for "
                f"{nt} transitions"
            )
        unknown = set(demo.transition_scores) - set(self.transition_names)
        if unknown:
            raise ValueError(f"{where}.transition_scores: unknown transitions {sorted(unknown)}")

    def append(self, demo: Demonstration) -> None:
        """Add a demonstration after checking it matches the set's names."""
        self._check_demo(demo, f"demos[{len(self.demos)}]")
        self.demos.append(demo)

    def __len__(self) -> int:
        return len(self.demos)

    def __iter__(self) -> Iterator[Demonstration]:
        return iter(self.demos)

    def __getitem__(self, i: int) -> Demonstration:
        return self.demos[i]

    def relabel(self, transition_names: Sequence[str]) -> DemoSet:
        """The same demonstrations with their transitions indexed in another order.

        Parameters
        ----------
        transition_names : sequence of str
            The new order: the same names as ``self.transition_names``, permuted (for the
            learner: the skill file's order).

        Returns
        -------
        DemoSet
            A new set; states, controls and labels are shared, transition indices remapped
            (``-1`` stays ``-1``).

        Raises
        ------
        ValueError
            If ``transition_names`` is not a permutation of the set's names.
        """
        target = [str(t) for t in transition_names]
        if sorted(target) != sorted(self.transition_names):
            raise ValueError(
                f"transition_names: expected a permutation of the demonstrations' "
                f"{self.transition_names}, got {target}"
            )
        lut = np.array([target.index(t) for t in self.transition_names], dtype=np.int16)
        out = []
        for d in self.demos:
            tr = np.asarray(d.transition)
            new = np.where(tr >= 0, lut[np.clip(tr, 0, None)], -1).astype(np.int16)
            out.append(
                Demonstration(
                    times=d.times,
                    states=d.states,
                    controls=d.controls,
                    transition=new,
                    success=d.success,
                    score=d.score,
                    style=d.style,
                    seed=d.seed,
                    transition_scores=dict(d.transition_scores),
                    extras=dict(d.extras),
                    metadata=dict(d.metadata),
                )
            )
        return DemoSet(self.task, list(self.state_names), list(self.control_names), target, out)

    @property
    def successes(self) -> list[Demonstration]:
        """The demonstrations labelled successful."""
        return [d for d in self.demos if d.success]

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the set to ``path`` (HDF5) atomically and return the path.

        Raises
        ------
        ValueError
            If the set holds more than :data:`MAX_DEMOS` demonstrations (nothing is written:
            :func:`load_demos` would refuse the file).
        """
        if len(self.demos) > MAX_DEMOS:
            raise ValueError(
                f"demos: a demonstration file holds at most {MAX_DEMOS} demonstrations "
                f"(MAX_DEMOS), got {len(self.demos)}"
            )
        path = Path(path)
        with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["task"] = self.task
            for name in ("state_names", "control_names", "transition_names"):
                f.attrs[name] = json.dumps(getattr(self, name))
            for i, demo in enumerate(self.demos):
                g = f.create_group(f"demo_{i:05d}")
                g.create_dataset("times", data=demo.times)
                g.create_dataset("states", data=demo.states, compression="gzip", compression_opts=4)
                g.create_dataset(
                    "controls", data=demo.controls, compression="gzip", compression_opts=4
                )
                g.create_dataset("transition", data=demo.transition)
                g.attrs["success"] = demo.success
                g.attrs["score"] = demo.score
                g.attrs["style"] = demo.style
                g.attrs["seed"] = demo.seed
                g.attrs["transition_scores"] = json.dumps(demo.transition_scores)
                g.attrs["metadata"] = json.dumps(demo.metadata)
                if demo.extras:
                    ex = g.create_group("extras")
                    for key, arr in demo.extras.items():
                        ex.create_dataset(key, data=arr)
        return path


def _json_attr(attrs: Mapping[str, Any], key: str, where: str, kind: type) -> Any:
    """Attribute ``key`` of a group (``where``: its name; ``""`` for the file) as JSON."""
    if key not in attrs:
        raise ValueError(f"{where + ': ' if where else ''}missing attribute {key!r}")
    field = f"{where}.{key}" if where else key
    try:
        value = json.loads(attrs[key])
    except (TypeError, ValueError, RecursionError) as exc:
        raise ValueError(f"{field}: expected JSON, got {_short(attrs[key])}") from exc
    if not isinstance(value, kind):
        raise ValueError(f"{field}: expected a JSON {kind.__name__}, got {_short(value)}")
    return value


def _short(value: Any, n: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= n else f"{text[: n // 2]}...{text[-n // 4 :]}"


#: Deflate, the strongest filter a demonstration file is saved with, packs at most 1032 bytes
#: into one: a file whose datasets declare more than this many times its size is refused
#: before anything is read (a dataset declared huge and never written reads as its fill value).
_MAX_RATIO = 1032
#: The most bytes the datasets of one demonstration file may hold once read (decompressed):
#: 2 million steps of a 6-dimensional state with its time, control and transition (35 minutes
#: at 1 kHz), or 4.5 times the 32 nunchaku demonstrations of the project's demo (28 MiB).
#: Within _MAX_RATIO, a 10 MB file of deflated zeros would still declare 10 GB; learning from
#: 125 MiB of valid data took 8.4 s and 0.3 GB, from 256 MiB 10.7 s and 0.5 GB, on a busy
#: 2-core machine (docs/benchmarks/hostile_input.md).
MAX_DEMO_BYTES = 128 * 2**20


class _DatasetReader:
    """Reads the datasets of one file within the bytes the file can hold and the bytes
    compskill reads (:data:`MAX_DEMO_BYTES`)."""

    def __init__(self, size: int) -> None:
        self.left = _MAX_RATIO * size + (1 << 20)
        self.room = MAX_DEMO_BYTES

    @staticmethod
    def member(group: h5py.Group, name: str, where: str) -> Any:
        """``group[name]``; a ValueError naming ``where`` for a link out of the file (HDF5
        would open the other file) or a link that leads nowhere."""
        link = group.get(name, getlink=True)
        if isinstance(link, h5py.ExternalLink):
            raise ValueError(
                f"{where}: a link to {link.filename!r}; a demonstration file holds its own data"
            )
        try:
            return group[name]
        except KeyError:
            raise ValueError(
                f"{where}: a link to {link.path!r}, which is not in the file"
            ) from None

    def read(self, group: h5py.Group, name: str, where: str) -> np.ndarray:
        """The dataset ``group[name]``; a ValueError naming ``where.name`` for a bad link, a
        group, or a size the file cannot hold or compskill does not read."""
        obj = self.member(group, name, f"{where}.{name}")
        if not isinstance(obj, h5py.Dataset):
            raise ValueError(f"{where}.{name}: expected a dataset, got a {type(obj).__name__}")
        self.admit(obj, f"{where}.{name}")
        return obj[()]

    def admit(self, obj: h5py.Dataset, where: str) -> None:
        """Count ``obj``'s bytes against both bounds; a ValueError naming ``where`` for a size
        the file cannot hold or compskill does not read."""
        if obj.nbytes > self.left:
            raise ValueError(
                f"{where}: declares {obj.nbytes:,} bytes (shape {obj.shape}), more than "
                "the file can hold"
            )
        if obj.nbytes > self.room:
            raise ValueError(
                f"{where}: declares {obj.nbytes:,} bytes (shape {obj.shape}), which "
                f"takes the file's datasets past the {MAX_DEMO_BYTES:,} bytes compskill reads "
                "from one demonstration file once decompressed (MAX_DEMO_BYTES)"
            )
        self.left -= obj.nbytes
        self.room -= obj.nbytes


def _flag(value: Any, where: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{where}: expected true or false, got {_short(value)}")
    return bool(value)


def _load_demo(g: h5py.Group, key: str, reader: _DatasetReader) -> Demonstration:
    """One ``demo_NNNNN`` group; a ValueError naming ``key`` and the field."""
    if not isinstance(g, h5py.Group):
        raise ValueError(f"{key}: expected a group of datasets, got a {type(g).__name__}")
    for ds in ("times", "states", "controls", "transition"):
        if ds not in g and g.get(ds, getlink=True) is None:
            raise ValueError(f"{key}: missing dataset {ds!r}")
    for attr in ("success", "score"):
        if attr not in g.attrs:
            raise ValueError(f"{key}: missing attribute {attr!r}")
    arrays = {n: reader.read(g, n, key) for n in ("times", "states", "controls", "transition")}
    extras = {}
    if g.get("extras", getlink=True) is not None:
        ex = reader.member(g, "extras", f"{key}.extras")
        if not isinstance(ex, h5py.Group):
            raise ValueError(f"{key}.extras: expected a group of datasets")
        extras = {k: reader.read(ex, k, f"{key}.extras") for k in ex}
    labels = {
        "success": _flag(g.attrs["success"], f"{key}.success"),
        "score": g.attrs["score"],
        "style": str(g.attrs.get("style", "")),
        "seed": g.attrs.get("seed", 0),
    }
    for name in ("transition_scores", "metadata"):
        labels[name] = _json_attr(g.attrs, name, key, dict) if name in g.attrs else {}
    try:
        labels["seed"] = check_int(labels["seed"], "seed")
        return Demonstration(**arrays, **labels, extras=extras)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{key}.{exc}") from exc


def load_demos(path: str | os.PathLike[str]) -> DemoSet:
    """Load and validate a demonstration file written by :meth:`DemoSet.save`.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If the file is not a compskill demonstration file, has another format version, or any
        field is malformed, or it holds more than :data:`MAX_DEMOS` demonstrations or
        datasets of more than :data:`MAX_DEMO_BYTES` once decompressed (both checked before
        reading); the message names the file, the group and the field.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"demonstration file not found: {path}")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ValueError(f"{path}: not an HDF5 file ({exc})") from exc
    with f:
        fmt = f.attrs.get("format")
        if not isinstance(fmt, str) or fmt != FORMAT:
            raise ValueError(f"{path}: attribute 'format' must be {FORMAT!r}, got {_short(fmt)}")
        version = f.attrs.get("format_version")
        version = version.item() if isinstance(version, np.generic) else version
        if not isinstance(version, int) or version != FORMAT_VERSION:
            raise ValueError(
                f"{path}: format_version {_short(version)} is not supported (this compskill "
                f"reads version {FORMAT_VERSION})"
            )
        task = f.attrs.get("task", "")
        if not isinstance(task, str):
            raise ValueError(f"{path}: attribute 'task' must be text, got {_short(task)}")
        reader = _DatasetReader(path.stat().st_size)
        try:
            names = {
                n: _json_attr(f.attrs, n, "", list)
                for n in ("state_names", "control_names", "transition_names")
            }
            keys = sorted(f.keys())
            if len(keys) > MAX_DEMOS:
                raise ValueError(
                    f"holds {len(keys):,} groups; compskill reads at most {MAX_DEMOS} "
                    "demonstrations from one file (MAX_DEMOS)"
                )
            demos = []
            for key in keys:
                if not key.startswith("demo_"):
                    raise ValueError(f"unexpected group {key!r} (expected demo_NNNNN)")
                demos.append(_load_demo(reader.member(f, key, key), key, reader))
            return DemoSet(task=task, demos=demos, **names)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: {exc}") from exc


def concat_steps(demos: Sequence[Demonstration], transition_index: int) -> tuple[np.ndarray, ...]:
    """Stack the (state, control, demo index) rows of every step of one transition.

    Returns
    -------
    states : ndarray of shape (n, d)
    controls : ndarray of shape (n, k)
    demo_index : ndarray of int, shape (n,)
        Which demonstration each row came from.
    """
    xs, us, idx = [], [], []
    for i, demo in enumerate(demos):
        steps = demo.steps_of(transition_index)
        xs.append(demo.states[steps])
        us.append(demo.controls[steps])
        idx.append(np.full(len(steps), i, dtype=np.int64))
    if not xs:
        raise ValueError("demos: expected at least one demonstration, got 0")
    return np.concatenate(xs), np.concatenate(us), np.concatenate(idx)
