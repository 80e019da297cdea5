"""Tests of filter_samples: timing rules, causality, exactness, smoothing."""

import numpy as np
import pytest

from compskill.filtering import filter_samples


def _capture(motion, rate_in, delay, duration, noise=0.0, seed=0, jitter=0.0):
    """Samples taken at k / rate_in (plus jitter), each arriving ``delay`` later."""
    rng = np.random.default_rng(seed)
    taken = np.arange(0.0, duration, 1.0 / rate_in)
    taken = taken + jitter * rng.uniform(-1, 1, size=taken.size)
    Y = motion(taken)
    Y = Y + noise * rng.normal(size=Y.shape)
    return taken + delay, Y


def _ramp_quadratic(t):
    return np.stack([0.5 + 2.0 * t, 1.0 - t + 3.0 * t**2], axis=1)


@pytest.mark.parametrize(
    "rate_in, delay, jitter",
    [(25.0, 0.08, 0.0), (30.0, 1 / 30, 0.0), (30.0, 0.0123456, 3e-3), (30.0, 0.0, 0.0)],
)
def test_exact_on_polynomial_motion(rate_in, delay, jitter):
    """Off-grid arrivals, fractional delays and jitter are all fused exactly (``offset``)."""
    t, Y = _capture(_ramp_quadratic, rate_in, delay, 2.0, jitter=jitter)
    out = filter_samples(t, Y, rate_in=rate_in, delay=delay, rate_out=1000, meas_std=1e-9, order=2)
    n_out = int(np.ceil((t[-1] - t[0]) * 1000 - 1e-9)) + 1
    assert out.t.shape == (n_out,) and out.x.shape == (n_out, 2, 3)
    np.testing.assert_allclose(np.diff(out.t), 1e-3, rtol=1e-9)
    assert out.t[-1] >= t[-1] > out.t[-2]
    late = out.t >= t[2]  # once r + 1 samples have arrived
    np.testing.assert_allclose(out.x[late, :, 0], _ramp_quadratic(out.t[late]), atol=1e-7)
    vel = np.stack([np.full(late.sum(), 2.0), -1.0 + 6.0 * out.t[late]], axis=1)
    np.testing.assert_allclose(out.x[late, :, 1], vel, atol=1e-5)
    np.testing.assert_allclose(out.x[late, 1, 2], 6.0, atol=1e-3)


def test_estimates_are_causal():
    """Changing a sample changes no output before it arrived."""
    t, Y = _capture(lambda s: np.sin(2 * np.pi * s)[:, None], 30.0, 1 / 30, 3.0, noise=1e-3)
    out = filter_samples(t, Y, rate_in=30, delay=1 / 30, rate_out=1000)
    Y2 = Y.copy()
    Y2[50] += 0.5
    out2 = filter_samples(t, Y2, rate_in=30, delay=1 / 30, rate_out=1000)
    arrived = int(np.ceil((t[50] - t[0]) * 1000))
    np.testing.assert_array_equal(out.x[:arrived], out2.x[:arrived])
    assert not np.allclose(out.x[arrived:], out2.x[arrived:])


def test_jittered_arrivals_and_delay_compensation():
    w = 2 * np.pi * 1.0
    t, Y = _capture(lambda s: np.sin(w * s)[:, None], 30.0, 0.04, 8.0, noise=1e-3, jitter=2e-3)
    out = filter_samples(t, Y, rate_in=30, delay=0.04, rate_out=1000, meas_std=1e-3)
    keep = out.t > 2.0
    truth = np.sin(w * out.t[keep])
    err = out.x[keep, 0, 0] - truth
    held = Y[np.searchsorted(t, out.t[keep], side="right") - 1, 0]
    assert np.sqrt(np.mean(err**2)) < 0.1 * np.sqrt(np.mean((held - truth) ** 2))


def test_smoothing_improves_a_noisy_recording():
    w = 2 * np.pi * 1.5
    t, Y = _capture(lambda s: np.sin(w * s)[:, None], 30.0, 1 / 30, 8.0, noise=5e-3, seed=1)
    kw = dict(rate_in=30, delay=1 / 30, rate_out=1000, meas_std=5e-3)
    causal = filter_samples(t, Y, **kw)
    smooth = filter_samples(t, Y, smooth=True, **kw)
    np.testing.assert_array_equal(causal.t, smooth.t)
    keep = (causal.t > 1.0) & (causal.t < causal.t[-1] - 0.2)
    pos = np.sin(w * causal.t[keep])
    vel = w * np.cos(w * causal.t[keep])

    def rms(x, truth):
        return np.sqrt(np.mean((x - truth) ** 2))

    assert rms(smooth.x[keep, 0, 0], pos) < 0.5 * rms(causal.x[keep, 0, 0], pos)
    assert rms(smooth.x[keep, 0, 1], vel) < 0.5 * rms(causal.x[keep, 0, 1], vel)


def test_fewer_samples_than_the_order():
    out = filter_samples([0.0, 0.1], [1.0, 2.0], rate_in=10, delay=0, rate_out=10, order=3)
    np.testing.assert_allclose(out.x[:, 0, :2], [[1.0, 0.0], [2.0, 10.0]])
    sm = filter_samples(
        [0.0, 0.1], [1.0, 2.0], rate_in=10, delay=0, rate_out=10, order=3, smooth=True
    )
    np.testing.assert_allclose(sm.x[-1, 0, :2], [2.0, 10.0])


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(t=[0.0, 0.2, 0.1]), r"t: time stamps must increase, got t\[2\] = 0.1 after"),
        (dict(t=[0.0, 0.1, 0.1]), r"t: time stamps must increase, got t\[2\] = 0.1"),
        (dict(Y=[1.0, np.nan, 2.0]), "Y: expected finite values"),
        (dict(Y=[1.0, 2.0]), r"Y: expected 3 rows \(one per time stamp\), got shape \(2, 1\)"),
        (dict(rate_in=0), r"rate_in: must be in \(0, inf\), got 0"),
        (dict(rate_out=-5.0), r"rate_out: must be in \(0, inf\), got -5.0"),
        (dict(rate_out=5.0), "rate_out: must be >= rate_in = 10 Hz, got 5"),
        (dict(delay=-0.1), r"delay: must be in \[0, inf\), got -0.1"),
        (dict(rate_in=30.0), r"rate_in: the samples arrive every 0.1 s \(median\), i.e. at 10 Hz"),
        (dict(meas_std=0.0), "meas_std: expected values > 0"),
        (
            dict(t=[0.0, 0.1002, 0.1008, 0.2, 0.3], Y=[1.0, 2, 3, 4, 5]),
            r"t: samples 1 and 2 \(t = 0.1002 and 0.1008 s\) fall into the same output period",
        ),
    ],
)
def test_errors_name_the_field(change, message):
    kw = dict(t=[0.0, 0.1, 0.2], Y=[1.0, 2.0, 3.0], rate_in=10, delay=0.1, rate_out=1000)
    kw.update(change)
    with pytest.raises(ValueError, match=message):
        filter_samples(kw.pop("t"), kw.pop("Y"), **kw)
