"""The exchange formats by name, for ``compskill data export`` and ``import``.

==========  ======================================  ==========================================
format      written as                              module
==========  ======================================  ==========================================
minari      a Minari dataset folder (HDF5 backend)  :mod:`compskill.data.minari_format`
lerobot     a LeRobotDataset v3.0 folder (parquet)  :mod:`compskill.data.lerobot_format`
robomimic   one robomimic HDF5 file                 :mod:`compskill.data.robomimic_format`
==========  ======================================  ==========================================
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from compskill.data.demos import DemoSet
from compskill.data.exchange import check_task

__all__ = ["FORMATS", "export_demos", "import_demos"]

FORMATS = ("minari", "lerobot", "robomimic")


def _check_format(fmt: Any) -> str:
    if fmt not in FORMATS:
        raise ValueError(f"format: expected one of {list(FORMATS)}, got {fmt!r}")
    return fmt


def _env_of(task_name: str) -> tuple[str, dict[str, Any]]:
    """The Gymnasium id and constructor arguments of a task, ``("", {})`` where the task is
    not installed (the dataset then records no environment)."""
    from compskill.learning.tasks import get_task

    try:
        spec = get_task(task_name)
    except (ValueError, ImportError):
        return "", {}
    return spec.env_id, dict(spec.env_kwargs)


def export_demos(
    demos: DemoSet,
    fmt: str,
    out: str | os.PathLike[str],
    *,
    force: bool = False,
    dataset_id: str | None = None,
) -> Path:
    """Write ``demos`` in format ``fmt`` to ``out``; return the path written.

    For ``minari`` ``out`` is the datasets' root and the dataset goes to ``out / dataset_id``
    (default ``compskill/<task>-demos-v0``); for ``lerobot`` ``out`` is the dataset's root
    folder; for ``robomimic`` the HDF5 file. The task's Gymnasium id is recorded where the
    format has a field for it.

    Raises
    ------
    ValueError
        An unknown format, or the set cannot be written in it (the message names the field).
    FileExistsError
        ``out`` exists and ``force`` is false.
    """
    fmt = _check_format(fmt)
    if not isinstance(demos, DemoSet):
        raise TypeError(f"demos: expected a DemoSet, got {type(demos).__name__}")
    env_id, env_kwargs = _env_of(demos.task)
    if fmt == "minari":
        from compskill.data.minari_format import export_minari

        return export_minari(
            demos, out, dataset_id=dataset_id, env_id=env_id, env_kwargs=env_kwargs, force=force
        )
    if dataset_id is not None:
        raise ValueError(f"dataset_id: only the minari format takes one, got {dataset_id!r}")
    if fmt == "lerobot":
        from compskill.data.lerobot_format import export_lerobot

        return export_lerobot(demos, out, env_id=env_id, force=force)
    from compskill.data.robomimic_format import export_robomimic

    out = Path(out)
    if out.exists() and not force:
        raise FileExistsError(f"{out} exists (use --force to overwrite)")
    return export_robomimic(demos, out, env_id=env_id, env_kwargs=env_kwargs)


def import_demos(path: str | os.PathLike[str], fmt: str, *, task: Any = None) -> DemoSet:
    """Read a dataset in format ``fmt`` back into a :class:`DemoSet`.

    Parameters
    ----------
    path : path-like
        The Minari dataset's folder (``root / dataset_id``), the LeRobot dataset's root, or the
        robomimic file.
    fmt : str
        One of :data:`FORMATS`.
    task : TaskSpec or str, optional
        Check that the set is this task's (:func:`compskill.data.exchange.check_task`: its
        name, its observation, its control rate, and LeRobot's declared ``fps``).

    Raises
    ------
    FileNotFoundError, ValueError
        A missing input; a malformed dataset, or one of another task or rate (the message
        names the field).
    """
    fmt = _check_format(fmt)
    rate = None
    if fmt == "minari":
        from compskill.data.minari_format import import_minari

        demos = import_minari(path)
    elif fmt == "lerobot":
        from compskill.data.lerobot_format import import_lerobot

        demos, rate = import_lerobot(path)
    else:
        from compskill.data.robomimic_format import import_robomimic

        demos = import_robomimic(path)
    if task is not None:
        check_task(demos, task, rate_hz=rate)
    return demos
