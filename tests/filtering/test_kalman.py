"""Tests of the dual-rate Kalman filter: pure functions, class, invariants, delay compensation."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compskill.filtering import DualRateKalmanFilter, TaylorModel, predict, update


def _spd(rng, n, c=None):
    A = rng.normal(size=(n, n) if c is None else (c, n, n))
    return A @ np.swapaxes(A, -1, -2) + 0.1 * np.eye(n)


@given(seed=st.integers(min_value=0, max_value=2**32 - 1), n=st.integers(1, 5))
def test_update_matches_textbook_form(seed, n):
    """Joseph form equals P - K S K^T and x + K (z - H x), per channel."""
    rng = np.random.default_rng(seed)
    c = 3
    x, P = rng.normal(size=(c, n)), _spd(rng, n, c)
    H = rng.normal(size=(2, n))
    R = _spd(rng, 2)
    z = rng.normal(size=(c, 2))
    x1, P1 = update(x, P, z, H, R)
    for i in range(c):
        S = H @ P[i] @ H.T + R
        K = P[i] @ H.T @ np.linalg.inv(S)
        np.testing.assert_allclose(x1[i], x[i] + K @ (z[i] - H @ x[i]), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(P1[i], P[i] - K @ S @ K.T, rtol=1e-7, atol=1e-9)
    # A single channel without the channel axis gives the same result.
    x0, P0 = update(x[0], P[0], z[0], H, R)
    np.testing.assert_allclose(x0, x1[0])
    np.testing.assert_allclose(P0, P1[0])


def test_predict_matches_textbook_form():
    rng = np.random.default_rng(1)
    m = TaylorModel(2, 0.01)
    x, P = rng.normal(size=(4, 3)), _spd(rng, 3, 4)
    Q = m.process_noise(rng.uniform(1, 2, size=4))
    x1, P1 = predict(x, P, m.F, Q)
    for i in range(4):
        np.testing.assert_allclose(x1[i], m.F @ x[i])
        np.testing.assert_allclose(P1[i], m.F @ P[i] @ m.F.T + Q[i], rtol=1e-12)


def test_pure_functions_validate_shapes():
    x, P = np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1))
    with pytest.raises(ValueError, match=r"P: expected a 3-D array, got shape \(3, 3\)"):
        predict(x, np.eye(3), np.eye(3), np.eye(3))
    with pytest.raises(ValueError, match=r"P: expected shape \(2, 3, 3\) to match x"):
        predict(x, np.zeros((2, 2, 2)), np.eye(3), np.eye(3))
    with pytest.raises(ValueError, match=r"F: expected shape \(3, 3\), got shape \(2, 2\)"):
        predict(x, P, np.eye(2), np.eye(3))
    with pytest.raises(ValueError, match=r"Q: expected shape \(3, 3\) or \(2, 3, 3\)"):
        predict(x, P, np.eye(3), np.eye(4))
    with pytest.raises(ValueError, match=r"z: expected shape \(2, 1\), got shape \(2,\)"):
        update(x, P, np.zeros(2), np.ones((1, 3)), np.eye(1))
    with pytest.raises(ValueError, match=r"H: expected shape \(m, 3\)"):
        update(x, P, np.zeros((2, 1)), np.ones((1, 2)), np.eye(1))
    with pytest.raises(ValueError, match="x: expected finite values"):
        predict([[np.nan, 0, 0]], np.eye(3)[None], np.eye(3), np.eye(3))


def _measurements(n_steps, N, L, signal, rng, noise):
    """z[i] is None or the noisy delayed sample arriving at step i (0-based)."""
    out = []
    for i in range(n_steps):
        if i >= L and (i - L) % N == 0:
            out.append(signal(i - L) + noise * rng.normal(size=signal(0).shape))
        else:
            out.append(None)
    return out


@pytest.mark.parametrize("adaptive", [False, True])
def test_class_agrees_with_pure_functions(adaptive):
    m = TaylorModel(2, 1e-3, delay_steps=7, measurement_interval=10)
    rng = np.random.default_rng(3)
    c = 3
    kf = DualRateKalmanFilter(m, R=1e-4, n_channels=c, adaptive=adaptive)
    w = np.array([3.0, 7.0, 11.0])
    zs = _measurements(3000, 10, 7, lambda i: np.sin(w * i * 1e-3), rng, 1e-2)
    i = 0
    while not kf.initialized:
        kf.step(zs[i])
        i += 1
    x, P = kf.x.copy(), kf.P.copy()
    H, R = m.H, np.full((c, 1, 1), 1e-4)
    for z in zs[i:]:
        Q = m.process_noise(kf.q)  # the intensity the class uses in this step
        present = kf.step(z)
        x, P = predict(x, P, m.F, Q)
        if z is not None:
            x, P = update(x, P, z[:, None], H, R)
        np.testing.assert_allclose(kf.x, x, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(kf.P, P, rtol=1e-10, atol=1e-16)
        np.testing.assert_allclose(present, x @ m.transition(7).T, rtol=1e-10, atol=1e-10)
    if adaptive:
        assert not np.allclose(kf.q, kf.q_unit)  # the adaptation did act


@pytest.mark.parametrize("r", [1, 3])
def test_covariance_stays_symmetric_psd_over_long_runs(r):
    m = TaylorModel(r, 1e-3, delay_steps=33, measurement_interval=33)
    rng = np.random.default_rng(4)
    c = 4
    freqs = np.array([0.2, 1.0, 3.0, 0.0])
    kf = DualRateKalmanFilter(m, R=(1e-3) ** 2, n_channels=c)
    worst = 0.0
    for i in range(100_000):
        z = None
        if i >= 33 and i % 33 == 0:
            z = np.sin(2 * np.pi * freqs * (i - 33) * 1e-3) + 1e-3 * rng.normal(size=c)
        kf.step(z)
        if kf.initialized and i % 250 == 0:
            for P in (kf.P, kf.P_present):
                assert np.all(P == np.swapaxes(P, -1, -2))
                eig = np.linalg.eigvalsh(P)
                scale = np.abs(P).max(axis=(1, 2))
                worst = min(worst, float((eig.min(axis=1) / scale).min()))
    assert np.all(np.isfinite(kf.P))
    assert worst > -1e-9, f"covariance lost positive semi-definiteness: {worst}"


@pytest.mark.parametrize("r,degree", [(1, 1), (2, 2), (3, 3), (3, 1)])
def test_converges_to_exact_derivatives_on_noise_free_polynomials(r, degree):
    T, L, N = 1e-3, 20, 25
    m = TaylorModel(r, T, delay_steps=L, measurement_interval=N)
    coef = np.array([[0.5, -1.0, 0.7, 0.3][: degree + 1], [2.0, 0.4, -0.2, -0.1][: degree + 1]])
    kf = DualRateKalmanFilter(m, R=1e-12, n_channels=2)

    def true_state(step):
        return np.stack([m.polynomial_state(cf, step * T) for cf in coef])

    for i in range(1500):
        z = true_state(i - L)[:, 0] if i >= L and i % N == 0 else None
        present = kf.step(z)
    np.testing.assert_allclose(present, true_state(1499), rtol=1e-6, atol=1e-6)


def test_delay_compensation_beats_the_raw_delayed_sample():
    """A 1 Hz sine seen by a 30 Hz camera one frame late: the present estimate is much closer
    to the present than the last (held) sample, and than the filter's own lagged estimate."""
    T, N, L = 1e-3, 33, 33
    m = TaylorModel(3, T, delay_steps=L, measurement_interval=N)
    kf = DualRateKalmanFilter(m, R=(1e-3) ** 2)
    rng = np.random.default_rng(5)
    w = 2 * np.pi * 1.0
    held, err_raw, err_lag, err_filt = None, [], [], []
    for i in range(6000):
        z = None
        if i >= L and i % N == 0:
            z = np.array([np.sin(w * (i - L) * T) + 1e-3 * rng.normal()])
            held = z[0]
        x = kf.step(z)
        if i >= 1000:
            truth = np.sin(w * i * T)
            err_raw.append(held - truth)
            err_lag.append(kf.x[0, 0] - truth)
            err_filt.append(x[0, 0] - truth)
    rms = [np.sqrt(np.mean(np.square(e))) for e in (err_raw, err_lag, err_filt)]
    assert rms[2] < 0.1 * rms[0], rms
    assert rms[2] < 0.1 * rms[1], rms


