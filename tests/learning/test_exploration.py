import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compskill.learning.exploration import (
    Exploration,
    MixArms,
    PlanArms,
    RhythmArms,
    ThompsonBandit,
    best_arm,
    split_rhythms,
)

tries_st = st.lists(st.tuples(st.integers(0, 20), st.integers(0, 20)), min_size=1, max_size=8).map(
    lambda rows: np.array(rows, dtype=float)
)


@given(tries_st, st.floats(0.0, 10.0))
def test_posterior_is_the_pooled_prior_plus_the_counts(tries, strength):
    bandit = ThompsonBandit(len(tries), strength)
    bandit.tries = tries
    alpha, beta = bandit.posterior()
    if strength > 0:
        p = (1.0 + tries[:, 0].sum()) / (2.0 + tries.sum())
        a0, b0 = strength * p, strength * (1.0 - p)
    else:
        a0 = b0 = 1.0
    np.testing.assert_allclose(alpha, a0 + tries[:, 0])
    np.testing.assert_allclose(beta, b0 + tries[:, 1])
    assert np.all(alpha > 0) and np.all(beta > 0)


@given(tries_st)
def test_best_is_a_tried_arm_of_highest_posterior_mean(tries):
    best = best_arm(tries)
    n = tries.sum(axis=1)
    if not n.sum():
        assert best is None
        return
    mean = (1.0 + tries[:, 0]) / (2.0 + n)
    assert n[best] > 0 and mean[best] == mean[n > 0].max()


def test_draw_is_seeded_and_the_record_counts():
    bandit = ThompsonBandit(3)
    bandit.record(2, True)
    bandit.record(2, True)
    bandit.record(0, False)
    assert bandit.tries.tolist() == [[0, 1], [0, 0], [2, 0]]
    draws = [bandit.draw(np.random.default_rng([1, k])) for k in range(20)]
    assert draws == [bandit.draw(np.random.default_rng([1, k])) for k in range(20)]
    with pytest.raises(IndexError, match=r"arm: expected an index in \[0, 3\)"):
        bandit.record(3, True)
    with pytest.raises(TypeError, match=r"rng: expected a numpy\.random\.Generator"):
        bandit.draw(7)
    with pytest.raises(ValueError, match="n_arms"):
        ThompsonBandit(0)


def test_exploration_round_trips_through_json():
    import json

    rhythm = RhythmArms([[0, 1], [2]], [0.5, 1.5], 1, ThompsonBandit(2, 4.0), {3: 1})
    rhythm.bandit.record(1, True)
    plan = PlanArms(ThompsonBandit(3), exemplars=np.ones((2, 2)), sources=np.array([0, 2]))
    plan.noise = np.zeros(2)
    plan.under("swing=1").record(2, False)
    plan.tried_by[3] = [0, 2]
    ex = Exploration({"swing": rhythm}, {"release": plan}, settled=True)
    again = Exploration.from_dict(json.loads(json.dumps(ex.to_dict())))
    assert again.to_dict() == ex.to_dict()
    assert again.rhythm_key() == "swing=1"
    assert again.plan_tries("release").tries.tolist() == [[0, 0], [0, 0], [0, 1]]
    runtime = again.plans["release"].runtime("swing=1")
    assert runtime["alpha"].tolist() == [1.0, 1.0] and runtime["beta"].tolist() == [1.0, 2.0]
    with pytest.raises(KeyError, match="does not explore plans"):
        again.plan_tries("swing")


def test_rhythms_split_within_styles_at_the_gap():
    runs = [(0.5, 0), (0.52, 1), (1.5, 2), (0.51, 3)]
    groups = split_rhythms(runs, ["a", "a", "a", "b"], 0.15)
    assert groups == [[(0.5, 0), (0.52, 1)], [(1.5, 2)], [(0.51, 3)]]
    assert len(split_rhythms(runs, [""] * 4, 0.15)) == 2
    with pytest.raises(ValueError, match="styles: expected one per run"):
        split_rhythms(runs, ["a"], 0.15)


def test_mixes_scale_one_style_per_arm_and_round_trip():
    mixes = MixArms.create(["slow", "fast", "slow"], (0.3, 0.1))
    assert mixes.styles == ["fast", "slow"]
    np.testing.assert_array_equal(mixes.factors, [[1, 1], [0.3, 1], [0.1, 1], [1, 0.3], [1, 0.1]])
    np.testing.assert_array_equal(mixes.weights(3, ["fast", "slow", "other"]), [1, 0.3, 1])
    assert mixes.describe(2) == "fast=0.1, slow=1"
    mixes.bandit.record(1, True)
    mixes.of_trial[0] = 1
    again = MixArms.from_dict(json.loads(json.dumps(mixes.to_dict())))
    np.testing.assert_array_equal(again.factors, mixes.factors)
    np.testing.assert_array_equal(again.bandit.tries, mixes.bandit.tries)
    assert again.of_trial == {0: 1} and again.styles == mixes.styles
    ex = Exploration(mixes=mixes)
    assert Exploration.from_dict(json.loads(json.dumps(ex.to_dict()))).mixes.current == 0
    assert Exploration.from_dict({**ex.to_dict(), "mixes": None}).mixes is None


def test_mixes_are_validated():
    with pytest.raises(ValueError, match="two styles"):
        MixArms.create(["only"], (0.3,))
    with pytest.raises(ValueError, match=r"cuts\[1\]"):
        MixArms.create(["a", "b"], (0.3, 1.0))
    with pytest.raises(IndexError, match="arm"):
        MixArms.create(["a", "b"], (0.3,)).weights(3, ["a"])
    bad = MixArms.create(["a", "b"], (0.3,)).to_dict()
    bad["factors"][1][0] = -1.0
    with pytest.raises(ValueError, match=r"mixes\.factors"):
        MixArms.from_dict(bad)
