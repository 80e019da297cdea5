"""Firing conditions: compiled path agrees with the reference, dict round trip, Eq. (4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from petri_strategies import STATE, conditions, states

from compskill.petri import (
    Above,
    AllOf,
    Always,
    AnyOf,
    Below,
    Between,
    Not,
    PlaceElapsed,
    PrototypeCondition,
    SkillElapsed,
    condition_from_dict,
)


@given(conditions(), states, st.floats(0, 3), st.floats(0, 3))
def test_compiled_condition_agrees_with_reference(cond, x, pe, se):
    f = cond.compile(STATE)
    state = dict(zip(STATE, x.tolist(), strict=True))
    assert f(x, pe, se) == cond.evaluate(state, pe, se)


@given(conditions())
def test_dict_round_trip(cond):
    assert condition_from_dict(cond.to_dict()) == cond


@pytest.mark.parametrize(
    ("cond", "text"),
    [
        (Above("pole_cos", 0.85), "pole_cos > 0.85"),
        (Below("wrist_force", 20.0), "wrist_force < 20"),
        (Between("x", -1.0, 2.5), "-1 <= x <= 2.5"),
        (PlaceElapsed(0.3), "place time >= 0.3 s"),
        (SkillElapsed(8.0), "skill time >= 8 s"),
        (Always(), "always"),
        (Not(Above("a", 1.0)), "not (a > 1)"),
        (AllOf((Above("a", 1.0), SkillElapsed(2.0))), "(a > 1) and (skill time >= 2 s)"),
        (AnyOf(()), "never"),
        (PrototypeCondition(("a",), (1.0,), (0.5,)), "prototype: |a - 1| <= 0.5"),
    ],
)
def test_describe(cond, text):
    assert cond.describe() == text


def test_thresholds_are_strict_and_between_inclusive():
    assert not Above("a", 1.0).evaluate({"a": 1.0})
    assert not Below("a", 1.0).evaluate({"a": 1.0})
    assert Between("a", 1.0, 2.0).evaluate({"a": 1.0})
    assert PlaceElapsed(1.0).evaluate({}, place_elapsed=1.0)
    assert not SkillElapsed(1.0).evaluate({}, skill_elapsed=0.999)


def test_nan_state_makes_thresholds_false():
    x = np.array([np.nan])
    assert not Above("a", 0.0).compile(["a"])(x, 0.0, 0.0)
    assert not Below("a", 0.0).compile(["a"])(x, 0.0, 0.0)


@pytest.mark.parametrize(
    ("obj", "message"),
    [
        ({"kind": "sideways"}, "condition.kind: must be one of"),
        ({"kind": "above", "var": "a"}, r"condition.value: missing \(required for kind 'above'\)"),
        ({"kind": "above", "var": "zz", "value": 1}, "condition.var: unknown state variable 'zz'"),
        ({"kind": "below", "var": "a", "value": "high"}, "condition.value: expected a number"),
        ({"kind": "between", "var": "a", "low": 2, "high": 1}, "expected low <= high"),
        ({"kind": "place_elapsed", "seconds": -1}, r"condition.seconds: must be in \[0, inf\)"),
        ({"kind": "all", "of": "x"}, "condition.of: expected a list of conditions"),
        ({"kind": "above", "var": "a", "value": 1, "extra": 2}, "condition.extra: unknown field"),
        (
            {"kind": "prototype", "vars": ["a"], "center": [1.0, 2.0], "tolerance": [1.0]},
            r"condition.center: expected 1 values \(one per var\), got 2",
        ),
        (
            {"kind": "any", "of": [{"kind": "above"}, {"kind": "nope"}]},
            r"condition.of\[0\].var: missing(.|\n)*condition.of\[1\].kind",
        ),
        ("a > 1", "condition: expected a mapping with a 'kind' field"),
    ],
)
def test_condition_from_dict_names_the_bad_field(obj, message):
    with pytest.raises(ValueError, match=message):
        condition_from_dict(obj, state_names=["a", "b"])


def test_compile_rejects_unknown_variable():
    with pytest.raises(ValueError, match="state variable 'b', which is not among"):
        Above("b", 0.0).compile(["a"])


def test_prototype_is_normalised_weighted_mean_with_weighted_spread():
    s = np.array([[0.0, 10.0], [2.0, 10.0], [4.0, 10.0]])
    w = np.array([1.0, 2.0, 1.0])
    c = PrototypeCondition.from_states(s, w, ["a", "b"], n_std=2.0, min_tolerance=0.01)
    assert c.center == pytest.approx((2.0, 10.0))  # sum w s / sum w, Eq. (4)
    assert c.tolerance[0] == pytest.approx(2.0 * np.sqrt(2.0))  # weighted std = sqrt(2)
    assert c.tolerance[1] == pytest.approx(0.5)  # zero spread: floored at 5 % of |10|
    assert c.n_samples == 3
    scaled = PrototypeCondition.from_states(s, 7.5 * w, ["a", "b"], n_std=2.0, min_tolerance=0.01)
    assert scaled.center == pytest.approx(c.center)
    assert scaled.tolerance == pytest.approx(c.tolerance)


@given(
    st.lists(st.floats(-10, 10), min_size=1, max_size=8).flatmap(
        lambda v: st.tuples(
            st.just(v), st.lists(st.floats(0.1, 5), min_size=len(v), max_size=len(v))
        )
    )
)
def test_prototype_accepts_the_weighted_mean_and_lies_within_the_data(data):
    values, weights = data
    c = PrototypeCondition.from_states(np.array(values)[:, None], weights, ["a"])
    assert min(values) - 1e-9 <= c.center[0] <= max(values) + 1e-9
    assert c.evaluate({"a": c.center[0]})
    assert c.tolerance[0] >= 1e-3


@pytest.mark.parametrize(
    ("states", "weights", "message"),
    [
        (np.zeros((0, 1)), np.zeros(0), "at least one recorded firing state"),
        (np.zeros((2, 1)), [1.0, -1.0], "weights: expected values >= 0"),
        (np.zeros((2, 1)), [0.0, 0.0], "at least one positive weight"),
        (np.zeros((2, 2)), [1.0, 1.0], r"states: expected 1 columns"),
        (np.zeros((2, 1)), [1.0], r"weights: expected shape \(2\)"),
    ],
)
def test_prototype_from_states_rejects_bad_input(states, weights, message):
    with pytest.raises(ValueError, match=message):
        PrototypeCondition.from_states(states, weights, ["a"])


@pytest.mark.parametrize(
    ("build", "exc", "message"),
    [
        (lambda: Above("", 1.0), ValueError, "above.var: expected a state variable name"),
        (lambda: Below("a", float("nan")), ValueError, "below.value: expected a finite number"),
        (lambda: Above("a", "1"), ValueError, "above.value: expected a finite number"),
        (lambda: Between("a", 2.0, 1.0), ValueError, "expected low <= high"),
        (lambda: PlaceElapsed(-1.0), ValueError, r"place_elapsed.seconds: must be >= 0"),
        (
            lambda: AllOf((Above("a", 1.0), "b > 1")),
            TypeError,
            r"all.of\[1\]: expected a Condition",
        ),
        (lambda: Not(True), TypeError, r"not.of\[0\]: expected a Condition"),
        (lambda: PrototypeCondition(("a",), (1.0,), (-1.0,)), ValueError, "tolerance: expected"),
    ],
)
def test_constructors_validate(build, exc, message):
    with pytest.raises(exc, match=message):
        build()


@pytest.mark.parametrize("m", [1, 3, 8, 9, 20])
def test_prototype_fast_paths_agree_with_reference_for_any_size(m):
    rng = np.random.default_rng(m)
    names = [f"v{i}" for i in range(25)]
    cond = PrototypeCondition(tuple(names[:m]), tuple(rng.normal(size=m)), (0.8,) * m)
    f = cond.compile(names[::-1])  # a different order of the state vector
    for _ in range(200):
        x = rng.normal(scale=0.5, size=25)
        if rng.random() < 0.1:
            x[rng.integers(25)] = np.nan
        state = dict(zip(names[::-1], x.tolist(), strict=True))
        assert f(x, 0.0, 0.0) == cond.evaluate(state)