def test_q_adapts_to_the_motion():
    """Innovation matching raises q for a fast motion and lowers it for a still one."""
    m = TaylorModel(2, 1e-3, delay_steps=10, measurement_interval=10)
    rng = np.random.default_rng(6)
    kf = DualRateKalmanFilter(m, R=1e-6, n_channels=2)
    f = np.array([10.0, 0.0])
    for i in range(5000):
        z = None
        if i >= 10 and i % 10 == 0:
            z = np.sin(2 * np.pi * f * (i - 10) * 1e-3) + 1e-3 * rng.normal(size=2)
        kf.step(z)
    assert kf.q[0] > 100 * kf.q_unit[0]
    assert kf.q_min[1] <= kf.q[1] < 1e-4 * kf.q_unit[1]
    fixed = DualRateKalmanFilter(m, R=1e-6, adaptive=False, q=5.0)
    for _ in range(50):
        fixed.step([1.0])
    assert fixed.q.tolist() == [5.0]


def test_before_initialisation_interpolates_and_P_is_undefined():
    m = TaylorModel(2, 0.1, measurement_interval=1)
    kf = DualRateKalmanFilter(m, R=1e-6)
    assert not kf.initialized and np.isnan(kf.P).all()
    kf.step([1.0])
    np.testing.assert_allclose(kf.x_present, [[1.0, 0.0, 0.0]])
    kf.step([1.5])
    np.testing.assert_allclose(kf.x_present, [[1.5, 5.0, 0.0]])
    kf.step([2.5])  # 1, 1.5, 2.5: p(t) = 1 + 2.5 t + 25 t^2 at t = 0, 0.1, 0.2
    assert kf.initialized
    np.testing.assert_allclose(kf.x_present, [[2.5, 12.5, 50.0]], rtol=1e-9)
    kf.reset()
    assert kf.n_measurements == 0 and not kf.initialized


