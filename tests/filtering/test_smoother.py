"""Tests of the RTS smoother."""

import numpy as np
import pytest

from compskill.filtering import TaylorModel, predict, rts_smooth, update


def _forward(F, Q, H, R, m0, P0, zs):
    xf, Pf, xp, Pp = [], [], [], []
    x, P = m0, P0
    for k, z in enumerate(zs):
        if k:
            x, P = predict(x, P, F, Q)
        xp.append(x)
        Pp.append(P)
        if z is not None:
            x, P = update(x, P, z, H, R)
        xf.append(x)
        Pf.append(P)
    return [np.stack(a) for a in (xf, Pf, xp, Pp)]


def test_rts_equals_the_batch_posterior_mean():
    """On a small linear Gaussian problem the smoother gives the exact posterior (conditioning
    the joint Gaussian of all states on all measurements)."""
    rng = np.random.default_rng(0)
    n, K, c = 2, 7, 2
    F = TaylorModel(1, 0.1).F
    A = rng.normal(size=(n, n))
    Q = 0.05 * (A @ A.T + 0.1 * np.eye(n))
    H, R = np.array([[1.0, 0.0]]), np.array([[0.01]])
    m0 = rng.normal(size=(c, n))
    P0 = np.tile(np.eye(n), (c, 1, 1))
    measured = [0, 2, 3, 6]
    zs = [rng.normal(size=(c, 1)) if k in measured else None for k in range(K)]
    xf, Pf, xp, Pp = _forward(F, Q, H, R, m0, P0, zs)
    xs, Ps = rts_smooth(xf, Pf, xp, Pp, F)

    # Joint prior of X = [x_0, ..., x_{K-1}]: X = M xi, xi = [x_0, w_0, ..., w_{K-2}].
    M = np.zeros((K * n, K * n))
    for k in range(K):
        for j in range(k + 1):
            M[k * n : (k + 1) * n, j * n : (j + 1) * n] = np.linalg.matrix_power(F, k - j)
    cov_xi = np.kron(np.eye(K), Q)
    cov_xi[:n, :n] = P0[0]
    Sigma = M @ cov_xi @ M.T
    C = np.zeros((len(measured), K * n))
    for row, k in enumerate(measured):
        C[row, k * n] = 1.0
    for ch in range(c):
        mu = np.concatenate([np.linalg.matrix_power(F, k) @ m0[ch] for k in range(K)])
        z = np.array([zs[k][ch, 0] for k in measured])
        S = C @ Sigma @ C.T + R[0, 0] * np.eye(len(measured))
        gain = Sigma @ C.T @ np.linalg.inv(S)
        post_mean = mu + gain @ (z - C @ mu)
        post_cov = Sigma - gain @ C @ Sigma
        np.testing.assert_allclose(xs[:, ch].ravel(), post_mean, rtol=1e-8, atol=1e-10)
        for k in range(K):
            blk = post_cov[k * n : (k + 1) * n, k * n : (k + 1) * n]
            np.testing.assert_allclose(Ps[k, ch], blk, rtol=1e-7, atol=1e-12)
    # The last smoothed estimate is the filtered one.
    np.testing.assert_allclose(xs[-1], xf[-1])


def test_smoother_reports_a_singular_prediction():
    F = np.eye(2)
    x = np.zeros((3, 1, 2))
    P = np.zeros((3, 1, 2, 2))
    with pytest.raises(ValueError, match="singular; increase the process noise"):
        rts_smooth(x, P, x, P, F)
    with pytest.raises(ValueError, match=r"P_filt: expected shape \(3, 1, 2, 2\)"):
        rts_smooth(x, P[:2], x, P, F)
