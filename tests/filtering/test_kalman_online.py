"""The filter in a control loop: advancing many periods at once, lost channels, the table of
estimates between measurements."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill.filtering import DualRateKalmanFilter, TaylorModel


def _filter(order=2, delay=17, interval=17, channels=3):
    return DualRateKalmanFilter(
        TaylorModel(order, 1e-3, delay, interval), 1e-6, n_channels=channels
    )


def _measurements(rng, n, channels):
    t = np.arange(n)[:, None] * 0.017
    return np.sin(3.0 * t + np.arange(channels)) + rng.normal(0, 1e-3, (n, channels))


@settings(max_examples=25, deadline=None)
@given(
    order=st.integers(0, 3),
    gaps=st.lists(st.integers(1, 40), min_size=1, max_size=25),
    seed=st.integers(0, 1000),
)
def test_advance_is_the_same_as_stepping(order, gaps, seed):
    rng = np.random.default_rng(seed)
    Z = _measurements(rng, len(gaps), 2)
    offsets = rng.uniform(0, 1e-3, len(gaps))
    a, b = _filter(order, channels=2), _filter(order, channels=2)
    for g, z, off in zip(gaps, Z, offsets, strict=True):
        for _ in range(g - 1):
            a.step()
        a.step(z, off)
        b.advance(g, z, off)
        scale = np.abs(a.x).max() + 1.0
        np.testing.assert_allclose(b.x / scale, a.x / scale, atol=1e-9, rtol=0)
        if a.initialized:
            np.testing.assert_allclose(b.P, a.P, rtol=1e-7, atol=1e-12 * np.abs(a.P).max())
        np.testing.assert_allclose(b.q, a.q, rtol=1e-9)
    assert a.steps == b.steps and a.n_measurements == b.n_measurements


def test_the_table_holds_the_estimates_of_the_next_steps():
    rng = np.random.default_rng(1)
    kf = _filter()
    for z in _measurements(rng, 8, 3):
        kf.advance(17, z)
    X, V = kf.present_table(30)
    ref = _filter()
    for z in _measurements(np.random.default_rng(1), 8, 3):
        ref.advance(17, z)
    for i in range(30):
        np.testing.assert_allclose(X[i], ref.x_present, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(V[i], np.diagonal(ref.P_present, axis1=1, axis2=2), rtol=1e-7)
        ref.step()
    assert np.all(np.diff(V[:, :, 0], axis=0) > 0)  # no measurement: the variance grows


def test_a_lost_channel_only_predicts_and_the_others_update():
    rng = np.random.default_rng(2)
    Z = _measurements(rng, 12, 3)
    kf = _filter()
    for z in Z[:6]:
        kf.advance(17, z)
    before = kf.P[1].copy()
    z = Z[6].copy()
    z[1] = np.nan  # lost
    kf.advance(17, z, mask=np.array([True, False, True]))
    full = _filter()
    for zz in Z[:6]:
        full.advance(17, zz)
    full.advance(17)  # nothing measured: only predicts
    np.testing.assert_allclose(kf.x[1], full.x[1], rtol=1e-12)
    np.testing.assert_allclose(kf.P[1], full.P[1], rtol=1e-12)
    assert kf.P[1, 0, 0] > before[0, 0]  # the lost one's uncertainty grew
    assert kf.P[0, 0, 0] < full.P[0, 0, 0]  # the seen ones were updated
    assert np.isfinite(kf.x).all()


def test_before_initialisation_a_partial_measurement_is_not_used():
    kf = _filter(order=2)
    kf.advance(17, [0.1, np.nan, 0.2], mask=np.array([True, False, True]))
    assert kf.n_measurements == 0 and not kf.initialized
    for z in _measurements(np.random.default_rng(3), 3, 3):
        kf.advance(17, z)
    assert kf.initialized


def test_bad_masks_and_measurements_are_named():
    kf = _filter()
    with pytest.raises(ValueError, match="mask: expected 3 booleans"):
        kf.advance(1, [0.0, 0.0, 0.0], mask=[1, 0, 1])
    with pytest.raises(ValueError, match="z: expected finite values in the measured"):
        kf.advance(1, [np.nan, 0.0, 0.0], mask=np.array([True, True, False]))
    with pytest.raises(ValueError, match="steps"):
        kf.advance(0)
    with pytest.raises(ValueError, match="n_ahead"):
        kf.present_table(0)
