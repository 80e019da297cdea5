"""Data conditioning by rank-revealing QR in the kernel's feature space, Eq. (9)-(10).

The paper selects a well-conditioned subset of the demonstration data with a rank-revealing QR
factorisation of the state stack :math:`S_t`, Eq. (9),

.. math::

    S_t \\Pi = Q \\begin{pmatrix} R_{11} & R_{12} \\\\ 0 & R_{22} \\end{pmatrix},

keeping the points named by the first ``m`` columns of :math:`\\Pi`, with the guarantee of
Eq. (10), :math:`\\sigma_m(R_{11}) \\ge \\sigma_m(S_t) / l(m, n)`.

Notation and what is computed
-----------------------------
A column-pivoted QR of the raw ``d x n`` state stack can select at most ``d`` points, fewer than a
policy needs. We therefore pivot in the kernel's feature space: let :math:`G` be any factor of the
kernel matrix, :math:`K = G^T G` (its columns are the states mapped to feature space). A
column-pivoted QR of :math:`G` is, step for step, the greedy pivoted Cholesky factorisation of
:math:`K` (``R^T R = \\Pi^T K \\Pi``): the next pivot is the point with the largest residual
(Nyström) variance :math:`d_j = K_{jj} - K_{jS} K_{SS}^{-1} K_{Sj}`. The factor's rows are
computed from kernel columns on demand, so :math:`K` is never formed: ``O(n m^2)`` time and
``O(n m)`` memory. Here :math:`R_{11}^T R_{11} = K_{SS}`, so
:math:`\\sigma_m(R_{11})^2 = \\lambda_{\\min}(K_{SS})` and :math:`\\sigma_m(G)^2 = \\lambda_m(K)`.

The greedy pivoting alone only guarantees a bound exponential in ``m``. ``method="rrqr"`` adds
the strong RRQR refinement of Gu and Eisenstat (1996, Algorithm 4): while some selected point
``i`` and unselected point ``j`` have

.. math::

    \\rho_{ij}^2 = \\left(R_{11}^{-1} R_{12}\\right)_{ij}^2
        + \\left(\\gamma_j(R_{22}) / \\omega_i(R_{11})\\right)^2 > f^2,

swap them (:math:`\\gamma_j` is the norm of column ``j`` of :math:`R_{22}`, i.e.
:math:`\\sqrt{d_j}`; :math:`1/\\omega_i` is the norm of row ``i`` of :math:`R_{11}^{-1}`, i.e.
:math:`\\sqrt{(K_{SS}^{-1})_{ii}}`). Each swap multiplies :math:`|\\det R_{11}|` by
:math:`\\rho_{ij} > f`, so the loop terminates, and at the end, for every ``i <= m``,
:math:`\\sigma_i(R_{11}) \\ge \\sigma_i(G) / \\sqrt{1 + f^2 m (n - m)}`: Eq. (10)
with :math:`l(m, n) = \\sqrt{1 + f^2 m (n - m)}`. Swaps are done with ``O(m n)`` updates of
:math:`K_{SS}^{-1}`, :math:`R_{11}^{-1} R_{12} = K_{SS}^{-1} K_{SN}` and the residuals, never by
refactorising.

Choices where the paper is silent
---------------------------------
* **Size.** ``m`` is set by a target size, by a tolerance on the relative Nyström residual
  ``trace(K - K_{nS} K_{SS}^{-1} K_{Sn}) / trace(K)`` (in ``[0, 1]``; for this kernel, the mean
  residual variance of the candidates relative to the prior variance), or by both (whichever
  stops first). The selection stops early, with ``exhausted=True``, when every remaining point's
  residual variance is below ``1e-12`` of the prior: the data hold no more numerically distinct
  points (repeated or near-repeated states, common in 1 kHz recordings).
* **Filling beyond the numerical rank.** With ``fill``, an exhausted selection of ``r < m``
  points is completed to ``m``: the ``r`` points stay as selected (for strong RRQR they keep
  Eq. (10) as a selection of ``r``), and the other ``m - r`` are drawn at random from the rest
  (``fill="random"``, the data's density: test states of a policy follow the states it is run
  in, not the extremes) or continue the greedy pivoting on the noisy covariance
  (``fill="greedy"``, the points of largest posterior variance). Beyond the rank the kernel
  columns of the added points lie in the span of the ``r`` points' columns, so no rule can
  improve the conditioning of Eq. (10); the added points only add observations. Measured in
  ``benchmarks/bench_conditioning.py`` (``docs/benchmarks/gp.md``).
* **Kernel.** Selection depends on the length scale and, through ``jitter``, on the noise
  relative to ``sigma``; the caller passes states in the kernel's coordinates.
  :class:`~compskill.gp.GPPolicy` standardises the inputs, fits the hyperparameters on a random
  subsample first, selects with them, then refines the hyperparameters on the selected subset
  (see its docstring). It selects on the covariance of the noisy observations,
  ``jitter = (sigma_n / sigma)^2``: on 1 kHz trajectories of a smooth policy the noise-free
  kernel reaches its numerical rank after a few hundred points (measured: 131-193 of 10 000
  states of a simulated arm), after which its residuals are rounding noise; with the noise
  the greedy pivots remain the points of largest posterior variance, and the target size is
  reached. Measured (``benchmarks/bench_conditioning.py``, normalised test RMSE): 0.089 with
  131 points -> 0.079 with 500 on the narrow arm data, 0.383 with 193 -> 0.393 with 500 on
  the wide one; random 500-point subsets: 0.070 and 0.366.
* **Weights.** A per-sample weight ``w_i`` (a demonstration's score) scales column ``i`` of the
  feature-space stack by ``sqrt(w_i)``, i.e. the selection runs on
  :math:`W^{1/2} K W^{1/2}`. The greedy pivot then maximises :math:`w_j d_j`, the information
  observing point ``j`` adds under the weighted noise model :math:`\\sigma_n^2 / w_j` of the fit,
  and the swaps maximise :math:`\\det(W_S K_{SS})`: low-scored demonstrations are picked only
  where they add something that better-scored ones do not. Weights are relative (scaling all of
  them changes nothing).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.linalg import solve_triangular
from threadpoolctl import threadpool_limits

from compskill._validation import (
    as_float_array,
    as_generator,
    check_choice,
    check_int,
    check_real,
)
from compskill.gp.kernels import _check_length_scale

__all__ = ["FILLS", "METHODS", "SubsetResult", "select_subset"]

METHODS = ("rrqr", "pivoted_cholesky", "random")
FILLS = (None, "random", "greedy")
_EXHAUSTED = 1e-12


@dataclass(frozen=True)
class SubsetResult:
    """The outcome of :func:`select_subset`.

    Attributes
    ----------
    indices : ndarray of shape (m,)
        Selected rows of ``X``, in pivot order (after swaps, a swapped-in point takes the place
        of the point it replaced).
    residual : float
        Relative Nyström residual ``trace(K - K_nS K_SS^-1 K_Sn) / trace(K)`` of the subset.
    n_swaps : int
        Strong-RRQR swaps made (0 for the other methods).
    method : str
        The selection method.
    max_rho : float
        Largest Gu-Eisenstat ratio :math:`\\rho_{ij}` left at the end (``nan`` unless
        ``method="rrqr"``); at most ``f`` when ``converged``.
    converged : bool
        For ``"rrqr"``: the strong-RRQR condition holds (``max_rho <= f``); ``False`` only if
        ``max_swaps`` stopped the loop. ``True`` for the other methods.
    exhausted : bool
        The selection stopped before the target because no numerically distinct point was left.
    n_filled : int
        Points added by ``fill`` after the selection was exhausted: the last ``n_filled``
        entries of ``indices`` (0 without ``fill``).
    """

    indices: np.ndarray
    residual: float
    n_swaps: int
    method: str
    max_rho: float
    converged: bool
    exhausted: bool
    n_filled: int = 0

    @property
    def m(self) -> int:
        """Number of selected points."""
        return int(self.indices.shape[0])

    def __repr__(self) -> str:
        return (
            f"SubsetResult(m={self.m}, method={self.method!r}, residual={self.residual:.3g}, "
            f"n_swaps={self.n_swaps}, max_rho={self.max_rho:.3g}, converged={self.converged}, "
            f"exhausted={self.exhausted}, n_filled={self.n_filled})"
        )


class _KernelColumns:
    """Columns of ``W^1/2 K W^1/2 + jitter I`` (unit-amplitude SE kernel) on demand."""

    def __init__(self, Xs: np.ndarray, sqrt_w: np.ndarray, jitter: float) -> None:
        self.Xs = Xs  # states divided by the length scale
        self.sq = np.einsum("ij,ij->i", Xs, Xs)
        self.sqrt_w = sqrt_w
        self.jitter = jitter
        self.diag = sqrt_w * sqrt_w + jitter

    def column(self, p: int, rows: np.ndarray | None = None) -> np.ndarray:
        """Kernel column of point ``p`` over all points (or over ``rows``)."""
        out = self._column(p, rows)
        if self.jitter:
            if rows is None:
                out[p] += self.jitter
            else:
                out[rows == p] += self.jitter
        return out

    def _column(self, p: int, rows: np.ndarray | None) -> np.ndarray:
        X = self.Xs if rows is None else self.Xs[rows]
        sq = self.sq if rows is None else self.sq[rows]
        sw = self.sqrt_w if rows is None else self.sqrt_w[rows]
        out = X @ (2.0 * self.Xs[p])
        out -= sq
        out -= self.sq[p]
        np.minimum(out, 0.0, out=out)
        np.exp(out, out=out)
        out *= sw
        out *= self.sqrt_w[p]
        return out


def _pivoted_cholesky(
    kc: _KernelColumns,
    m_max: int,
    tol: float | None,
    order: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Pivoted Cholesky of the weighted kernel: the pivots of ``order`` first, then greedy.

    With ``order is None`` every pivot is greedy; with ``len(order) >= m_max`` none is (a
    repeated point of ``order`` is skipped). Returns the factor rows ``F`` of shape (m, n)
    (``K ~= F.T @ F``), the pivots, the residual
    diagonal and whether the data were exhausted.
    """
    n = kc.Xs.shape[0]
    d = kc.diag.copy()
    trace = float(d.sum())
    F = np.empty((min(m_max, 256), n))
    piv: list[int] = []
    exhausted = False
    floor = _EXHAUSTED * float(kc.diag.max())
    for j in range(m_max):
        if tol is not None and float(d.sum()) <= tol * trace:
            break
        greedy = order is None or j >= order.shape[0]
        p = int(np.argmax(d)) if greedy else int(order[j])
        dp = float(d[p])
        if dp <= floor:
            if greedy:
                exhausted = True
                break
            continue  # fixed order: a repeated point adds nothing; skip it
        if len(piv) >= F.shape[0]:
            grown = np.empty((min(m_max, 2 * F.shape[0]), n))
            grown[: F.shape[0]] = F
            F = grown
        k = len(piv)
        col = kc.column(p)
        if k:
            col -= F[:k].T @ F[:k, p]
        col /= np.sqrt(dp)
        F[k] = col
        d -= col * col
        np.maximum(d, 0.0, out=d)
        d[p] = 0.0
        piv.append(p)
    k = len(piv)
    return F[:k], np.asarray(piv, dtype=np.intp), d, exhausted


