"""Adaptation: Eq. (3) decay, Eq. (4) condition update, structural edits, the audit log."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from petri_strategies import nets

from compskill.learning.tasks import skill_file
from compskill.petri import (
    Above,
    AdaptivePetriNet,
    Below,
    PrototypeCondition,
    adapt_transition,
    add_place,
    add_transition,
    decay_fire_prob,
    drop_place,
    drop_transition,
    load_skill,
    prototype_variables,
    set_condition,
    set_duration,
    set_fire_prob,
    update_condition,
)


@pytest.fixture
def pendulum() -> AdaptivePetriNet:
    return load_skill(skill_file("pendulum_swingup")).net


def test_decay_is_eq3_and_logged(pendulum):
    new = decay_fire_prob(pendulum, "t2", 0.8, reason="trial 3 failed at t2", trial=3)
    assert new == pytest.approx(0.8) and pendulum.fire_prob("t2") == new
    (rec,) = pendulum.audit
    assert (rec.action, rec.target, rec.old, rec.new, rec.trial) == ("decay", "t2", 1.0, new, 3)
    assert rec.reason == "trial 3 failed at t2"


@pytest.mark.parametrize("kappa", [0.0, 1.0, 1.5, -0.1])
def test_decay_rejects_kappa_outside_open_unit_interval(pendulum, kappa):
    with pytest.raises(ValueError, match=r"kappa: must be in \(0, 1\)"):
        decay_fire_prob(pendulum, "t2", kappa, reason="r")


def test_adapt_rebuilds_condition_below_floor_and_resets_lambda(pendulum):
    states = np.zeros((3, len(pendulum.state_names)))
    states[:, pendulum.state_names.index("pole_cos")] = [0.9, 0.95, 0.8]
    weights = [1.0, 1.0, 0.0]
    out = adapt_transition(
        pendulum, "t2", kappa=0.5, floor=0.6, states=states, weights=weights, reason="r", trial=1
    )
    assert out.condition_updated and out.fire_prob == 1.0  # reset to the mentor's value
    cond = pendulum.condition("t2")
    assert isinstance(cond, PrototypeCondition)
    assert cond.vars == ("pole_cos",)  # the variables the old condition read
    assert cond.center == pytest.approx((0.925,))  # the zero-weight trial does not count
    assert [r.action for r in pendulum.audit] == ["decay", "update_condition", "reset_fire_prob"]
    assert pendulum.audit[1].old == {"kind": "above", "var": "pole_cos", "value": 0.85}


def test_adapt_above_floor_only_decays(pendulum):
    out = adapt_transition(pendulum, "t2", kappa=0.9, floor=0.5, states=[], weights=[], reason="r")
    assert not out.condition_updated and out.fire_prob == pytest.approx(0.9)
    assert pendulum.condition("t2") == Above("pole_cos", 0.85)


def test_adapt_needing_a_rebuild_without_states_fails_before_any_change(pendulum):
    before = pendulum.copy()
    with pytest.raises(ValueError, match="needs at least one recorded firing state"):
        adapt_transition(pendulum, "t2", kappa=0.1, floor=0.5, states=[], weights=[], reason="r")
    assert pendulum == before


def test_update_condition_with_reset_value_and_explicit_vars(pendulum):
    states = np.ones((2, len(pendulum.state_names)))
    cond = update_condition(
        pendulum, "t0", states, [1, 1], reason="r", vars=["cart_pos", "pole_cos"], reset_to=0.7
    )
    assert cond.vars == ("cart_pos", "pole_cos") and pendulum.fire_prob("t0") == 0.7
    with pytest.raises(ValueError, match="vars: expected state variables among"):
        update_condition(pendulum, "t0", states, [1, 1], reason="r", vars=["nope"])


@pytest.fixture
def nunchaku() -> AdaptivePetriNet:
    return load_skill(skill_file("nunchaku_flip")).net


def _touch_back_states(net: AdaptivePetriNet, values) -> np.ndarray:
    states = np.zeros((len(values), len(net.state_names)))
    states[:, net.state_names.index("touch_back")] = values
    return states


def test_eq4_rebuild_keeps_the_time_limits_of_a_conjunction(nunchaku):
    # t4: (place time >= 0.3 s) and (touch_back < 1); the firing states say nothing of the wait
    states = _touch_back_states(nunchaku, [0.0, 0.2, 0.4])
    proto = update_condition(nunchaku, "t4", states, [1, 1, 1], reason="r")
    assert proto.vars == ("touch_back",)
    cond = nunchaku.condition("t4")
    assert cond.to_dict()["kind"] == "all"
    assert cond.to_dict()["of"][0] == {"kind": "place_elapsed", "seconds": 0.3}
    x = np.zeros(len(nunchaku.state_names))
    j = nunchaku.transition_index("t4")
    assert not cond.compile(nunchaku.state_names)(x, 0.1, 5.0)  # the wait still holds it back
    assert cond.compile(nunchaku.state_names)(x, 0.4, 5.0)
    assert nunchaku.audit[-2].new == cond.to_dict()
    # a second rebuild replaces the prototype and keeps the same timer once
    update_condition(nunchaku, "t4", states + 0.1, [1, 1, 1], reason="r")
    parts = nunchaku.condition(j).to_dict()["of"]
    assert [p["kind"] for p in parts] == ["place_elapsed", "prototype"]


def test_eq4_rebuild_can_drop_the_time_limits(nunchaku):
    states = _touch_back_states(nunchaku, [0.0, 0.2, 0.4])
    proto = update_condition(nunchaku, "t4", states, [1, 1, 1], reason="r", keep_time_limits=False)
    assert nunchaku.condition("t4") == proto
    with pytest.raises(TypeError, match="keep_time_limits: expected a bool"):
        update_condition(nunchaku, "t4", states, [1, 1, 1], reason="r", keep_time_limits="yes")


def test_adapt_transition_keeps_the_time_limits_when_it_rebuilds(nunchaku):
    states = _touch_back_states(nunchaku, [0.0, 0.2, 0.4])
    out = adapt_transition(
        nunchaku, "t4", kappa=0.5, floor=0.9, states=states, weights=[1, 1, 1], reason="r"
    )
    assert out.condition_updated
    assert [p["kind"] for p in out.condition.to_dict()["of"]] == ["place_elapsed", "prototype"]
    out = adapt_transition(
        nunchaku,
        "t4",
        kappa=0.5,
        floor=0.9,
        states=states,
        weights=[1, 1, 1],
        reason="r",
        keep_time_limits=False,
    )
    assert out.condition.to_dict()["kind"] == "prototype"


def test_recovery_transition_from_fall_back_to_swinging(pendulum):
    add_transition(
        pendulum,
        "t6",
        inputs=["P2"],
        outputs=["P1"],
        condition=Below("pole_cos", 0.5),
        policy="swing",
        priority=2,
        reason="trial 7: t4 fired; add a recovery",
        trial=7,
    )
    j = pendulum.transition_index("t6")
    assert pendulum.incidence[:, j].tolist() == [0, 1, -1, 0, 0]
    x = np.zeros(len(pendulum.state_names))
    chosen = pendulum.decide([0, 0, 1, 0, 0], x, 0.0, 1.0, np.random.default_rng(0))
    assert chosen == ["t6"]  # priority 2 beats the fall t4 (priority 1)
    assert pendulum.audit[-1].action == "add_transition"
    assert pendulum.audit[-1].new["condition"] == {"kind": "below", "var": "pole_cos", "value": 0.5}


@given(nets(), st.integers(0, 4), st.integers(0, 4), st.integers(1, 3))
def test_add_then_drop_transition_gives_back_the_net(net, i, o, w):
    before = net.copy()
    inp, out = net.places[i % net.n_places], net.places[o % net.n_places]
    add_transition(net, "t_new", inputs={inp: w}, outputs=[out], reason="r")
    assert net.n_transitions == before.n_transitions + 1
    assert np.array_equal(net.incidence[:, :-1], before.incidence)
    drop_transition(net, "t_new", reason="r")
    assert net.equals(before, audit=False)
    assert [r.action for r in net.audit] == ["add_transition", "drop_transition"]


@given(nets())
def test_add_then_drop_place_gives_back_the_net(net):
    before = net.copy()
    add_place(net, "P_new", tokens=2, role="failure", reason="r")
    assert net.initial_marking[-1] == 2 and net.place_info("P_new").role == "failure"
    drop_place(net, "P_new", reason="r")
    assert net.equals(before, audit=False)


def test_drop_place_in_use_names_the_transitions(pendulum):
    with pytest.raises(
        ValueError, match=r"cannot drop 'P2', used by transitions t2 \(output\), t3"
    ):
        drop_place(pendulum, "P2", reason="r")


@pytest.mark.parametrize(
    ("kwargs", "exc", "message"),
    [
        ({"inputs": ["PX"]}, ValueError, "inputs: unknown place 'PX'"),
        ({"inputs": []}, ValueError, "needs at least one input place"),
        ({"inputs": {"P1": 0}}, ValueError, r"inputs.P1: must be in \[1, inf\]"),
        ({"fire_prob": 2.0}, ValueError, r"fire_prob: must be in \[0, 1\]"),
        ({"condition": Above("nope", 1.0)}, ValueError, "reads undeclared state variables"),
        ({"name": "P1"}, ValueError, "'P1' is already used"),
        ({"form": "other"}, ValueError, "form: must be one of"),
        ({"reason": ""}, ValueError, "reason: expected a non-empty string"),
    ],
)
def test_add_transition_rejects_bad_input_and_leaves_the_net(pendulum, kwargs, exc, message):
    before = pendulum.copy()
    args = {"name": "t9", "inputs": ["P1"], "outputs": ["P2"], "reason": "r"} | kwargs
    name = args.pop("name")
    with pytest.raises(exc, match=message):
        add_transition(pendulum, name, **args)
    assert pendulum == before


def test_setters_log_old_and_new(pendulum):
    set_fire_prob(pendulum, "t1", 0.25, reason="tune")
    set_condition(pendulum, "t1", Below("pole_cos", 0.8), reason="tune", trial=2)
    assert pendulum.fire_prob("t1") == 0.25
    assert [(r.action, r.old, r.new) for r in pendulum.audit] == [
        ("set_fire_prob", 1.0, 0.25),
        (
            "set_condition",
            {"kind": "below", "var": "pole_cos", "value": 0.85},
            {"kind": "below", "var": "pole_cos", "value": 0.8},
        ),
    ]


def test_compiled_conditions_follow_an_edit(pendulum):
    x = np.zeros(len(pendulum.state_names))
    x[pendulum.state_names.index("pole_cos")] = 0.8
    j = pendulum.transition_index("t1")
    assert pendulum.compiled_conditions()[j](x, 0.0, 0.0)  # 0.8 < 0.85
    set_condition(pendulum, "t1", Below("pole_cos", 0.5), reason="r")
    assert not pendulum.compiled_conditions()[j](x, 0.0, 0.0)


def test_set_duration_is_logged_saved_and_validated(tmp_path):
    from compskill.petri import save_skill

    skill = load_skill(skill_file("pendulum_swingup"))
    net = skill.net
    old = net.transition_info("t1").duration
    set_duration(net, "t1", 1.25, reason="the kept rhythm's median", trial=None)
    assert net.transition_info("t1").duration == 1.25
    (rec,) = net.audit
    assert (rec.action, rec.target, rec.old, rec.new) == ("set_duration", "t1", old, 1.25)
    save_skill(skill, tmp_path / "s.yaml")
    again = load_skill(tmp_path / "s.yaml").net
    assert again.transition_info("t1").duration == 1.25 and again.audit[-1].action == "set_duration"
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="seconds"):
            set_duration(net, "t1", bad, reason="r")
    assert net.transition_info("t1").duration == 1.25 and len(net.audit) == 1


def test_prototype_variables_are_the_given_or_the_conditions_own(pendulum):
    read = pendulum.condition("t2").variables()
    own = prototype_variables(pendulum, "t2")
    assert own and set(own) == set(read)
    assert prototype_variables(pendulum, "t2", ["pole_vel", "cart_pos"]) == ("pole_vel", "cart_pos")
    with pytest.raises(ValueError, match="vars: expected state variables"):
        prototype_variables(pendulum, "t2", ["nope"])
