"""What every exchange format carries of a compskill demonstration set, and the checks shared by
the readers and writers of :mod:`compskill.data.minari_format`,
:mod:`compskill.data.lerobot_format` and :mod:`compskill.data.robomimic_format`.

A format stores a demonstration's states and controls in its own fields (Minari's
``observations``/``actions``, LeRobot's ``observation.state``/``action``, robomimic's
``obs``/``actions``). What no format has a field for travels in the format's own extension
point, always under the name ``compskill`` (documented per format):

* the set's **header** (:func:`set_header`): ``format``, ``format_version``, ``task`` and the
  state, control and transition names, as a JSON object;
* each demonstration's **labels** (:func:`demo_labels`): ``success``, ``score``, ``style``,
  ``seed``, ``transition_scores``, ``metadata``, as a JSON object;
* each demonstration's **per-step arrays** beside the states and controls: ``times`` (float64,
  seconds), ``transition`` (int16) and every ``extras/<name>`` array, in their own dtype.

So a set goes out and comes back equal: arrays to the last bit, labels equal
(:func:`demo_sets_equal` says where two sets differ). :func:`write_directory` writes a
directory-shaped format atomically: into a temporary folder beside the target, renamed onto it
when complete, so an error or a kill never leaves half a dataset under the target's name.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from compskill.data.demos import FORMAT, FORMAT_VERSION, MAX_DEMOS, Demonstration, DemoSet

__all__ = [
    "EXTENSION_KEY",
    "build_set",
    "check_hdf5_contents",
    "check_task",
    "demo_from_parts",
    "demo_labels",
    "demo_sets_equal",
    "parse_header",
    "parse_labels",
    "set_header",
    "task_period",
    "write_directory",
]

#: The name under which each format keeps what it has no field for.
EXTENSION_KEY = "compskill"


def set_header(demos: DemoSet) -> dict[str, Any]:
    """The set's header: what :class:`~compskill.data.demos.DemoSet` holds beside its
    demonstrations, as a JSON-serialisable object."""
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "task": demos.task,
        "state_names": list(demos.state_names),
        "control_names": list(demos.control_names),
        "transition_names": list(demos.transition_names),
    }


def parse_header(value: Any, where: str) -> dict[str, Any]:
    """A header written by :func:`set_header` (a dict, or its JSON text), checked.

    Raises
    ------
    ValueError
        Naming ``where`` and the field: not a JSON object, another format or version, a
        missing or malformed name list.
    """
    value = _json_object(value, where)
    if value.get("format") != FORMAT:
        raise ValueError(f"{where}.format: expected {FORMAT!r}, got {value.get('format')!r}")
    if value.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"{where}.format_version: this compskill reads version {FORMAT_VERSION}, got "
            f"{value.get('format_version')!r}"
        )
    if not isinstance(value.get("task"), str):
        raise ValueError(f"{where}.task: expected text, got {value.get('task')!r}")
    for key in ("state_names", "control_names", "transition_names"):
        names = value.get(key)
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise ValueError(f"{where}.{key}: expected a list of names, got {names!r}")
    return value


def demo_labels(demo: Demonstration) -> dict[str, Any]:
    """One demonstration's labels as a JSON-serialisable object."""
    return {
        "success": demo.success,
        "score": demo.score,
        "style": demo.style,
        "seed": demo.seed,
        "transition_scores": dict(demo.transition_scores),
        "metadata": demo.metadata,
    }


_LABEL_TYPES: dict[str, tuple[type, ...]] = {
    "success": (bool,),
    "score": (int, float),
    "style": (str,),
    "seed": (int,),
    "transition_scores": (dict,),
    "metadata": (dict,),
}


