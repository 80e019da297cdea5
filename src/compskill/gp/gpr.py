"""Gaussian-process policies: state -> control regression on conditioned, weighted data.

:class:`GPPolicy` is the paper's learning from demonstration (Section II-B): the kernel of
Eq. (5), the posterior mean of Eq. (8) on a subset selected by RRQR data conditioning (Eq. (9)-
(10), :mod:`compskill.gp.conditioning`), and per-sample weights that let low-scored
demonstrations count less. It follows scikit-learn's estimator conventions.

Model
-----
Inputs are standardised inside (``Z = (X - X_mean_) / X_scale_``) so that one isotropic length
scale, as in Eq. (5), suits inputs of different units; outputs are centred and scaled per
component (``Y = (y - y_mean_) / y_scale_``). All ``k`` outputs share the hyperparameters
``sigma, l, sigma_n`` (fitted on the summed log marginal likelihood of the scaled outputs): one
Cholesky factor serves every output, which makes fitting and queries as cheap as for one output.
Sample ``i`` with weight ``w_i`` has noise variance ``sigma_n**2 / w_i``.

The fit, in order:

1. hyperparameters (if ``optimize``): maximise the log marginal likelihood with analytic
   gradients (L-BFGS-B, ``n_restarts`` seeded restarts) on a random subsample of at most
   ``max_fit_points`` points (all points when there are fewer);
2. conditioning: select the subset with :func:`~compskill.gp.select_subset` using the fitted
   length scale, the weights and the fitted noise, i.e. on the weighted covariance of the noisy
   observations ``W^1/2 (K + noise**2 W^-1) W^1/2`` (``jitter = (noise / sigma)**2 / max(w)``);
3. refinement (if ``optimize`` and the subset is not the subsample and has at most
   ``max_fit_points`` points): L-BFGS-B on the subset, because the subset is the data the
   policy is conditioned on, started from step 1's optimum and from ``n_restarts`` seeded
   restarts (the best optimum kept). Step 1's optimum alone is a poor start where the data are
   nearly noise-free: its noise sits at the lower bound, the subset's covariance is then
   numerically singular, and from there the optimiser may end in the "everything is noise"
   optimum (length scale at its lower bound, the policy a constant), far below what a
   restart finds; measured on a new user's Gymnasium pendulum, a balance policy that did
   nothing in 3 of 12 fits (``docs/practice.md``);
4. the exact GP on the subset: ``L_`` = Cholesky of ``K_SS + sigma_n**2 diag(1 / w_S)`` and
   ``alpha_ = K_y^-1 Y_S``.

The paper does not say which hyperparameters the selection uses; a first fit on a random
subsample is cheap (``O(max_fit_points^3)`` per step, independent of ``n``) and random subsamples
estimate length scales without bias, while refitting on the subset keeps the noise level
consistent with the data finally used.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from scipy.linalg import LinAlgError, cho_solve, cholesky, solve_triangular
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from compskill._validation import (
    as_float_array,
    as_generator,
    check_choice,
    check_int,
    check_real,
)
from compskill.gp._likelihood import fit_hyperparameters, log_marginal_likelihood
from compskill.gp.conditioning import FILLS, SubsetResult, select_subset
from compskill.gp.kernels import _check_length_scale, se_kernel

__all__ = ["CONDITIONING", "GPPolicy"]

CONDITIONING = ("rrqr", "pivoted_cholesky", "random", "none")

# scikit-learn estimator checks that do not apply to GPPolicy, with the reason: pass as
# ``expected_failed_checks`` to ``check_estimator`` / ``parametrize_with_checks``.
_EXPECTED_FAILED_CHECKS = {
    "check_sample_weight_equivalence_on_dense_data": (
        "sample_weight is a noise precision (sample i has noise variance noise**2 / w_i), not "
        "a repetition count: a zero weight is rejected (infinite noise), and the "
        "standardisation of X and y, the marginal-likelihood fit of the hyperparameters and "
        "the subset selection count points, so weight k is not k repeated points (only the "
        "posterior of fixed hyperparameters on unstandardised data is equivalent)"
    ),
}


def _standardise(A: np.ndarray, on: bool) -> tuple[np.ndarray, np.ndarray]:
    if not on:
        return np.zeros(A.shape[1]), np.ones(A.shape[1])
    mean = A.mean(axis=0)
    scale = A.std(axis=0)
    scale[scale <= 1e-12 * np.maximum(1.0, np.abs(mean))] = 1.0
    return mean, scale


def _cholesky_or_explain(Ky: np.ndarray, noise: float) -> np.ndarray:
    try:
        return cholesky(Ky, lower=True, check_finite=False)
    except LinAlgError as exc:
        raise LinAlgError(
            f"The covariance K + noise**2 * diag(1 / sample_weight) of the {Ky.shape[0]} "
            f"selected points is not positive definite (noise={noise:.3g} in standardised "
            "units). Try: raise `noise` (or give sample weights closer to 1); enable data "
            "conditioning (conditioning='rrqr' with n_subset or subset_tol), which drops "
            "near-duplicate states; or remove duplicate points."
        ) from exc


class GPPolicy(RegressorMixin, BaseEstimator):
    """A Gaussian-process policy from state to control, Eq. (5)-(10).

    Parameters
    ----------
    sigma : float, default 1.0
        Kernel amplitude :math:`\\sigma` of Eq. (5), in units of the scaled outputs; the initial
        value when ``optimize``.
    length_scale : float or array-like of shape (n_features,), default 1.0
        Distance scale :math:`l` of Eq. (5) on the standardised inputs (a vector needs
        ``ard=True``); the initial value when ``optimize``.
    noise : float, default 0.1
        Noise level :math:`\\sigma_n` (standard deviation) in scaled output units; the initial
        value when ``optimize``.
    optimize : bool, default True
        Fit ``sigma``, ``length_scale`` and ``noise`` by maximising the log marginal likelihood.
    n_restarts : int, default 2
        Random restarts of the optimiser beyond the start at the given values, in the first
        fit and in the refinement on the subset.
    noisy_selection : bool, default True
        Select on the covariance of the noisy observations (step 2 of the fit); ``False``
        selects on the noise-free kernel, as the paper's RRQR of the state stack does (the
        selection may then stop below ``n_subset`` at the kernel's numerical rank).
    subset_fill : {None, "random", "greedy"}, default None
        When the selection stops at the numerical rank below ``n_subset`` (only possible with
        ``noisy_selection=False``), complete it to ``n_subset`` points: ``"random"`` draws the
        rest uniformly from the unselected samples, ``"greedy"`` continues the pivoting on the
        noisy covariance (``fill`` of :func:`~compskill.gp.select_subset`, with
        ``fill_jitter = (noise / sigma)**2 / max(w)``); ``None`` keeps the smaller subset.
    noise_bounds : (float, float), default (1e-4, 10.0)
        Search range of ``noise`` (scaled output units). The lower end is a floor against
        numerically singular covariances on densely sampled (1 kHz) data; lower it for data
        that are truly noise-free. ``sigma`` is searched in [1e-2, 1e2] and ``length_scale`` in
        [1e-2, 1e3].
    ard : bool, default False
        One length scale per input (beyond the paper's isotropic Eq. (5)).
    n_subset : int, optional
        Target number ``m`` of conditioned points (``1 <= m <= n_samples``).
    subset_tol : float, optional
        Stop the selection when the relative Nyström residual drops to this value (see
        :func:`~compskill.gp.select_subset`). With neither ``n_subset`` nor ``subset_tol`` the
        policy uses all points.
    conditioning : {"rrqr", "pivoted_cholesky", "random", "none"}, default "rrqr"
        Subset selection method; ``"none"`` uses all points (then ``n_subset`` and
        ``subset_tol`` must be ``None``).
    rrqr_f : float, default 2.0
        Gu-Eisenstat bound ``f > 1`` of the strong RRQR.
    max_fit_points : int, default 500
        Optimise the hyperparameters on at most this many points.
    normalize_X : bool, default True
        Standardise the inputs (mean 0, standard deviation 1 per feature).
    normalize_y : bool, default True
        Centre and scale each output.
    random_state : numpy.random.Generator or int, optional
        Randomness of the subsample, the restarts and ``conditioning="random"``. An int makes
        every fit reproducible; a generator is consumed (successive fits differ).

    Attributes
    ----------
    n_features_in_ : int
        Number of features of the training ``X``.
    feature_names_in_ : ndarray of shape (n_features,)
        Column names of the training ``X``; only set when they were all strings (a data
        frame).
    n_outputs_ : int
        Number of outputs (1 for 1-D ``y``).
    X_mean_, X_scale_ : ndarray of shape (n_features,)
    y_mean_, y_scale_ : ndarray of shape (n_outputs,)
    subset_indices_ : ndarray of shape (m,)
        Rows of the training ``X`` the policy is conditioned on.
    subset_ : SubsetResult or None
        The selection's report (``None`` when all points are used).
    selection_length_scale_ : float, ndarray of shape (n_features,) or None
        The length scale the selection used (step 2 above; ``None`` without selection).
    selection_jitter_ : float or None
        The ``jitter`` the selection used.
    X_train_ : ndarray of shape (m, n_features)
        The selected states, standardised.
    y_train_ : ndarray of shape (m, n_outputs)
        The selected controls, centred and scaled.
    weights_ : ndarray of shape (m,)
        The selected samples' weights.
    sigma_, length_scale_, noise_ : float (``length_scale_`` an array with ARD)
        The hyperparameters used.
    L_ : ndarray of shape (m, m)
        Lower Cholesky factor of ``K_SS + noise_**2 * diag(1 / weights_)``.
    alpha_ : ndarray of shape (m, n_outputs)
        ``K_y^-1 y_train_``, the weights of Eq. (8).
    log_marginal_likelihood_value_ : float
        Of ``y_train_`` under the fitted hyperparameters.

    Notes
    -----
    The estimator passes scikit-learn's ``check_estimator`` (run by the test suite) except the
    checks listed, each with the reason it does not apply, in the module's
    ``_EXPECTED_FAILED_CHECKS``. Its tags declare multi-output support.
    """

    def __init__(
        self,
        *,
        sigma: float = 1.0,
        length_scale: float | Any = 1.0,
        noise: float = 0.1,
        optimize: bool = True,
        n_restarts: int = 2,
        noise_bounds: tuple[float, float] = (1e-4, 10.0),
        ard: bool = False,
        n_subset: int | None = None,
        subset_tol: float | None = None,
        conditioning: str = "rrqr",
        rrqr_f: float = 2.0,
        noisy_selection: bool = True,
        subset_fill: str | None = None,
        max_fit_points: int = 500,
        normalize_X: bool = True,
        normalize_y: bool = True,
        random_state: np.random.Generator | int | None = None,
    ) -> None:
        self.sigma = sigma
        self.length_scale = length_scale
        self.noise = noise
        self.optimize = optimize
        self.n_restarts = n_restarts
        self.noise_bounds = noise_bounds
        self.ard = ard
        self.n_subset = n_subset
        self.subset_tol = subset_tol
        self.conditioning = conditioning
        self.rrqr_f = rrqr_f
        self.noisy_selection = noisy_selection
        self.subset_fill = subset_fill
        self.max_fit_points = max_fit_points
        self.normalize_X = normalize_X
        self.normalize_y = normalize_y
        self.random_state = random_state

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags

    # ------------------------------------------------------------------ fit
    def _check_params(self, n: int, d: int) -> dict[str, Any]:
        p: dict[str, Any] = {}
        p["sigma"] = check_real(self.sigma, "sigma", low=0.0, low_open=True)
        p["noise"] = check_real(self.noise, "noise", low=0.0, low_open=True)
        ls = _check_length_scale(self.length_scale, d)
        if np.ndim(ls) == 1 and self.ard is False:
            raise ValueError(
                "length_scale: a vector of length scales needs ard=True, got ard=False"
            )
        p["length_scale"] = np.full(d, ls) if self.ard and np.ndim(ls) == 0 else ls
        for flag in ("optimize", "ard", "normalize_X", "normalize_y", "noisy_selection"):
            value = getattr(self, flag)
            if not isinstance(value, bool | np.bool_):
                raise TypeError(f"{flag}: expected a bool, got {value!r}")
        p["optimize"] = bool(self.optimize)
        p["n_restarts"] = check_int(self.n_restarts, "n_restarts", low=0)
        nb = as_float_array(self.noise_bounds, "noise_bounds", shape=(2,))
        if not 0 < nb[0] < nb[1]:
            raise ValueError(
                f"noise_bounds: expected 0 < low < high, got {tuple(float(v) for v in nb)}"
            )
        p["noise_bounds"] = (float(nb[0]), float(nb[1]))
        p["max_fit_points"] = check_int(self.max_fit_points, "max_fit_points", low=2)
        p["conditioning"] = check_choice(self.conditioning, "conditioning", CONDITIONING)
        p["subset_fill"] = check_choice(self.subset_fill, "subset_fill", FILLS)
        p["rrqr_f"] = check_real(self.rrqr_f, "rrqr_f", low=1.0, low_open=True)
        m = self.n_subset
        if m is not None:
            m = check_int(m, "n_subset", low=1)
            if m > n:
                raise ValueError(f"n_subset: must be <= the number of samples n={n}, got {m}")
        tol = self.subset_tol
        if tol is not None:
            tol = check_real(tol, "subset_tol", low=0.0, high=1.0, high_open=True)
        if p["conditioning"] == "none" and (m is not None or tol is not None):
            raise ValueError(
                "conditioning: 'none' uses all points; set n_subset=None and subset_tol=None "
                f"or choose a method, got n_subset={m!r}, subset_tol={tol!r}"
            )
        if p["conditioning"] == "random" and m is None and tol is not None:
            raise ValueError("n_subset: conditioning='random' needs n_subset, got None")
        if p["subset_fill"] is not None and m is None and p["conditioning"] != "none":
            raise ValueError(
                f"n_subset: subset_fill={p['subset_fill']!r} fills up to n_subset, got None"
            )
        p["n_subset"], p["subset_tol"] = m, tol
        return p

    def fit(self, X: Any, y: Any, sample_weight: Any | None = None) -> GPPolicy:
        """Fit the policy to states ``X`` and controls ``y``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            States (converted to float64; sparse, complex and non-numeric input is rejected).
        y : array-like of shape (n_samples,) or (n_samples, n_outputs)
            Controls (targets). With 1-D ``y``, :meth:`predict` returns 1-D arrays; a column
            ``(n_samples, 1)`` is kept 2-D.
        sample_weight : array-like of shape (n_samples,), optional
            Positive finite weights; sample ``i`` gets noise variance ``noise**2 / w_i`` (so a
            weight is a noise precision, not a repetition count, and zero is rejected).

        Returns
        -------
        self : GPPolicy

        Raises
        ------
        ValueError
            If the shapes disagree, ``X`` has no sample or no feature, ``y`` is missing, the
            data hold NaN or infinite values, a weight is not positive, or a constructor
            parameter is out of range (``n_subset > n_samples``...).
        TypeError
            If ``X`` is sparse or ``X``, ``y`` cannot be converted to numbers.
        numpy.linalg.LinAlgError
            If the covariance of the selected points is not positive definite (the message
            says what to change).
        """
        # Sets n_features_in_ (and feature_names_in_ for data frames); checks X and y.
        Xa, ya = validate_data(self, X, y, dtype=np.float64, multi_output=True, y_numeric=True)
        ya = np.asarray(ya, dtype=np.float64)
        n, d = Xa.shape
        y2 = ya.reshape(n, -1)
        if sample_weight is None:
            w = np.ones(n)
        else:
            w = as_float_array(sample_weight, "sample_weight", shape=(n,))
            if np.any(w <= 0):
                zero = " (a zero weight would mean infinite noise)" if w.min() == 0 else ""
                raise ValueError(
                    "sample_weight: expected positive weights, got minimum "
                    f"{float(w.min())!r} at index {int(np.argmin(w))}{zero}"
                )
        p = self._check_params(n, d)
        rng = as_generator(self.random_state, "random_state")

        X_mean, X_scale = _standardise(Xa, self.normalize_X)
        y_mean, y_scale = _standardise(y2, self.normalize_y)
        Z = (Xa - X_mean) / X_scale
        Y = (y2 - y_mean) / y_scale
        inv_w = 1.0 / w
        ls = p["length_scale"]
        theta = np.concatenate(
            ([np.log(p["sigma"])], np.log(np.atleast_1d(ls)), [np.log(p["noise"])])
        )

        fit_idx = np.arange(n)
        if p["optimize"]:
            if n > p["max_fit_points"]:
                fit_idx = np.sort(rng.choice(n, size=p["max_fit_points"], replace=False))
            theta, _ = fit_hyperparameters(
                theta,
                Z[fit_idx],
                Y[fit_idx],
                inv_w[fit_idx],
                p["n_restarts"],
                rng,
                p["noise_bounds"],
            )

        subset: SubsetResult | None = None
        S = np.arange(n)
        selection_ls = selection_jitter = None
        if p["conditioning"] != "none" and (
            p["n_subset"] is not None or p["subset_tol"] is not None
        ):
            selection_ls = np.exp(theta[1:-1]) if self.ard else float(np.exp(theta[1]))
            rel_noise = float(np.exp(2.0 * (theta[-1] - theta[0])))  # (noise / sigma)^2
            selection_jitter = rel_noise / float(w.max()) if self.noisy_selection else 0.0
            subset = select_subset(
                Z,
                p["n_subset"],
                tol=p["subset_tol"],
                length_scale=selection_ls,
                sample_weight=w,
                method=p["conditioning"],
                f=p["rrqr_f"],
                jitter=selection_jitter,
                fill=p["subset_fill"],
                fill_jitter=rel_noise / float(w.max()),
                rng=rng,
            )
            S = subset.indices
            if (
                p["optimize"]
                and S.shape[0] <= p["max_fit_points"]
                and not np.array_equal(np.sort(S), fit_idx)
            ):
                theta, _ = fit_hyperparameters(
                    theta, Z[S], Y[S], inv_w[S], p["n_restarts"], rng, p["noise_bounds"]
                )

        sigma = float(np.exp(theta[0]))
        length_scale = np.exp(theta[1:-1]) if self.ard else float(np.exp(theta[1]))
        noise = float(np.exp(theta[-1]))
        Zs, Ys, ws = Z[S], Y[S], w[S]
        Ky = se_kernel(Zs, sigma=sigma, length_scale=length_scale)
        Ky[np.diag_indices_from(Ky)] += noise * noise / ws
        L = _cholesky_or_explain(Ky, noise)
        alpha = cho_solve((L, True), Ys, check_finite=False)

        self.n_outputs_ = y2.shape[1]
        self._y_1d = ya.ndim == 1
        self.X_mean_, self.X_scale_ = X_mean, X_scale
        self.y_mean_, self.y_scale_ = y_mean, y_scale
        self.subset_indices_ = np.asarray(S, dtype=np.intp)
        self.subset_ = subset
        self.selection_length_scale_ = selection_ls
        self.selection_jitter_ = selection_jitter
        self.X_train_, self.y_train_, self.weights_ = Zs, Ys, ws
        self.sigma_, self.length_scale_, self.noise_ = sigma, length_scale, noise
        self.L_, self.alpha_ = L, alpha
        self.log_marginal_likelihood_value_ = log_marginal_likelihood(
            theta, Zs, Ys, 1.0 / ws, eval_gradient=False
        )[0]
        return self

    # -------------------------------------------------------------- predict
    def predict(
        self, X: Any, return_std: bool = False, return_cov: bool = False
    ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Posterior mean of Eq. (8), optionally with its standard deviation or covariance.

        The reference implementation; :meth:`compile` gives the fast single-state path.

        Parameters
        ----------
        X : array-like of shape (n_queries, n_features)
            Query states.
        return_std : bool, default False
            Also return the posterior standard deviation of the latent function (no noise).
        return_cov : bool, default False
            Also return the posterior covariance of the latent function.

        Returns
        -------
        y_mean : ndarray of shape (n_queries,) or (n_queries, n_outputs)
            1-D when the training ``y`` was 1-D, else 2-D.
        y_std : ndarray of shape (n_queries,) or (n_queries, n_outputs), optional
            Returned with ``return_std``.
        y_cov : ndarray of shape (n_queries, n_queries) or (n_queries, n_queries, n_outputs)
            Returned with ``return_cov``.

        Raises
        ------
        sklearn.exceptions.NotFittedError
            If the policy has not been fitted.
        ValueError
            If ``X`` is not 2-D, has another number of features than the training ``X`` or
            non-finite values, or both ``return_std`` and ``return_cov`` are asked.
        TypeError
            If ``X`` is sparse or cannot be converted to numbers.
        """
        check_is_fitted(self, "alpha_")
        if return_std and return_cov:
            raise ValueError("return_std, return_cov: at most one may be True, got both")
        Xq = validate_data(self, X, reset=False, dtype=np.float64, ensure_min_samples=0)
        Zq = (Xq - self.X_mean_) / self.X_scale_
        Ks = se_kernel(Zq, self.X_train_, sigma=self.sigma_, length_scale=self.length_scale_)
        mean = (Ks @ self.alpha_) * self.y_scale_ + self.y_mean_
        if self._y_1d:
            mean = mean[:, 0]
        if not (return_std or return_cov):
            return mean
        V = solve_triangular(self.L_, Ks.T, lower=True, check_finite=False)
        if return_std:
            var = self.sigma_**2 - np.einsum("ij,ij->j", V, V)
            np.maximum(var, 0.0, out=var)
            std = np.sqrt(var)[:, None] * self.y_scale_
            return mean, (std[:, 0] if self._y_1d else std)
        cov = se_kernel(Zq, sigma=self.sigma_, length_scale=self.length_scale_) - V.T @ V
        cov_k = cov[:, :, None] * (self.y_scale_**2)
        return mean, (cov_k[:, :, 0] if self._y_1d else cov_k)

    # ---------------------------------------------------- compile, save/load
    def compile(self) -> Any:
        """Return a :class:`~compskill.gp.CompiledGPPolicy` for single-state queries.

        Raises
        ------
        sklearn.exceptions.NotFittedError
            If the policy has not been fitted.
        """
        from compskill.gp.policy import CompiledGPPolicy

        return CompiledGPPolicy(self)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Save the fitted policy to one NPZ file (arrays plus JSON metadata), atomically.

        Raises
        ------
        sklearn.exceptions.NotFittedError
            If the policy has not been fitted.
        """
        from compskill.gp._persist import save_policy

        save_policy(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> GPPolicy:
        """Load a policy written by :meth:`save`.

        Raises
        ------
        FileNotFoundError
            If ``path`` does not exist.
        ValueError
            If the file is not a compskill GP policy or has another format version.
        """
        from compskill.gp._persist import load_policy

        return load_policy(path)
