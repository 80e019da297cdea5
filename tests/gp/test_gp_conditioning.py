"""Tests of the RRQR data conditioning, Eq. (9)-(10)."""

import numpy as np
import pytest
from scipy.linalg import qr

from compskill.gp import se_kernel, select_subset


def _clustered(n, d, seed, n_clusters=6, spread=0.05):
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(n_clusters, d))
    return centres[rng.integers(0, n_clusters, n)] + spread * rng.normal(size=(n, d))


def _explicit(K, S):
    """Gu-Eisenstat quantities computed from the full kernel matrix."""
    n = K.shape[0]
    N = np.setdiff1d(np.arange(n), S)
    KSS = K[np.ix_(S, S)]
    A = np.linalg.solve(KSS, K[np.ix_(S, N)])
    dN = np.diag(K)[N] - np.einsum("ij,ij->j", K[np.ix_(S, N)], A)
    rho = np.sqrt(np.max(A**2 + np.outer(np.diag(np.linalg.inv(KSS)), dN)))
    return rho, dN


CASES = [  # n, m, d, f, length scale, clustered
    (60, 8, 2, 2.0, 1.0, False),
    (120, 20, 3, 1.05, 0.7, True),
    (200, 30, 4, 1.5, 1.5, True),
    (150, 40, 2, 1.01, 0.5, False),
]


@pytest.mark.parametrize(("n", "m", "d", "f", "ls", "clustered"), CASES)
def test_strong_rrqr_condition_and_bound_eq10(n, m, d, f, ls, clustered):
    X = _clustered(n, d, seed=n) if clustered else np.random.default_rng(n).normal(size=(n, d))
    res = select_subset(X, m, length_scale=ls, method="rrqr", f=f)
    assert res.converged and res.m == m and len(set(res.indices.tolist())) == m
    K = se_kernel(X, length_scale=ls)
    rho, dN = _explicit(K, res.indices)
    assert rho <= f * (1 + 1e-8)
    assert res.max_rho == pytest.approx(rho, rel=1e-6)
    # Eq. (10) for every i <= m on the factor G of K = G^T G: sigma_i(G)^2 = lambda_i(K) and
    # sigma_i(R11)^2 = lambda_i(K_SS); l(m, n) = sqrt(1 + f^2 m (n - m)).
    lam = np.linalg.eigvalsh(K)[::-1][:m]
    lam_s = np.linalg.eigvalsh(K[np.ix_(res.indices, res.indices)])[::-1]
    bound = lam / (1 + f**2 * m * (n - m))
    assert np.all(lam_s >= bound * (1 - 1e-9))
    assert res.residual == pytest.approx(dN.sum() / n, rel=1e-8, abs=1e-12)


def test_swaps_happen_on_clustered_data_and_increase_the_determinant():
    X = _clustered(120, 3, seed=120)
    pc = select_subset(X, 20, length_scale=0.7, method="pivoted_cholesky")
    rr = select_subset(X, 20, length_scale=0.7, method="rrqr", f=1.05)
    assert rr.n_swaps > 0
    K = se_kernel(X, length_scale=0.7)
    det_pc = np.linalg.slogdet(K[np.ix_(pc.indices, pc.indices)])[1]
    det_rr = np.linalg.slogdet(K[np.ix_(rr.indices, rr.indices)])[1]
    # Each swap multiplies det(K_SS) = det(R11)^2 by more than f^2.
    assert det_rr - det_pc > rr.n_swaps * 2 * np.log(1.05) - 1e-9


def test_greedy_pivoted_cholesky_picks_the_points_of_pivoted_qr_of_a_factor():
    rng = np.random.default_rng(5)
    X = rng.normal(size=(50, 3))
    w = rng.uniform(0.5, 1.0, 50)  # distinct column norms: no ties for the first pivot
    sw = np.sqrt(w / w.max())
    K = sw[:, None] * se_kernel(X, length_scale=1.2) * sw[None, :]
    lam, V = np.linalg.eigh(K)
    G = (V * np.sqrt(np.maximum(lam, 0))).T  # K = G^T G
    _, _, piv = qr(G, pivoting=True)
    res = select_subset(X, 12, length_scale=1.2, sample_weight=w, method="pivoted_cholesky")
    np.testing.assert_array_equal(res.indices, piv[:12])


def test_tolerance_stops_at_the_first_size_below_it():
    X = np.random.default_rng(1).normal(size=(100, 2))
    res = select_subset(X, tol=0.05, length_scale=1.0, method="pivoted_cholesky")
    assert res.residual <= 0.05
    fewer = select_subset(X, res.m - 1, length_scale=1.0, method="pivoted_cholesky")
    assert fewer.residual > 0.05
    both = select_subset(X, 3, tol=0.05, length_scale=1.0, method="pivoted_cholesky")
    assert both.m == 3


