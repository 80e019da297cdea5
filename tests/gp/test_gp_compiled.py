"""The compiled single-state path agrees with the plain reference, GPPolicy.predict."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compskill.gp import CompiledGPPolicy, GPPolicy


def _fit(seed, n=40, d=3, k=2, ard=False, weighted=False, normalize=True, one_d=False):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, d)) * rng.uniform(0.1, 10, d) + rng.normal(size=d)
    U = np.column_stack([np.sin(X @ rng.normal(size=d) / 3 + j) for j in range(k)]) * 5 + 2
    w = rng.uniform(0.1, 2.0, n) if weighted else None
    ls = rng.uniform(0.5, 3.0, d) if ard else rng.uniform(0.5, 3.0)
    pol = GPPolicy(
        sigma=rng.uniform(0.5, 2),
        length_scale=ls,
        noise=rng.uniform(0.01, 0.3),
        ard=ard,
        optimize=False,
        conditioning="none",
        normalize_X=normalize,
        normalize_y=normalize,
    )
    pol.fit(X, U[:, 0] if one_d else U, sample_weight=w)
    Xq = X[:5] + 0.3 * rng.normal(size=(5, d))
    return pol, np.vstack([Xq, X[:3]])


@given(
    seed=st.integers(0, 2**16),
    ard=st.booleans(),
    weighted=st.booleans(),
    normalize=st.booleans(),
    one_d=st.booleans(),
)
def test_compiled_mean_and_std_agree_with_predict(seed, ard, weighted, normalize, one_d):
    pol, Xq = _fit(seed, ard=ard, weighted=weighted, normalize=normalize, one_d=one_d)
    fast = pol.compile()
    assert isinstance(fast, CompiledGPPolicy)
    mean, std = pol.predict(Xq, return_std=True)
    mean, std = mean.reshape(len(Xq), -1), std.reshape(len(Xq), -1)
    for i, x in enumerate(Xq):
        np.testing.assert_allclose(fast(x), mean[i], rtol=0, atol=1e-9)
        u, s = fast.mean_std(x)
        np.testing.assert_allclose(u, mean[i], rtol=0, atol=1e-9)
        np.testing.assert_allclose(s, std[i], rtol=0, atol=1e-9)


def test_out_argument_is_written_and_returned():
    pol, Xq = _fit(0)
    fast = pol.compile()
    out = np.empty(2)
    assert fast(Xq[0], out) is out
    np.testing.assert_allclose(out, pol.predict(Xq[:1])[0], atol=1e-9)
    u, _ = fast.mean_std(Xq[1], out)
    assert u is out


def test_far_from_the_data_the_prior_is_returned_without_overflow():
    pol, _ = _fit(1)
    fast = pol.compile()
    x = np.full(3, 1e6)
    u, s = fast.mean_std(x)
    np.testing.assert_allclose(u, pol.y_mean_, atol=1e-12)
    np.testing.assert_allclose(s, pol.sigma_ * pol.y_scale_, rtol=1e-12)


def test_compiled_copy_is_independent_of_a_later_refit():
    pol, Xq = _fit(2)
    fast = pol.compile()
    before = fast(Xq[0]).copy()
    pol.set_params(length_scale=0.1).fit(np.eye(4, 3), np.ones((4, 2)))
    np.testing.assert_array_equal(fast(Xq[0]), before)
    assert fast.n_features_in_ == 3 and fast.n_outputs_ == 2


def test_conditioned_policy_compiles():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(200, 4))
    U = np.sin(X).sum(axis=1, keepdims=True)
    pol = GPPolicy(n_subset=50, optimize=False, length_scale=2.0).fit(X, U)
    fast = pol.compile()
    Xq = rng.normal(size=(4, 4))
    np.testing.assert_allclose([fast(x)[0] for x in Xq], pol.predict(Xq)[:, 0], atol=1e-9)


def test_compile_needs_a_fitted_policy():
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError):
        CompiledGPPolicy(GPPolicy())


def test_pickled_compiled_policy_still_agrees():
    import pickle

    pol, Xq = _fit(4, ard=True)
    fast = pickle.loads(pickle.dumps(pol.compile()))
    mean, std = pol.predict(Xq, return_std=True)
    for i, x in enumerate(Xq):
        u, s = fast.mean_std(x)
        np.testing.assert_allclose(u, mean[i], atol=1e-9)
        np.testing.assert_allclose(s, std[i], atol=1e-9)
