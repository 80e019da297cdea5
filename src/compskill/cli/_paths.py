"""Output paths of the commands: what stands in the way of writing one."""

from __future__ import annotations

from pathlib import Path

__all__ = ["blocked_by_file"]


def blocked_by_file(path: Path) -> Path | None:
    """The nearest existing folder of ``path`` when it is a file (so ``path`` cannot be
    written), else None."""
    for parent in Path(path).parents:
        if parent.exists():
            return None if parent.is_dir() else parent
    return None
