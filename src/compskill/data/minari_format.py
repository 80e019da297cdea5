"""Demonstrations as a Minari dataset (the Gymnasium ecosystem's offline-data standard),
written and read with ``minari``'s own storage (package ``minari``, HDF5 backend).

A dataset lives in ``<root>/<dataset_id>/data/`` (``main_data.hdf5`` and ``metadata.json``);
``minari.load_dataset(dataset_id)`` finds it when ``MINARI_DATASETS_PATH`` is ``<root>``.
:func:`export_minari` writes one episode per demonstration:

* ``observations`` (T + 1, d) float64: the sensed states. A Minari episode holds one
  observation more than actions (the one after the last step); compskill records no state after
  its last control, so the last state is written twice (``metadata.compskill_final_observation``
  says so) and dropped again on import;
* ``actions`` (T, k) float64: the controls; ``rewards`` 1 at the last step of a successful
  demonstration, else 0; ``terminations`` true at the last step (the net reached an end place),
  ``truncations`` false;
* ``infos.compskill``: ``times``, ``transition`` (the active transition per step) and
  ``extras/<name>``, each with T + 1 rows (the last repeated, as the observations);
* the episode's metadata ``compskill``: the labels (success, score, per-transition scores,
  style, seed, metadata) as JSON; the episode's Minari ``seed`` is the recording seed;
* the dataset's metadata ``compskill``: the set's header (task, names), and ``env_spec``: the
  task's Gymnasium spec, so ``dataset.recover_environment()`` makes the task's environment
  (compskill installed).
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from compskill.data.demos import MAX_DEMOS, DemoSet
from compskill.data.exchange import (
    EXTENSION_KEY,
    build_set,
    check_hdf5_contents,
    demo_from_parts,
    demo_labels,
    parse_header,
    parse_labels,
    set_header,
    write_directory,
)

__all__ = ["default_dataset_id", "export_minari", "import_minari"]


def _minari() -> Any:
    try:
        import minari
    except ImportError as exc:  # pragma: no cover - minari is a pinned dependency
        raise ImportError(
            "the Minari format needs the package 'minari' (pip install 'compskill[formats]')"
        ) from exc
    return minari


def default_dataset_id(task: str) -> str:
    """``compskill/<task>-demos-v0``: Minari's ``namespace/name-vN`` form."""
    return f"{EXTENSION_KEY}/{task}-demos-v0"


def _env_spec(env_id: str, env_kwargs: dict[str, Any]) -> Any:
    """The Gymnasium spec of ``env_id`` with ``env_kwargs``, or None where it has none that
    JSON can hold (an entry point given as a callable)."""
    import gymnasium as gym

    if not env_id:
        return None
    try:
        spec = gym.spec(env_id)
    except gym.error.Error:
        return None
    spec = dataclasses.replace(spec, kwargs={**spec.kwargs, **env_kwargs})  # not the registry's
    try:
        spec.to_json()
    except (TypeError, ValueError, gym.error.Error):
        return None
    return spec


def _padded(arr: np.ndarray) -> np.ndarray:
    return np.concatenate([arr, arr[-1:]], axis=0)


def export_minari(
    demos: DemoSet,
    root: str | os.PathLike[str],
    *,
    dataset_id: str | None = None,
    env_id: str = "",
    env_kwargs: dict[str, Any] | None = None,
    force: bool = False,
) -> Path:
    """Write ``demos`` as the Minari dataset ``dataset_id`` under ``root``; return its folder.

    Parameters
    ----------
    demos : DemoSet
    root : path-like
        The datasets' root (what ``MINARI_DATASETS_PATH`` names); the dataset is written to
        ``root / dataset_id`` atomically (a temporary folder renamed when complete).
    dataset_id : str, optional
        Minari id (default :func:`default_dataset_id`).
    env_id, env_kwargs : optional
        The task's Gymnasium id and constructor arguments (the dataset's ``env_spec``).
    force : bool, default False
        Replace an existing dataset of that id.

    Raises
    ------
    FileExistsError
        If the dataset exists and ``force`` is false.
    ValueError
        If ``dataset_id`` is not Minari's form.
    """
    minari = _minari()
    import gymnasium as gym
    from minari.data_collector import EpisodeBuffer
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.dataset.minari_storage import MinariStorage

    if not isinstance(demos, DemoSet):
        raise TypeError(f"demos: expected a DemoSet, got {type(demos).__name__}")
    dataset_id = default_dataset_id(demos.task) if dataset_id is None else str(dataset_id)
    try:
        parse_dataset_id(dataset_id)
    except (ValueError, AttributeError) as exc:
        raise ValueError(f"dataset_id: {exc}") from exc
    if not len(demos):
        raise ValueError("demos: a Minari dataset needs at least one episode, got 0")
    d, k = len(demos.state_names), len(demos.control_names)
    obs_space = gym.spaces.Box(-np.inf, np.inf, (d,), np.float64)
    act_space = gym.spaces.Box(-np.inf, np.inf, (k,), np.float64)
    env_kwargs = dict(env_kwargs or {})
    spec = _env_spec(env_id, env_kwargs)
    buffers, episode_meta = [], []
    for i, demo in enumerate(demos):
        n = demo.n_steps
        rewards = np.zeros(n)
        rewards[-1] = float(demo.success)
        infos: dict[str, Any] = {
            "times": _padded(demo.times),
            "transition": _padded(demo.transition),
        }
        if demo.extras:
            infos["extras"] = {key: _padded(arr) for key, arr in demo.extras.items()}
        buffers.append(
            EpisodeBuffer(
                id=i,
                seed=demo.seed,
                observations=_padded(demo.states),
                actions=demo.controls,
                rewards=list(rewards),
                terminations=[False] * (n - 1) + [True],
                truncations=[False] * n,
                infos={EXTENSION_KEY: infos},
            )
        )
        episode_meta.append({EXTENSION_KEY: json.dumps(demo_labels(demo))})
    target = Path(root).absolute() / dataset_id  # minari joins a relative path to itself
    with write_directory(target, force=force) as tmp:
        storage = MinariStorage.new(
            tmp / "data",
            observation_space=obs_space,
            action_space=act_space,
            env_spec=spec,
            data_format="hdf5",
        )
        storage.update_metadata(
            {
                "dataset_id": dataset_id,
                "minari_version": minari.__version__,
                "algorithm_name": "compskill mentor demonstrations",
                "description": (
                    f"Labelled demonstrations of compskill's task {demos.task!r}; labels in "
                    "each episode's metadata 'compskill', per-step times and transitions in "
                    "infos['compskill']."
                ),
                EXTENSION_KEY: set_header(demos),
                "compskill_final_observation": "repeat of the last state",
                "compskill_env_kwargs": env_kwargs,
            }
        )
        storage.update_episodes(buffers)
        storage.update_episode_metadata(episode_meta)
    return target