def _strong_rrqr(
    kc: _KernelColumns,
    F: np.ndarray,
    piv: np.ndarray,
    d: np.ndarray,
    f: float,
    max_swaps: int,
) -> tuple[np.ndarray, np.ndarray, int, float]:
    """Gu-Eisenstat swaps from a pivoted Cholesky start; returns (S, d_N, swaps, max rho)."""
    n = F.shape[1]
    m = piv.shape[0]
    mask = np.ones(n, dtype=bool)
    mask[piv] = False
    S = piv.copy()
    N = np.flatnonzero(mask)
    if m == 0 or N.size == 0:
        return S, d[N], 0, 0.0
    R11 = F[:, S]  # upper triangular, R11.T @ R11 = K_SS
    A = solve_triangular(R11, F[:, N], lower=False, check_finite=False)  # K_SS^-1 K_SN
    Rinv = solve_triangular(R11, np.eye(m), lower=False, check_finite=False)
    M = Rinv @ Rinv.T  # K_SS^-1
    dN = d[N].copy()
    f2 = f * f
    swaps = 0
    while True:
        rho2 = A * A
        rho2 += np.outer(np.diag(M), dN)
        flat = int(np.argmax(rho2))
        i, j = divmod(flat, N.size)
        best = float(rho2[i, j])
        if best <= f2 or swaps >= max_swaps:
            return S, dN, swaps, float(np.sqrt(max(best, 0.0)))
        del rho2
        pj = int(N[j])
        # Add point pj: regression of every unselected point on S + {pj}.
        a = A[:, j].copy()
        dj = float(dN[j])
        kN = kc.column(pj, N)
        kS = kc.column(pj, S)
        r = kN - kS @ A  # residual cross-covariance of pj with the unselected points
        b = r / dj
        A -= np.outer(a, b)
        dN -= r * b
        # Remove point S[i] from S + {pj}: its column of the bordered inverse.
        mu_top = M[:, i] + a * (a[i] / dj)
        mu_bot = -a[i] / dj
        mu_ii = float(mu_top[i])
        row_i = A[i].copy()
        coef = mu_top / mu_ii
        A -= np.outer(coef, row_i)
        A[i] = b - (mu_bot / mu_ii) * row_i
        dN += row_i * row_i / mu_ii
        # The removed point becomes unselected column j.
        c = -coef
        c[i] = -mu_bot / mu_ii
        A[:, j] = c
        dN[j] = 1.0 / mu_ii
        np.maximum(dN, 0.0, out=dN)
        # New inverse, with pj in position i.
        Mp = M + np.outer(a, a) / dj
        off = -a / dj
        Mp[i, :] = off
        Mp[:, i] = off
        Mp[i, i] = 1.0 / dj
        mu = mu_top.copy()
        mu[i] = mu_bot
        Mp -= np.outer(mu, mu) / mu_ii
        M = 0.5 * (Mp + Mp.T)
        N[j] = S[i]
        S[i] = pj
        swaps += 1