def test_filter_validates_parameters():
    m = TaylorModel(2, 1e-3)
    with pytest.raises(TypeError, match="model: expected a TaylorModel, got dict"):
        DualRateKalmanFilter({}, R=1.0)
    with pytest.raises(ValueError, match=r"R: expected variances > 0, got min 0\.0"):
        DualRateKalmanFilter(m, R=0.0)
    with pytest.raises(ValueError, match=r"R: expected shape \(3,\), got shape \(2,\)"):
        DualRateKalmanFilter(m, R=[1.0, 1.0], n_channels=3)
    with pytest.raises(ValueError, match="q_min: must be <= q_max"):
        DualRateKalmanFilter(m, R=1.0, q_min=2.0, q_max=1.0)
    with pytest.raises(ValueError, match=r"gain: must be in \(0, 1\], got 0"):
        DualRateKalmanFilter(m, R=1.0, gain=0)
    with pytest.raises(ValueError, match="window: must be in"):
        DualRateKalmanFilter(m, R=1.0, window=0)
    kf = DualRateKalmanFilter(m, R=1.0, n_channels=2)
    with pytest.raises(ValueError, match=r"z: expected shape \(2\), got shape \(3,\)"):
        kf.step([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="z: expected finite values"):
        kf.step([1.0, np.nan])
