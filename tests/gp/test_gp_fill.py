"""Tests of filling a selection beyond the kernel's numerical rank (``fill`` of select_subset)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill.gp import GPPolicy, se_kernel, select_subset


def _repeated(n_distinct, repeats, d, seed):
    """States of which only ``n_distinct`` are distinct (a hold phase, in miniature)."""
    X = np.random.default_rng(seed).normal(size=(n_distinct, d))
    return np.repeat(X, repeats, axis=0)


def _rho_and_eq10(K, S, f):
    """Largest Gu-Eisenstat ratio of ``S`` and whether Eq. (10) holds for it, from ``K``."""
    n, m = K.shape[0], S.shape[0]
    N = np.setdiff1d(np.arange(n), S)
    KSS = K[np.ix_(S, S)]
    A = np.linalg.solve(KSS, K[np.ix_(S, N)])
    dN = np.diag(K)[N] - np.einsum("ij,ij->j", K[np.ix_(S, N)], A)
    rho = np.sqrt(np.max(A**2 + np.outer(np.diag(np.linalg.inv(KSS)), np.maximum(dN, 0))))
    lam = np.linalg.eigvalsh(K)[::-1][:m]
    lam_s = np.linalg.eigvalsh(KSS)[::-1]
    return rho, bool(np.all(lam_s >= lam / (1 + f**2 * m * (n - m)) * (1 - 1e-9)))


@pytest.mark.parametrize("fill", ["random", "greedy"])
def test_fill_keeps_the_rank_revealing_points_and_reaches_m(fill):
    X = _repeated(12, 8, 2, seed=0)
    alone = select_subset(X, 30, length_scale=1.0, f=1.2)
    assert alone.exhausted and alone.m == 12 and alone.n_filled == 0
    res = select_subset(X, 30, length_scale=1.0, f=1.2, fill=fill, fill_jitter=1e-4, rng=3)
    assert res.m == 30 and res.n_filled == 18 and res.exhausted
    np.testing.assert_array_equal(res.indices[:12], alone.indices)
    assert len(set(res.indices.tolist())) == 30
    assert res.residual == alone.residual and res.converged
    # Eq. (10) still holds for the first r points, as a selection of r.
    rho, eq10 = _rho_and_eq10(se_kernel(X, length_scale=1.0), alone.indices, 1.2)
    assert rho <= 1.2 * (1 + 1e-8) and eq10


def test_random_fill_is_seeded_and_draws_from_the_unselected():
    X = _repeated(10, 10, 3, seed=1)
    a = select_subset(X, 40, length_scale=1.0, fill="random", rng=5)
    b = select_subset(X, 40, length_scale=1.0, fill="random", rng=5)
    c = select_subset(X, 40, length_scale=1.0, fill="random", rng=6)
    np.testing.assert_array_equal(a.indices, b.indices)
    assert not np.array_equal(a.indices, c.indices)
    np.testing.assert_array_equal(a.indices[:10], c.indices[:10])


def test_greedy_fill_adds_the_point_of_largest_noisy_posterior_variance():
    X = _repeated(8, 5, 2, seed=2)
    jit = 1e-2
    res = select_subset(X, 20, length_scale=0.8, fill="greedy", fill_jitter=jit)
    K = se_kernel(X, length_scale=0.8) + jit * np.eye(X.shape[0])
    r = res.m - res.n_filled
    for k in range(r, res.m):
        S = res.indices[:k]
        post = np.diag(K) - np.einsum(
            "ij,ij->j", K[np.ix_(S, np.arange(len(X)))], np.linalg.solve(K[np.ix_(S, S)], K[S])
        )
        post[S] = -np.inf
        assert post[res.indices[k]] == pytest.approx(post.max(), rel=1e-7)


def test_fill_does_nothing_when_the_selection_reaches_m():
    X = np.random.default_rng(3).normal(size=(60, 3))
    plain = select_subset(X, 15, length_scale=1.0)
    filled = select_subset(X, 15, length_scale=1.0, fill="random", rng=0)
    np.testing.assert_array_equal(plain.indices, filled.indices)
    assert not filled.exhausted and filled.n_filled == 0


@settings(max_examples=40, deadline=None)
@given(
    n_distinct=st.integers(1, 12),
    repeats=st.integers(1, 6),
    extra=st.integers(0, 30),
    fill=st.sampled_from(["random", "greedy"]),
    seed=st.integers(0, 2**16),
)
def test_filled_subsets_are_unique_valid_indices_of_the_asked_size(
    n_distinct, repeats, extra, fill, seed
):
    X = _repeated(n_distinct, repeats, 2, seed)
    n = X.shape[0]
    m = min(n, n_distinct + extra)
    res = select_subset(X, m, length_scale=1.0, fill=fill, fill_jitter=1e-3, rng=seed)
    assert res.m == m
    assert len(set(res.indices.tolist())) == m
    assert np.all((res.indices >= 0) & (res.indices < n))
    plain = select_subset(X, m, length_scale=1.0)
    assert res.n_filled == m - plain.m
    np.testing.assert_array_equal(res.indices[: plain.m], plain.indices)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tol": 0.1, "fill": "random"}, "m: fill='random' fills up to a target size m"),
        ({"m": 3, "fill": "nearest"}, "fill: must be one of"),
        ({"m": 3, "fill": "greedy"}, "fill_jitter: fill='greedy' needs a positive noise"),
        ({"m": 3, "fill": "greedy", "fill_jitter": -1.0}, "fill_jitter: must be in"),
    ],
)
def test_bad_fill_arguments_name_the_argument(kwargs, match):
    X = np.zeros((5, 2))
    m = kwargs.pop("m", None)
    with pytest.raises(ValueError, match=match):
        select_subset(X, m, **kwargs)


def test_policy_subset_fill_reaches_n_subset_on_noise_free_selection():
    X = _repeated(15, 10, 2, seed=4)
    U = np.sin(X).sum(axis=1)
    kw = dict(n_subset=40, noisy_selection=False, optimize=False, length_scale=1.0, noise=0.01)
    alone = GPPolicy(**kw, random_state=0).fit(X, U)
    assert alone.subset_.exhausted and alone.subset_indices_.shape[0] < 40
    for fill in ("random", "greedy"):
        pol = GPPolicy(**kw, subset_fill=fill, random_state=0).fit(X, U)
        assert pol.subset_indices_.shape[0] == 40 and pol.subset_.n_filled > 0
        m0 = alone.subset_indices_.shape[0]
        np.testing.assert_array_equal(pol.subset_indices_[:m0], alone.subset_indices_)
    with pytest.raises(ValueError, match="subset_fill: must be one of"):
        GPPolicy(n_subset=5, subset_fill="all").fit(X, U)
    with pytest.raises(ValueError, match="n_subset: subset_fill='random' fills up to n_subset"):
        GPPolicy(subset_tol=0.1, subset_fill="random").fit(X, U)


def test_policy_with_fill_round_trips_through_save_and_load(tmp_path):
    X = _repeated(10, 6, 2, seed=5)
    U = np.cos(X).sum(axis=1)
    pol = GPPolicy(
        n_subset=30, noisy_selection=False, subset_fill="random", optimize=False, random_state=1
    ).fit(X, U)
    pol.save(tmp_path / "p.npz")
    back = GPPolicy.load(tmp_path / "p.npz")
    assert back.subset_fill == "random" and back.subset_.n_filled == pol.subset_.n_filled
    np.testing.assert_allclose(back.predict(X), pol.predict(X), rtol=0, atol=1e-12)