def select_subset(
    X: Any,
    m: int | None = None,
    *,
    tol: float | None = None,
    length_scale: float | Any = 1.0,
    sample_weight: Any | None = None,
    method: str = "rrqr",
    f: float = 2.0,
    max_swaps: int | None = None,
    jitter: float = 0.0,
    fill: str | None = None,
    fill_jitter: float = 0.0,
    rng: np.random.Generator | int | None = None,
) -> SubsetResult:
    """Select a well-conditioned subset of states for a GP policy, Eq. (9)-(10).

    Parameters
    ----------
    X : array-like of shape (n, n_features)
        Candidate states, in the kernel's coordinates (e.g. standardised).
    m : int, optional
        Target subset size, ``1 <= m <= n``.
    tol : float, optional
        Stop once the relative Nyström residual ``trace(K - K_nS K_SS^-1 K_Sn) / trace(K)`` is
        at most ``tol`` (in ``[0, 1)``). At least one of ``m`` and ``tol`` must be given; with
        both, whichever is reached first stops the selection.
    length_scale : float or array-like of shape (n_features,), default 1.0
        Length scale :math:`l` of the kernel of Eq. (5) (a vector for ARD).
    sample_weight : array-like of shape (n,), optional
        Positive weights; see the module docstring for how they enter.
    method : {"rrqr", "pivoted_cholesky", "random"}, default "rrqr"
        ``"pivoted_cholesky"``: greedy column pivoting in feature space; ``"rrqr"``: the same
        followed by Gu-Eisenstat strong-RRQR swaps, which guarantee Eq. (10) with
        ``l(m, n) = sqrt(1 + f**2 m (n - m))``; ``"random"``: ``m`` points drawn uniformly
        without replacement (a baseline; needs ``m``).
    f : float, default 2.0
        Gu-Eisenstat bound ``f > 1`` (``"rrqr"`` only).
    max_swaps : int, optional
        Cap on the swaps (default ``100 * m``; the loop always terminates, the cap only bounds
        the time on adversarial data).
    jitter : float, default 0.0
        Select on ``W^1/2 K W^1/2 + jitter I`` (``K`` of unit amplitude, weights divided by
        their maximum): the factor is then ``[G W^1/2; sqrt(jitter) I]``, so Eq. (10) holds for
        it. With ``jitter = noise**2 / (sigma**2 max(w))`` this is the weighted covariance of the
        noisy observations the GP conditions on; greedy pivots are then the points of largest
        posterior variance, which stay meaningful beyond the noise-free kernel's numerical rank
        (the selection is never ``exhausted``). ``residual`` refers to this matrix.
    fill : {None, "random", "greedy"}, default None
        What to do when the selection is exhausted (the numerical rank ``r`` of the selection
        matrix is reached) before ``m`` points; needs ``m``. ``None``: stop with ``r`` points.
        ``"random"``: add ``m - r`` of the unselected states drawn uniformly without
        replacement (``rng``; the weights are not used), i.e. following the density of the
        data. ``"greedy"``: continue the greedy pivoted Cholesky from the ``r`` points on
        ``W^1/2 K W^1/2 + fill_jitter I``, each added point having the largest posterior
        variance under noise ``fill_jitter`` given the points before it. Either way the first
        ``r`` indices are those of ``fill=None`` (for ``"rrqr"`` they satisfy the strong-RRQR
        condition and Eq. (10) as a selection of ``r`` points); the filled points lie in their
        numerical span and carry no such guarantee. ``residual`` is that of the ``r`` points
        (filling can only lower it, by less than the exhaustion floor of ``1e-12`` per point).
        Ignored by ``method="random"``.
    fill_jitter : float, default 0.0
        The noise ``fill="greedy"`` selects with, relative to the kernel amplitude (e.g.
        ``noise**2 / (sigma**2 max(w))``); must be positive for ``"greedy"``.
    rng : numpy.random.Generator or int, optional
        Randomness for ``"random"`` and ``fill="random"``.

    Returns
    -------
    SubsetResult

    Raises
    ------
    ValueError
        If ``X`` is not a finite 2-D array, ``m`` is not in ``[1, n]``, neither ``m`` nor
        ``tol`` is given, ``method="random"`` is asked without ``m``, the weights are not
        positive and finite with one per state, ``f <= 1``, ``fill`` is not one of
        :data:`FILLS` or is given without ``m``, or ``fill="greedy"`` has no positive
        ``fill_jitter``.
    """
    Xa = as_float_array(X, "X", ndim=2)
    n = Xa.shape[0]
    if n == 0:
        raise ValueError("X: expected at least one state, got shape (0, ...)")
    method = check_choice(method, "method", METHODS)
    if m is None and tol is None:
        raise ValueError("m, tol: expected a target size m, a residual tolerance tol or both")
    if m is not None:
        m = check_int(m, "m", low=1)
        if m > n:
            raise ValueError(f"m: must be <= the number of states n={n}, got {m}")
    if tol is not None:
        tol = check_real(tol, "tol", low=0.0, high=1.0, high_open=True)
    if method == "random" and m is None:
        raise ValueError("m: method='random' needs a target size m, got None")
    f = check_real(f, "f", low=1.0, low_open=True)
    m_max = n if m is None else m
    if max_swaps is None:
        max_swaps = 100 * m_max
    max_swaps = check_int(max_swaps, "max_swaps", low=0)
    jitter = check_real(jitter, "jitter", low=0.0)
    fill = check_choice(fill, "fill", FILLS)
    fill_jitter = check_real(fill_jitter, "fill_jitter", low=0.0)
    if fill is not None and m is None:
        raise ValueError(f"m: fill={fill!r} fills up to a target size m, got None")
    if fill == "greedy" and fill_jitter == 0.0:
        raise ValueError(
            "fill_jitter: fill='greedy' needs a positive noise to select with beyond the "
            "numerical rank (e.g. noise**2 / sigma**2), got 0.0"
        )
    ls = _check_length_scale(length_scale, Xa.shape[1])
    if sample_weight is None:
        sqrt_w = np.ones(n)
    else:
        w = as_float_array(sample_weight, "sample_weight", shape=(n,))
        if np.any(w <= 0):
            raise ValueError(
                f"sample_weight: expected positive weights, got minimum {float(w.min())!r}"
            )
        sqrt_w = np.sqrt(w / w.max())
    gen = as_generator(rng, "rng") if "random" in (method, fill) else None
    kc = _KernelColumns(Xa / ls, sqrt_w, jitter)
    # The work is matrix-vector products, memory-bound: BLAS threads gain little and lose 10x
    # on a loaded machine (measured on 2 cores: 0.06 s single-threaded against 0.6-1.0 s).
    with threadpool_limits(limits=1, user_api="blas"):
        res = _select(kc, m_max, tol, method, f, max_swaps, gen)
        if fill is None or method == "random" or not res.exhausted:
            return res
        return _fill(kc, res, m_max, fill, fill_jitter, gen)