def test_residual_is_the_relative_nystrom_trace_error():
    X = np.random.default_rng(2).normal(size=(80, 3))
    for method in ("rrqr", "pivoted_cholesky", "random"):
        res = select_subset(X, 15, length_scale=1.5, method=method, rng=0)
        K = se_kernel(X, length_scale=1.5)
        S = res.indices
        nys = K[:, S] @ np.linalg.solve(K[np.ix_(S, S)], K[S, :])
        assert res.residual == pytest.approx(np.trace(K - nys) / np.trace(K), rel=1e-6)


def test_exhausted_when_the_data_hold_fewer_distinct_points():
    X = np.repeat(np.random.default_rng(3).normal(size=(5, 2)), 4, axis=0)
    res = select_subset(X, 10, length_scale=1.0)
    assert res.exhausted and res.m == 5
    assert len({tuple(r) for r in X[res.indices]}) == 5


def test_weights_steer_the_choice_between_duplicates_and_are_relative():
    A = np.random.default_rng(4).normal(size=(10, 2))
    X = np.vstack([A, A])
    w = np.r_[np.full(10, 0.01), np.ones(10)]
    res = select_subset(X, 10, length_scale=1.0, sample_weight=w)
    assert np.all(res.indices >= 10)
    res2 = select_subset(X, 10, length_scale=1.0, sample_weight=7 * w)
    np.testing.assert_array_equal(res.indices, res2.indices)


def test_random_is_seeded_and_distinct():
    X = np.random.default_rng(6).normal(size=(50, 2))
    a = select_subset(X, 10, method="random", rng=1)
    b = select_subset(X, 10, method="random", rng=1)
    c = select_subset(X, 10, method="random", rng=2)
    np.testing.assert_array_equal(a.indices, b.indices)
    assert not np.array_equal(a.indices, c.indices)
    assert len(set(a.indices.tolist())) == 10


def test_rrqr_subset_is_better_conditioned_than_random_on_redundant_data():
    t = np.linspace(0, 2, 400)[:, None]  # a densely sampled trajectory
    X = np.hstack([np.sin(3 * t), np.cos(2 * t), t])
    rr = select_subset(X, 25, length_scale=0.5)
    rnd = select_subset(X, 25, method="random", rng=0)
    K = se_kernel(X, length_scale=0.5)
    cond = [np.linalg.cond(K[np.ix_(r.indices, r.indices)]) for r in (rr, rnd)]
    assert cond[0] < cond[1] / 100


@pytest.mark.parametrize(
    ("args", "kwargs", "exc", "match"),
    [
        ((np.zeros((5, 2)), 6), {}, ValueError, "m: must be <= the number of states n=5, got 6"),
        ((np.zeros((5, 2)), 0), {}, ValueError, "m: must be in"),
        ((np.zeros((5, 2)),), {}, ValueError, "m, tol: expected"),
        ((np.zeros((5, 2)), 2), {"method": "qr"}, ValueError, "method: must be one of"),
        ((np.zeros((5, 2)), 2), {"f": 1.0}, ValueError, "f: must be in"),
        ((np.zeros((5, 2)),), {"tol": 1.0}, ValueError, "tol: must be in"),
        ((np.zeros((5, 2)),), {"tol": 0.1, "method": "random"}, ValueError, "m: method='random'"),
        (
            (np.zeros((5, 2)), 2),
            {"sample_weight": np.r_[1, 1, 0, 1, 1]},
            ValueError,
            "sample_weight: expected positive",
        ),
        (
            (np.zeros((5, 2)), 2),
            {"sample_weight": np.ones(4)},
            ValueError,
            r"sample_weight: expected shape \(5\)",
        ),
        ((np.array([[0.0, np.inf]]), 1), {}, ValueError, "X: expected finite"),
        ((np.zeros(5), 1), {}, ValueError, "X: expected a 2-D array"),
        ((np.zeros((5, 2)), 2.5), {}, TypeError, "m: expected an integer"),
    ],
)
def test_bad_input_names_the_argument(args, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        select_subset(*args, **kwargs)


def test_jitter_selects_beyond_the_numerical_rank_and_keeps_eq10():
    X = np.repeat(np.random.default_rng(7).normal(size=(30, 2)), 3, axis=0)
    assert select_subset(X, 40, length_scale=1.0).exhausted
    jitter, f, m = 1e-3, 1.2, 40
    res = select_subset(X, m, length_scale=1.0, jitter=jitter, f=f)
    assert res.m == m and not res.exhausted and res.converged
    K = se_kernel(X, length_scale=1.0) + jitter * np.eye(X.shape[0])
    rho, _ = _explicit(K, res.indices)
    assert rho <= f * (1 + 1e-8)
    n = X.shape[0]
    lam = np.linalg.eigvalsh(K)[::-1][:m]
    lam_s = np.linalg.eigvalsh(K[np.ix_(res.indices, res.indices)])[::-1]
    assert np.all(lam_s >= lam / (1 + f**2 * m * (n - m)) * (1 - 1e-9))
