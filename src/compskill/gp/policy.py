"""A fitted GP policy compiled for single-state queries in a 1 kHz control loop.

At the sizes of a policy (m of a few hundred points, d ~ 12 inputs, k ~ 6 outputs) the cost of
Eq. (8) for one state is dominated by Python and numpy call overhead, not by arithmetic. The
compiled path therefore folds everything it can into precomputed arrays and makes seven numpy
calls per query, all into preallocated buffers:

* ``q = (x - X_mean) / (X_scale * l)`` (two ufuncs with ``out=``) and ``|q|^2`` (one dot);
* one matrix-vector product ``B @ [q, 1, |q|^2]`` with ``B = [2 P, -|P|^2, -1]`` stacked over the
  subset's scaled points ``P`` (row ``m`` is zero), giving ``-|q - p_i|^2`` exactly in one
  call, without the overflow a factored ``exp(-|q|^2) exp(2 P q)`` would risk far from the data;
* ``exp`` in place;
* one product with ``A = [sigma^2 alpha * y_scale; y_mean]``: the kernel amplitude, the output
  scaling and the output mean (the extra entry ``exp(0) = 1``) all folded in.

The standard deviation adds one BLAS triangular matrix-vector product (``dtrmv``, which reads
only the triangle) with the precomputed inverse Cholesky factor scaled by ``sigma^2``, and one
dot: ``var = sigma^2 - |sigma^2 L^-1 e|^2``. (``dtrmv`` with ``L^-1`` measured faster than a
``dtrsv`` solve with ``L``: 12 against 19 us at m = 500.)

BLAS threads: OpenBLAS threads that ``dtrmv`` even at m = 100; on a loaded machine waiting for
the second thread cost 3-50x (measured at m = 500 on 2 cores: about 25 us single-threaded,
68 us with two threads under load). Run the control loop with BLAS limited to one thread, e.g.
``with threadpoolctl.threadpool_limits(1, user_api="blas"):`` around the loop. The mean path's
products are too small to be threaded. (A ``dsymv`` with a precomputed ``K_y^-1`` measured
faster, 19 us, but its quadratic form lost accuracy near the data, 1e-7 relative in the
standard deviation, so the sum of squares of ``L^-1 k`` is kept.)

:meth:`GPPolicy.predict <compskill.gp.GPPolicy.predict>` is the plain reference; a test checks the
two agree to 1e-9.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.linalg import solve_triangular
from scipy.linalg.blas import dtrmv
from sklearn.utils.validation import check_is_fitted

__all__ = ["CompiledGPPolicy"]


class CompiledGPPolicy:
    """Fast single-state query path of a fitted :class:`~compskill.gp.GPPolicy`.

    No input validation is done per call: ``x`` must be a float64 ndarray of shape
    ``(n_features,)``. Not thread-safe (the buffers are shared); compile once per thread.
    Picklable (for process pools): the buffers are rebuilt on unpickling.

    Parameters
    ----------
    policy : GPPolicy
        A fitted policy. The compiled object copies what it needs; refitting the policy does
        not change it.

    Raises
    ------
    sklearn.exceptions.NotFittedError
        If ``policy`` has not been fitted.
    """

    __slots__ = (
        "_A",
        "_B",
        "_Linv",
        "_e",
        "_ek",
        "_inv",
        "_mean",
        "_q",
        "_qq_index",
        "_qv",
        "_s2",
        "_std",
        "_v",
        "_yscale",
        "n_features_in_",
        "n_outputs_",
    )

    def __init__(self, policy: Any) -> None:
        check_is_fitted(policy, "alpha_")
        m, d = policy.X_train_.shape
        k = policy.n_outputs_
        ls = policy.length_scale_
        P = policy.X_train_ / ls
        B = np.zeros((m + 1, d + 2))
        B[:m, :d] = 2.0 * P
        B[:m, d] = -np.einsum("ij,ij->i", P, P)
        B[:m, d + 1] = -1.0
        s2 = policy.sigma_**2
        A = np.empty((m + 1, k))
        A[:m] = (s2 * policy.alpha_) * policy.y_scale_
        A[m] = policy.y_mean_
        # Stored transposed: q @ B.T and A.T @ e are the faster BLAS layouts here.
        self._B = np.ascontiguousarray(B.T)
        self._A = np.ascontiguousarray(A.T)
        self._mean = np.array(policy.X_mean_, dtype=np.float64)
        self._inv = np.array(1.0 / (policy.X_scale_ * ls), dtype=np.float64) * np.ones(d)
        self._q = np.zeros(d + 2)
        self._q[d] = 1.0
        self._qv = self._q[:d]
        self._qq_index = d + 1
        self._e = np.empty(m + 1)
        self._ek = self._e[:m]
        # sigma^2 L^-1, lower triangular, Fortran order for BLAS dtrmv: v = L^-1 k(x).
        eye = np.eye(m)
        Linv = solve_triangular(policy.L_, eye, lower=True, check_finite=False)
        self._Linv = np.asfortranarray(s2 * Linv)
        self._v = np.empty(m)
        self._s2 = s2
        self._yscale = np.array(policy.y_scale_, dtype=np.float64)
        self._std = np.empty(k)
        self.n_features_in_ = d
        self.n_outputs_ = k

    def __getstate__(self) -> dict[str, Any]:
        # The buffers ``_qv`` and ``_ek`` are views: pickle the arrays they view, rebuild them.
        skip = {"_qv", "_ek"}
        return {k: getattr(self, k) for k in self.__slots__ if k not in skip}

    def __setstate__(self, state: dict[str, Any]) -> None:
        for k, v in state.items():
            setattr(self, k, v)
        self._qv = self._q[: self.n_features_in_]
        self._ek = self._e[: self._e.shape[0] - 1]

    def __call__(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Posterior mean control of Eq. (8) for one state.

        Parameters
        ----------
        x : ndarray of shape (n_features,), float64
            The state (not validated).
        out : ndarray of shape (n_outputs,), optional
            Where to write the control (then nothing is allocated).

        Returns
        -------
        u : ndarray of shape (n_outputs,)
            ``out`` if given, else a new array.
        """
        qv = self._qv
        np.subtract(x, self._mean, out=qv)
        np.multiply(qv, self._inv, out=qv)
        q = self._q
        q[self._qq_index] = np.dot(qv, qv)
        e = self._e
        np.dot(q, self._B, out=e)
        np.exp(e, out=e)
        return np.dot(self._A, e, out=out)

    def mean_std(
        self, x: np.ndarray, out: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and standard deviation (latent, no noise) for one state.

        Parameters
        ----------
        x : ndarray of shape (n_features,), float64
            The state (not validated).
        out : ndarray of shape (n_outputs,), optional
            Where to write the mean.

        Returns
        -------
        u : ndarray of shape (n_outputs,)
        std : ndarray of shape (n_outputs,)
            An internal buffer, overwritten by the next call: copy it to keep it.
        """
        u = self(x, out)
        v = self._v
        np.copyto(v, self._ek)
        dtrmv(self._Linv, v, lower=1, overwrite_x=1)
        var = self._s2 - np.dot(v, v)
        return u, np.multiply(self._yscale, math.sqrt(var) if var > 0.0 else 0.0, out=self._std)
