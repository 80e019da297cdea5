"""Hypothesis strategies for random adaptive Petri nets (shared by the petri tests)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from compskill.petri import (
    Above,
    AdaptivePetriNet,
    AllOf,
    Always,
    AnyOf,
    Below,
    Between,
    Not,
    PlaceElapsed,
    PlaceInfo,
    PrototypeCondition,
    SkillDefinition,
    SkillElapsed,
    TransitionInfo,
)

STATE = ("x0", "x1", "x2")

finite = st.floats(-5, 5, allow_nan=False, allow_infinity=False, width=32).map(float)


def leaf_conditions() -> st.SearchStrategy:
    var = st.sampled_from(STATE)
    return st.one_of(
        st.just(Always()),
        st.builds(Above, var, finite),
        st.builds(Below, var, finite),
        st.tuples(var, finite, finite).map(lambda a: Between(a[0], min(a[1:]), max(a[1:]))),
        st.builds(PlaceElapsed, st.floats(0, 2).map(float)),
        st.builds(SkillElapsed, st.floats(0, 2).map(float)),
        st.lists(st.sampled_from(STATE), min_size=1, max_size=3, unique=True).flatmap(
            lambda vs: st.builds(
                PrototypeCondition,
                st.just(tuple(vs)),
                st.tuples(*[finite] * len(vs)),
                st.tuples(*[st.floats(0, 3).map(float)] * len(vs)),
            )
        ),
    )


def conditions() -> st.SearchStrategy:
    return st.recursive(
        leaf_conditions(),
        lambda inner: st.one_of(
            st.lists(inner, max_size=3).map(lambda cs: AllOf(tuple(cs))),
            st.lists(inner, max_size=3).map(lambda cs: AnyOf(tuple(cs))),
            inner.map(Not),
        ),
        max_leaves=6,
    )


@st.composite
def nets(draw, max_places: int = 5, max_transitions: int = 5) -> AdaptivePetriNet:
    """A random APN over state variables ``STATE``; every transition has an input place."""
    n_p = draw(st.integers(1, max_places))
    n_t = draw(st.integers(1, max_transitions))
    pre = draw(arrays(np.int64, (n_p, n_t), elements=st.integers(0, 2)))
    for j in range(n_t):
        if not pre[:, j].any():
            pre[draw(st.integers(0, n_p - 1)), j] = 1
    post = draw(arrays(np.int64, (n_p, n_t), elements=st.integers(0, 2)))
    m0 = draw(arrays(np.int64, (n_p,), elements=st.integers(0, 3)))
    probs = draw(st.lists(st.floats(0, 1).map(float), min_size=n_t, max_size=n_t))
    conds = draw(st.lists(conditions(), min_size=n_t, max_size=n_t))
    prio = draw(st.lists(st.integers(0, 2), min_size=n_t, max_size=n_t))
    places = [f"P{i}" for i in range(n_p)]
    transitions = [f"t{j}" for j in range(n_t)]
    return AdaptivePetriNet(
        places,
        transitions,
        pre,
        post,
        m0,
        fire_probs=probs,
        conditions=conds,
        state_names=STATE,
        transition_info={
            t: TransitionInfo(policy=t, priority=p) for t, p in zip(transitions, prio, strict=True)
        },
    )


states = arrays(np.float64, (len(STATE),), elements=st.floats(-6, 6, width=32))


@st.composite
def skills(draw) -> SkillDefinition:
    """A valid skill: a random net with an initial token, plus a success place without arcs."""
    net = draw(nets().filter(lambda n: n.initial_marking.any()))
    zeros = np.zeros((1, net.n_transitions), dtype=int)
    infos = {t: net.transition_info(t) for t in net.transitions}
    if draw(st.booleans()):  # some timed actions with a termination condition
        infos = {
            t: TransitionInfo(i.policy, "contextual", 0.5, draw(conditions()), i.priority, "d")
            for t, i in infos.items()
        }
    return SkillDefinition(
        "random",
        AdaptivePetriNet(
            [*net.places, "PF"],
            net.transitions,
            np.vstack([net.pre, zeros]),
            np.vstack([net.post, zeros]),
            [*net.initial_marking, 0],
            fire_probs=net.fire_probs,
            conditions=net.conditions,
            state_names=net.state_names,
            place_info={"PF": PlaceInfo("success")},
            transition_info=infos,
        ),
        ("u",),
    )
