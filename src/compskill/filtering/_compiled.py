"""The causal filter over a recorded capture, compiled: one pass over the measurements.

:class:`~compskill.filtering.DualRateKalmanFilter` is the reference: one call of
:meth:`~compskill.filtering.DualRateKalmanFilter.step` per algorithm period, 20-30 small NumPy
operations each, about 265 us a step on the development machine. A 10 MB capture holds
0.1-0.5 M samples and asks for 0.1-1.2 M output steps, which took 30-180 s that way
(``docs/benchmarks/hostile_input.md``). No library runs this recursion (the adaptive ``q``
makes every gain depend on the innovations before it), so it is written here by hand and
compiled with Numba, and it does per *measurement*, not per step, what the reference does:

* between two measurements the filter only predicts, so ``g`` predictions are one,
  ``x <- F^g x``, ``P <- F^g P F^gT + q W_g`` (``W_g`` the noise Gramian,
  :meth:`~compskill.filtering.TaylorModel.noise_gramian`; exact, since ``q`` changes only at an
  update), and the estimate of the present ``i`` steps after a measurement is
  ``F^(L+i) x`` (Eq. (12));
* each measurement is fused with the same Joseph-form update (Eq. (13)) and the same
  innovation-matching rule for ``q`` as the reference.

The two agree to rounding (``tests/filtering/test_compiled.py``). The diffuse initialisation
(the first ``r + 1`` measurements) stays with the reference, which hands its state over.
This module imports Numba, so :mod:`compskill.filtering.samples` imports it only when it runs
(Numba's import and the loading of its compiled code cost a second that no other command should
pay); the compiled code is cached on disk beside this file.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["causal_pass"]


_jit = numba.njit(cache=True, nogil=True)


@_jit
def _transition_into(F: np.ndarray, dt: float) -> None:
    """``F(dt)`` of the Taylor model in place: ``F[a, b] = dt^(b - a) / (b - a)!``, Eq. (12)."""
    n = F.shape[0]
    for a in range(n):
        for b in range(n):
            F[a, b] = 0.0
    for a in range(n):
        term = 1.0
        for k in range(n - a):
            F[a, a + k] = term
            term = term * dt / (k + 1)


@_jit
def _gramian_into(W: np.ndarray, G: np.ndarray, period: float, steps: int, FiG: np.ndarray):
    """``W_k = sum_{i<k} F^i G G^T F^iT`` in place (``F^i = F(i T)``)."""
    n = W.shape[0]
    for a in range(n):
        for b in range(n):
            W[a, b] = 0.0
    for i in range(steps):
        dt = i * period
        for a in range(n):  # (F(dt) G)_a = sum_k dt^k / k! G_(a+k)
            s = 0.0
            term = 1.0
            for k in range(n - a):
                s += term * G[a + k]
                term = term * dt / (k + 1)
            FiG[a] = s
        for a in range(n):
            for b in range(n):
                W[a, b] += FiG[a] * FiG[b]


@_jit
def _matvec_into(out, A, v):
    """``out = A v``."""
    n = A.shape[0]
    for a in range(n):
        s = 0.0
        for b in range(A.shape[1]):
            s += A[a, b] * v[b]
        out[a] = s


@_jit
def _congruence_into(out, A, P, tmp):
    """``out = A P A^T`` (``tmp`` holds ``A P``)."""
    n = A.shape[0]
    for a in range(n):
        for b in range(n):
            s = 0.0
            for k in range(n):
                s += A[a, k] * P[k, b]
            tmp[a, b] = s
    for a in range(n):
        for b in range(n):
            s = 0.0
            for k in range(n):
                s += tmp[a, k] * A[b, k]
            out[a, b] = s


@_jit
def _measurement(x, P, q, e2, S_buf, slot, F, W, h, z, mask, R, adaptive, gain, q_min, q_max):
    """Predict ``g`` steps (``F = F^g``, ``W = W_g``) and fuse ``z`` (row ``h``) in the
    channels of ``mask``; the others only predict. In place; the reference's formulas."""
    c, n = x.shape
    xp = np.empty(n)
    Pn = np.empty((n, n))
    Pj = np.empty((n, n))
    T1 = np.empty((n, n))
    PHt = np.empty(n)
    K = np.empty(n)
    A = np.empty((n, n))
    for ch in range(c):
        # Predict g steps: x <- F^g x, P <- F^g P F^gT + q W_g (symmetrised), Eq. (12).
        _matvec_into(xp, F, x[ch])
        _congruence_into(Pn, F, P[ch], T1)
        for a in range(n):
            for b in range(n):
                Pn[a, b] += q[ch] * W[a, b]
        for a in range(n):
            for b in range(a + 1, n):
                v = 0.5 * (Pn[a, b] + Pn[b, a])
                Pn[a, b] = v
                Pn[b, a] = v
        if not mask[ch]:
            for a in range(n):
                x[ch, a] = xp[a]
                for b in range(n):
                    P[ch, a, b] = Pn[a, b]
            continue
        # Joseph-form update with z = h x + v, Eq. (13).
        e = z[ch]
        for a in range(n):
            e -= h[a] * xp[a]
        _matvec_into(PHt, Pn, h)
        S = R[ch]
        for a in range(n):
            S += h[a] * PHt[a]
        for a in range(n):
            K[a] = PHt[a] / S
            x[ch, a] = xp[a] + K[a] * e
        for a in range(n):  # A = I - K h
            for b in range(n):
                A[a, b] = (1.0 if a == b else 0.0) - K[a] * h[b]
        _congruence_into(Pj, A, Pn, T1)
        for a in range(n):
            for b in range(n):
                Pj[a, b] += K[a] * R[ch] * K[b]
        for a in range(n):
            for b in range(n):
                P[ch, a, b] = 0.5 * (Pj[a, b] + Pj[b, a])
        if adaptive:  # innovation matching (the module docstring of kalman.py)
            e2[slot, ch] = e * e
            S_buf[slot, ch] = S
            se = 0.0
            ss = 0.0
            for w in range(e2.shape[0]):
                se += e2[w, ch]
                ss += S_buf[w, ch]
            v = q[ch] * (se / ss) ** gain
            q[ch] = min(max(v, q_min[ch]), q_max[ch])