def parse_labels(value: Any, where: str) -> dict[str, Any]:
    """Labels written by :func:`demo_labels` (a dict, or its JSON text), checked for their
    keys and types (the values' ranges are checked by :class:`Demonstration`).

    Raises
    ------
    ValueError
        Naming ``where`` and the field.
    """
    value = _json_object(value, where)
    for key, kinds in _LABEL_TYPES.items():
        if key not in value:
            raise ValueError(f"{where}: missing label {key!r}")
        item = value[key]
        if not isinstance(item, kinds) or (bool not in kinds and isinstance(item, bool)):
            names = " or ".join(k.__name__ for k in kinds)
            raise ValueError(f"{where}.{key}: expected {names}, got {item!r}")
    return {key: value[key] for key in _LABEL_TYPES}


def demo_from_parts(
    arrays: Mapping[str, np.ndarray],
    labels: Mapping[str, Any],
    extras: Mapping[str, np.ndarray],
    where: str,
) -> Demonstration:
    """A :class:`Demonstration` from a format's arrays (``times``, ``states``, ``controls``,
    ``transition``), parsed labels and extras; a ValueError naming ``where`` on bad data."""
    try:
        return Demonstration(
            times=arrays["times"],
            states=arrays["states"],
            controls=arrays["controls"],
            transition=arrays["transition"],
            extras=dict(extras),
            **labels,
        )
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from exc


def build_set(header: Mapping[str, Any], demos: Sequence[Demonstration], where: str) -> DemoSet:
    """The :class:`DemoSet` of a parsed header and its demonstrations (at most
    :data:`~compskill.data.demos.MAX_DEMOS`); a ValueError naming ``where``."""
    if len(demos) > MAX_DEMOS:
        raise ValueError(
            f"{where}: holds {len(demos)} episodes; a compskill demonstration set holds at most "
            f"{MAX_DEMOS} (MAX_DEMOS)"
        )
    try:
        return DemoSet(
            task=header["task"],
            state_names=header["state_names"],
            control_names=header["control_names"],
            transition_names=header["transition_names"],
            demos=list(demos),
        )
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from exc


def _json_object(value: Any, where: str) -> dict[str, Any]:
    if isinstance(value, (bytes, np.bytes_)):
        value = bytes(value).decode("utf-8", errors="replace")
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except (ValueError, RecursionError) as exc:
            raise ValueError(f"{where}: expected a JSON object, got {value[:60]!r}") from exc
    if not isinstance(value, dict):
        raise ValueError(f"{where}: expected a JSON object, got {type(value).__name__}")
    return value


def demo_sets_equal(a: DemoSet, b: DemoSet) -> list[str]:
    """Where two sets differ: an empty list when they hold the same names, labels and arrays
    (same dtype, shape and bits; NaN equal to NaN), else one line per difference."""
    diffs = []
    for key in ("task", "state_names", "control_names", "transition_names"):
        if getattr(a, key) != getattr(b, key):
            diffs.append(f"{key}: {getattr(a, key)!r} != {getattr(b, key)!r}")
    if len(a) != len(b):
        return [*diffs, f"len: {len(a)} != {len(b)}"]
    for i, (x, y) in enumerate(zip(a, b, strict=True)):
        if demo_labels(x) != demo_labels(y):
            diffs.append(f"demos[{i}] labels: {demo_labels(x)} != {demo_labels(y)}")
        for name in ("times", "states", "controls", "transition"):
            if not _same_array(getattr(x, name), getattr(y, name)):
                diffs.append(f"demos[{i}].{name} differ")
        if sorted(x.extras) != sorted(y.extras):
            diffs.append(f"demos[{i}].extras: {sorted(x.extras)} != {sorted(y.extras)}")
        else:
            diffs += [
                f"demos[{i}].extras.{k} differ"
                for k in x.extras
                if not _same_array(x.extras[k], y.extras[k])
            ]
    return diffs


def _same_array(x: np.ndarray, y: np.ndarray) -> bool:
    x, y = np.asarray(x), np.asarray(y)
    if x.dtype != y.dtype or x.shape != y.shape:
        return False
    return x.tobytes() == y.tobytes()


