"""Tests of the log marginal likelihood, its analytic gradient and the hyperparameter search."""

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor

from compskill.gp import sklearn_equivalent_kernel
from compskill.gp._likelihood import (
    BOUNDS,
    NOISE_BOUNDS,
    fit_hyperparameters,
    log_marginal_likelihood,
)


def _data(n=40, d=3, k=2, seed=0):
    rng = np.random.default_rng(seed)
    Z = rng.normal(size=(n, d))
    Y = np.column_stack([np.sin(Z @ rng.normal(size=d) + j) for j in range(k)])
    Y += 0.05 * rng.normal(size=Y.shape)
    return Z, Y, rng.uniform(0.5, 2.0, n)


@pytest.mark.parametrize("ard", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_analytic_gradient_matches_finite_differences(ard, seed):
    Z, Y, inv_w = _data(seed=seed)
    rng = np.random.default_rng(seed + 10)
    n_ls = Z.shape[1] if ard else 1
    theta = np.concatenate(([rng.normal(0, 0.3)], rng.normal(0.3, 0.3, n_ls), [np.log(0.2)]))
    _, grad = log_marginal_likelihood(theta, Z, Y, inv_w)
    h = 1e-6
    fd = np.empty_like(theta)
    for i in range(theta.shape[0]):
        e = np.zeros_like(theta)
        e[i] = h
        up = log_marginal_likelihood(theta + e, Z, Y, inv_w, eval_gradient=False)[0]
        dn = log_marginal_likelihood(theta - e, Z, Y, inv_w, eval_gradient=False)[0]
        fd[i] = (up - dn) / (2 * h)
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-5)


def test_value_equals_sklearn_with_per_sample_alpha():
    Z, Y, inv_w = _data(k=3)
    sigma, ls, noise = 1.3, 1.7, 0.2
    theta = np.log([sigma, ls, noise])
    ours, _ = log_marginal_likelihood(theta, Z, Y, inv_w)
    gp = GaussianProcessRegressor(
        sklearn_equivalent_kernel(sigma, ls), alpha=noise**2 * inv_w, optimizer=None
    ).fit(Z, Y)
    assert ours == pytest.approx(gp.log_marginal_likelihood_value_, rel=1e-10)


def test_not_positive_definite_gives_minus_inf():
    Z = np.zeros((3, 1))
    lml, grad = log_marginal_likelihood(np.log([1.0, 1.0, 1e-12]), Z, np.ones((3, 1)), np.ones(3))
    assert lml == -np.inf
    np.testing.assert_array_equal(grad, 0.0)


def test_search_improves_the_likelihood_is_seeded_and_stays_in_bounds():
    Z, Y, inv_w = _data(n=60)
    theta0 = np.log([5.0, 20.0, 1.0])
    start = log_marginal_likelihood(theta0, Z, Y, inv_w, eval_gradient=False)[0]
    t1, v1 = fit_hyperparameters(theta0, Z, Y, inv_w, 2, np.random.default_rng(3))
    t2, v2 = fit_hyperparameters(theta0, Z, Y, inv_w, 2, np.random.default_rng(3))
    assert v1 > start + 10
    np.testing.assert_array_equal(t1, t2)
    assert v1 == v2
    lo = np.log([BOUNDS["sigma"][0], BOUNDS["length_scale"][0], NOISE_BOUNDS[0]])
    hi = np.log([BOUNDS["sigma"][1], BOUNDS["length_scale"][1], NOISE_BOUNDS[1]])
    assert np.all(t1 >= lo) and np.all(t1 <= hi)
    # The noise found is near the 0.05 used to make the data (in units of Y).
    assert 0.01 < np.exp(t1[-1]) < 0.2
