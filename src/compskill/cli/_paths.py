"""Output paths of the commands: what stands in the way of writing one."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["blocked_by_file", "missing_folders", "output_problem", "unwritable_folder"]


def _nearest(path: Path) -> Path | None:
    """The nearest existing path above ``path`` (None where none exists, as for a relative
    path whose working folder was removed)."""
    return next((parent for parent in Path(path).parents if parent.exists()), None)


def blocked_by_file(path: Path) -> Path | None:
    """The nearest existing folder of ``path`` when it is a file (so ``path`` cannot be
    written), else None."""
    parent = _nearest(path)
    return parent if parent is not None and not parent.is_dir() else None


def unwritable_folder(path: Path) -> Path | None:
    """The nearest existing folder of ``path`` when this process may not create files in it
    (no write or search permission, a read-only file system), else None.

    A check before the work, not a promise: the folder may still refuse the write (a full
    disk, a change of permissions meanwhile), and a privileged process passes it for most
    folders.
    """
    parent = _nearest(path)
    if parent is None or not parent.is_dir():
        return None
    return None if os.access(parent, os.W_OK | os.X_OK) else parent


def output_problem(path: Path) -> str | None:
    """Why ``path`` cannot be written, checked before the work that makes it: an existing
    folder of it is a file (:func:`blocked_by_file`) or one this user may not write in
    (:func:`unwritable_folder`); None when nothing is seen in the way."""
    blocked = blocked_by_file(path)
    if blocked is not None:
        return f"cannot write {path}: {blocked} is a file, not a folder"
    locked = unwritable_folder(path)
    if locked is not None:
        return f"cannot write {path}: {locked} is not a folder this user may write in"
    return None


def missing_folders(path: Path) -> list[Path]:
    """The folders above ``path`` that do not exist yet, the deepest first: those that writing
    ``path`` creates, to remove again when the write fails."""
    missing = []
    for parent in Path(path).parents:
        if parent.exists():
            break
        missing.append(parent)
    return missing