def check_task(demos: DemoSet, task: Any, *, rate_hz: float | None = None) -> None:
    """Check that an imported set is a set of ``task``'s demonstrations.

    Parameters
    ----------
    demos : DemoSet
        The imported set.
    task : TaskSpec or str
        The task named on the command line (:func:`compskill.learning.tasks.as_task`).
    rate_hz : float, optional
        The rate the dataset declares (LeRobot's ``fps``); checked against the task's control
        rate (``1 / env.unwrapped.dt``) and the demonstrations' own time steps.

    Raises
    ------
    ValueError
        ``task`` when the set is another task's, ``state_names`` when its states are not the
        task's observation, ``rate`` when the declared rate or the time steps are not the
        task's control rate.
    """
    from compskill.learning.tasks import as_task

    spec = as_task(task)
    if demos.task != spec.name:
        raise ValueError(
            f"task: the dataset holds demonstrations of {demos.task!r}, not of {spec.name!r}"
        )
    if tuple(demos.state_names) != tuple(spec.observation_names):
        raise ValueError(
            f"state_names: expected the task's observation {list(spec.observation_names)}, "
            f"got {list(demos.state_names)}"
        )
    period = task_period(spec)
    if rate_hz is not None and not np.isclose(rate_hz * period, 1.0, rtol=1e-6):
        raise ValueError(
            f"rate: the dataset declares {rate_hz:g} Hz; task {spec.name!r} is controlled at "
            f"{1.0 / period:g} Hz"
        )
    for i, demo in enumerate(demos):
        if demo.n_steps > 1:
            step = float(np.median(np.diff(demo.times)))
            if not np.isclose(step, period, rtol=1e-3):
                raise ValueError(
                    f"rate: demos[{i}].times step by {step:g} s; task {spec.name!r} is "
                    f"controlled every {period:g} s"
                )


def check_hdf5_contents(path: str | os.PathLike[str], where: str) -> None:
    """Check an HDF5 file another library will read in full (Minari's storage) before it does:
    no link out of the file or to nowhere, and datasets that declare no more than the file can
    hold and compskill reads (:data:`~compskill.data.demos.MAX_DEMO_BYTES`, the bounds
    :func:`~compskill.data.load_demos` applies).

    Raises
    ------
    ValueError
        Naming ``where`` and the object's path in the file.
    """
    import h5py

    from compskill.data.demos import _DatasetReader

    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ValueError(f"{where}: not an HDF5 file ({exc})") from exc
    reader = _DatasetReader(path.stat().st_size)
    with f:
        stack, seen = [(f, "")], {f.id}
        while stack:
            group, prefix = stack.pop()
            for name in group:
                obj = reader.member(group, name, f"{where}:{prefix}/{name}")
                if isinstance(obj, h5py.Group):
                    if obj.id in seen:  # a hard link back up the tree: walked once
                        raise ValueError(
                            f"{where}:{prefix}/{name}: links to a group already in the file's "
                            "tree (linked twice, or a cycle)"
                        )
                    seen.add(obj.id)
                    stack.append((obj, f"{prefix}/{name}"))
                elif isinstance(obj, h5py.Dataset):
                    reader.admit(obj, f"{where}:{prefix}/{name}")


def task_period(task: Any) -> float:
    """The task's control period in seconds (``env.unwrapped.dt`` of its environment)."""
    from compskill.learning.tasks import as_task

    spec = as_task(task)
    env = spec.make_env()
    try:
        return float(env.unwrapped.dt)
    finally:
        env.close()


@contextlib.contextmanager
def write_directory(target: str | os.PathLike[str], *, force: bool = False) -> Iterator[Path]:
    """Yield an empty temporary folder beside ``target``; when the block ends without an
    exception it becomes ``target`` (an existing ``target`` is replaced only with ``force``).

    Raises
    ------
    FileExistsError
        If ``target`` exists and ``force`` is false (checked before the block runs).
    """
    target = Path(target)
    if target.exists() and not force:
        raise FileExistsError(f"{target} exists (use --force to overwrite)")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    try:
        yield tmp
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
            old.rmdir()
            os.replace(target, old)
        os.replace(tmp, target)
        if old is not None:
            shutil.rmtree(old) if old.is_dir() else old.unlink()
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
