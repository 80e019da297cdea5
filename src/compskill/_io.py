"""Atomic file writes (write to a temporary file beside the target, then rename) and reads of
text, JSON and JSON Lines that name the file (and the line) they fail on.

An interrupted run (``kill -9`` included) therefore leaves either the old file or the new one,
never a half-written file.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

__all__ = [
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "is_temporary",
    "json_lines",
    "read_json",
    "read_jsonl",
    "read_text",
    "remove_stale_temporaries",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    The temporary file keeps the target's suffix (so libraries that choose a format by the file
    name, such as h5py or matplotlib, see the right one). On an exception the temporary file is
    removed and ``path`` is untouched.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.name}.",
        suffix=target.suffix if suffix is None else suffix,
        dir=target.parent,
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        # mkstemp creates the file readable by its owner only; give it the usual permissions
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


#: The name of an :func:`atomic_path` temporary: ``.<target>.<8 random chars><target suffix>``.
_TEMPORARY = re.compile(r"^\.(?P<target>.+)\.(?P<random>[a-z0-9_]{8})(?P<suffix>.*)$")


def is_temporary(name: str) -> bool:
    """Whether ``name`` is the name of an :func:`atomic_path` temporary file."""
    m = _TEMPORARY.match(name)
    return m is not None and m["suffix"] == Path(m["target"]).suffix


def remove_stale_temporaries(folder: str | os.PathLike[str]) -> list[Path]:
    """Remove the :func:`atomic_path` temporaries under ``folder`` (recursively) and return
    them: a process killed while writing (``kill -9`` skips the clean-up) leaves its
    temporary beside the target, which itself is intact (the old file or none). Call it only
    when nothing else writes in ``folder`` (e.g. before resuming an interrupted run)."""
    removed = []
    for path in sorted(Path(folder).rglob(".*")):
        if path.is_file() and is_temporary(path.name):
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
                removed.append(path)
    return removed


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Write ``obj`` as indented JSON to ``path`` atomically."""
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True) + "\n")


def read_json(path: str | os.PathLike[str], keys: tuple[str, ...] = ()) -> Any:
    """The JSON document in ``path``; with ``keys``, a JSON object holding at least those.

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        If the file is not UTF-8 JSON (the message names the file and the position), or is not
        an object holding ``keys``.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 (byte {exc.start})") from None
    except ValueError as exc:  # not JSON, or an integer too long for Python to read
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise ValueError(f"{path}: JSON nested too deeply") from None
    if keys:
        if not isinstance(data, dict):
            raise ValueError(f"{path}: expected a JSON object, got {type(data).__name__}")
        missing = [k for k in keys if k not in data]
        if missing:
            raise ValueError(f"{path}: missing {', '.join(missing)}")
    return data


def read_text(path: str | os.PathLike[str]) -> str:
    """The UTF-8 text of the file ``path``.

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        If the file is not UTF-8 (the message names the file, the line and the byte).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ValueError(f"{path}: line {line}: not UTF-8 (byte {exc.start})") from None


def json_lines(text: str, source: str) -> list[tuple[int, Any]]:
    """The JSON value of each non-blank line of ``text`` (JSON Lines), with its line number.

    Lines end at ``"\\n"`` only (a line's JSON may hold other line separators, such as
    U+2028, inside its strings); numbers count from 1 and include the blank lines.

    Parameters
    ----------
    text : str
        The document.
    source : str
        What ``text`` is (a file name), used in error messages.

    Raises
    ------
    TypeError
        If ``text`` is not a string.
    ValueError
        If a line is not JSON or is nested past the JSON reader (the message names ``source``
        and the line).
    """
    if not isinstance(text, str):
        raise TypeError(f"{source}: expected text, got {type(text).__name__}")
    rows = []
    for number, line in enumerate(text.split("\n"), start=1):
        if not line.strip():
            continue
        try:
            rows.append((number, json.loads(line)))
        except ValueError as exc:  # not JSON, or an integer too long for Python to read
            raise ValueError(f"{source}: line {number}: not valid JSON ({exc})") from None
        except RecursionError:
            raise ValueError(
                f"{source}: line {number}: not valid JSON (nested too deeply)"
            ) from None
    return rows


def read_jsonl(
    path: str | os.PathLike[str],
    keys: tuple[str, ...] | None = None,
    types: Mapping[str, tuple[type, ...]] | None = None,
) -> list[Any]:
    """The JSON value of each non-blank line of the JSON Lines file ``path``.

    With ``keys`` (a tuple, possibly empty), each line must be a JSON object holding at least
    those keys; with ``types`` (implies ``keys=()``), each object must also hold every field
    named there with a value of one of its types (``bool`` is not an ``int`` here), checked
    once every line is known to be an object.

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        If the file is not UTF-8, a line is not JSON (or is nested past the JSON reader), or,
        with ``keys`` or ``types``, a line is not an object holding them; the message names the
        file, the line and the field.
    """
    if keys is not None and (
        not isinstance(keys, tuple) or not all(isinstance(k, str) for k in keys)
    ):
        raise TypeError(f"keys: expected a tuple of names, got {keys!r}")
    if types is not None and keys is None:
        keys = ()
    path = Path(path)
    rows = json_lines(read_text(path), str(path))
    if keys is not None:
        for number, row in rows:
            if not isinstance(row, dict):
                raise ValueError(
                    f"{path}: line {number}: expected a JSON object, got {type(row).__name__}"
                )
            missing = [k for k in keys if k not in row]
            if missing:
                raise ValueError(f"{path}: line {number}: missing {', '.join(missing)}")
    for number, row in rows:
        for field, allowed in (types or {}).items():
            value = row.get(field)
            if not isinstance(value, allowed) or (bool not in allowed and isinstance(value, bool)):
                want = " or ".join(t.__name__ for t in allowed)
                got = "missing" if field not in row else f"got {type(value).__name__}"
                raise ValueError(f"{path}: line {number}: field {field!r}: expected {want}, {got}")
    return [row for _, row in rows]
