"""Tests of the Taylor state-space model, Eq. (11)-(13)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compskill.filtering import TaylorModel, input_vector, output_matrix, transition_matrix

orders = st.integers(min_value=0, max_value=6)
periods = st.floats(min_value=1e-4, max_value=0.5)


@pytest.mark.parametrize("r", [0, 1, 2, 5])
def test_matrices_have_the_papers_entries(r):
    T = 0.01
    F = transition_matrix(r, T)
    for a in range(r + 1):
        for b in range(r + 1):
            want = T ** (b - a) / math.factorial(b - a) if b >= a else 0.0
            assert F[a, b] == pytest.approx(want, rel=1e-15, abs=0)
    G = input_vector(r, T)
    assert G[0] == pytest.approx(T ** (r + 1) / math.factorial(r + 1))
    assert G[-1] == pytest.approx(T)
    assert output_matrix(r).tolist() == [[1.0] + [0.0] * r]


@given(r=orders, T=periods, k=st.integers(min_value=0, max_value=12))
def test_power_of_F_is_the_model_for_k_periods(r, T, k):
    m = TaylorModel(r, T)
    np.testing.assert_allclose(
        np.linalg.matrix_power(m.F, k), transition_matrix(r, k * T), rtol=1e-12, atol=1e-14
    )
    np.testing.assert_allclose(m.transition(k), transition_matrix(r, k * T), rtol=1e-12)
    np.testing.assert_allclose(m.transition(-k) @ m.transition(k), np.eye(r + 1), atol=1e-9)


@given(
    r=orders,
    T=periods,
    t0=st.floats(min_value=-2, max_value=2),
    coef=st.lists(st.floats(min_value=-3, max_value=3), min_size=1, max_size=7),
)
def test_exact_on_polynomials_up_to_degree_r(r, T, t0, coef):
    coef = coef[: r + 1]  # degree <= r
    m = TaylorModel(r, T)
    x0 = m.polynomial_state(coef, t0)
    np.testing.assert_allclose(m.F @ x0, m.polynomial_state(coef, t0 + T), rtol=1e-9, atol=1e-9)


@given(
    r=st.integers(min_value=0, max_value=5),
    T=periods,
    coef=st.lists(st.floats(min_value=-3, max_value=3), min_size=1, max_size=6),
    top=st.floats(min_value=-3, max_value=3),
)
def test_input_vector_is_exact_for_degree_r_plus_one(r, T, coef, top):
    """With u = p^(r+1) (constant for a degree r+1 polynomial), F x + G u is exact: Eq. (11)."""
    coef = [*coef[: r + 1], *[0.0] * (r + 1 - len(coef[: r + 1])), top]
    m = TaylorModel(r, T)
    u = math.factorial(r + 1) * top
    x0 = m.polynomial_state(coef, 0.3)
    np.testing.assert_allclose(
        m.F @ x0 + m.G * u, m.polynomial_state(coef, 0.3 + T), rtol=1e-9, atol=1e-9
    )
    # ...whereas F alone is not, unless the top coefficient vanishes.
    if abs(top) > 1e-3:
        assert not np.allclose(m.F @ x0, m.polynomial_state(coef, 0.3 + T), rtol=1e-12, atol=0)


@pytest.mark.parametrize("r", [0, 2, 3])
def test_noise_gramian_and_process_noise(r):
    m = TaylorModel(r, 0.002, delay_steps=3, measurement_interval=5)
    W = np.zeros((r + 1, r + 1))
    Fi = np.eye(r + 1)
    for _ in range(7):
        W += np.outer(Fi @ m.G, Fi @ m.G)
        Fi = m.F @ Fi
    np.testing.assert_allclose(m.noise_gramian(7), W, rtol=1e-12, atol=0)
    assert np.all(m.noise_gramian(0) == 0)
    np.testing.assert_allclose(m.process_noise(2.5), 2.5 * np.outer(m.G, m.G))
    Q = m.process_noise([1.0, 4.0])
    assert Q.shape == (2, r + 1, r + 1)
    np.testing.assert_allclose(Q[1], 4.0 * np.outer(m.G, m.G))


def test_model_is_read_only_and_validated():
    m = TaylorModel(2, 1e-3, delay_steps=33, measurement_interval=33)
    assert m.n_states == 3
    with pytest.raises(ValueError, match="read-only"):
        m.F[0, 0] = 2.0
    with pytest.raises(ValueError, match="order: must be in \\[0, inf\\], got -1"):
        TaylorModel(-1, 1e-3)
    with pytest.raises(ValueError, match="period: must be in \\(0, inf\\), got 0"):
        TaylorModel(2, 0.0)
    with pytest.raises(ValueError, match="period: expected a finite number"):
        TaylorModel(2, math.inf)
    with pytest.raises(ValueError, match="delay_steps: must be in \\[0, inf\\], got -2"):
        TaylorModel(2, 1e-3, delay_steps=-2)
    with pytest.raises(ValueError, match="measurement_interval: must be in \\[1, inf\\]"):
        TaylorModel(2, 1e-3, measurement_interval=0)
    with pytest.raises(TypeError, match=r"order: expected an integer, got 2\.5"):
        TaylorModel(2.5, 1e-3)
    with pytest.raises(ValueError, match="q: expected values >= 0"):
        m.process_noise(-1.0)
