"""CSV in, CSV out: the file side of ``compskill filter``.

Input: a header row, then one row per sample. One column is named ``t`` (the arrival time in
seconds); every other column is a channel (e.g. a joint of the capture device). Every cell must
hold a finite number. Output: a column ``t`` (the output times), the same channel columns
(estimated positions) in the same order, then one column ``<name>_d1`` per channel (estimated
first derivatives). The output is written atomically: on any error nothing is written.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from compskill._io import atomic_path
from compskill._validation import check_int
from compskill.filtering.samples import FilterOutput, filter_samples

__all__ = ["MAX_CSV_VALUES", "filter_csv", "read_samples_csv", "write_estimates_csv"]

#: ``compskill filter`` refuses, unless asked (``--large``; :func:`filter_csv`'s
#: ``max_values``), to write more numbers than this. Formatting numbers as text is the slow
#: part of filtering a capture: 2.3-3 us a number on the development machine (shortest
#: round-trip form, whether by Python or NumPy), so 1 M numbers, a CSV of about 20 MB, take
#: about 3 s there; e.g. one minute of 8 channels at 1 kHz, or five minutes of one channel.
MAX_CSV_VALUES = 1_000_000
_ROWS_PER_BLOCK = 65_536


def read_samples_csv(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Read a capture file.

    Parameters
    ----------
    path : path-like
        The CSV file (UTF-8, a byte-order mark is accepted).

    Returns
    -------
    t : numpy.ndarray of shape (n_samples,)
        The ``t`` column.
    Y : numpy.ndarray of shape (n_samples, n_channels)
        The other columns, in file order.
    names : list of str
        The channel names.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        Naming the file, line and column: not UTF-8 text, no header, no ``t`` column, no
        channel column, duplicate or empty column names, a row with the wrong number of cells,
        an empty or non-numeric or non-finite cell, or time stamps that do not increase.
    """
    where = str(path)
    data = Path(path).read_bytes()
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:  # its offsets count from after a byte-order mark
        at = exc.start + len(data) - len(exc.object)
        raise ValueError(
            f"{where}: not UTF-8 text: byte 0x{data[at]:02x} at offset {at} "
            "(save the file as UTF-8)"
        ) from None
    fast = _read_fast(text, where)
    if fast is not None:
        return fast
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        rows = list(reader)
    except csv.Error as exc:  # a cell over the csv module's size limit
        raise ValueError(f"{where}, line {reader.line_num}: not readable as CSV ({exc})") from None
    if not rows:
        raise ValueError(f"{where}: empty file, expected a header row with a column 't'")
    header = _header(rows[0], where)
    values: list[list[float]] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue  # blank line
        if len(row) != len(header):
            raise ValueError(f"{where}, line {line}: expected {len(header)} cells, got {len(row)}")
        values.append([_cell(c, where, line, name) for c, name in zip(row, header, strict=True)])
    if not values:
        raise ValueError(f"{where}: no samples after the header")
    lines = [i for i, row in enumerate(rows) if row and any(c.strip() for c in row)][1:]
    data = np.array(values)
    j_t = header.index("t")
    t = data[:, j_t]
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise ValueError(
            f"{where}, line {lines[i] + 1}, column 't': time stamps must increase, got "
            f"{t[i]:g} after {t[i - 1]:g} on line {lines[i - 1] + 1}"
        )
    names = [h for h in header if h != "t"]
    Y = np.delete(data, j_t, axis=1)
    return t, Y, names


def _header(row: list[str], where: str) -> list[str]:
    """The column names of the header row, checked."""
    header = [h.strip() for h in row]
    if "t" not in header:
        raise ValueError(f"{where}, line 1: no column 't' (the arrival times), got {header}")
    seen: set[str] = set()  # (header.index per column took minutes for 10^5 columns)
    for j, name in enumerate(header):
        if not name:
            raise ValueError(f"{where}, line 1: column {j + 1} has an empty name")
        if name in seen:
            raise ValueError(f"{where}, line 1: column name {name!r} appears twice")
        seen.add(name)
    if len(header) < 2:
        raise ValueError(f"{where}, line 1: expected at least one channel column besides 't'")
    return header


def _read_fast(text: str, where: str) -> tuple[np.ndarray, np.ndarray, list[str]] | None:
    """The common case, parsed by NumPy's C reader: no quotes, every row complete and finite,
    time stamps increasing. ``None`` for anything else, which the line-by-line reader then
    reads and names (it takes 5-10 s for a 10 MB file on the development machine, this about
    one). Both parse each cell as the correctly rounded double, so they agree where both read.
    """
    if '"' in text or not text.strip():
        return None
    first, _, body = text.partition("\n")
    first = first.removesuffix("\r")
    if "\r" in first or not body.strip():
        return None
    try:
        header = _header(next(csv.reader([first]), []), where)
    except csv.Error:
        return None
    try:
        data = np.loadtxt(
            io.StringIO(body, newline=None), delimiter=",", comments=None, ndmin=2, dtype=float
        )
    except ValueError:
        return None
    n_lines = sum(1 for ln in io.StringIO(body, newline=None) if ln.strip(" \t\n"))
    if data.shape != (n_lines, len(header)) or not np.isfinite(data).all():
        return None
    j_t = header.index("t")
    if np.any(np.diff(data[:, j_t]) <= 0):
        return None
    return data[:, j_t].copy(), np.delete(data, j_t, axis=1), [h for h in header if h != "t"]


