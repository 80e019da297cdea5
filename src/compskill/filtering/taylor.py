"""The r-th order Taylor state-space model of a sensed motion, Eq. (11)-(13) of the paper.

Notation
--------
A position signal :math:`s(t)` is expanded to order :math:`r` about the current time (Eq. (11));
the state is :math:`x = [s, s', \\dots, s^{(r)}]^T` (``n_states = r + 1``). Over one algorithm
period :math:`T` (Eq. (12))::

    x(i + 1) = F x(i) + G u(i),   F[a, b] = T^(b - a) / (b - a)!  (b >= a),
                                  G[a]    = T^(r + 1 - a) / (r + 1 - a)!,

where the unknown input :math:`u` is the :math:`(r+1)`-th derivative (the Taylor residual). The
camera measures the position :math:`L` algorithm steps late, every :math:`N` steps (Eq. (13))::

    y(j) = H x(j - L) + v(j),     H = [1, 0, ..., 0],   j = N, 2N, 3N, ...

``F`` is exact for polynomials of degree ``<= r`` and ``F(T)^k = F(kT)``; with ``u`` held
constant over a step, ``F x + G u`` is exact for polynomials of degree ``r + 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from compskill._validation import as_float_array, check_int, check_real

__all__ = ["TaylorModel", "input_vector", "output_matrix", "transition_matrix"]


def transition_matrix(order: int, period: float) -> np.ndarray:
    """The state transition matrix ``F`` of Eq. (12).

    Parameters
    ----------
    order : int
        The expansion order ``r >= 0``.
    period : float
        The time step ``T``. Any real value is accepted, so that ``transition_matrix(r, -T)``
        is the inverse of ``transition_matrix(r, T)``.

    Returns
    -------
    numpy.ndarray of shape (r + 1, r + 1)
        Upper triangular, ``F[a, b] = T**(b - a) / (b - a)!``.

    Raises
    ------
    TypeError, ValueError
        If ``order`` is not a non-negative integer or ``period`` is not a finite real number.
    """
    r = check_int(order, "order", low=0)
    T = check_real(period, "period")
    if not math.isfinite(T):
        raise ValueError(f"period: expected a finite number, got {period!r}")
    n = r + 1
    F = np.zeros((n, n))
    for a in range(n):
        for b in range(a, n):
            F[a, b] = T ** (b - a) / math.factorial(b - a)
    return F


def input_vector(order: int, period: float) -> np.ndarray:
    """The input vector ``G`` of Eq. (12): ``[T^(r+1)/(r+1)!, T^r/r!, ..., T]``.

    Parameters
    ----------
    order : int
        The expansion order ``r >= 0``.
    period : float
        The algorithm period ``T > 0``.

    Returns
    -------
    numpy.ndarray of shape (r + 1,)

    Raises
    ------
    TypeError, ValueError
        If ``order`` is not a non-negative integer or ``period`` is not positive and finite.
    """
    r = check_int(order, "order", low=0)
    T = _check_period(period)
    return np.array([T ** (r + 1 - a) / math.factorial(r + 1 - a) for a in range(r + 1)])


def output_matrix(order: int) -> np.ndarray:
    """The output matrix ``H = [1, 0, ..., 0]`` of Eq. (13), of shape (1, r + 1).

    Raises
    ------
    TypeError, ValueError
        If ``order`` is not a non-negative integer.
    """
    r = check_int(order, "order", low=0)
    H = np.zeros((1, r + 1))
    H[0, 0] = 1.0
    return H


def _check_period(period: float) -> float:
    T = check_real(period, "period", low=0.0, low_open=True)
    if not math.isfinite(T):
        raise ValueError(f"period: expected a finite number, got {period!r}")
    return T


@dataclass(frozen=True)
class TaylorModel:
    """The dual-rate, delayed Taylor model of Eq. (12)-(13).

    Parameters
    ----------
    order : int
        The expansion order ``r >= 0``; the state holds ``s`` and its first ``r`` derivatives.
    period : float
        The algorithm period ``T`` in seconds (e.g. 1e-3 for a 1 kHz control loop).
    delay_steps : int, default 0
        The measurement delay ``L`` in algorithm steps: ``y(j)`` measures ``x(j - L)``.
    measurement_interval : int, default 1
        The nominal number ``N`` of algorithm steps between two measurements.

    Attributes
    ----------
    F : numpy.ndarray of shape (r + 1, r + 1)
        The transition matrix of Eq. (12).
    G : numpy.ndarray of shape (r + 1,)
        The input vector of Eq. (12).
    H : numpy.ndarray of shape (1, r + 1)
        The output matrix of Eq. (13).

    Raises
    ------
    TypeError, ValueError
        If a parameter has the wrong type or range.
    """

    order: int
    period: float
    delay_steps: int = 0
    measurement_interval: int = 1
    F: np.ndarray = field(init=False, repr=False, compare=False)
    G: np.ndarray = field(init=False, repr=False, compare=False)
    H: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        r = check_int(self.order, "order", low=0)
        T = _check_period(self.period)
        L = check_int(self.delay_steps, "delay_steps", low=0)
        N = check_int(self.measurement_interval, "measurement_interval", low=1)
        for name, value in (
            ("order", r),
            ("period", T),
            ("delay_steps", L),
            ("measurement_interval", N),
        ):
            object.__setattr__(self, name, value)
        for name, value in (
            ("F", transition_matrix(r, T)),
            ("G", input_vector(r, T)),
            ("H", output_matrix(r)),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def n_states(self) -> int:
        """The state dimension ``r + 1``."""
        return self.order + 1

    def transition(self, steps: int) -> np.ndarray:
        """``F^k``, which equals the transition matrix for the period ``k T``.

        Parameters
        ----------
        steps : int
            ``k``; negative values propagate backwards in time.

        Returns
        -------
        numpy.ndarray of shape (r + 1, r + 1)
        """
        k = check_int(steps, "steps")
        return transition_matrix(self.order, k * self.period)

    def process_noise(self, q: float | np.ndarray) -> np.ndarray:
        """The equivalent process noise ``Q = G q G^T`` of the unknown input ``u``.

        Parameters
        ----------
        q : float or array-like of shape (n_channels,)
            The variance of ``u`` per step, one value or one per channel; each ``>= 0``.

        Returns
        -------
        numpy.ndarray of shape (r + 1, r + 1) or (n_channels, r + 1, r + 1)

        Raises
        ------
        ValueError
            If ``q`` is negative, not finite or not 0-D/1-D.
        """
        q_arr = as_float_array(q, "q", ndim=(0, 1))
        if np.any(q_arr < 0):
            raise ValueError(f"q: expected values >= 0, got min {float(q_arr.min())!r}")
        GGt = np.outer(self.G, self.G)
        return q_arr[..., None, None] * GGt

    def noise_gramian(self, steps: int) -> np.ndarray:
        """``W_k = sum_{i<k} F^i G G^T F^iT``: the state covariance that ``k`` steps of ``u``
        with unit variance add (so ``k`` predictions add ``q W_k``).

        Parameters
        ----------
        steps : int
            ``k >= 0``.

        Returns
        -------
        numpy.ndarray of shape (r + 1, r + 1)
        """
        k = check_int(steps, "steps", low=0)
        # F^i G for i = 0..k-1 in closed form: F(iT) G.
        n = self.n_states
        i = np.arange(k, dtype=np.float64)[:, None, None] * self.period
        c = np.arange(n)
        expo = c[None, :] - c[:, None]
        fact = np.array([math.factorial(max(e, 0)) for e in expo.ravel()]).reshape(n, n)
        Fi = np.where(expo >= 0, i ** np.maximum(expo, 0) / fact, 0.0)
        FiG = Fi @ self.G
        return FiG.T @ FiG

    def polynomial_state(self, coefficients: np.ndarray, t: float) -> np.ndarray:
        """The exact state ``[p(t), p'(t), ..., p^(r)(t)]`` of a polynomial.

        Parameters
        ----------
        coefficients : array-like of shape (n_coef,)
            Coefficients in increasing powers of ``t``: ``p(t) = sum_k c_k t^k``.
        t : float
            The time.

        Returns
        -------
        numpy.ndarray of shape (r + 1,)
        """
        coef = as_float_array(coefficients, "coefficients", ndim=1)
        tt = check_real(t, "t")
        p = np.polynomial.Polynomial(coef)
        return np.array([p.deriv(c)(tt) if c else p(tt) for c in range(self.n_states)])
