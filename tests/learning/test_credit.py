import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from compskill.learning.credit import update_demo_weights

STYLES = np.array(["a", "a", "b", "b", "c"])
USED = np.array([True, True, True, True, False])


def test_a_failing_trial_that_leaned_on_a_style_lowers_it():
    w = np.ones(5)
    share = np.array([0.4, 0.4, 0.1, 0.1, 0.0])
    out = update_demo_weights(w, USED, share, -1.0, 0.5, (0.01, 10.0), STYLES)
    assert out[0] == out[1] < 1.0 < out[2] == out[3]
    assert out[4] == 1.0  # unused demonstrations are left alone
    up = update_demo_weights(w, USED, share, +1.0, 0.5, (0.01, 10.0), STYLES)
    assert up[0] > 1.0 > up[2]


def test_even_shares_move_nothing():
    share = np.array([0.25, 0.25, 0.25, 0.25, 0.0])
    out = update_demo_weights(np.ones(5), USED, share, -2.0, 1.0, (0.01, 10.0), STYLES)
    np.testing.assert_allclose(out, 1.0)


@given(
    st.lists(st.floats(0.0, 1.0), min_size=5, max_size=5),
    st.floats(-2.0, 2.0),
    st.floats(0.0, 2.0),
    st.booleans(),
)
def test_used_weights_keep_mean_one_within_bounds(raw, advantage, lr, by_style):
    share = np.array(raw)
    out = update_demo_weights(
        np.ones(5), USED, share, advantage, lr, (0.05, 5.0), STYLES if by_style else None
    )
    assert np.all((out[USED] >= 0.05) & (out[USED] <= 5.0))
    if 0.05 < out[USED].min() and out[USED].max() < 5.0:
        np.testing.assert_allclose(out[USED].mean(), 1.0)
    assert out[4] == 1.0
