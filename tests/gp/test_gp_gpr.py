"""Tests of GPPolicy: the estimator contract, Eq. (8), weights, conditioning, bad input."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.linalg import LinAlgError
from scipy import sparse
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.gaussian_process import GaussianProcessRegressor

from compskill.gp import GPPolicy, SubsetResult, sklearn_equivalent_kernel

FIXED = {"optimize": False, "conditioning": "none"}


def _data(n=60, d=3, k=2, seed=0, noise=0.0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, d)) * np.arange(1, d + 1) + np.arange(d)
    U = np.column_stack([np.sin(0.5 * X @ rng.normal(size=d) + j) for j in range(k)])
    return X, U + noise * rng.normal(size=U.shape), rng


@given(
    n=st.integers(2, 25),
    d=st.integers(1, 4),
    k=st.integers(1, 3),
    sigma=st.floats(0.3, 3.0),
    ls=st.floats(0.3, 5.0),
    noise=st.floats(0.01, 1.0),
    seed=st.integers(0, 2**16),
)
def test_equals_sklearn_on_identical_data_and_hyperparameters(n, d, k, sigma, ls, noise, seed):
    X, U, rng = _data(n, d, k, seed)
    w = rng.uniform(0.2, 3.0, n)
    Xq = rng.normal(size=(4, d))
    pol = GPPolicy(
        sigma=sigma, length_scale=ls, noise=noise, normalize_X=False, normalize_y=False, **FIXED
    ).fit(X, U, sample_weight=w)
    sk = GaussianProcessRegressor(
        sklearn_equivalent_kernel(sigma, ls), alpha=noise**2 / w, optimizer=None
    ).fit(X, U)
    m, s = pol.predict(Xq, return_std=True)
    m2, s2 = sk.predict(Xq, return_std=True)
    np.testing.assert_allclose(m, m2.reshape(m.shape), rtol=0, atol=1e-8)
    np.testing.assert_allclose(s, s2.reshape(s.shape), rtol=0, atol=1e-8)


def test_equals_sklearn_with_internal_scaling():
    X, U, rng = _data(40, 3, 2, seed=1)
    pol = GPPolicy(sigma=1.2, length_scale=1.5, noise=0.1, **FIXED).fit(X, U)
    Z = (X - pol.X_mean_) / pol.X_scale_
    sk = GaussianProcessRegressor(
        sklearn_equivalent_kernel(1.2, 1.5), alpha=0.01, optimizer=None, normalize_y=True
    ).fit(Z, U)
    Xq = rng.normal(size=(6, 3))
    m, s = pol.predict(Xq, return_std=True)
    m2, s2 = sk.predict((Xq - pol.X_mean_) / pol.X_scale_, return_std=True)
    np.testing.assert_allclose(m, m2, atol=1e-8)
    np.testing.assert_allclose(s, s2, atol=1e-8)


@given(seed=st.integers(0, 2**16), k=st.integers(1, 3))
def test_interpolates_training_points_with_tiny_noise(seed, k):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-3, 3, size=(12, 2))
    U = rng.normal(size=(12, k))
    pol = GPPolicy(sigma=1.0, length_scale=0.5, noise=1e-6, **FIXED).fit(X, U)
    np.testing.assert_allclose(pol.predict(X), U, atol=1e-5)
    _, std = pol.predict(X, return_std=True)
    assert np.all(std < 1e-4)


@pytest.mark.parametrize("k", [None, 1, 3])
def test_std_is_sqrt_of_diag_cov(k):
    X, U, rng = _data(30, 2, 3 if k is None else k, seed=2)
    U = U[:, 0] if k is None else U
    pol = GPPolicy(sigma=0.8, length_scale=1.0, noise=0.1, **FIXED).fit(X, U)
    Xq = rng.normal(size=(5, 2))
    m1, std = pol.predict(Xq, return_std=True)
    m2, cov = pol.predict(Xq, return_cov=True)
    np.testing.assert_array_equal(m1, m2)
    diag = np.einsum("ii...->i...", cov)
    np.testing.assert_allclose(std, np.sqrt(np.maximum(diag, 0)), rtol=1e-10, atol=1e-12)
    assert m1.shape == ((5,) if k is None else (5, k)) and std.shape == m1.shape


def test_huge_weight_makes_the_fit_pass_through_that_point():
    X, U, _ = _data(30, 2, 1, seed=3, noise=0.3)
    w = np.ones(30)
    w[7] = 1e10
    pol = GPPolicy(sigma=1.0, length_scale=1.0, noise=0.5, **FIXED).fit(X, U, sample_weight=w)
    plain = GPPolicy(sigma=1.0, length_scale=1.0, noise=0.5, **FIXED).fit(X, U)
    pred, pred_plain = pol.predict(X), plain.predict(X)
    assert abs(pred[7, 0] - U[7, 0]) < 1e-4
    assert abs(pred_plain[7, 0] - U[7, 0]) > 1e-3


def test_equal_weights_equal_a_smaller_noise():
    X, U, rng = _data(30, 2, 2, seed=4)
    a = GPPolicy(sigma=1.0, length_scale=1.0, noise=0.4, **FIXED).fit(X, U, np.full(30, 4.0))
    b = GPPolicy(sigma=1.0, length_scale=1.0, noise=0.2, **FIXED).fit(X, U)
    Xq = rng.normal(size=(5, 2))
    for ra, rb in zip(a.predict(Xq, return_std=True), b.predict(Xq, return_std=True), strict=True):
        np.testing.assert_allclose(ra, rb, rtol=1e-10, atol=1e-12)


def test_low_weighted_outlier_counts_less():
    X, U, _ = _data(40, 1, 1, seed=5)
    U = U.copy()
    U[10] += 5.0
    w = np.ones(40)
    kw = {"sigma": 1.0, "length_scale": 1.0, "noise": 0.2, **FIXED}
    err_plain = abs(GPPolicy(**kw).fit(X, U).predict(X[10:11])[0, 0] - U[10, 0] + 5)
    w[10] = 0.01
    err_weighted = abs(GPPolicy(**kw).fit(X, U, w).predict(X[10:11])[0, 0] - U[10, 0] + 5)
    assert err_weighted < err_plain / 3


def test_estimator_contract_get_set_params_clone_and_predict_does_not_mutate():
    pol = GPPolicy(noise=0.3, n_subset=10, random_state=0)
    assert pol.get_params()["noise"] == 0.3 and pol.get_params()["n_subset"] == 10
    assert pol.set_params(noise=0.2) is pol and pol.noise == 0.2
    assert clone(pol).get_params() == pol.get_params()
    assert not hasattr(pol, "alpha_")
    X, U, rng = _data(30, 2, 2, seed=6)
    assert pol.fit(X, U) is pol
    before = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in vars(pol).items()}
    pol.predict(rng.normal(size=(3, 2)), return_std=True)
    pol.predict(rng.normal(size=(3, 2)), return_cov=True)
    for key, val in vars(pol).items():
        if isinstance(val, np.ndarray):
            np.testing.assert_array_equal(val, before[key])
        else:
            assert val is before[key] or val == before[key]


def test_one_dimensional_and_column_targets_keep_their_shape():
    X, U, _ = _data(20, 2, 1, seed=7)
    assert GPPolicy(**FIXED).fit(X, U[:, 0]).predict(X[:3]).shape == (3,)
    assert GPPolicy(**FIXED).fit(X, U).predict(X[:3]).shape == (3, 1)


def _smooth(X):
    return np.column_stack([np.sin(X[:, 0]) + 0.5 * X[:, 1], np.cos(0.7 * X[:, 1] * X[:, 2])])


def test_optimised_fit_is_seeded_and_accurate():
    rng = np.random.default_rng(8)
    X = rng.uniform(-2, 2, size=(300, 3))
    U = _smooth(X) + 0.01 * rng.normal(size=(300, 2))
    Xq = rng.uniform(-1.8, 1.8, size=(200, 3))
    kw = {"n_subset": 120, "max_fit_points": 150, "random_state": 1}
    a = GPPolicy(**kw).fit(X, U)
    b = GPPolicy(**kw).fit(X, U)
    np.testing.assert_array_equal(a.subset_indices_, b.subset_indices_)
    assert a.length_scale_ == b.length_scale_ and a.noise_ == b.noise_
    rmse = np.sqrt(np.mean((a.predict(Xq) - _smooth(Xq)) ** 2))
    assert rmse < 0.05, rmse
    start = GPPolicy(optimize=False, **kw).fit(X, U)
    assert a.log_marginal_likelihood_value_ > start.log_marginal_likelihood_value_ + 50


@pytest.mark.parametrize("method", ["rrqr", "pivoted_cholesky", "random"])
def test_conditioned_policy_is_the_gp_on_the_selected_subset(method):
    X, U, rng = _data(80, 2, 2, seed=9)
    kw = {"sigma": 1.0, "length_scale": 0.8, "noise": 0.05, "optimize": False}
    pol = GPPolicy(n_subset=25, conditioning=method, random_state=0, **kw).fit(X, U)
    assert isinstance(pol.subset_, SubsetResult) and pol.subset_.method == method
    S = pol.subset_indices_
    assert S.shape == (25,) and pol.X_train_.shape == (25, 2)
    # The policy standardises with the full data's statistics, then conditions on S.
    Z = (X[S] - pol.X_mean_) / pol.X_scale_
    np.testing.assert_allclose(pol.X_train_, Z)
    Xq = rng.normal(size=(5, 2))
    sk = GaussianProcessRegressor(
        sklearn_equivalent_kernel(1.0, 0.8), alpha=0.05**2, optimizer=None
    ).fit(Z, (U[S] - pol.y_mean_) / pol.y_scale_)
    want = sk.predict((Xq - pol.X_mean_) / pol.X_scale_) * pol.y_scale_ + pol.y_mean_
    np.testing.assert_allclose(pol.predict(Xq), want, atol=1e-8)


def test_subset_tol_sets_the_size():
    X, U, _ = _data(100, 2, 1, seed=10)
    pol = GPPolicy(subset_tol=0.01, length_scale=1.0, optimize=False).fit(X, U)
    assert 1 <= pol.subset_indices_.shape[0] < 100 and pol.subset_.residual <= 0.01


def test_ard_fits_one_length_scale_per_input():
    rng = np.random.default_rng(11)
    X = rng.normal(size=(80, 3))
    U = np.sin(2 * X[:, 0]) + 0.01 * rng.normal(size=80)  # only input 0 matters
    pol = GPPolicy(ard=True, n_restarts=1, random_state=0).fit(X, U)
    assert pol.length_scale_.shape == (3,)
    assert pol.length_scale_[0] < pol.length_scale_[1] / 5


def test_cholesky_failure_says_what_to_change():
    X = np.zeros((4, 2))
    X[3] = 1.0
    U = np.arange(4.0)
    with pytest.raises(
        LinAlgError,
        match=r"not positive definite.*raise `noise`.*conditioning"
        r"='rrqr'.*remove duplicate points",
    ):
        GPPolicy(noise=1e-12, optimize=False, conditioning="none").fit(X, U)


@pytest.mark.parametrize(
    ("X", "y", "w", "params", "exc", "match"),
    [
        # X and y: scikit-learn's validate_data and its messages.
        (np.zeros(5), np.zeros(5), None, {}, ValueError, "Expected 2D array, got 1D array"),
        (np.zeros((5, 0)), np.zeros(5), None, {}, ValueError, r"0 feature\(s\)"),
        (np.zeros((5, 2)), None, None, {}, ValueError, "requires y to be passed"),
        (np.zeros((5, 2)), np.zeros(4), None, {}, ValueError, r"inconsistent numbers.*\[5, 4\]"),
        (np.zeros((5, 2)), np.zeros((5, 2, 1)), None, {}, ValueError, "Found array with dim 3"),
        (
            np.r_[[[np.nan, 0]], np.zeros((4, 2))],
            np.zeros(5),
            None,
            {},
            ValueError,
            "Input X contains NaN",
        ),
        (np.eye(5, 2), np.r_[np.inf, 0, 0, 0, 0], None, {}, ValueError, "Input y contains inf"),
        (np.eye(5, 2) + 1j, np.zeros(5), None, {}, ValueError, "Complex data not supported"),
        (sparse.csr_array(np.eye(5, 2)), np.zeros(5), None, {}, TypeError, "Sparse data"),
        (
            np.eye(5, 2),
            np.zeros(5),
            np.r_[1, 1, -1, 1, 1],
            {},
            ValueError,
            "sample_weight: expected positive weights, got minimum -1.0 at index 2$",
        ),
        (
            np.eye(5, 2),
            np.zeros(5),
            np.r_[1, 0, 1, 1, 1],
            {},
            ValueError,
            r"got minimum 0.0 at index 1 \(a zero weight would mean infinite noise\)",
        ),
        (np.eye(5, 2), np.zeros(5), np.ones(3), {}, ValueError, r"sample_weight: expected shape"),
        (
            np.eye(5, 2),
            np.zeros(5),
            np.r_[1, 1, np.nan, 1, 1],
            {},
            ValueError,
            "sample_weight: expected finite",
        ),
        (
            np.eye(5, 2),
            np.zeros(5),
            None,
            {"n_subset": 6},
            ValueError,
            "n_subset: must be <= the number of samples n=5, got 6",
        ),
        (
            np.eye(5, 2),
            np.zeros(5),
            None,
            {"n_subset": 3, "conditioning": "none"},
            ValueError,
            "conditioning: 'none' uses all points",
        ),
        (
            np.eye(5, 2),
            np.zeros(5),
            None,
            {"conditioning": "qr"},
            ValueError,
            "conditioning: must be one of",
        ),
        (np.eye(5, 2), np.zeros(5), None, {"noise": 0.0}, ValueError, "noise: must be in"),
        (
            np.eye(5, 2),
            np.zeros(5),
            None,
            {"length_scale": [1.0, 2.0]},
            ValueError,
            "length_scale: a vector of length scales needs ard=True",
        ),
        (np.eye(5, 2), np.zeros(5), None, {"rrqr_f": 0.5}, ValueError, "rrqr_f: must be in"),
        (np.eye(5, 2), np.zeros(5), None, {"subset_tol": 1.5}, ValueError, "subset_tol: must be"),
        (np.eye(5, 2), np.zeros(5), None, {"n_restarts": -1}, ValueError, "n_restarts: must be"),
        (np.eye(5, 2), np.zeros(5), None, {"optimize": "yes"}, TypeError, "optimize: expected"),
        (np.eye(5, 2), np.zeros(5), None, {"normalize_X": 1}, TypeError, "normalize_X: expected"),
        (np.eye(5, 2), np.zeros(5), None, {"random_state": "x"}, TypeError, "random_state:"),
    ],
)
def test_bad_fit_input_is_rejected_with_a_clear_message(X, y, w, params, exc, match):
    with pytest.raises(exc, match=match):
        GPPolicy(**params).fit(X, y, sample_weight=w)


def test_query_errors():
    pol = GPPolicy(**FIXED)
    with pytest.raises(NotFittedError):
        pol.predict(np.zeros((1, 2)))
    with pytest.raises(NotFittedError):
        pol.compile()
    pol.fit(np.eye(5, 2), np.arange(5.0))
    with pytest.raises(ValueError, match="X has 3 features, but GPPolicy is expecting 2"):
        pol.predict(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="Reshape your data"):
        pol.predict(np.zeros(2))
    with pytest.raises(ValueError, match="Input X contains NaN"):
        pol.predict(np.array([[np.nan, 0.0]]))
    assert pol.predict(np.zeros((0, 2))).shape == (0,)
    with pytest.raises(ValueError, match="return_std, return_cov"):
        pol.predict(np.zeros((1, 2)), return_std=True, return_cov=True)


def test_noise_bounds_limit_the_search():
    rng = np.random.default_rng(12)
    X = rng.uniform(-2, 2, size=(60, 2))
    U = np.sin(X[:, 0])  # noise-free: the likelihood drives the noise to its floor
    low = GPPolicy(noise_bounds=(1e-3, 1.0), n_restarts=0, random_state=0).fit(X, U)
    assert low.noise_ == pytest.approx(1e-3, rel=1e-6)
    with pytest.raises(
        ValueError, match=r"noise_bounds: expected 0 < low < high, got \(1.0, 0.1\)"
    ):
        GPPolicy(noise_bounds=(1.0, 0.1)).fit(X, U)
    with pytest.raises(ValueError, match=r"noise_bounds: expected shape \(2\)"):
        GPPolicy(noise_bounds=(1.0,)).fit(X, U)


def test_noise_free_selection_stops_at_the_numerical_rank():
    X = np.repeat(np.random.default_rng(13).normal(size=(20, 2)), 4, axis=0)
    U = np.sin(X[:, 0])
    kw = {"n_subset": 30, "optimize": False, "length_scale": 1.0, "noise": 0.1}
    noisy = GPPolicy(**kw).fit(X, U)
    plain = GPPolicy(noisy_selection=False, **kw).fit(X, U)
    assert noisy.subset_indices_.shape == (30,) and noisy.selection_jitter_ > 0
    assert plain.subset_.exhausted and plain.subset_indices_.shape == (20,)
    assert plain.selection_jitter_ == 0.0
    with pytest.raises(TypeError, match="noisy_selection: expected a bool"):
        GPPolicy(noisy_selection="no", **kw).fit(X, U)
