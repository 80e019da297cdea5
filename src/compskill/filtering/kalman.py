"""Dual-rate adaptive Kalman filter with delay compensation, on the Taylor model of Eq. (12)-(13).

The filter runs at the algorithm rate ``1 / T`` (e.g. 1 kHz): every step it predicts with
Eq. (12); when a measurement arrives (nominally every ``N`` steps) it fuses it with Eq. (13).

Delay compensation
------------------
A measurement ``y(j)`` arriving at step ``j`` measures ``x(j - L)``. The filter therefore keeps
its Kalman recursion on the *measured-time* axis, ``L`` steps behind the present: at step ``i``
the attributes ``x`` and ``P`` estimate ``x(i - L)`` given every measurement arrived so far, so
a new measurement always refers exactly to the state being filtered and is fused with an
ordinary update. The present is then the ``L``-step prediction
``x_present = F^L x`` with ``P_present = F^L P F^LT + q W_L`` (``W_L`` the noise Gramian of
:meth:`~compskill.filtering.TaylorModel.noise_gramian`). This is the "re-filter from the stored
estimate at ``j - L``, then re-predict ``L`` steps" scheme with constant delay and measurements
arriving in order: no measurement of a time later than ``j - L`` is known at step ``j``, so the
re-prediction is a pure prediction and need not be stored. It is exact for the linear Gaussian
model (no approximation as in the extrapolated-measurement method) and costs one extra
matrix-vector product per step; it holds for any ``L``, also ``L >= N``.

Initialisation
--------------
Scale-free and diffuse: the first ``r + 1`` measurements are interpolated by a polynomial of
degree ``r`` (with fewer, by the polynomial of degree ``k - 1`` through the ``k`` so far, higher
derivatives zero); from then on the Kalman recursion runs with ``P0 = R (A^T A)^-1 + q W``, the
least-squares covariance of that fit plus the process noise over its span. Before that
``P`` is NaN and :attr:`DualRateKalmanFilter.initialized` is False.

Adaptive equivalent noise
-------------------------
The unknown input ``u`` (the Taylor residual) is treated as process noise with
``Q = G q G^T`` (the equivalent-noise approach), ``q`` per channel. If ``q`` is right, the
innovation ``e = y - H x_prior`` of each measurement has the variance ``S = H P_prior H^T + R``
that the filter predicts. Innovation (covariance) matching in the manner of Mehra (1972) adjusts
``q`` until the two agree over the last ``window`` measurements; the rule is a relaxation in the
log domain,

    q <- clip(q * (sum_w e_w^2 / sum_w S_w) ** gain, q_min, q_max),

applied after each update: too large innovations raise ``q`` (the model is trusted less, the
filter follows the measurements more closely), too small ones lower it (more smoothing). It is
scale free and needs no knowledge of the motion. The direct moment solution (solving
``mean(e^2) = mean(S)`` for ``q`` at once) was tried first and oscillated between ``q_min`` and
large values on sinusoids, because the posterior part of ``S`` lags the change of ``q``; the
relaxation oscillates too when ``gain * window`` is much above 2 (measured: 0.3 x 16, 0.3 x 32).
The defaults ``gain = 0.1``, ``window = 16`` gave, in ``experiments/capture_rate.py``
(30 Hz camera, one frame of delay, sampling 10-40 times the bandwidth), velocity errors within
3 % of the best fixed ``q`` chosen afresh for each bandwidth, and much better than one fixed
``q`` for all bandwidths. With ``adaptive=False``, ``q`` stays at its initial value.
"""

from __future__ import annotations

import math

import numpy as np

from compskill._validation import as_float_array, check_int, check_real
from compskill.filtering.taylor import TaylorModel, transition_matrix

__all__ = ["DualRateKalmanFilter", "predict", "update"]


def _predict(x: np.ndarray, P: np.ndarray, F: np.ndarray, Q: np.ndarray):
    x = x @ F.T
    P = F @ P @ F.T + Q
    P = 0.5 * (P + np.swapaxes(P, -1, -2))
    return x, P


