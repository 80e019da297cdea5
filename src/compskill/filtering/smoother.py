"""Rauch-Tung-Striebel (RTS) fixed-interval smoother for recorded demonstrations.

The forward pass is the causal filter (:class:`~compskill.filtering.DualRateKalmanFilter`), run
over the whole recording; the backward pass combines each filtered estimate with the smoothed
estimate one step later::

    C_k = P_f[k] F^T P_p[k+1]^-1
    x_s[k] = x_f[k] + C_k (x_s[k+1] - x_p[k+1])
    P_s[k] = P_f[k] + C_k (P_s[k+1] - P_p[k+1]) C_k^T

so every estimate uses all measurements, before and after it. That is only possible offline
(for demonstrations already recorded), never in the control loop.
"""

from __future__ import annotations

import numpy as np

from compskill._validation import as_float_array

__all__ = ["rts_smooth"]


def rts_smooth(
    x_filt: object, P_filt: object, x_pred: object, P_pred: object, F: object
) -> tuple[np.ndarray, np.ndarray]:
    """Smooth a forward Kalman pass with the RTS backward recursion.

    Parameters
    ----------
    x_filt : array-like of shape (n_steps, n_channels, n)
        Filtered (posterior) estimates ``x_f[k]``.
    P_filt : array-like of shape (n_steps, n_channels, n, n)
        Their covariances.
    x_pred : array-like of shape (n_steps, n_channels, n)
        Predicted (prior) estimates ``x_p[k] = F x_f[k - 1]`` (entry 0 is not used).
    P_pred : array-like of shape (n_steps, n_channels, n, n)
        Their covariances ``F P_f[k - 1] F^T + Q[k - 1]``; positive definite.
    F : array-like of shape (n, n)
        The state transition matrix (Eq. (12)).

    Returns
    -------
    x_smooth : numpy.ndarray of shape (n_steps, n_channels, n)
    P_smooth : numpy.ndarray of shape (n_steps, n_channels, n, n)

    Raises
    ------
    ValueError
        If the shapes do not match, a value is not finite, or a predicted covariance is
        singular (then the process noise ``q`` is too small: raise ``q_min``).
    """
    x_f = as_float_array(x_filt, "x_filt", ndim=3)
    K, c, n = x_f.shape
    P_f = as_float_array(P_filt, "P_filt", shape=(K, c, n, n))
    x_p = as_float_array(x_pred, "x_pred", shape=(K, c, n))
    P_p = as_float_array(P_pred, "P_pred", shape=(K, c, n, n))
    F = as_float_array(F, "F", shape=(n, n))
    x_s = x_f.copy()
    P_s = P_f.copy()
    for k in range(K - 2, -1, -1):
        try:
            # C^T = P_p[k+1]^-1 F P_f[k]  (P symmetric)
            Ct = np.linalg.solve(P_p[k + 1], F @ P_f[k])
        except np.linalg.LinAlgError as exc:
            raise ValueError(
                f"P_pred: the predicted covariance at step {k + 1} is singular; "
                "increase the process noise (q_min) so that every prediction is uncertain"
            ) from exc
        C = np.swapaxes(Ct, -1, -2)
        x_s[k] = x_f[k] + (C @ (x_s[k + 1] - x_p[k + 1])[..., None])[..., 0]
        P = P_f[k] + C @ (P_s[k + 1] - P_p[k + 1]) @ Ct
        P_s[k] = 0.5 * (P + np.swapaxes(P, -1, -2))
    return x_s, P_s