@_jit
def _output_row_into(h, offset):
    """``H F(-offset)``: the position ``offset`` before the filtered time, as a row."""
    h[0] = 1.0
    for j in range(1, h.shape[0]):
        h[j] = h[j - 1] * (-offset) / j


@_jit
def _causal_kernel(
    x, P, q, e2, S_buf, n_meas, order, window, steps, Z, offsets, first, delay_steps,
    period, G, R, adaptive, gain, q_min, q_max, out,
):  # fmt: skip
    """The loop: outputs from measurement ``first`` on, fusing ``first + 1 ..`` (in place)."""
    c, n = x.shape
    M = steps.shape[0]
    n_out = out.shape[0]
    F = np.empty((n, n))
    W = np.empty((n, n))
    FiG = np.empty(n)
    h = np.empty(n)
    every = np.ones(c, dtype=np.bool_)
    for m in range(first, M):
        end = steps[m + 1] if m + 1 < M else n_out
        for k in range(steps[m], end):  # the present, F^(L + i) x, Eq. (12)
            _transition_into(F, (delay_steps + k - steps[m]) * period)
            for ch in range(c):
                _matvec_into(out[k, ch], F, x[ch])
        if m + 1 >= M:
            break
        g = steps[m + 1] - steps[m]
        _transition_into(F, g * period)
        _gramian_into(W, G, period, g, FiG)
        _output_row_into(h, offsets[m + 1])
        n_meas += 1
        slot = (n_meas - order - 2) % window
        _measurement(
            x, P, q, e2, S_buf, slot, F, W, h, Z[m + 1], every, R, adaptive, gain, q_min, q_max
        )
    return n_meas


@_jit
def _frame_kernel(
    x, P, q, e2, S_buf, slot, g, z, mask, offset, period, G, R, adaptive, gain, q_min, q_max
):  # fmt: skip
    n = x.shape[1]
    F = np.empty((n, n))
    W = np.empty((n, n))
    FiG = np.empty(n)
    h = np.empty(n)
    _transition_into(F, g * period)
    _gramian_into(W, G, period, g, FiG)
    _output_row_into(h, offset)
    _measurement(x, P, q, e2, S_buf, slot, F, W, h, z, mask, R, adaptive, gain, q_min, q_max)