def _update(x: np.ndarray, P: np.ndarray, z: np.ndarray, H: np.ndarray, R: np.ndarray):
    """Joseph-form update; returns ``x, P, innovation e, innovation covariance S``."""
    e = z - x @ H.T  # (..., m)
    PHt = P @ H.T  # (..., n, m)
    S = H @ PHt + R  # (..., m, m)
    if S.shape[-1] == 1:
        K = PHt / S  # (..., n, 1)
    else:
        K = np.swapaxes(np.linalg.solve(S, np.swapaxes(PHt, -1, -2)), -1, -2)
    x = x + (K @ e[..., None])[..., 0]
    I_KH = np.eye(P.shape[-1]) - K @ H
    P = I_KH @ P @ np.swapaxes(I_KH, -1, -2) + K @ R @ np.swapaxes(K, -1, -2)
    P = 0.5 * (P + np.swapaxes(P, -1, -2))
    return x, P, e, S


def _check_state(x: object, P: object) -> tuple[np.ndarray, np.ndarray]:
    x = as_float_array(x, "x", ndim=(1, 2))
    n = x.shape[-1]
    P = as_float_array(P, "P", ndim=x.ndim + 1)
    if P.shape != (*x.shape, n):
        raise ValueError(f"P: expected shape {(*x.shape, n)} to match x, got shape {P.shape}")
    return x, P


def predict(x: object, P: object, F: object, Q: object) -> tuple[np.ndarray, np.ndarray]:
    """Kalman prediction: ``x <- F x``, ``P <- F P F^T + Q`` (Eq. (12) with ``Q = G q G^T``).

    Parameters
    ----------
    x : array-like of shape (n,) or (n_channels, n)
        State estimate(s).
    P : array-like of shape (n, n) or (n_channels, n, n)
        Covariance(s), matching ``x``.
    F : array-like of shape (n, n)
        State transition matrix.
    Q : array-like of shape (n, n) or (n_channels, n, n)
        Process noise covariance, shared or per channel.

    Returns
    -------
    x, P : numpy.ndarray
        The predicted state and (symmetrised) covariance, same shapes as the inputs.

    Raises
    ------
    ValueError
        If a shape does not match or a value is not finite.
    """
    x, P = _check_state(x, P)
    n = x.shape[-1]
    F = as_float_array(F, "F", shape=(n, n))
    Q = as_float_array(Q, "Q", ndim=(2, 3))
    if Q.shape not in ((n, n), P.shape):
        raise ValueError(f"Q: expected shape {(n, n)} or {P.shape}, got shape {Q.shape}")
    return _predict(x, P, F, Q)


def update(x: object, P: object, z: object, H: object, R: object) -> tuple[np.ndarray, np.ndarray]:
    """Kalman measurement update (Joseph form) with measurement ``z = H x + v``, Eq. (13).

    Parameters
    ----------
    x : array-like of shape (n,) or (n_channels, n)
        Prior state estimate(s).
    P : array-like of shape (n, n) or (n_channels, n, n)
        Prior covariance(s), matching ``x``.
    z : array-like of shape (m,) or (n_channels, m)
        Measurement(s), matching ``x``.
    H : array-like of shape (m, n)
        Output matrix.
    R : array-like of shape (m, m) or (n_channels, m, m)
        Measurement noise covariance, shared or per channel; positive definite.

    Returns
    -------
    x, P : numpy.ndarray
        The posterior state and (symmetrised) covariance, same shapes as the inputs.

    Raises
    ------
    ValueError
        If a shape does not match or a value is not finite.
    """
    x, P = _check_state(x, P)
    n = x.shape[-1]
    H = as_float_array(H, "H", ndim=2)
    if H.shape[1] != n:
        raise ValueError(f"H: expected shape (m, {n}), got shape {H.shape}")
    m = H.shape[0]
    z = as_float_array(z, "z", shape=(*x.shape[:-1], m))
    R = as_float_array(R, "R", ndim=(2, 3))
    if R.shape not in ((m, m), (*x.shape[:-1], m, m)):
        raise ValueError(
            f"R: expected shape {(m, m)} or {(*x.shape[:-1], m, m)}, got shape {R.shape}"
        )
    x, P, _, _ = _update(x, P, z, H, R)
    return x, P


