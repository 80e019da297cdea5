"""Firing semantics: Eq. (1) state equation, Eq. (2) decisions, the conflict rule."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from petri_strategies import STATE, nets, states

from compskill.petri import AdaptivePetriNet, Always, Below, PetriNet, TransitionInfo


@given(nets(), st.lists(st.booleans(), min_size=5, max_size=5), st.integers(0, 3))
def test_fire_follows_state_equation_and_start_complete_sum_to_it(net, mask, extra):
    m = net.initial_marking + extra
    mu = np.array(mask[: net.n_transitions], dtype=bool)
    if np.any(net.pre @ mu.astype(int) > m):
        with pytest.raises(ValueError, match="cannot fire together"):
            net.fire(m, mu)
        return
    fired = net.fire(m, mu)
    assert np.array_equal(fired, m + net.incidence @ mu.astype(int))  # Eq. (1)
    mid = net.start(m, mu)
    assert np.all(mid >= 0)
    assert np.array_equal(net.complete(mid, mu), fired)
    assert np.all(fired >= 0)


@given(nets(), states, st.floats(0, 3), st.floats(0, 3), st.integers(0, 2**32 - 1))
def test_decide_starts_only_enabled_transitions_whose_condition_holds(net, x, pe, se, seed):
    m = net.initial_marking
    chosen = net.decide(m, x, pe, se, np.random.default_rng(seed))
    ref = net.explain_decision(m, x, pe, se, np.random.default_rng(seed))
    assert tuple(chosen) == ref.chosen
    state = dict(zip(STATE, x.tolist(), strict=True))
    for t in chosen:
        j = net.transition_index(t)
        assert ref.enabled[j] and ref.p[j] and ref.mu[j]
        assert net.condition(t).evaluate(state, pe, se)
    assert np.array_equal(ref.mu, ref.d & ref.p)  # Eq. (2)
    assert not np.any(ref.d & ~ref.enabled)
    after = net.start(m, chosen)  # raises if the chosen set is not jointly enabled
    assert np.all(after >= 0)


@given(nets(), st.integers(0, 2**32 - 1))
def test_marking_never_negative_over_many_decisions(net, seed):
    rng = np.random.default_rng(seed)
    m = net.initial_marking
    running: list[str] = []
    for _ in range(30):
        x = rng.normal(size=len(STATE))
        for t in running:
            m = net.complete(m, t)
        running = net.decide(m, x, float(rng.uniform(0, 3)), 1.0, rng)
        m = net.start(m, running)
        assert np.all(m >= 0)


def test_one_uniform_per_transition_per_decision_whatever_the_state():
    net = AdaptivePetriNet(
        ["P0", "P1"],
        ["a", "b", "c"],
        [[1, 1, 0], [0, 0, 1]],
        [[0, 0, 1], [1, 1, 0]],
        [1, 0],
        fire_probs=[0.5, 0.5, 0.5],
        conditions=[Below("x0", 0.0), Always(), Always()],
        state_names=STATE,
    )
    for x in (np.full(3, -1.0), np.full(3, 1.0)):
        rng, ref = np.random.default_rng(7), np.random.default_rng(7)
        net.decide([0, 0], x, 0.0, 0.0, rng)
        ref.random(3)
        assert rng.random() == ref.random()


@pytest.mark.parametrize("lam", [0.05, 0.3, 0.9])
def test_bernoulli_firing_frequency_matches_lambda(lam):
    n = 20_000
    net = AdaptivePetriNet(["P"], ["t"], [[1]], [[1]], [1], fire_probs=[lam])
    rng = np.random.default_rng(12345)
    fired = sum(bool(net.decide_indices([1], np.zeros(0), 0.0, 0.0, rng)) for _ in range(n))
    sd = np.sqrt(n * lam * (1 - lam))
    assert abs(fired - n * lam) < 4 * sd  # binomial tolerance, fixed seed


def _conflict_net(priorities, tokens=1):
    return AdaptivePetriNet(
        ["P", "A", "B"],
        ["ta", "tb"],
        [[1, 1], [0, 0], [0, 0]],
        [[0, 0], [1, 0], [0, 1]],
        [tokens, 0, 0],
        transition_info={
            "ta": TransitionInfo("ta", priority=priorities[0]),
            "tb": TransitionInfo("tb", priority=priorities[1]),
        },
    )


@pytest.mark.parametrize(
    ("priorities", "tokens", "expected"),
    [
        ((0, 0), 1, ["ta"]),  # tie: declaration order
        ((0, 1), 1, ["tb"]),  # higher priority first
        ((0, 1), 2, ["tb", "ta"]),  # enough tokens: both
    ],
)
def test_conflict_rule(priorities, tokens, expected):
    net = _conflict_net(priorities, tokens)
    m = [tokens, 0, 0]
    assert net.decide(m, np.zeros(0), 0.0, 0.0, np.random.default_rng(0)) == expected


def test_place_elapsed_array_uses_the_last_arrival_among_inputs():
    from compskill.petri import PlaceElapsed

    net = AdaptivePetriNet(
        ["A", "B", "C"],
        ["t"],
        [[1], [1], [0]],
        [[0], [0], [1]],
        [1, 1, 0],
        conditions=[PlaceElapsed(1.0)],
    )
    rng = np.random.default_rng(0)
    assert net.decide([1, 1, 0], np.zeros(0), np.array([5.0, 0.5, 9.0]), 0.0, rng) == []
    assert net.decide([1, 1, 0], np.zeros(0), np.array([5.0, 1.5, 0.0]), 0.0, rng) == ["t"]


def test_entered_places_excludes_self_loops():
    net = PetriNet(["A", "B"], ["loop", "go"], [[1, 1], [0, 0]], [[1, 0], [0, 1]], [1, 0])
    assert net.entered_places("loop") == ()
    assert net.entered_places("go") == ("B",)
    assert net.entered_place_indices("go").tolist() == [1]
    assert net.entered_place_indices("loop").tolist() == []


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"places": ["A", "A"]}, "places: names must be unique"),
        ({"transitions": ["A"]}, "transitions: names already used by places"),
        ({"pre": [[1], [0], [0]]}, r"pre: expected shape \(2, 1\)"),
        ({"post": [[-1], [0]]}, "post: arc weights must be >= 0"),
        ({"initial_marking": [1, -1]}, "initial_marking: token counts must be >= 0"),
        ({"initial_marking": [0.5, 0]}, "initial_marking: expected integer token counts"),
    ],
)
def test_petri_net_rejects_bad_input_naming_the_field(kwargs, message):
    args = {
        "places": ["A", "B"],
        "transitions": ["t"],
        "pre": [[1], [0]],
        "post": [[0], [1]],
        "initial_marking": [1, 0],
    } | kwargs
    with pytest.raises(ValueError, match=message):
        PetriNet(**args)


def test_apn_rejects_probability_and_undeclared_variables():
    base = dict(places=["A"], transitions=["t"], pre=[[1]], post=[[1]], initial_marking=[1])
    with pytest.raises(ValueError, match=r"fire_probs.t: must be in \[0, 1\], got 1.5"):
        AdaptivePetriNet(**base, fire_probs=[1.5])
    with pytest.raises(ValueError, match=r"conditions.t: reads undeclared state variables \['y'\]"):
        AdaptivePetriNet(**base, conditions=[Below("y", 0.0)], state_names=["x"])


def test_fire_names_the_disabled_transition_and_short_place():
    net = PetriNet(["A", "B"], ["t"], [[1], [0]], [[0], [1]], [0, 0])
    with pytest.raises(ValueError, match=r"\['t'\] cannot fire together .* in \['A'\]"):
        net.fire([0, 0], "t")
    with pytest.raises(KeyError, match="unknown transition 'u'"):
        net.fire([1, 0], "u")


def test_decide_checks_the_state_length_and_fire_accepts_a_bool_list():
    net = AdaptivePetriNet(["A", "B"], ["t"], [[1], [0]], [[0], [1]], [1, 0], state_names=STATE)
    with pytest.raises(ValueError, match=r"x: expected shape \(3,\), got 2 entries"):
        net.decide([1, 0], np.zeros(2), 0.0, 0.0, np.random.default_rng(0))
    with pytest.raises(TypeError, match=r"rng: expected a numpy\.random\.Generator"):
        net.decide([1, 0], np.zeros(3), 0.0, 0.0, 7)
    assert net.fire([1, 0], [True]).tolist() == [0, 1]
    with pytest.raises(ValueError, match=r"mu: expected shape \(1,\)"):
        net.fire([1, 0], [True, False])
