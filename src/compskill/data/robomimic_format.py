"""Demonstrations in robomimic's HDF5 layout (one file; h5py only).

Layout written by :func:`export_robomimic` (robomimic's own, plus a ``compskill`` extension)::

    data/                   attrs: total (int, steps of all demonstrations),
                                   env_args (JSON: env_name = the task's Gymnasium id, type = 2
                                   (robomimic's gym environments), env_kwargs),
                                   compskill (JSON: the set's header, exchange.set_header)
        demo_<i>/           attrs: num_samples (int), compskill (JSON: the labels)
            obs/<state name>  (T, 1) float64, one key per state component, in the header's order
            next_obs/<name>   (T, 1) float64: the next step's state; compskill records none
                                     after the last step, so the last row repeats it
            actions           (T, k) float64
            rewards           (T,)   float64: 1 at the last step of a successful
                                     demonstration, else 0 (robomimic's sparse reward)
            dones             (T,)   int64: 1 at the last step
            states            (T, d) float64: the sensed state; compskill records no simulator
                                     state to reset MuJoCo to, so robomimic's playback by
                                     states does not apply
            compskill/times, compskill/transition, compskill/extras/<name>
    mask/success, mask/failure, mask/style_<style>   robomimic filter keys (demo names)

robomimic has no field for the labels, the times, the active transition or the extras: they
are the ``compskill`` attributes and group above (nothing is dropped). robomimic's own readers
(``robomimic.utils.file_utils``, ``SequenceDataset``, 0.3.0) load the file
(``docs/data_formats.md``). Two things stay a user's step: actions are in the task's units
(newtons for the pendulum), while robomimic's policies squash theirs into [-1, 1] (its
dataset-info script reports other bounds as an error); and its environment of type 2 speaks
the old ``gym`` API, so rollouts in it need a wrapper around the task's Gymnasium environment.
:func:`import_robomimic` reads the file back, validating every field within the sizes
:func:`compskill.data.load_demos` accepts.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

from compskill._io import atomic_path
from compskill.data.demos import MAX_DEMOS, DemoSet, _DatasetReader
from compskill.data.exchange import (
    EXTENSION_KEY,
    build_set,
    demo_from_parts,
    demo_labels,
    parse_header,
    parse_labels,
    set_header,
)

__all__ = ["ENV_TYPE_GYM", "export_robomimic", "import_robomimic"]

#: robomimic's ``EnvType.GYM_TYPE``: the environment is made with ``gym.make(env_name)``.
ENV_TYPE_GYM = 2


def _check_obs_names(names: list[str]) -> None:
    for i, name in enumerate(names):
        if not name or "/" in name or name == ".":
            raise ValueError(
                f"state_names[{i}]: {name!r} cannot name a robomimic obs key (no '/', not empty)"
            )


def export_robomimic(
    demos: DemoSet,
    path: str | os.PathLike[str],
    *,
    env_id: str = "",
    env_kwargs: dict | None = None,
) -> Path:
    """Write ``demos`` to ``path`` in robomimic's layout (atomically) and return the path.

    Parameters
    ----------
    demos : DemoSet
    path : path-like
        The HDF5 file to write.
    env_id : str, optional
        The Gymnasium id of the task's environment (``env_args.env_name``).
    env_kwargs : dict, optional
        Its constructor arguments (``env_args.env_kwargs``).

    Raises
    ------
    ValueError
        If a state name cannot name an obs key.
    """
    if not isinstance(demos, DemoSet):
        raise TypeError(f"demos: expected a DemoSet, got {type(demos).__name__}")
    _check_obs_names(demos.state_names)
    env_args = {"env_name": str(env_id), "type": ENV_TYPE_GYM, "env_kwargs": dict(env_kwargs or {})}
    json.dumps(env_args)
    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        data = f.create_group("data")
        data.attrs["total"] = int(sum(d.n_steps for d in demos))
        data.attrs["env_args"] = json.dumps(env_args)
        data.attrs[EXTENSION_KEY] = json.dumps(set_header(demos))
        masks: dict[str, list[str]] = {"success": [], "failure": []}
        for i, demo in enumerate(demos):
            name = f"demo_{i}"
            g = data.create_group(name)
            n = demo.n_steps
            g.attrs["num_samples"] = n
            g.attrs[EXTENSION_KEY] = json.dumps(demo_labels(demo))
            obs, next_obs = g.create_group("obs"), g.create_group("next_obs")
            following = np.concatenate([demo.states[1:], demo.states[-1:]])
            for j, state in enumerate(demos.state_names):
                obs.create_dataset(state, data=demo.states[:, j : j + 1])
                next_obs.create_dataset(state, data=following[:, j : j + 1])
            g.create_dataset("actions", data=demo.controls)
            rewards = np.zeros(n)
            rewards[-1] = float(demo.success)
            dones = np.zeros(n, dtype=np.int64)
            dones[-1] = 1
            g.create_dataset("rewards", data=rewards)
            g.create_dataset("dones", data=dones)
            g.create_dataset("states", data=demo.states)
            ext = g.create_group(EXTENSION_KEY)
            ext.create_dataset("times", data=demo.times)
            ext.create_dataset("transition", data=demo.transition)
            if demo.extras:
                ex = ext.create_group("extras")
                for key, arr in demo.extras.items():
                    ex.create_dataset(key, data=arr)
            masks["success" if demo.success else "failure"].append(name)
            masks.setdefault(f"style_{demo.style}", []).append(name)
        mask = f.create_group("mask")
        for key, names in masks.items():
            mask.create_dataset(key, data=np.array(names, dtype="S"))
    return path


def _demo_key(name: str) -> int:
    if not name.startswith("demo_") or not name[5:].isdigit():
        raise ValueError(f"data: unexpected group {name!r} (expected demo_<i>)")
    return int(name[5:])


def import_robomimic(path: str | os.PathLike[str]) -> DemoSet:
    """Read a robomimic file written by :func:`export_robomimic` back into a :class:`DemoSet`.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If it is not such a file, or a field is missing or malformed; the message names the
        file, the group and the field (``data.compskill`` for a robomimic file compskill did
        not write: its labels are missing).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"robomimic file not found: {path}")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ValueError(f"{path}: not an HDF5 file ({exc})") from exc
    with f:
        try:
            return _read(f, _DatasetReader(path.stat().st_size))
        except (TypeError, ValueError, KeyError) as exc:
            raise ValueError(f"{path}: {exc}") from exc


