"""Input validation shared by every public function of compskill.

Each helper takes the name of the variable it checks, so that an error names the bad field,
what was expected and what was got, for example::

    ValueError: X: expected a 2-D array of shape (n_samples, 12), got shape (5, 3)

No helper uses ``assert``: checks stay active under ``python -O``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Integral, Real
from typing import Any

import numpy as np

__all__ = [
    "as_float_array",
    "as_generator",
    "check_choice",
    "check_finite",
    "check_int",
    "check_real",
]


def as_float_array(
    value: Any,
    name: str,
    *,
    ndim: int | Sequence[int] | None = None,
    shape: Sequence[int | None] | None = None,
    finite: bool = True,
    copy: bool = False,
) -> np.ndarray:
    """Convert ``value`` to a float64 array and check its dimensions, shape and values.

    Parameters
    ----------
    value : array-like
        The input.
    name : str
        The argument's name, used in error messages.
    ndim : int or sequence of int, optional
        Allowed numbers of dimensions.
    shape : sequence of (int or None), optional
        Expected shape; ``None`` entries match any length.
    finite : bool, default True
        Reject NaN and infinite entries.
    copy : bool, default False
        Always return a fresh array.

    Returns
    -------
    numpy.ndarray of dtype float64

    Raises
    ------
    TypeError
        If ``value`` cannot be converted to a float array, or holds complex numbers (even with
        a zero imaginary part: ``"x: expected real numbers, got complex"``).
    ValueError
        If the dimensions, the shape or the values are not as expected.
    """
    if _is_complex(value):  # numpy would drop the imaginary part with only a warning
        raise TypeError(f"{name}: expected real numbers, got complex")
    try:
        arr = (
            np.array(value, dtype=np.float64, copy=True)
            if copy
            else np.asarray(value, dtype=np.float64)
        )
    except (TypeError, ValueError) as exc:
        if _holds_complex(value):
            raise TypeError(f"{name}: expected real numbers, got complex") from None
        raise TypeError(
            f"{name}: expected an array of numbers, got {type(value).__name__}"
        ) from exc
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if arr.ndim not in allowed:
            want = " or ".join(f"{d}-D" for d in allowed)
            raise ValueError(f"{name}: expected a {want} array, got shape {arr.shape}")
    if shape is not None:
        shape = tuple(shape)
        ok = arr.ndim == len(shape) and all(
            s is None or s == a for s, a in zip(shape, arr.shape, strict=True)
        )
        if not ok:
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{name}: expected shape {want}, got shape {arr.shape}")
    if finite:
        check_finite(arr, name)
    return arr


def _is_complex(value: Any) -> bool:
    """Whether ``value`` is a complex number or has a complex dtype (an array, a numpy
    scalar, an HDF5 dataset)."""
    if isinstance(value, complex):
        return True
    dtype = getattr(value, "dtype", None)
    try:
        return dtype is not None and np.issubdtype(np.dtype(dtype), np.complexfloating)
    except TypeError:  # a dtype attribute that is not a numpy dtype
        return False


def _holds_complex(value: Any) -> bool:
    """Whether ``value``, which did not convert to float, holds complex numbers (a list of
    them, an object array): what the error then says."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return False
    if np.iscomplexobj(arr):
        return True
    return arr.dtype == object and any(isinstance(v, complex) for v in arr.ravel().tolist())


def check_finite(arr: np.ndarray, name: str) -> None:
    """Raise ``ValueError`` naming ``name`` if ``arr`` holds NaN or infinite entries."""
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(np.atleast_1d(arr)))
        where = tuple(int(i) for i in bad[0])
        n_bad = len(bad)
        raise ValueError(
            f"{name}: expected finite values, got {n_bad} NaN or infinite "
            f"entr{'y' if n_bad == 1 else 'ies'} (first at index {where})"
        )


def check_real(
    value: Any,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Check a real scalar lies in ``[low, high]`` (ends open when asked); return it as float.

    Raises
    ------
    TypeError
        If ``value`` is not a real number (booleans are rejected).
    ValueError
        If it is NaN or outside the range.
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{name}: expected a real number, got {value!r}")
    v = float(value)
    if math.isnan(v):
        raise ValueError(f"{name}: expected a real number, got nan")
    too_low = low is not None and (v <= low if low_open else v < low)
    too_high = high is not None and (v >= high if high_open else v > high)
    if too_low or too_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "(" if (low_open or low is None) else "["
        rb = ")" if (high_open or high is None) else "]"
        raise ValueError(f"{name}: must be in {lb}{lo}, {hi}{rb}, got {value!r}")
    return v


def check_int(value: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """Check an integer lies in ``[low, high]``; return it as ``int``.

    Raises
    ------
    TypeError
        If ``value`` is not an integer (booleans are rejected).
    ValueError
        If it is outside the range.
    """
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise TypeError(f"{name}: expected an integer, got {value!r}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        lo = "-inf" if low is None else str(low)
        hi = "inf" if high is None else str(high)
        raise ValueError(f"{name}: must be in [{lo}, {hi}], got {v}")
    return v


def check_choice(value: Any, name: str, choices: Sequence[Any]) -> Any:
    """Check ``value`` is one of ``choices``; return it.

    Raises
    ------
    ValueError
        If it is not.
    """
    if value not in choices:
        raise ValueError(f"{name}: must be one of {list(choices)!r}, got {value!r}")
    return value


def as_generator(rng: np.random.Generator | int | None, name: str = "rng") -> np.random.Generator:
    """Return a ``numpy.random.Generator`` from a generator, a seed or ``None``.

    A generator is returned as is (so that callers share its stream); an integer seeds a new
    PCG64 generator; ``None`` draws fresh entropy.

    Raises
    ------
    TypeError
        If ``rng`` is none of these.
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (isinstance(rng, Integral) and not isinstance(rng, bool)):
        if rng is not None and int(rng) < 0:
            raise ValueError(f"{name}: a seed must be >= 0, got {rng}")
        return np.random.default_rng(rng)
    if isinstance(rng, np.random.SeedSequence):
        return np.random.default_rng(rng)
    raise TypeError(f"{name}: expected a numpy.random.Generator, an int seed or None, got {rng!r}")