def _select(
    kc: _KernelColumns,
    m_max: int,
    tol: float | None,
    method: str,
    f: float,
    max_swaps: int,
    gen: np.random.Generator | None,
) -> SubsetResult:
    n = kc.Xs.shape[0]
    trace = float(kc.diag.sum())
    if method == "random":
        assert gen is not None  # select_subset makes one for method="random"
        idx = np.sort(gen.choice(n, size=m_max, replace=False))
        _, _, d, _ = _pivoted_cholesky(kc, m_max, None, order=idx)
        return SubsetResult(idx, float(d.sum()) / trace, 0, method, float("nan"), True, False)
    F, piv, d, exhausted = _pivoted_cholesky(kc, m_max, tol, order=None)
    if method == "pivoted_cholesky":
        return SubsetResult(piv, float(d.sum()) / trace, 0, method, float("nan"), True, exhausted)
    S, dN, n_swaps, max_rho = _strong_rrqr(kc, F, piv, d, f, max_swaps)
    return SubsetResult(
        S, float(dN.sum()) / trace, n_swaps, method, max_rho, max_rho <= f, exhausted
    )


def _fill(
    kc: _KernelColumns,
    res: SubsetResult,
    m: int,
    fill: str,
    fill_jitter: float,
    gen: np.random.Generator | None,
) -> SubsetResult:
    """Complete an exhausted selection of ``r`` points to ``m`` (``fill`` of select_subset)."""
    n = kc.Xs.shape[0]
    S = res.indices
    unselected = np.ones(n, dtype=bool)
    unselected[S] = False
    if fill == "random":
        assert gen is not None  # select_subset makes one for fill="random"
        added = gen.choice(np.flatnonzero(unselected), size=m - S.shape[0], replace=False)
    else:
        noisy = _KernelColumns(kc.Xs, kc.sqrt_w, kc.jitter + fill_jitter)
        _, piv, _, _ = _pivoted_cholesky(noisy, m, None, order=S)
        added = piv[unselected[piv]]  # the greedy pivots after the forced ones
    added = np.asarray(added, dtype=np.intp)
    return replace(res, indices=np.concatenate([S, added]), n_filled=int(added.shape[0]))
