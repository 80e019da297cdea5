"""Helpers shared by the benchmark scripts: timing medians, a text table, JSON records.

Each script builds a list of records (one dict per measured case), prints them with
:func:`print_table` and, given ``--json OUT``, writes them with :func:`write_json` together with
the machine and library versions, so that a number can always be traced to where it came from.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from compskill._io import atomic_write_json

__all__ = ["environment", "make_parser", "median_us", "print_table", "write_json"]


def make_parser(description: str) -> argparse.ArgumentParser:
    """An argument parser with the flags every benchmark takes: ``--json OUT`` and ``--quick``."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--json", metavar="OUT", help="write the records to this JSON file")
    parser.add_argument("--quick", action="store_true", help="a fast smoke run (small sizes)")
    return parser


def median_us(fn: Callable[[], Any], *, number: int = 200, repeats: int = 31) -> float:
    """Median over ``repeats`` batches of the mean time of one call of ``fn``, in microseconds.

    Each batch times ``number`` back-to-back calls with :func:`time.perf_counter`, so the timer's
    own cost (tens of nanoseconds) is spread over the batch; one warm-up batch runs first.
    """
    for _ in range(number):
        fn()
    times = np.empty(repeats)
    for r in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times[r] = (time.perf_counter() - t0) / number
    return float(np.median(times) * 1e6)


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        v = float(value)
        if v != v:
            return "nan"
        if v == 0 or 1e-3 <= abs(v) < 1e5:
            return f"{v:.4g}"
        return f"{v:.3e}"
    return str(value)


def print_table(records: Sequence[dict[str, Any]], columns: Sequence[str], title: str = "") -> str:
    """Print ``records`` as an aligned Markdown table of ``columns``; return the text."""
    rows = [[_fmt(r.get(c)) for c in columns] for r in records]
    widths = [max(len(c), *(len(row[i]) for row in rows)) for i, c in enumerate(columns)]
    lines = []
    if title:
        lines.append(title)
    lines.append("| " + " | ".join(c.ljust(w) for c, w in zip(columns, widths, strict=True)) + " |")
    lines.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for row in rows:
        lines.append("| " + " | ".join(v.rjust(w) for v, w in zip(row, widths, strict=True)) + " |")
    text = "\n".join(lines)
    print(text, flush=True)
    return text


def environment() -> dict[str, Any]:
    """Machine and library versions, recorded with every result."""
    import scipy
    import sklearn

    return {
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "sklearn": sklearn.__version__,
        "machine": platform.machine(),
        "processor": platform.processor() or platform.platform(),
        "cpu_count": os.cpu_count(),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def write_json(path: str, records: Sequence[dict[str, Any]], **meta: Any) -> None:
    """Write ``{"records": records, "environment": ..., **meta}`` to ``path`` atomically."""
    atomic_write_json(path, {"records": list(records), "environment": environment(), **meta})
