"""Log marginal likelihood of the weighted GP and its analytic gradient; hyperparameter search.

The model (Eq. (5)-(8) with per-sample noise): outputs ``Y`` of shape (n, k), each column an
independent GP with the shared kernel of Eq. (5) and noise variance ``sigma_n**2 / w_i`` on sample
``i``. With ``K_y = K + sigma_n**2 diag(1 / w)`` and ``alpha = K_y^-1 Y``,

.. math::

    \\log p(Y) = -\\tfrac12 \\operatorname{tr}(Y^T \\alpha) - k \\sum_i \\log L_{ii}
                 - \\tfrac{n k}{2} \\log 2\\pi,

    \\frac{\\partial \\log p}{\\partial \\theta}
        = \\tfrac12 \\operatorname{tr}\\left((\\alpha\\alpha^T - k K_y^{-1})
          \\frac{\\partial K_y}{\\partial \\theta}\\right).

Hyperparameters are searched in log space, ``theta = [log sigma, log l (1 or d entries),
log sigma_n]``.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_solve
from scipy.linalg.lapack import dpotrf, dpotri
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from compskill.gp.kernels import _scaled_sqdist

__all__ = ["BOUNDS", "NOISE_BOUNDS", "fit_hyperparameters", "log_marginal_likelihood"]

#: Search bounds (standardised units) for sigma and the length scale; the noise bounds are a
#: parameter of the search (``GPPolicy(noise_bounds=...)``), by default :data:`NOISE_BOUNDS`.
BOUNDS = {"sigma": (1e-2, 1e2), "length_scale": (1e-2, 1e3)}
NOISE_BOUNDS = (1e-4, 1e1)


def _split(theta: np.ndarray) -> tuple[float, np.ndarray, float]:
    return float(np.exp(theta[0])), np.exp(theta[1:-1]), float(np.exp(theta[-1]))


class _Data:
    """Squared distances precomputed once per optimisation (they do not depend on theta)."""

    def __init__(self, Z: np.ndarray, Y: np.ndarray, inv_w: np.ndarray, n_ls: int) -> None:
        self.Y, self.inv_w = Y, inv_w
        if n_ls == 1:
            self.D2 = _scaled_sqdist(Z, Z)  # |z_i - z_j|^2
            self.diff2 = None
        else:
            diff = Z.T[:, :, None] - Z.T[:, None, :]
            self.diff2 = diff * diff  # (d, n, n): (z_ik - z_jk)^2
            self.D2 = None


def _lml(theta: np.ndarray, data: _Data, eval_gradient: bool) -> tuple[float, np.ndarray]:
    sigma, ls, noise = _split(theta)
    Y, inv_w = data.Y, data.inv_w
    n, k = Y.shape
    if data.diff2 is None:
        D2 = data.D2 / (ls[0] * ls[0])
    else:
        D2 = np.tensordot(1.0 / (ls * ls), data.diff2, axes=1)
    Kf = np.exp(-D2)
    Kf *= sigma * sigma
    Ky = Kf.copy()
    Ky[np.diag_indices(n)] += noise * noise * inv_w
    grad = np.zeros_like(theta)
    L, info = dpotrf(Ky, lower=1, clean=1, overwrite_a=1)
    if info != 0:
        return -np.inf, grad
    alpha = cho_solve((L, True), Y, check_finite=False)
    lml = (
        -0.5 * float(np.sum(Y * alpha))
        - k * float(np.sum(np.log(np.diag(L))))
        - 0.5 * n * k * np.log(2.0 * np.pi)
    )
    if not eval_gradient:
        return lml, grad
    Kinv, info = dpotri(L, lower=1)
    if info != 0:
        return -np.inf, grad
    Kinv = np.tril(Kinv) + np.tril(Kinv, -1).T
    W = alpha @ alpha.T
    W -= k * Kinv
    WK = W * Kf
    grad[0] = float(WK.sum())
    if data.diff2 is None:
        grad[1] = float(np.sum(WK * D2))
    else:
        grad[1:-1] = np.tensordot(data.diff2, WK, axes=([1, 2], [0, 1])) / (ls * ls)
    grad[-1] = noise * noise * float(np.sum(np.diag(W) * inv_w))
    return lml, grad


def log_marginal_likelihood(
    theta: np.ndarray,
    Z: np.ndarray,
    Y: np.ndarray,
    inv_w: np.ndarray,
    *,
    eval_gradient: bool = True,
) -> tuple[float, np.ndarray]:
    """Log marginal likelihood of ``Y`` given ``Z`` and its gradient with respect to ``theta``.

    Parameters
    ----------
    theta : ndarray of shape (2 + n_ls,)
        ``[log sigma, log l_1..l_n_ls, log sigma_n]``; ``n_ls`` is 1 (isotropic, Eq. (5)) or the
        number of features (ARD).
    Z : ndarray of shape (n, d)
        Inputs (standardised).
    Y : ndarray of shape (n, k)
        Outputs (centred and scaled).
    inv_w : ndarray of shape (n,)
        Inverse sample weights: sample ``i`` has noise variance ``sigma_n**2 * inv_w[i]``.
    eval_gradient : bool, default True

    Returns
    -------
    lml : float
        ``-inf`` if the covariance is not positive definite.
    grad : ndarray of shape (2 + n_ls,)
        Zeros unless ``eval_gradient``.
    """
    theta = np.asarray(theta, dtype=float)
    return _lml(theta, _Data(Z, Y, inv_w, theta.shape[0] - 2), eval_gradient)


def _log_bounds(n_ls: int, noise_bounds: tuple[float, float]) -> list[tuple[float, float]]:
    b = [np.log(BOUNDS["sigma"])]
    b += [np.log(BOUNDS["length_scale"])] * n_ls
    b += [np.log(noise_bounds)]
    return [(float(lo), float(hi)) for lo, hi in b]


def fit_hyperparameters(
    theta0: np.ndarray,
    Z: np.ndarray,
    Y: np.ndarray,
    inv_w: np.ndarray,
    n_restarts: int,
    rng: np.random.Generator,
    noise_bounds: tuple[float, float] = NOISE_BOUNDS,
) -> tuple[np.ndarray, float]:
    """Maximise :func:`log_marginal_likelihood` with L-BFGS-B from ``theta0`` and restarts.

    Restarts draw ``sigma`` log-uniformly in [0.3, 3], ``l`` in [0.3, 3] * sqrt(d) (the scale
    of distances between standardised inputs) and ``sigma_n`` in [1e-3, 0.3].

    Returns
    -------
    theta : ndarray
        The best optimum found (within :data:`BOUNDS` and ``noise_bounds``).
    lml : float
        Its log marginal likelihood.
    """
    bounds = _log_bounds(theta0.shape[0] - 2, noise_bounds)
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    starts = [np.clip(theta0, lo, hi)]
    d = Z.shape[1]
    for _ in range(n_restarts):
        t = np.empty_like(theta0)
        t[0] = rng.uniform(np.log(0.3), np.log(3.0))
        t[1:-1] = rng.uniform(np.log(0.3), np.log(3.0), size=theta0.shape[0] - 2) + 0.5 * np.log(d)
        t[-1] = rng.uniform(np.log(1e-3), np.log(0.3))
        starts.append(np.clip(t, lo, hi))

    data = _Data(Z, Y, inv_w, theta0.shape[0] - 2)

    def objective(t: np.ndarray) -> tuple[float, np.ndarray]:
        lml, g = _lml(t, data, True)
        if not np.isfinite(lml):
            return 1e300, np.zeros_like(t)
        return -lml, -g

    best_t, best_v = starts[0], -np.inf
    # Small dense factorisations: BLAS threads cost more than they bring (measured 20x slower
    # Cholesky at n = 500 with 2 OpenBLAS threads on a loaded 2-core machine).
    with threadpool_limits(limits=1, user_api="blas"):
        for t0 in starts:
            res = minimize(objective, t0, jac=True, method="L-BFGS-B", bounds=bounds)
            t = np.clip(res.x, lo, hi)
            v, _ = _lml(t, data, False)
            if v > best_v:
                best_t, best_v = t, v
    return best_t, float(best_v)
