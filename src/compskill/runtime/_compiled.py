"""The safety layer's two per-tick calls, compiled.

:class:`~compskill.runtime.safety.SafetyLayer` runs :meth:`~SafetyLayer.filter` and
:meth:`~SafetyLayer.check` at every 1 kHz control tick. In NumPy each is four to six ufunc calls
on a few numbers, 3.2-3.3 us a call on the project's 2-core machine, mostly per-call overhead;
compiled with Numba, 0.5 us (``docs/benchmarks/executor.md``). The arithmetic is NumPy's:
``maximum(a, b)`` is ``a if a >= b or a is NaN else b`` and ``minimum`` the mirror, so the
clipped controls are the same numbers, NaN included (``tests/runtime/test_safety_policy.py``
checks them against ``np.clip``). This module imports Numba; the safety layer imports it
when one is built, and the compiled code is cached on disk beside this file.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["clip_control", "first_out_of_bounds"]

_jit = numba.njit(cache=True, nogil=True)


@_jit
def _maximum(a: float, b: float) -> float:
    return a if (a >= b or a != a) else b


@_jit
def _minimum(a: float, b: float) -> float:
    return a if (a <= b or a != a) else b


@_jit
def clip_control(
    u: np.ndarray,
    prev: np.ndarray,
    step: np.ndarray,
    rate_limited: bool,
    low: np.ndarray,
    high: np.ndarray,
    out: np.ndarray,
) -> bool:
    """``out = min(max(min(max(u, prev - step), prev + step), low), high)`` (the rate clip
    only if ``rate_limited``), then ``prev = out``; True if ``out`` differs from ``u``."""
    changed = False
    for i in range(u.shape[0]):
        v = u[i]
        if rate_limited:
            v = _minimum(_maximum(v, prev[i] - step[i]), prev[i] + step[i])
        v = _minimum(_maximum(v, low[i]), high[i])
        out[i] = v
        prev[i] = v
        if v != u[i]:
            changed = True
    return changed


@_jit
def first_out_of_bounds(x: np.ndarray, idx: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> int:
    """The first ``k`` with ``x[idx[k]]`` below ``lo[k]`` or above ``hi[k]``, or -1."""
    for k in range(idx.shape[0]):
        v = x[idx[k]]
        if v < lo[k] or v > hi[k]:
            return k
    return -1