def _cell(text: str, where: str, line: int, column: str) -> float:
    s = text.strip()
    if not s:
        raise ValueError(f"{where}, line {line}, column {column!r}: empty cell (missing value)")
    try:
        v = float(s)
    except ValueError:
        raise ValueError(
            f"{where}, line {line}, column {column!r}: expected a number, got {s!r}"
        ) from None
    if not math.isfinite(v):
        raise ValueError(
            f"{where}, line {line}, column {column!r}: expected a finite number, got {s!r}"
        )
    return v


def write_estimates_csv(path: str | os.PathLike[str], out: FilterOutput, names: list[str]) -> None:
    """Write ``t``, the positions and the ``<name>_d1`` derivatives, atomically.

    Parameters
    ----------
    path : path-like
        The output file.
    out : FilterOutput
        Estimates with ``out.x`` of shape (n_out, len(names), r + 1), ``r >= 1``.
    names : list of str
        Channel names.

    Raises
    ------
    ValueError
        If a derivative column name collides with a channel name, or the shapes do not match.
    """
    if out.x.shape[1] != len(names):
        raise ValueError(f"names: expected {out.x.shape[1]} names, got {len(names)}")
    if out.x.shape[2] < 2:
        raise ValueError("order: must be >= 1 to write the derivative columns, got 0")
    header = ["t", *names, *(f"{n}_d1" for n in names)]
    clash = sorted(h for h, n in Counter(header).items() if n > 1)
    if clash:
        raise ValueError(f"names: output column names would repeat: {clash}")
    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        # In blocks of rows, so that the text of a long output is never all in memory; the csv
        # module writes a float as repr() does (shortest round trip).
        for k in range(0, out.t.size, _ROWS_PER_BLOCK):
            block = slice(k, k + _ROWS_PER_BLOCK)
            table = np.column_stack([out.t[block], out.x[block, :, 0], out.x[block, :, 1]])
            writer.writerows(table.tolist())


def filter_csv(
    in_path: str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    *,
    rate_in: float,
    delay: float,
    rate_out: float,
    max_values: int | None = None,
    **options: Any,
) -> FilterOutput:
    """Filter a capture file: :func:`read_samples_csv`, :func:`filter_samples`,
    :func:`write_estimates_csv`. The Python side of ``compskill filter``.

    Parameters
    ----------
    in_path, out_path : path-like
        Input and output CSV files (see the module docstring for their columns).
    rate_in, delay, rate_out : float
        As in :func:`~compskill.filtering.filter_samples`.
    max_values : int, optional
        Refuse (before filtering) an output of more numbers than this (``compskill filter``
        passes :data:`MAX_CSV_VALUES` unless ``--large``). Default: no bound.
    **options
        Further keyword arguments of :func:`~compskill.filtering.filter_samples` (``order``,
        ``meas_std``, ``q``, ``q_min``, ``q_max``, ``adaptive``, ``window``, ``gain``,
        ``smooth``).

    Returns
    -------
    FilterOutput
        What was written.

    Raises
    ------
    OSError
        If a file cannot be read or written.
    ValueError
        For a malformed input (naming the line and column), unusable rates or delay, or an
        output of more than ``max_values`` numbers; then ``out_path`` is left untouched.
    """
    if max_values is not None:
        max_values = check_int(max_values, "max_values", low=1)
    t, Y, names = read_samples_csv(in_path)
    rate_ok = isinstance(rate_out, int | float) and rate_out > 0 and math.isfinite(rate_out)
    if max_values is not None and rate_ok:  # (a bad rate_out: filter_samples names it)
        n_rows = math.floor((t[-1] - t[0]) * rate_out) + 1
        n_values = n_rows * (1 + 2 * Y.shape[1])
        if n_values > max_values:
            raise ValueError(
                f"rate_out: {rate_out:g} Hz over the capture's {t[-1] - t[0]:g} s gives "
                f"{n_rows:,} output rows of {1 + 2 * Y.shape[1]} columns, {n_values:,} numbers; "
                f"at most {max_values:,} are written unless asked (compskill filter --large, "
                "about 3 s a million numbers on a slow machine), or lower --rate-out"
            )
    out = filter_samples(t, Y, rate_in=rate_in, delay=delay, rate_out=rate_out, **options)
    write_estimates_csv(Path(out_path), out, names)
    return out
