"""Tests of the squared-exponential kernel, Eq. (5)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compskill.gp import se_kernel, se_kernel_diag, sklearn_equivalent_kernel


@given(
    n=st.integers(1, 15),
    d=st.integers(1, 4),
    sigma=st.floats(0.1, 10.0),
    ls=st.floats(0.05, 20.0),
    seed=st.integers(0, 2**16),
)
def test_kernel_matrix_is_symmetric_psd_with_sigma2_diagonal(n, d, sigma, ls, seed):
    X = np.random.default_rng(seed).normal(size=(n, d))
    K = se_kernel(X, sigma=sigma, length_scale=ls)
    assert K.shape == (n, n)
    np.testing.assert_array_equal(K, K.T)
    np.testing.assert_allclose(np.diag(K), sigma**2, rtol=0, atol=0)
    assert np.linalg.eigvalsh(K).min() >= -1e-10 * n * sigma**2
    assert np.all(K > -1e-300) and np.all(sigma**2 + 1e-12 >= K)


@pytest.mark.parametrize("ls", [0.7, np.array([0.5, 2.0, 1.3])])
def test_equals_sklearn_constant_times_rbf_with_l_over_sqrt2(ls):
    rng = np.random.default_rng(0)
    X1, X2 = rng.normal(size=(7, 3)), rng.normal(size=(5, 3))
    sk = sklearn_equivalent_kernel(1.7, ls)
    np.testing.assert_allclose(
        se_kernel(X1, X2, sigma=1.7, length_scale=ls), sk(X1, X2), rtol=1e-12, atol=1e-14
    )
    np.testing.assert_allclose(se_kernel(X1, sigma=1.7, length_scale=ls), sk(X1), rtol=1e-12)


def test_eq5_divides_by_l_squared():
    K = se_kernel(np.array([[0.0], [2.0]]), sigma=2.0, length_scale=2.0)
    assert K[0, 1] == pytest.approx(4.0 * np.exp(-1.0), rel=1e-14)


def test_diag():
    np.testing.assert_array_equal(se_kernel_diag(np.zeros((4, 2)), sigma=3.0), np.full(4, 9.0))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"X1": np.zeros(3)}, "X1: expected a 2-D array"),
        ({"X1": np.zeros((3, 2)), "X2": np.zeros((3, 3))}, r"X2: expected shape \(n, 2\)"),
        ({"X1": np.array([[np.nan, 0.0]])}, "X1: expected finite values"),
        ({"X1": np.zeros((3, 2)), "length_scale": 0.0}, "length_scale: must be in"),
        ({"X1": np.zeros((3, 2)), "length_scale": [1.0, -1.0]}, "length_scale: expected positive"),
        (
            {"X1": np.zeros((3, 2)), "length_scale": [1.0, 1.0, 1.0]},
            r"length_scale: expected shape",
        ),
        ({"X1": np.zeros((3, 2)), "sigma": -1.0}, "sigma: must be in"),
    ],
)
def test_bad_input_names_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        se_kernel(**kwargs)
