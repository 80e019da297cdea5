"""Demonstrations as a LeRobotDataset v3.0 (``meta/`` JSON and parquet, ``data/`` parquet),
written and read with ``pyarrow``.

LeRobot's own package needs torch and torchvision (its dataset class is a torch ``Dataset``), so
compskill writes the layout itself; the layout is the one LeRobot's writer produces (checked
against its reader, ``docs/data_formats.md``)::

    meta/info.json       codebase_version "v3.0", fps (the task's control rate: 1000 for a
                         1 kHz task, legal in v3.0), total_episodes, total_frames, total_tasks,
                         chunks_size, data_files_size_in_mb, video_files_size_in_mb, splits,
                         data_path, video_path (null: no videos), robot_type, features,
                         and "compskill": the set's header (exchange.set_header)
    meta/stats.json      per feature: min, max, mean, std, count, q01, q10, q50, q90, q99
    meta/tasks.parquet   the task string (pandas index) and its task_index
    meta/episodes/chunk-000/file-000.parquet
                         episode_index, tasks, length, data/chunk_index, data/file_index,
                         dataset_from_index, dataset_to_index, stats/<feature>/<stat>,
                         meta/episodes/chunk_index, meta/episodes/file_index, and
                         "compskill.labels": the episode's labels as JSON,
                         "compskill.extras": the names of its extras (JSON list)
    data/chunk-000/file-000.parquet
                         observation.state (float64 [d], names = the state names),
                         action (float64 [k], names = the control names), timestamp
                         (float32, frame_index / fps), frame_index, episode_index, index,
                         task_index (int64), compskill.time (float64: the exact times),
                         compskill.transition (int16: the active transition),
                         compskill.extras.<name> (each extra, its own dtype; zeros in the
                         frames of an episode that has none of that name)

A feature of shape [1] is a plain column, one of shape [d] a fixed-size list, as LeRobot's
``datasets`` features expect. Times must be regular (one step of ``1 / fps``) and ``fps`` an
integer, as LeRobot's frame indexing assumes; an extra of more than two dimensions is refused
(name and shape in the message) rather than flattened.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from compskill.data.demos import MAX_DEMO_BYTES, MAX_DEMOS, DemoSet
from compskill.data.exchange import (
    EXTENSION_KEY,
    build_set,
    demo_from_parts,
    demo_labels,
    parse_header,
    parse_labels,
    set_header,
    write_directory,
)

__all__ = ["CODEBASE_VERSION", "export_lerobot", "import_lerobot", "set_rate"]

CODEBASE_VERSION = "v3.0"
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
LABELS_COLUMN = f"{EXTENSION_KEY}.labels"
#: The extras each episode has (the others' features are zeros in its frames).
EXTRAS_COLUMN = f"{EXTENSION_KEY}.extras"
_STANDARD = ("timestamp", "frame_index", "episode_index", "index", "task_index")
_QUANTILES = (1, 10, 50, 90, 99)


def _pyarrow() -> tuple[Any, Any]:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:  # pragma: no cover - pyarrow is a pinned dependency
        raise ImportError(
            "the LeRobot format needs the package 'pyarrow' (pip install 'compskill[formats]')"
        ) from exc
    return pa, pq


def set_rate(demos: DemoSet) -> int:
    """The set's frame rate in whole Hz, from its demonstrations' time steps.

    Raises
    ------
    ValueError
        Naming ``demos[i].times`` where a demonstration's steps are irregular, its rate is not
        a whole number of Hz, or differs from the others'.
    """
    rate = None
    for i, demo in enumerate(demos):
        if demo.n_steps < 2:
            continue
        steps = np.diff(demo.times)
        step = float(np.median(steps))
        if not np.allclose(steps, step, rtol=1e-6, atol=1e-12):
            raise ValueError(
                f"demos[{i}].times: LeRobot frames are regular (one step of 1 / fps); steps "
                f"range from {steps.min():g} to {steps.max():g} s"
            )
        hz = 1.0 / step
        if abs(hz - round(hz)) > 1e-6 * hz:
            raise ValueError(f"demos[{i}].times: {hz:g} Hz; LeRobot's fps is a whole number")
        if rate is not None and round(hz) != rate:
            raise ValueError(f"demos[{i}].times: {round(hz)} Hz, the others {rate} Hz")
        rate = round(hz)
    if rate is None:
        raise ValueError("demos: no demonstration has two steps to give the rate (fps)")
    return int(rate)


def _feature(dtype: np.dtype, shape: tuple[int, ...], names: list[str] | None = None) -> dict:
    return {"dtype": np.dtype(dtype).name, "shape": list(shape), "names": names}


def _features(demos: DemoSet) -> dict[str, dict]:
    d, k = len(demos.state_names), len(demos.control_names)
    features = {
        "observation.state": _feature(np.float64, (d,), list(demos.state_names)),
        "action": _feature(np.float64, (k,), list(demos.control_names)),
        "timestamp": _feature(np.float32, (1,)),
        "frame_index": _feature(np.int64, (1,)),
        "episode_index": _feature(np.int64, (1,)),
        "index": _feature(np.int64, (1,)),
        "task_index": _feature(np.int64, (1,)),
        f"{EXTENSION_KEY}.time": _feature(np.float64, (1,)),
        f"{EXTENSION_KEY}.transition": _feature(np.int16, (1,)),
    }
    for i, demo in enumerate(demos):
        for key, arr in demo.extras.items():
            if "/" in key:
                raise ValueError(f"demos[{i}].extras.{key}: a LeRobot feature name has no '/'")
            if arr.ndim > 2 or arr.dtype.kind not in "biuf":
                raise ValueError(
                    f"demos[{i}].extras.{key}: LeRobot features here are numbers of shape (T,) "
                    f"or (T, m); got dtype {arr.dtype} and shape {arr.shape}"
                )
            feature = _feature(arr.dtype, (1,) if arr.ndim == 1 else (arr.shape[1],))
            name = f"{EXTENSION_KEY}.extras.{key}"
            if features.setdefault(name, feature) != feature:
                raise ValueError(
                    f"demos[{i}].extras.{key}: dtype {arr.dtype} and shape {arr.shape[1:]} differ "
                    f"from the earlier demonstrations' {features[name]}"
                )
    return features


def _column(pa: Any, arr: np.ndarray, feature: dict) -> Any:
    arr = np.asarray(arr, dtype=np.dtype(feature["dtype"]))
    if feature["shape"] == [1]:
        return pa.array(arr.reshape(-1))
    width = int(feature["shape"][0])
    return pa.FixedSizeListArray.from_arrays(pa.array(arr.reshape(-1)), width)


def _stats(x: np.ndarray) -> dict[str, list]:
    x = np.asarray(x).reshape(len(x), -1)
    xf = x.astype(np.float64)
    out = {"min": x.min(0), "max": x.max(0), "mean": xf.mean(0), "std": xf.std(0)}
    out["count"] = np.array([len(x)])
    for q in _QUANTILES:
        out[f"q{q:02d}"] = np.quantile(xf, q / 100, axis=0)
    return {key: value.tolist() for key, value in out.items()}


def export_lerobot(
    demos: DemoSet,
    root: str | os.PathLike[str],
    *,
    env_id: str = "",
    force: bool = False,
) -> Path:
    """Write ``demos`` as a LeRobotDataset v3.0 at ``root`` (atomically); return ``root``.

    Raises
    ------
    ValueError
        The set has irregular times or rates (:func:`set_rate`), or an extra LeRobot cannot
        hold; nothing is written.
    FileExistsError
        ``root`` exists and ``force`` is false.
    """
    pa, pq = _pyarrow()
    if not isinstance(demos, DemoSet):
        raise TypeError(f"demos: expected a DemoSet, got {type(demos).__name__}")
    if not len(demos):
        raise ValueError("demos: a LeRobot dataset needs at least one episode, got 0")
    fps = set_rate(demos)
    features = _features(demos)
    task_text = demos.task
    columns: dict[str, list[np.ndarray]] = {name: [] for name in features}
    episodes, start = [], 0
    for e, demo in enumerate(demos):
        n = demo.n_steps
        frames = np.arange(n)
        per = {
            "observation.state": demo.states,
            "action": demo.controls,
            "timestamp": (frames / fps).astype(np.float32),
            "frame_index": frames,
            "episode_index": np.full(n, e),
            "index": start + frames,
            "task_index": np.zeros(n, dtype=np.int64),
            f"{EXTENSION_KEY}.time": demo.times,
            f"{EXTENSION_KEY}.transition": demo.transition,
        }
        for key, arr in demo.extras.items():
            per[f"{EXTENSION_KEY}.extras.{key}"] = arr
        for name in features:  # a feature is in every frame: zeros where a demo lacks it
            if name not in per:
                shape = (n,) if features[name]["shape"] == [1] else (n, features[name]["shape"][0])
                per[name] = np.zeros(shape, dtype=features[name]["dtype"])
        row: dict[str, Any] = {
            "episode_index": e,
            "tasks": [task_text],
            "length": n,
            "data/chunk_index": 0,
            "data/file_index": 0,
            "dataset_from_index": start,
            "dataset_to_index": start + n,
        }
        for name in features:
            columns[name].append(per[name])
            for stat, value in _stats(per[name]).items():
                row[f"stats/{name}/{stat}"] = value
        row["meta/episodes/chunk_index"] = 0
        row["meta/episodes/file_index"] = 0
        row[LABELS_COLUMN] = json.dumps(demo_labels(demo))
        row[EXTRAS_COLUMN] = json.dumps(sorted(demo.extras))
        episodes.append(row)
        start += n
    full = {name: np.concatenate(parts) for name, parts in columns.items()}
    header = set_header(demos)
    header["extras_ndim"] = {
        key: int(arr.ndim) for demo in demos for key, arr in demo.extras.items()
    }
    header["fps_note"] = (
        f"fps is the task's control rate ({fps} Hz); compskill.time holds the exact times"
    )
    info = {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": None,
        "total_episodes": len(demos),
        "total_frames": start,
        "total_tasks": 1,
        "chunks_size": 1000,
        "data_files_size_in_mb": 100,
        "video_files_size_in_mb": 200,
        "fps": fps,
        "splits": {"train": f"0:{len(demos)}"},
        "data_path": DATA_PATH,
        "video_path": None,
        "features": features,
        "env_id": env_id or None,
        EXTENSION_KEY: header,
    }
    with write_directory(root, force=force) as tmp:
        data = tmp / DATA_PATH.format(chunk_index=0, file_index=0)
        data.parent.mkdir(parents=True)
        table = pa.table({name: _column(pa, full[name], f) for name, f in features.items()})
        pq.write_table(table, data)
        meta = tmp / "meta"
        path = tmp / EPISODES_PATH.format(chunk_index=0, file_index=0)
        path.parent.mkdir(parents=True)
        pq.write_table(pa.Table.from_pylist(episodes), path)
        pq.write_table(_tasks_table(pa, [task_text]), meta / "tasks.parquet")
        stats = {name: _stats(full[name]) for name in features}
        (meta / "stats.json").write_text(json.dumps(stats, indent=2))
        (meta / "info.json").write_text(json.dumps(info, indent=2))
    return Path(root)


def _tasks_table(pa: Any, tasks: list[str]) -> Any:
    """``meta/tasks.parquet`` as pandas would write a frame indexed by the task string (LeRobot
    reads it with ``pandas.read_parquet``; compskill does not depend on pandas)."""
    table = pa.table(
        {
            "task_index": pa.array(range(len(tasks)), pa.int64()),
            "__index_level_0__": pa.array(tasks, pa.string()),
        }
    )
    pandas_meta = {
        "index_columns": ["__index_level_0__"],
        "column_indexes": [],
        "columns": [
            {
                "name": "task_index",
                "field_name": "task_index",
                "pandas_type": "int64",
                "numpy_type": "int64",
                "metadata": None,
            },
            {
                "name": None,
                "field_name": "__index_level_0__",
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": None,
            },
        ],
    }
    return table.replace_schema_metadata({"pandas": json.dumps(pandas_meta)})


def _read_info(root: Path) -> dict[str, Any]:
    path = root / "meta" / "info.json"
    if not path.is_file():
        raise ValueError("meta/info.json: missing (not a LeRobot dataset root)")
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ValueError(f"meta/info.json: not JSON ({exc})") from exc
    if not isinstance(info, dict):
        raise ValueError("meta/info.json: expected a JSON object")
    version = info.get("codebase_version")
    if not isinstance(version, str) or not version.startswith("v3."):
        raise ValueError(f"info.codebase_version: expected v3.x, got {version!r}")
    fps = info.get("fps")
    if not isinstance(fps, int) or isinstance(fps, bool) or fps < 1:
        raise ValueError(f"info.fps: expected a whole number >= 1, got {fps!r}")
    if not isinstance(info.get("features"), dict):
        raise ValueError("info.features: missing")
    return info


def _array(column: Any, feature: dict, where: str) -> np.ndarray:
    import pyarrow as pa

    shape = feature.get("shape")
    column = column.combine_chunks() if isinstance(column, pa.ChunkedArray) else column
    if isinstance(column.type, pa.FixedSizeListType | pa.ListType | pa.LargeListType):
        flat = column.flatten().to_numpy(zero_copy_only=False)
        width = int(shape[0]) if shape else 0
        if width < 1 or flat.size != len(column) * width:
            raise ValueError(f"{where}: expected {width} values a frame, got {flat.size} in all")
        return flat.reshape(len(column), width)
    return column.to_numpy(zero_copy_only=False)


def _extra(arr: np.ndarray, ndim: Any, name: str) -> np.ndarray:
    if ndim == 1:
        return arr.reshape(-1)
    if ndim == 2:
        return arr.reshape(len(arr), -1)
    raise ValueError(f"info.compskill.extras_ndim.{name}: expected 1 or 2, got {ndim!r}")


def import_lerobot(root: str | os.PathLike[str]) -> tuple[DemoSet, int]:
    """Read a LeRobotDataset v3 written by :func:`export_lerobot` back; return the set and the
    dataset's ``fps``.

    Raises
    ------
    FileNotFoundError
        If ``root`` does not exist.
    ValueError
        Not a v3 dataset, a missing feature (``features.observation.state``, ...), a missing
        ``info.compskill`` (a LeRobot dataset compskill did not write: no labels), or more data
        than a compskill demonstration file holds; the message names the field.
    """
    pa, pq = _pyarrow()
    root = Path(root)
    if not root.exists():
        raise FileNotFoundError(f"LeRobot dataset not found: {root}")
    try:
        return _read(root, pa, pq)
    except (TypeError, ValueError, KeyError, OSError, pa.ArrowException) as exc:
        raise ValueError(f"{root}: {exc}") from exc


def _read(root: Path, pa: Any, pq: Any) -> tuple[DemoSet, int]:
    info = _read_info(root)
    features = info["features"]
    for name in ("observation.state", "action", *_STANDARD):
        if name not in features:
            raise ValueError(f"features.{name}: missing")
    if EXTENSION_KEY not in info:
        raise ValueError(
            "info.compskill: missing (a LeRobot dataset compskill did not write: it has no "
            "success labels, scores or transitions to learn from)"
        )
    header = parse_header(info[EXTENSION_KEY], "info.compskill")
    for name in (f"{EXTENSION_KEY}.time", f"{EXTENSION_KEY}.transition"):
        if name not in features:
            raise ValueError(f"features.{name}: missing")
    for key, names in (("observation.state", "state_names"), ("action", "control_names")):
        if features[key].get("names") != header[names]:
            raise ValueError(
                f"features.{key}.names: {features[key].get('names')!r} differ from "
                f"info.compskill.{names} {header[names]!r}"
            )
    files = sorted((root / "data").glob("*/*.parquet"))
    if not files:
        raise ValueError("data: no parquet files (data/chunk-*/file-*.parquet)")
    width = sum(int(np.prod(f.get("shape") or [1])) for f in features.values())
    rows = sum(pq.ParquetFile(p).metadata.num_rows for p in files)
    if rows * width * 8 > MAX_DEMO_BYTES:
        raise ValueError(
            f"data: {rows:,} frames of {width} numbers, more than the {MAX_DEMO_BYTES:,} bytes a "
            "compskill demonstration file holds (MAX_DEMO_BYTES)"
        )
    table = pa.concat_tables([pq.read_table(p) for p in files])
    data = {}
    for name, feature in features.items():
        if name not in table.column_names:
            raise ValueError(f"data: no column {name!r} (a feature of info.features)")
        data[name] = _array(table[name], feature, f"data.{name}")
    episode_files = sorted((root / "meta" / "episodes").glob("*/*.parquet"))
    if not episode_files:
        raise ValueError("meta/episodes: no parquet files")
    episodes = pa.concat_tables([pq.read_table(p) for p in episode_files])
    if LABELS_COLUMN not in episodes.column_names or "episode_index" not in episodes.column_names:
        raise ValueError(f"meta/episodes: no column {LABELS_COLUMN!r} (the labels)")
    if EXTRAS_COLUMN not in episodes.column_names:
        raise ValueError(f"meta/episodes: no column {EXTRAS_COLUMN!r} (each episode's extras)")
    keys = episodes["episode_index"].to_pylist()
    labels_of = dict(zip(keys, episodes[LABELS_COLUMN].to_pylist(), strict=True))
    extras_of = dict(zip(keys, episodes[EXTRAS_COLUMN].to_pylist(), strict=True))
    if len(labels_of) > MAX_DEMOS:
        raise ValueError(f"meta/episodes: {len(labels_of)} episodes; at most {MAX_DEMOS}")
    ndims = info[EXTENSION_KEY].get("extras_ndim", {})
    if not isinstance(ndims, dict):
        raise ValueError(f"info.compskill.extras_ndim: expected an object, got {ndims!r}")
    episode_index = data["episode_index"].astype(np.int64)
    order = np.argsort(data["index"], kind="stable")
    demos = []
    prefix = f"{EXTENSION_KEY}.extras."
    for e in sorted(labels_of):
        where = f"episode {e}"
        rows_e = order[episode_index[order] == e]
        if rows_e.size == 0:
            raise ValueError(f"{where}: no frames in data/")
        labels = parse_labels(labels_of[e], f"{where}.{LABELS_COLUMN}")
        arrays = {
            "times": data[f"{EXTENSION_KEY}.time"][rows_e].reshape(-1),
            "states": data["observation.state"][rows_e],
            "controls": data["action"][rows_e],
            "transition": data[f"{EXTENSION_KEY}.transition"][rows_e].reshape(-1),
        }
        if arrays["states"].ndim == 1:
            arrays["states"] = arrays["states"][:, None]
        if arrays["controls"].ndim == 1:
            arrays["controls"] = arrays["controls"][:, None]
        has = extras_of[e]
        has = json.loads(has) if isinstance(has, str) else has
        if not isinstance(has, list) or any(f"{prefix}{k}" not in features for k in has):
            raise ValueError(f"{where}.{EXTRAS_COLUMN}: expected a list of extras, got {has!r}")
        extras = {k: _extra(data[prefix + k][rows_e], ndims.get(k), prefix + k) for k in has}
        demos.append(demo_from_parts(arrays, labels, extras, where))
    unknown = set(np.unique(episode_index).tolist()) - set(labels_of)
    if unknown:
        raise ValueError(
            f"data: frames of episodes {sorted(unknown)[:5]} with no meta/episodes row"
        )
    return build_set(header, demos, "dataset"), int(info["fps"])