def _read(f: h5py.File, reader: _DatasetReader) -> DemoSet:
    if "data" not in f or not isinstance(f["data"], h5py.Group):
        raise ValueError("data: missing group (not a robomimic file)")
    data = f["data"]
    if EXTENSION_KEY not in data.attrs:
        raise ValueError(
            "data.compskill: missing attribute (a robomimic file compskill did not write: it "
            "has no success labels, scores or transitions to learn from)"
        )
    header = parse_header(data.attrs[EXTENSION_KEY], "data.compskill")
    names = sorted(data.keys(), key=_demo_key)
    if len(names) > MAX_DEMOS:
        raise ValueError(f"data: holds {len(names)} demos; compskill reads at most {MAX_DEMOS}")
    demos = []
    for name in names:
        where = f"data.{name}"
        g = reader.member(data, name, where)
        if not isinstance(g, h5py.Group):
            raise ValueError(f"{where}: expected a group")
        if EXTENSION_KEY not in g.attrs:
            raise ValueError(f"{where}.compskill: missing attribute (the labels)")
        labels = parse_labels(g.attrs[EXTENSION_KEY], f"{where}.compskill")
        for key in ("obs", "actions", EXTENSION_KEY):
            if key not in g:
                raise ValueError(f"{where}: missing {key!r}")
        obs = reader.member(g, "obs", f"{where}.obs")
        columns = []
        for state in header["state_names"]:
            if state not in obs:
                raise ValueError(f"{where}.obs: missing key {state!r}")
            col = reader.read(obs, state, f"{where}.obs")
            if col.ndim != 2 or col.shape[1] != 1:
                raise ValueError(f"{where}.obs.{state}: expected shape (T, 1), got {col.shape}")
            columns.append(col[:, 0])
        ext = reader.member(g, EXTENSION_KEY, f"{where}.compskill")
        for key in ("times", "transition"):
            if key not in ext:
                raise ValueError(f"{where}.compskill: missing dataset {key!r}")
        extras = {}
        if "extras" in ext:
            ex = reader.member(ext, "extras", f"{where}.compskill.extras")
            extras = {k: reader.read(ex, k, f"{where}.compskill.extras") for k in ex}
        d = len(header["state_names"])
        times = reader.read(ext, "times", f"{where}.compskill")
        arrays = {
            "times": times,
            "states": np.stack(columns, axis=1) if columns else np.zeros((len(times), d)),
            "controls": reader.read(g, "actions", where),
            "transition": reader.read(ext, "transition", f"{where}.compskill"),
        }
        demos.append(demo_from_parts(arrays, labels, extras, where))
    return build_set(header, demos, "data")
