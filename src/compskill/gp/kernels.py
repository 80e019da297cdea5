"""The squared-exponential kernel of the paper, Eq. (5).

.. math::

    k(x_i, x_j \\mid \\theta)
        = \\sigma^2 \\exp\\left(-\\frac{1}{l^2}(x_i - x_j)^T (x_i - x_j)\\right)

Note the paper divides the squared distance by :math:`l^2`, not by :math:`2 l^2` as
scikit-learn's :class:`~sklearn.gaussian_process.kernels.RBF` does. The two are the same kernel
with ``RBF(length_scale=l / sqrt(2))``; so Eq. (5) with ``sigma`` and ``l`` equals
``ConstantKernel(sigma**2) * RBF(l / np.sqrt(2))`` in scikit-learn.

``length_scale`` may be a scalar (the isotropic kernel of Eq. (5)) or a vector of shape
``(n_features,)`` (automatic relevance determination, ARD: one :math:`l` per input dimension, an
option beyond the paper).

The kernel matrices of Eq. (6) and (7) are :func:`se_kernel` of the training states with
themselves and of a query state with the training states.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from compskill._validation import as_float_array, check_real

__all__ = ["se_kernel", "se_kernel_diag", "sklearn_equivalent_kernel"]


def _check_length_scale(length_scale: Any, n_features: int) -> np.ndarray | float:
    """Return ``length_scale`` as a positive float or a positive ``(n_features,)`` array."""
    if np.ndim(length_scale) == 0:
        return check_real(length_scale, "length_scale", low=0.0, low_open=True)
    ls = as_float_array(length_scale, "length_scale", shape=(n_features,))
    if np.any(ls <= 0):
        raise ValueError(f"length_scale: expected positive entries, got {ls.tolist()}")
    return ls


def _scaled_sqdist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances between the rows of ``A`` and ``B``, clipped at 0."""
    sq = (
        np.einsum("ij,ij->i", A, A)[:, None]
        + np.einsum("ij,ij->i", B, B)[None, :]
        - 2.0 * (A @ B.T)
    )
    np.maximum(sq, 0.0, out=sq)
    return sq


def se_kernel(
    X1: Any,
    X2: Any | None = None,
    *,
    sigma: float = 1.0,
    length_scale: float | Any = 1.0,
) -> np.ndarray:
    """Squared-exponential kernel matrix of Eq. (5): ``sigma**2 * exp(-|xi - xj|**2 / l**2)``.

    Parameters
    ----------
    X1 : array-like of shape (n1, n_features)
        First set of states.
    X2 : array-like of shape (n2, n_features), optional
        Second set of states; ``None`` means ``X1`` (then the result is the matrix ``K`` of
        Eq. (6), exactly symmetric with ``sigma**2`` on its diagonal).
    sigma : float, default 1.0
        Covariance scaling factor :math:`\\sigma` (> 0).
    length_scale : float or array-like of shape (n_features,), default 1.0
        Distance scaling factor :math:`l` (> 0); a vector gives one per input (ARD).

    Returns
    -------
    K : ndarray of shape (n1, n2)

    Raises
    ------
    ValueError
        If the inputs are not 2-D with the same number of columns, hold NaN or infinite values,
        or ``sigma``/``length_scale`` are not positive.
    """
    A = as_float_array(X1, "X1", ndim=2)
    B = A if X2 is None else as_float_array(X2, "X2", shape=(None, A.shape[1]))
    s = check_real(sigma, "sigma", low=0.0, low_open=True)
    ls = _check_length_scale(length_scale, A.shape[1])
    As = A / ls
    Bs = As if X2 is None else B / ls
    K = _scaled_sqdist(As, Bs)
    np.negative(K, out=K)
    np.exp(K, out=K)
    K *= s * s
    if X2 is None:
        K += K.T  # exact symmetry (one temporary, not two)
        K *= 0.5
        np.fill_diagonal(K, s * s)
    return K


def se_kernel_diag(X: Any, *, sigma: float = 1.0) -> np.ndarray:
    """Diagonal of :func:`se_kernel` ``(X, X)``: ``sigma**2`` for every state.

    Parameters
    ----------
    X : array-like of shape (n, n_features)
    sigma : float, default 1.0

    Returns
    -------
    ndarray of shape (n,)

    Raises
    ------
    ValueError
        If ``X`` is not 2-D and finite or ``sigma`` is not positive.
    """
    A = as_float_array(X, "X", ndim=2)
    s = check_real(sigma, "sigma", low=0.0, low_open=True)
    return np.full(A.shape[0], s * s)


def sklearn_equivalent_kernel(sigma: float, length_scale: float | Any) -> Any:
    """The scikit-learn kernel equal to Eq. (5): ``ConstantKernel(sigma**2) * RBF(l / sqrt 2)``.

    Parameters
    ----------
    sigma : float
    length_scale : float or array-like of shape (n_features,)

    Returns
    -------
    sklearn.gaussian_process.kernels.Kernel
        With fixed hyperparameters (``"fixed"`` bounds), for use with ``optimizer=None``.

    Raises
    ------
    ValueError
        If ``sigma`` or ``length_scale`` are not positive.
    """
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel

    s = check_real(sigma, "sigma", low=0.0, low_open=True)
    ls = np.asarray(length_scale, dtype=float)
    if np.any(ls <= 0) or not np.all(np.isfinite(ls)):
        raise ValueError(f"length_scale: expected positive finite values, got {ls.tolist()}")
    ls_sk = ls / np.sqrt(2.0) if ls.ndim else float(ls) / np.sqrt(2.0)
    return ConstantKernel(s * s, constant_value_bounds="fixed") * RBF(
        ls_sk, length_scale_bounds="fixed"
    )