class DualRateKalmanFilter:
    """Dual-rate adaptive Kalman filter for delayed, slow position measurements of several
    independent channels (Section III-C; model of Eq. (12)-(13)).

    Call :meth:`step` once per algorithm period ``T``, with the measurement that arrived in that
    period (or ``None``); it returns the delay-compensated estimate of the present.

    Parameters
    ----------
    model : TaylorModel
        Order ``r``, period ``T``, delay ``L`` and nominal measurement interval ``N``.
    R : float or array-like of shape (n_channels,)
        Measurement noise variance ``v`` (in squared position units), ``> 0``.
    n_channels : int, default 1
        Number of independent channels, filtered at once.
    q : float or array-like of shape (n_channels,), optional
        Initial intensity (variance per step) of the unknown input ``u``. Default: ``q_unit``,
        the intensity at which ``u`` adds as much variance to a position predicted ``N`` steps
        ahead as the measurement noise, ``R / (H W_N H^T)``.
    q_min, q_max : float, optional
        Bounds for the adapted ``q``; default ``1e-6 q_unit`` and ``1e12 q_unit``.
    adaptive : bool, default True
        Adapt ``q`` on line by innovation matching (see the module docstring).
    window : int, default 16
        Number of recent measurements in the innovation-matching window.
    gain : float, default 0.1
        Exponent of the log-domain relaxation of ``q``, in (0, 1].

    Attributes
    ----------
    x : numpy.ndarray of shape (n_channels, r + 1)
        Estimate of the state ``L`` steps ago, ``x(i - L)``.
    P : numpy.ndarray of shape (n_channels, r + 1, r + 1)
        Its covariance (NaN until :attr:`initialized`).
    x_prior, P_prior : numpy.ndarray
        The same before this step's measurement update (for smoothing).
    q : numpy.ndarray of shape (n_channels,)
        Current input intensity.
    q_unit, q_min, q_max : numpy.ndarray of shape (n_channels,)
        The natural scale of ``q`` (see ``q`` above) and the bounds of the adaptation.
    steps : int
        Number of steps taken.
    n_measurements : int
        Number of measurements fused.

    Raises
    ------
    TypeError, ValueError
        If a parameter has the wrong type, shape or range.
    """

    def __init__(
        self,
        model: TaylorModel,
        R: float | np.ndarray,
        *,
        n_channels: int = 1,
        q: float | np.ndarray | None = None,
        q_min: float | None = None,
        q_max: float | None = None,
        adaptive: bool = True,
        window: int = 16,
        gain: float = 0.1,
    ) -> None:
        if not isinstance(model, TaylorModel):
            raise TypeError(f"model: expected a TaylorModel, got {type(model).__name__}")
        self.model = model
        self.n_channels = check_int(n_channels, "n_channels", low=1)
        R_arr = as_float_array(R, "R", ndim=(0, 1))
        if R_arr.ndim == 1 and R_arr.shape != (self.n_channels,):
            raise ValueError(f"R: expected shape ({self.n_channels},), got shape {R_arr.shape}")
        if np.any(R_arr <= 0):
            raise ValueError(f"R: expected variances > 0, got min {float(R_arr.min())!r}")
        self.R = np.broadcast_to(R_arr, (self.n_channels,)).copy()
        self.window = check_int(window, "window", low=1)
        self.gain = check_real(gain, "gain", low=0.0, high=1.0, low_open=True)
        if not isinstance(adaptive, bool):
            raise TypeError(f"adaptive: expected a bool, got {adaptive!r}")
        self.adaptive = adaptive

        self._F = model.F
        self._H = model.H
        self._GGt = np.outer(model.G, model.G)
        self._FL = model.transition(model.delay_steps)
        self._WL = model.noise_gramian(model.delay_steps)
        h_N = model.noise_gramian(model.measurement_interval)[0, 0]
        self.q_unit = self.R / h_N
        self.q_min = self._bound(q_min, "q_min", 1e-6, finite=True)
        self.q_max = self._bound(q_max, "q_max", 1e12, finite=False)
        if np.any(self.q_min > self.q_max):
            raise ValueError(f"q_min: must be <= q_max, got q_min={q_min!r}, q_max={q_max!r}")
        if q is None:
            q0 = np.clip(self.q_unit, self.q_min, self.q_max)
        else:
            q0 = as_float_array(q, "q", ndim=(0, 1))
            if q0.ndim == 1 and q0.shape != (self.n_channels,):
                raise ValueError(f"q: expected shape ({self.n_channels},), got shape {q0.shape}")
            if np.any(q0 < 0):
                raise ValueError(f"q: expected values >= 0, got min {float(q0.min())!r}")
        self._q0 = np.broadcast_to(q0, (self.n_channels,)).astype(float)
        self.reset()

    def _bound(
        self, value: float | None, name: str, default_factor: float, *, finite: bool
    ) -> np.ndarray:
        if value is None:
            return default_factor * self.q_unit
        v = check_real(value, name, low=0.0)
        if finite and not math.isfinite(v):
            raise ValueError(f"{name}: expected a finite number, got {value!r}")
        return np.full(self.n_channels, v)

    def reset(self) -> None:
        """Forget all measurements (back to the uninitialised state); ``q`` returns to its
        initial value."""
        n, c = self.model.n_states, self.n_channels
        self.x = np.zeros((c, n))
        self.P = np.full((c, n, n), np.nan)
        self.x_prior = self.x.copy()
        self.P_prior = self.P.copy()
        self.q = self._q0.copy()
        self.steps = 0
        self.n_measurements = 0
        self._init_times: list[float] = []
        self._init_z: list[np.ndarray] = []
        self._e2 = np.zeros((self.window, c))
        self._S = np.zeros((self.window, c))
        self._power_cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._table: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def initialized(self) -> bool:
        """Whether ``r + 1`` measurements have been fused (``P`` is defined)."""
        return self.n_measurements > self.model.order

    def step(self, z: object = None, offset: float = 0.0, mask: object = None) -> np.ndarray:
        """Advance one algorithm period and fuse the measurement that arrived in it.

        Parameters
        ----------
        z : array-like of shape (n_channels,), optional
            The positions measured ``L`` steps ago, one per channel, or ``None`` when no
            measurement arrived in this period.
        offset : float, default 0.0
            How long (seconds, ``>= 0``) before the time ``L`` steps ago ``z`` was measured,
            for arrival times and delays that are not whole steps. The measurement is then
            ``y = H F(-offset) x(i - L) + v``, the Taylor model run backwards by ``offset``
            (exact for polynomials of degree ``<= r``).
        mask : array-like of bool, shape (n_channels,), optional
            Which channels ``z`` measured (e.g. a point the camera lost is not); the others
            only predict (their covariance grows) and their ``z`` entries are ignored (NaN
            allowed). Until the filter is initialised, a measurement that misses a channel is
            not used at all (the initial fit needs every channel at the same times).

        Returns
        -------
        numpy.ndarray of shape (n_channels, r + 1)
            The estimate of the present state (:attr:`x_present`).

        Raises
        ------
        ValueError
            If ``z`` or ``mask`` has the wrong shape, a measured entry of ``z`` is not finite,
            or ``offset`` is negative.
        """
        self.advance(1, z, offset, mask)
        return self.x_present

    def advance(
        self, steps: int, z: object = None, offset: float = 0.0, mask: object = None
    ) -> None:
        """Advance ``steps`` algorithm periods at once, then fuse ``z`` (if any) at the last.

        The same as ``steps - 1`` calls of :meth:`step` without a measurement and one with
        ``z`` (to rounding), done as one prediction of ``steps`` periods, ``x <- F^k x``,
        ``P <- F^k P F^kT + q W_k`` (Eq. (12); ``q`` changes only at an update): for a control
        loop that reads the estimate between measurements from :meth:`present_table`.

        Parameters
        ----------
        steps : int
            Periods to advance, ``>= 1``.
        z, offset, mask
            As in :meth:`step`.

        Raises
        ------
        ValueError
            As :meth:`step`, or if ``steps < 1``.
        """
        k = check_int(steps, "steps", low=1)
        if z is not None:
            z, mask = self._check_measurement(z, mask)
            offset = check_real(offset, "offset", low=0.0)
            if not math.isfinite(offset):
                raise ValueError(f"offset: expected a finite number, got {offset!r}")
        self.steps += k
        if self.initialized:
            F, W = self._powers(k)
            P = F @ self.P @ F.T + self.q[:, None, None] * W
            self.x, self.P = self.x @ F.T, 0.5 * (P + np.swapaxes(P, -1, -2))
        elif self.n_measurements:
            self.x = self.x @ self._powers(k)[0].T
        self.x_prior, self.P_prior = self.x, self.P
        if z is not None:
            self._fuse(z, offset, mask)

    def _check_measurement(self, z: object, mask: object) -> tuple[np.ndarray, np.ndarray | None]:
        if mask is None:
            return as_float_array(z, "z", shape=(self.n_channels,)), None
        m = np.asarray(mask)
        if m.dtype != bool or m.shape != (self.n_channels,):
            raise ValueError(
                f"mask: expected {self.n_channels} booleans, got dtype {m.dtype} shape {m.shape}"
            )
        zz = as_float_array(z, "z", shape=(self.n_channels,), finite=False)
        if not np.isfinite(zz[m]).all():
            raise ValueError("z: expected finite values in the measured (masked) channels")
        return zz, (None if m.all() else m.copy())

    def _powers(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """``F^k`` and ``W_k`` (cached: a loop asks for a few values of ``k`` again and again)."""
        hit = self._power_cache.get(k)
        if hit is None:
            hit = (self.model.transition(k), self.model.noise_gramian(k))
            if len(self._power_cache) < 4096:
                self._power_cache[k] = hit
        return hit

    def present_table(self, n_ahead: int) -> tuple[np.ndarray, np.ndarray]:
        """The estimate of the present and its variances for each of the next steps without
        a measurement: entry ``i`` is what :attr:`x_present` and the diagonal of
        :attr:`P_present` would be after ``i`` more calls of :meth:`step` without ``z``.

        Parameters
        ----------
        n_ahead : int
            Number of entries, ``>= 1`` (entry 0 is the present now).

        Returns
        -------
        X : numpy.ndarray of shape (n_ahead, n_channels, r + 1)
            ``F^(L + i) x``.
        V : numpy.ndarray of shape (n_ahead, n_channels, r + 1)
            The diagonals of ``F^(L + i) P F^(L + i)T + q W_(L + i)``; NaN until
            :attr:`initialized`.
        """
        n = check_int(n_ahead, "n_ahead", low=1)
        if self._table is None or self._table[0].shape[0] != n:
            L = self.model.delay_steps
            Fs = np.stack([self.model.transition(L + i) for i in range(n)])  # (n, s, s)
            Ws = np.stack([np.diagonal(self.model.noise_gramian(L + i)) for i in range(n)])
            self._table = (Fs, Ws)
        Fs, Ws = self._table
        Ft = np.swapaxes(Fs, -1, -2)[:, None]  # (n, 1, s, s); matmul, not a 3-operand einsum
        X = (self.x[None, :, None, :] @ Ft)[:, :, 0, :]  # F^(L+i) x
        FP = Fs[:, None] @ self.P[None]  # (n, c, s, s)
        V = np.sum(FP * Fs[:, None], axis=-1) + self.q[None, :, None] * Ws[:, None]
        return X, V

    def _fuse(self, z: np.ndarray, offset: float, mask: np.ndarray | None = None) -> None:
        if mask is not None and not self.initialized:
            return  # the initial fit needs every channel (see step)
        self.n_measurements += 1
        if self.n_measurements <= self.model.order + 1:
            self._interpolate(z, offset)
            return
        H = self._H if offset == 0.0 else self._output_row(-offset)[None, :]
        if mask is None:
            x, P, e, S = _update(self.x, self.P, z[:, None], H, self.R[:, None, None])
            if self.adaptive:
                self._adapt(e[:, 0], S[:, 0, 0])
            self.x, self.P = x, P
            return
        idx = np.flatnonzero(mask)
        if idx.size == 0:
            return
        x, P, e, S = _update(self.x[idx], self.P[idx], z[idx, None], H, self.R[idx, None, None])
        if self.adaptive:
            self._adapt(e[:, 0], S[:, 0, 0], idx)
        self.x, self.P = self.x.copy(), self.P.copy()
        self.x[idx], self.P[idx] = x, P

    def _output_row(self, dt: float) -> np.ndarray:
        """``H F(dt)``: the position ``dt`` seconds from the filtered time, as a row."""
        return transition_matrix(self.model.order, dt)[0]

    def _interpolate(self, z: np.ndarray, offset: float) -> None:
        """Polynomial through the first measurements (the diffuse initialisation)."""
        self._init_times.append(self.steps * self.model.period - offset)
        self._init_z.append(z)
        k = len(self._init_times)
        now = self.steps * self.model.period
        # Row w of A: the position at measurement time w as a function of x (now).
        A = np.stack([self._output_row(tau - now)[:k] for tau in self._init_times])  # (k, k)
        Z = np.stack(self._init_z, axis=1)  # (n_channels, k)
        self.x = np.zeros_like(self.x)
        self.x[:, :k] = np.linalg.solve(A, Z.T).T
        if k == self.model.order + 1:
            AtA_inv = np.linalg.inv(A.T @ A)
            span = round((now - self._init_times[0]) / self.model.period)
            W = self.model.noise_gramian(span)
            P = self.R[:, None, None] * AtA_inv + self.q[:, None, None] * W
            self.P = 0.5 * (P + np.swapaxes(P, -1, -2))
            self._init_times, self._init_z = [], []

    def _adapt(self, e: np.ndarray, S: np.ndarray, idx: np.ndarray | None = None) -> None:
        """Innovation matching (module docstring); with ``idx``, for those channels only
        (the others keep their window, ``q`` and their old entry in this slot)."""
        slot = (self.n_measurements - self.model.order - 2) % self.window
        cols = slice(None) if idx is None else idx
        self._e2[slot, cols] = e**2
        self._S[slot, cols] = S
        rho = self._e2[:, cols].sum(axis=0) / self._S[:, cols].sum(axis=0)
        q = np.clip(self.q[cols] * rho**self.gain, self.q_min[cols], self.q_max[cols])
        if idx is None:
            self.q = q
        else:
            self.q = self.q.copy()
            self.q[idx] = q

    @property
    def x_present(self) -> np.ndarray:
        """The delay-compensated estimate of the present, ``F^L x``, shape (n_channels, r + 1)."""
        return self.x @ self._FL.T

    @property
    def P_present(self) -> np.ndarray:
        """Its covariance ``F^L P F^LT + q W_L``, shape (n_channels, r + 1, r + 1)."""
        P = self._FL @ self.P @ self._FL.T + self.q[:, None, None] * self._WL
        return 0.5 * (P + np.swapaxes(P, -1, -2))
