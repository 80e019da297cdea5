"""Filtering a recorded capture: slow, delayed samples in, a dense delay-compensated estimate out.

This is the library side of ``compskill filter``: :func:`filter_samples` takes the arrival
times and values of the samples, runs a :class:`~compskill.filtering.DualRateKalmanFilter` at
the output rate and returns, for every output time, the estimate of the motion at that time
from the samples arrived by then (or, with ``smooth=True``, from all samples).

Timing conventions
------------------
* The algorithm period of the filter is the output period ``T = 1 / rate_out``; the output
  rows are at ``t[0] + k T``, from the first sample's arrival until the last one has arrived.
* A sample arriving at ``t`` measures the motion at ``t - delay``. It is fused at the first
  output step at or after its arrival (so an output row only ever uses samples that had
  arrived by its time), with ``L = floor(delay / T)`` whole steps of delay (Eq. (13)) and the
  remainder, plus the time between the arrival and that step, as the measurement's ``offset``
  (:meth:`~compskill.filtering.DualRateKalmanFilter.step`): the output matrix becomes
  ``H F(-offset)``. Any delay ``>= 0`` is therefore representable exactly, and arrival times
  need not be regular (jitter, dropped frames) nor lie on the output grid.
* ``rate_out`` must be at least ``rate_in``, and two samples may not arrive within the same
  output period (fuse at most one sample per step).
* ``rate_in`` is the nominal sampling rate; it sets the nominal measurement interval
  ``N = rate_out / rate_in`` (which scales the default process noise) and is checked against
  the median interval of the arrival times (to within 20 %), which catches a rate given in the
  wrong unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from compskill._validation import as_float_array, check_int, check_real
from compskill.filtering.kalman import DualRateKalmanFilter
from compskill.filtering.smoother import rts_smooth
from compskill.filtering.taylor import TaylorModel

__all__ = ["MAX_ORDER", "MAX_ROWS", "MAX_VALUES", "FilterOutput", "filter_samples"]

_STEP_TOL = 1e-9
#: The highest Taylor order the filter takes. The paper's model uses low orders; higher ones
#: fit the noise: on a 0.7 Hz sine sampled at 30 Hz, the mean error is 0.09-0.11 for r = 1-6,
#: 0.6 at r = 8, 14 at r = 10, 85 at r = 11, and at r = 12, 14 and 15 half the estimates are NaN.
MAX_ORDER = 8
#: At most this many output rows (``rate_out`` times the capture's length).
MAX_ROWS = 10_000_000
#: At most this many numbers held for the estimates: ``rows x channels x (r + 1)``, and with
#: ``smooth`` the forward pass's states and covariances too, ``rows x channels x (r + 1)(2r + 5)``
#: (512 MiB of float64).
MAX_VALUES = 64 * 2**20
_RATE_TOL = 0.2
#: Captures of fewer output steps run all through the reference filter: importing Numba and
#: loading the compiled pass take 2-3 s on the development machine, as long as the reference
#: takes for 10,000-50,000 steps (50-265 us a step, 1-8 channels).
COMPILED_FROM_STEPS = 10_000


@dataclass(frozen=True)
class FilterOutput:
    """The result of :func:`filter_samples`.

    Attributes
    ----------
    t : numpy.ndarray of shape (n_out,)
        Output times (seconds).
    x : numpy.ndarray of shape (n_out, n_channels, r + 1)
        Estimated state at each output time: position and its first ``r`` derivatives.
    q : numpy.ndarray of shape (n_channels,)
        The input intensity of each channel at the end of the run.
    """

    t: np.ndarray
    x: np.ndarray
    q: np.ndarray


def arrival_steps(t: np.ndarray, rate_in: float, rate_out: float) -> np.ndarray:
    """The output step at which each sample is fused: the first at or after its arrival.

    Parameters
    ----------
    t : numpy.ndarray of shape (n_samples,)
        Arrival times, strictly increasing.

    Returns
    -------
    numpy.ndarray of int64, shape (n_samples,)
        ``ceil((t - t[0]) * rate_out)`` (to within 1e-9 of a step).

    Raises
    ------
    ValueError
        If the median arrival interval does not match ``rate_in`` or two samples fall into the
        same output step.
    """
    if t.size >= 2:
        median = float(np.median(np.diff(t)))
        if abs(median * rate_in - 1.0) > _RATE_TOL:
            raise ValueError(
                f"rate_in: the samples arrive every {median:g} s (median), i.e. at "
                f"{1 / median:g} Hz, not at rate_in = {rate_in:g} Hz"
            )
    steps = np.ceil((t - t[0]) * rate_out - _STEP_TOL).astype(np.int64)
    same = np.flatnonzero(np.diff(steps) == 0)
    if same.size:
        i = int(same[0])
        raise ValueError(
            f"t: samples {i} and {i + 1} (t = {t[i]:g} and {t[i + 1]:g} s) fall into the same "
            f"output period of {1 / rate_out:g} s; raise rate_out"
        )
    return steps


def filter_samples(
    t: object,
    Y: object,
    *,
    rate_in: float,
    delay: float,
    rate_out: float,
    order: int = 3,
    meas_std: float | np.ndarray = 1e-3,
    q: float | np.ndarray | None = None,
    q_min: float | None = None,
    q_max: float | None = None,
    adaptive: bool = True,
    window: int = 16,
    gain: float = 0.1,
    smooth: bool = False,
) -> FilterOutput:
    """Estimate a motion and its derivatives at ``rate_out`` from slow, delayed samples.

    Parameters
    ----------
    t : array-like of shape (n_samples,)
        Arrival time of each sample (seconds), strictly increasing.
    Y : array-like of shape (n_samples, n_channels) or (n_samples,)
        The samples; sample ``i`` measures the motion at ``t[i] - delay``.
    rate_in : float
        Nominal sampling rate of the samples (Hz), ``> 0``.
    delay : float
        Measurement delay (seconds), ``>= 0``.
    rate_out : float
        Output (and algorithm) rate (Hz), ``>= rate_in``.
    order : int, default 3
        Order ``r`` of the Taylor model, Eq. (12), in [0, :data:`MAX_ORDER`].
    meas_std : float or array-like of shape (n_channels,), default 1e-3
        Standard deviation of the measurement noise ``v`` of Eq. (13), in the channel's units.
    q, q_min, q_max, adaptive, window, gain
        Process-noise settings of :class:`~compskill.filtering.DualRateKalmanFilter`.
    smooth : bool, default False
        Return the RTS-smoothed estimates (each from all samples, before and after it) instead
        of the causal ones. For recorded demonstrations only.

    Returns
    -------
    FilterOutput
        Output times and state estimates; the causal estimate at ``t_out[k]`` uses only the
        samples arrived by ``t_out[k]``.

    Raises
    ------
    TypeError, ValueError
        If an array has the wrong shape or non-finite values, the times do not increase, or a
        rate or the delay is out of range, or two samples arrive within one output period.
    """
    t = as_float_array(t, "t", ndim=1)
    if t.size == 0:
        raise ValueError("t: expected at least one sample, got none")
    Y = as_float_array(Y, "Y", ndim=(1, 2))
    if Y.ndim == 1:
        Y = Y[:, None]
    if Y.shape[0] != t.size:
        raise ValueError(f"Y: expected {t.size} rows (one per time stamp), got shape {Y.shape}")
    if Y.shape[1] == 0:
        raise ValueError(f"Y: expected at least one channel, got shape {Y.shape}")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise ValueError(
            f"t: time stamps must increase, got t[{i}] = {t[i]:g} after t[{i - 1}] = {t[i - 1]:g}"
        )
    rate_in = _positive(rate_in, "rate_in")
    rate_out = _positive(rate_out, "rate_out")
    if rate_out < rate_in:
        raise ValueError(f"rate_out: must be >= rate_in = {rate_in:g} Hz, got {rate_out:g}")
    delay = check_real(delay, "delay", low=0.0)
    if not math.isfinite(delay):
        raise ValueError(f"delay: expected a finite number, got {delay!r}")
    order = check_int(order, "order", low=0)
    if order > MAX_ORDER:
        raise ValueError(
            f"order: expected an integer in [0, {MAX_ORDER}] (higher orders fit the noise and "
            f"diverge), got {order!r}"
        )
    n_rows = (t[-1] - t[0]) * rate_out + 1
    if n_rows > MAX_ROWS:
        raise ValueError(
            f"rate_out: {rate_out:g} Hz over the capture's {t[-1] - t[0]:g} s gives "
            f"{n_rows:,.0f} output rows, at most {MAX_ROWS:,} are allowed (lower --rate-out)"
        )
    n_states = order + 1
    held = n_rows * Y.shape[1] * n_states * ((2 * n_states + 3) if smooth else 1)
    if held > MAX_VALUES:
        raise ValueError(
            f"rate_out: {n_rows:,.0f} output rows of {Y.shape[1]:,} channels at order {order}"
            f"{' smoothed' if smooth else ''} hold {held:,.0f} numbers, at most {MAX_VALUES:,} "
            "are allowed (lower --rate-out or the order, or split the capture)"
        )
    L = math.floor(delay * rate_out + _STEP_TOL)
    steps = arrival_steps(t, rate_in, rate_out)
    # How long before the lagged time t_out[step] - L T each sample was measured (>= 0).
    offsets = np.maximum(steps / rate_out - (t - t[0]) + (delay - L / rate_out), 0.0)
    n_channels = Y.shape[1]
    std = as_float_array(meas_std, "meas_std", ndim=(0, 1))
    if np.any(std <= 0):
        raise ValueError(f"meas_std: expected values > 0, got min {float(std.min())!r}")
    model = TaylorModel(order, 1.0 / rate_out, L, max(1, round(rate_out / rate_in)))
    kf = DualRateKalmanFilter(
        model,
        std**2,
        n_channels=n_channels,
        q=q,
        q_min=q_min,
        q_max=q_max,
        adaptive=adaptive,
        window=window,
        gain=gain,
    )
    n_out = int(steps[-1]) + 1
    t_out = t[0] + np.arange(n_out) / rate_out
    sample_at = np.full(n_out + (L if smooth else 0), -1, dtype=np.int64)
    sample_at[steps] = np.arange(t.size)
    if not smooth:
        x = _causal(kf, Y, steps, offsets, sample_at, n_out)
    else:
        x = _smoothed(kf, Y, offsets, sample_at, n_out)
    bad = ~np.isfinite(x).all(axis=(1, 2))
    if bad.any():
        raise FloatingPointError(
            f"the filter diverged: {int(bad.sum())} of {n_out} estimates are not finite "
            f"(first at t = {t_out[int(np.argmax(bad))]:g} s); try a lower order (got {order}) "
            "or a larger meas_std"
        )
    return FilterOutput(t_out, x, kf.q.copy())


def _causal(
    kf: DualRateKalmanFilter,
    Y: np.ndarray,
    steps: np.ndarray,
    offsets: np.ndarray,
    sample_at: np.ndarray,
    n_out: int,
) -> np.ndarray:
    """The causal estimates: the reference filter step by step until it is initialised (the
    first ``r + 1`` samples), then the compiled pass over the remaining samples; a short
    capture all by the reference (loading the compiled code costs more)."""
    x = np.empty((n_out, kf.n_channels, kf.model.n_states))
    first = kf.model.order  # the sample that completes the initialisation
    stop = int(steps[first]) + 1 if first < steps.size else n_out
    if n_out - stop < COMPILED_FROM_STEPS:
        stop = n_out
    for k in range(stop):
        i = sample_at[k]
        x[k] = kf.step(Y[i], offsets[i]) if i >= 0 else kf.step()
    if stop < n_out:
        from compskill.filtering._compiled import causal_pass  # imports Numba

        causal_pass(kf, Y, steps, offsets, first, x)
    return x


def _smoothed(
    kf: DualRateKalmanFilter,
    Y: np.ndarray,
    offsets: np.ndarray,
    sample_at: np.ndarray,
    n_out: int,
) -> np.ndarray:
    """Forward pass on the measured-time axis (``L`` steps past the end), RTS backward pass.

    The lagged estimate after step ``j`` refers to the motion at output row ``j - L``.
    """
    model = kf.model
    L = model.delay_steps
    n_steps = n_out + L
    start = None
    xs, Ps, xp, Pp = [], [], [], []
    lagged = np.empty((n_steps, kf.n_channels, model.n_states))
    for j in range(n_steps):
        i = sample_at[j]
        if i >= 0:
            kf.step(Y[i], offsets[i])
        else:
            kf.step()
        lagged[j] = kf.x
        if kf.initialized:
            if start is None:
                start = j
            xs.append(kf.x)
            Ps.append(kf.P)
            xp.append(kf.x_prior)
            Pp.append(kf.P_prior)
    if start is None:  # fewer than r + 1 samples: nothing to smooth, use the interpolation
        return lagged[L:]
    xp[0] = xs[0]
    Pp[0] = Ps[0]
    x_s, _ = rts_smooth(np.stack(xs), np.stack(Ps), np.stack(xp), np.stack(Pp), model.F)
    lagged[start:] = x_s
    # Before the filter had r + 1 samples: propagate the first smoothed state backwards.
    back = np.arange(start, 0, -1)  # steps from j = start - back to start
    for j, k in zip(range(start), back, strict=True):
        lagged[j] = x_s[0] @ model.transition(-int(k)).T
    return lagged[L:]


def _positive(value: float, name: str) -> float:
    v = check_real(value, name, low=0.0, low_open=True)
    if not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return v