@_jit
def _table_kernel(x, P, q, delay_steps, period, G, X, V):
    """``X[i] = F^(L+i) x`` and ``V[i]`` the diagonals of ``F^(L+i) P F^(L+i)T + q W_(L+i)``."""
    c, n = x.shape
    F = np.empty((n, n))
    W = np.empty((n, n))
    FiG = np.empty(n)
    T1 = np.empty((n, n))
    _gramian_into(W, G, period, delay_steps, FiG)  # W_L, then one term a row: W_(k+1)
    for i in range(X.shape[0]):
        k = delay_steps + i
        _transition_into(F, k * period)
        for ch in range(c):
            _matvec_into(X[i, ch], F, x[ch])
            Pc = P[ch]
            for a in range(n):  # only the diagonal of F P F^T: (F P)_a . F_a
                v = 0.0
                for b in range(a, n):  # F is upper triangular
                    s = 0.0
                    for d in range(n):
                        s += F[a, d] * Pc[d, b]
                    v += s * F[a, b]
                V[i, ch, a] = v + q[ch] * W[a, a]
        _transition_into(T1, k * period)  # W_(k+1) = W_k + F^k G G^T F^kT
        _matvec_into(FiG, T1, G)
        for a in range(n):
            for b in range(n):
                W[a, b] += FiG[a] * FiG[b]


def fuse_frame(kf, steps: int, z: np.ndarray, offset: float, mask: np.ndarray) -> None:
    """:meth:`DualRateKalmanFilter.advance` ``(steps, z, offset, mask)`` compiled, for an
    initialised filter (in place: ``kf.x``, ``kf.P``, ``kf.q`` and the window)."""
    kf.n_measurements += 1
    kf.steps += steps
    slot = (kf.n_measurements - kf.model.order - 2) % kf.window
    _frame_kernel(
        kf.x, kf.P, kf.q, kf._e2, kf._S, slot, steps, z, mask, offset, kf.model.period,
        kf.model.G, kf.R, kf.adaptive, kf.gain, kf.q_min, kf.q_max,
    )  # fmt: skip


def present_rows(kf, X: np.ndarray, V: np.ndarray) -> None:
    """:meth:`DualRateKalmanFilter.present_table` compiled, into ``X`` and ``V`` of shape
    (n_ahead, n_channels, r + 1)."""
    m = kf.model
    _table_kernel(kf.x, kf.P, kf.q, m.delay_steps, m.period, m.G, X, V)


def causal_pass(
    kf,
    Y: np.ndarray,
    steps: np.ndarray,
    offsets: np.ndarray,
    first: int,
    out: np.ndarray,
) -> None:
    """Continue ``kf`` from its measurement ``first`` (fused at ``steps[first]``) to the end.

    Fills ``out[steps[first]:]`` with the estimates of the present and leaves ``x``, ``P``,
    ``q``, the innovation window and the counters of ``kf`` as the reference would after its
    last step (not ``x_prior`` and ``P_prior``). ``kf`` must be initialised, ``first`` its last
    fused measurement, and ``out`` a C-contiguous float64 array of shape
    (n_out, n_channels, r + 1).
    """
    if not kf.initialized:
        raise ValueError("kf: the filter must be initialised before the compiled pass")
    model = kf.model
    x = np.ascontiguousarray(kf.x, dtype=np.float64)
    P = np.ascontiguousarray(kf.P, dtype=np.float64)
    q = kf.q.astype(np.float64)
    e2 = kf._e2.copy()
    S_buf = kf._S.copy()
    n_meas = _causal_kernel(
        x, P, q, e2, S_buf, kf.n_measurements, model.order, kf.window,
        np.ascontiguousarray(steps, dtype=np.int64), np.ascontiguousarray(Y, dtype=np.float64),
        np.ascontiguousarray(offsets, dtype=np.float64), first, model.delay_steps,
        model.period, np.ascontiguousarray(model.G, dtype=np.float64), kf.R.astype(np.float64),
        kf.adaptive, kf.gain, kf.q_min.astype(np.float64), kf.q_max.astype(np.float64), out,
    )  # fmt: skip
    kf.x, kf.P, kf.q = x, P, q
    kf._e2, kf._S = e2, S_buf
    kf.steps += int(steps[-1] - steps[first])
    kf.n_measurements = int(n_meas)
