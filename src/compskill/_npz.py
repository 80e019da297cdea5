"""Checking an ``.npz`` file's arrays before reading them.

``numpy.load`` allocates each array at the shape its ``.npy`` header declares before it reads a
byte of data, so a 300-byte file whose header declares ``2**34`` values asks for 128 GiB (a
``MemoryError``, or the machine's memory), and a small zip of zeros may inflate to gigabytes.
:func:`check_npz` reads only the headers (the zip directory and each member's first bytes)
and refuses a file whose arrays declare more bytes than the member holds, hold Python
objects, or hold more than :data:`MAX_NPZ_BYTES` in all.
"""

from __future__ import annotations

import math
import os
import zipfile
from pathlib import Path

import numpy as np

__all__ = ["MAX_NPZ_BYTES", "check_npz"]

#: The most bytes the arrays of one ``.npz`` file compskill reads may hold (a fitted policy
#: holds well under 1 MiB, a practice trial a few MiB).
MAX_NPZ_BYTES = 256 * 2**20


def _header(fh, where: str) -> tuple[tuple[int, ...], np.dtype]:
    try:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            raise ValueError(f"format version {version} is not read")
    except ValueError as exc:
        raise ValueError(f"{where}: not an array in NumPy's format ({exc})") from None
    return shape, dtype


def check_npz(path: str | os.PathLike[str], max_bytes: int | None = None) -> None:
    """Check that ``path`` is an ``.npz`` file whose arrays can be read within bounds.

    Parameters
    ----------
    path : path-like
        The file.
    max_bytes : int, optional
        The most bytes its arrays may hold in all (default :data:`MAX_NPZ_BYTES`).

    Raises
    ------
    ValueError
        Naming the file and the array: not a zip of ``.npy`` arrays, an array of Python
        objects, an array whose header declares more (or fewer) bytes than the file holds for
        it, or arrays over ``max_bytes`` in all.
    """
    path = Path(path)
    limit = MAX_NPZ_BYTES if max_bytes is None else int(max_bytes)
    total = 0
    try:
        with zipfile.ZipFile(path) as zf:
            for info in zf.infolist():
                name = info.filename.removesuffix(".npy")
                where = f"{path}: array {name!r}"
                with zf.open(info) as fh:
                    shape, dtype = _header(fh, where)
                    held = info.file_size - fh.tell()
                if dtype.hasobject:
                    raise ValueError(f"{where}: holds Python objects (dtype {dtype}), not read")
                declared = math.prod(shape) * dtype.itemsize
                if declared != held:
                    raise ValueError(
                        f"{where}: its header declares {declared:,} bytes (shape {shape}, "
                        f"{dtype}) but the file holds {held:,} (damaged or not written by numpy)"
                    )
                total += declared
                if total > limit:
                    raise ValueError(
                        f"{where}: the file's arrays hold more than {limit:,} bytes, the most "
                        "compskill reads from one .npz (MAX_NPZ_BYTES)"
                    )
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise
        raise ValueError(f"{path}: not an .npz file ({exc})") from None