def _data_path(path: Path) -> Path:
    """The ``data`` folder of a dataset given by its folder (or by that ``data`` folder)."""
    if (path / "data" / "metadata.json").is_file():
        return path / "data"
    if (path / "metadata.json").is_file():
        return path
    raise ValueError(
        f"{path}: not a Minari dataset (expected {path / 'data' / 'metadata.json'}; give the "
        "dataset's folder, <root>/<dataset_id>)"
    )


def import_minari(path: str | os.PathLike[str]) -> DemoSet:
    """Read a Minari dataset written by :func:`export_minari` (its folder, ``root /
    dataset_id``) back into a :class:`DemoSet`, through ``minari``'s own reader.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If it is not such a dataset or a field is missing or malformed; the message names the
        dataset and the field (``metadata.compskill`` for a Minari dataset compskill did not
        write: it has no labels to learn from).
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"Minari dataset not found: {path}")
    data_path = _data_path(path)
    try:
        return _read(data_path)
    except (TypeError, ValueError, KeyError, AssertionError, OSError) as exc:
        raise ValueError(f"{path}: {exc}") from exc


def _read(data_path: Path) -> DemoSet:
    _minari()
    from minari.dataset.minari_storage import MinariStorage

    raw = MinariStorage.read_raw_metadata(data_path)
    if EXTENSION_KEY not in raw:
        raise ValueError(
            "metadata.compskill: missing (a Minari dataset compskill did not write: it has no "
            "success labels, scores or transitions to learn from)"
        )
    header = parse_header(raw[EXTENSION_KEY], "metadata.compskill")
    if raw.get("data_format") != "hdf5":
        raise ValueError(
            f"metadata.data_format: compskill reads Minari's hdf5 storage, got "
            f"{raw.get('data_format')!r}"
        )
    # Minari reads every episode whole: links out of the file and datasets declared huge are
    # refused before it does (as compskill's own reader refuses them).
    check_hdf5_contents(data_path / "main_data.hdf5", "main_data.hdf5")
    storage = MinariStorage.read(data_path)
    n = storage.total_episodes
    if n > MAX_DEMOS:
        raise ValueError(f"total_episodes: {n}; compskill reads at most {MAX_DEMOS}")
    metas = list(storage.get_episode_metadata(range(n)))
    demos = []
    for i, (episode, meta) in enumerate(zip(storage.get_episodes(range(n)), metas, strict=True)):
        where = f"episode_{i}"
        if EXTENSION_KEY not in meta:
            raise ValueError(f"{where}.metadata.compskill: missing (the labels)")
        labels = parse_labels(meta[EXTENSION_KEY], f"{where}.metadata.compskill")
        infos = episode.get("infos") or {}
        ext = infos.get(EXTENSION_KEY)
        if not isinstance(ext, dict):
            raise ValueError(f"{where}.infos.compskill: missing")
        arrays = {
            "states": _unpadded(episode["observations"], f"{where}.observations"),
            "controls": np.asarray(episode["actions"]),
        }
        for key in ("times", "transition"):
            if key not in ext:
                raise ValueError(f"{where}.infos.compskill: missing {key!r}")
            arrays[key] = _unpadded(ext[key], f"{where}.infos.compskill.{key}")
        extras = {
            key: _unpadded(arr, f"{where}.infos.compskill.extras.{key}")
            for key, arr in dict(ext.get("extras") or {}).items()
        }
        n_steps = len(arrays["controls"])
        for key in ("states", "times", "transition"):
            if len(arrays[key]) != n_steps:
                raise ValueError(
                    f"{where}: {key} has {len(arrays[key]) + 1} rows for {n_steps} actions "
                    "(expected one more)"
                )
        demos.append(demo_from_parts(arrays, labels, extras, where))
    return build_set(header, demos, "dataset")


def _unpadded(arr: Any, where: str) -> np.ndarray:
    arr = np.asarray(arr)
    if arr.ndim == 0 or len(arr) < 2:
        raise ValueError(f"{where}: expected at least 2 rows (T + 1), got shape {arr.shape}")
    return arr[:-1]
