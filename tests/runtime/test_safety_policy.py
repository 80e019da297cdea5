import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compskill.runtime.policy import (
    ContextualPolicy,
    FunctionPolicy,
    HoldPolicy,
    ReactivePolicy,
    TransitionPolicy,
)
from compskill.runtime.safety import SafetyLayer, SafetyLimits


@given(st.lists(st.floats(-100, 100), min_size=2, max_size=2), st.floats(0.1, 50))
def test_filter_respects_range_and_rate(u, rate):
    layer = SafetyLayer(SafetyLimits([-1, -2], [1, 2], max_rate=[rate, rate]), ["a"], dt=1e-3)
    layer.reset()
    prev = np.zeros(2)
    for _ in range(3):
        out = layer.filter(np.array(u)).copy()
        assert np.all(out >= [-1, -2]) and np.all(out <= [1, 2])
        assert np.all(np.abs(out - prev) <= rate * 1e-3 + 1e-12)
        prev = out


@given(
    st.lists(st.lists(st.floats(-100, 100), min_size=3, max_size=3), min_size=1, max_size=5),
    st.one_of(st.none(), st.floats(0.01, 500.0)),  # a rate must be > 0 (SafetyLimits)
)
def test_filter_is_the_range_clip_of_the_rate_clip(us, rate):
    """Each output is np.clip to the rate limit around the previous output, then to the range;
    the count of clipped controls counts the outputs that differ from their input."""
    low, high = np.array([-1.0, -2.0, 0.0]), np.array([1.0, 2.0, 0.0])
    limits = SafetyLimits(low, high, max_rate=None if rate is None else [rate] * 3)
    layer = SafetyLayer(limits, ["a"], dt=1e-3)
    layer.reset()
    prev, clipped = np.zeros(3), 0
    for u in map(np.array, us):
        want = u if rate is None else np.clip(u, prev - rate * 1e-3, prev + rate * 1e-3)
        want = np.clip(want, low, high)
        clipped += not np.array_equal(want, u)
        out = layer.filter(u)
        assert np.array_equal(out, want)
        prev = out.copy()
    assert layer.n_clipped == clipped


def test_check_names_variable():
    layer = SafetyLayer(SafetyLimits([-1], [1], state_bounds={"x": (-0.5, 0.5)}), ["v", "x"], 1e-3)
    assert layer.check(np.array([9.0, 0.1])) is None
    assert layer.check(np.array([0.0, 0.7])).startswith("x=0.7 outside")


def test_limits_validation():
    with pytest.raises(ValueError, match="control_low and control_high"):
        SafetyLimits([1.0], [-1.0])
    with pytest.raises(ValueError, match=r"state_bounds.x: expected low < high"):
        SafetyLimits([-1.0], [1.0], state_bounds={"x": (1, 0)})
    with pytest.raises(ValueError, match="unknown state variables"):
        SafetyLayer(SafetyLimits([-1.0], [1.0], state_bounds={"q": (0, 1)}), ["x"], 1e-3)
    lim = SafetyLimits([-1.0], [1.0], [2.0], {"x": (0, 1)})
    assert SafetyLimits.from_dict(lim.to_dict()).to_dict() == lim.to_dict()


def test_policies_share_interface():
    rp = ReactivePolicy(lambda z: 2 * z, 1, input_index=[1])
    assert isinstance(rp, TransitionPolicy)
    np.testing.assert_allclose(rp(np.array([5.0, 3.0]), 0.0), [6.0])
    cp = ContextualPolicy(lambda z: np.array([0.0, 10.0, 20.0, 40.0]) + z[0], [0.0, 0.1], 2)
    cp.start(np.array([1.0]), 0.0)
    np.testing.assert_allclose(cp(None, 0.05), [11.0, 26.0])
    np.testing.assert_allclose(cp(None, 1.0), [21.0, 41.0])
    np.testing.assert_allclose(cp(None, -1.0), [1.0, 11.0])
    assert HoldPolicy([0.0, 1.0])(None, 3.0).tolist() == [0.0, 1.0]
    assert FunctionPolicy(lambda x, t: [t], 1)(None, 0.5).tolist() == [0.5]


def test_contextual_rejects_bad_knots():
    with pytest.raises(ValueError, match="knot_times"):
        ContextualPolicy(lambda z: z, [0.1, 0.1], 1)


@given(
    st.lists(
        st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=3, max_size=3),
        min_size=1,
        max_size=4,
    ),
    st.one_of(st.none(), st.floats(0.01, 500.0)),
)
def test_filter_gives_numpys_numbers_for_any_float(us, rate):
    """The compiled clip is NumPy's minimum(maximum(...)) for every float, NaN and infinities
    included (a NaN control stays NaN, and the rate limit then follows NumPy's NaN)."""
    low, high = np.array([-1.0, -2.0, 0.0]), np.array([1.0, 2.0, 0.0])
    limits = SafetyLimits(low, high, max_rate=None if rate is None else [rate] * 3)
    layer = SafetyLayer(limits, ["a"], dt=1e-3)
    layer.reset()
    prev = np.zeros(3)
    with np.errstate(invalid="ignore"):
        for u in map(np.array, us):
            want = u
            if rate is not None:
                step = rate * 1e-3
                want = np.minimum(np.maximum(want, prev - step), prev + step)
            want = np.minimum(np.maximum(want, low), high)
            out = layer.filter(u)
            assert np.array_equal(out, want, equal_nan=True)
            assert np.array_equal(np.signbit(out), np.signbit(want))
            prev = out.copy()


def test_check_reads_any_state_layout():
    """A state that is a non-contiguous view or of integers is checked as its float values."""
    layer = SafetyLayer(SafetyLimits([-1], [1], state_bounds={"b": (0, 5)}), ["a", "b"], dt=1e-3)
    wide = np.array([[0.0, 1.0], [9.0, 2.0]])  # column 0 is the state (0, 9)
    assert layer.check(wide[:, 0]) == "b=9 outside [0, 5]"
    assert layer.check(np.array([0, 3])) is None


@given(
    st.lists(st.floats(0.001, 1.0), min_size=1, max_size=8),
    st.lists(st.floats(-3.0, 3.0), min_size=16, max_size=16),
    st.lists(st.floats(-0.5, 2.0), min_size=1, max_size=10),
)
def test_contextual_interpolates_its_knots_as_np_interp(gaps, values, taus):
    """Between knots the control is the linear interpolation of the two around ``tau`` (to
    rounding), the first knot's before them and the last one's after."""
    knot_times = np.cumsum(gaps)
    k = len(knot_times)
    theta = np.resize(np.array(values), 2 * k)
    pol = ContextualPolicy(lambda x: theta, knot_times, 2)
    pol.start(np.zeros(1), 0.0)
    knots = theta.reshape(k, 2)
    for tau in taus:
        want = [np.interp(tau, knot_times, knots[:, c]) for c in range(2)]
        np.testing.assert_allclose(pol(np.zeros(1), tau), want, rtol=1e-12, atol=1e-12)
