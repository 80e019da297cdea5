"""Skill files: the shipped definitions, every-problem validation, round trips, atomic saves."""

from __future__ import annotations

import copy
import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from petri_strategies import skills

from compskill.learning.tasks import skill_file, skill_names
from compskill.petri import (
    AdaptivePetriNet,
    Below,
    SkillDefinition,
    SkillFileError,
    adapt_transition,
    add_transition,
    check_skill_file,
    dump_skill,
    load_skill,
    loads_skill,
    save_skill,
    skill_from_dict,
    skill_warnings,
)

REPO = Path(__file__).resolve().parents[2]


def _base() -> dict:
    return yaml.safe_load(skill_file("pendulum_swingup").read_text())


def test_builtin_skills_ship_and_examples_link_to_them():
    assert set(skill_names()) >= {"nunchaku_flip", "pendulum_swingup"}
    for name in ("nunchaku_flip", "pendulum_swingup"):
        link = REPO / "examples" / "skills" / f"{name}.yaml"
        assert link.is_symlink() and not os.path.isabs(os.readlink(link))
        assert link.resolve() == skill_file(name).resolve()
    with pytest.raises(ValueError, match="unknown built-in skill 'juggle'"):
        skill_file("juggle")


def test_nunchaku_net_is_fig5():
    skill = load_skill(skill_file("nunchaku_flip"))
    net = skill.net
    arcs = {t: (tuple(net.inputs(t)), tuple(net.outputs(t))) for t in net.transitions}
    assert arcs == {
        "t0": (("P0",), ("P1",)),
        "t1": (("P1",), ("P1",)),
        "t2": (("P1",), ("P2",)),
        "t6": (("P1",), ("PF_fail",)),
        "t3": (("P2",), ("P2",)),
        "t4": (("P2",), ("P3",)),
        "t7": (("P2",), ("PF_fail",)),
        "t5": (("P3",), ("PF_success",)),
        "t8": (("P3",), ("PF_fail",)),
    }
    assert net.initial_marking.tolist() == [1, 0, 0, 0, 0, 0]
    assert net.places_with_role("success") == ("PF_success",)
    assert net.places_with_role("failure") == ("PF_fail",)
    forms = {t: skill.transition_info(t).form for t in ("t1", "t2", "t3", "t4")}
    assert forms == {"t1": "reactive", "t2": "contextual", "t3": "contextual", "t4": "contextual"}
    assert net.fire_prob("t2") < 1.0
    assert net.condition("t2").variables() == {"wrist_force"}
    assert len(skill.state_names) == 29 and skill.control_names[-1] == "hand_cmd"


def test_pendulum_skill_names():
    skill = load_skill(skill_file("pendulum_swingup"))
    assert skill.state_names == (
        "cart_pos",
        "cart_vel",
        "pole_cos",
        "pole_sin",
        "pole_vel",
        "effort",
    )
    assert skill.control_names == ("force",)
    info = skill.transition_info("t2")
    assert (info.policy, info.duration, info.termination) == (
        "balance",
        3.0,
        Below("pole_cos", 0.5),
    )


def _set(path: str, value):
    def edit(d):
        keys = path.split(".")
        for k in keys[:-1]:
            d = d[k]
        if value is _DELETE:
            del d[keys[-1]]
        else:
            d[keys[-1]] = value

    return edit


_DELETE = object()

MALFORMED = [
    (
        _set("transitions.t2.fire_prob", 1.5),
        r"transitions.t2.fire_prob: must be in \[0, 1\], got 1.5",
    ),
    (_set("transitions.t2.inputs", ["P9"]), r"transitions.t2.inputs: unknown place 'P9'"),
    (
        _set("transitions.t1.condition", {"kind": "below", "var": "pole_angle", "value": 0.1}),
        r"transitions.t1.condition.var: unknown state variable 'pole_angle'",
    ),
    (
        _set("transitions.t1.condition", {"kind": "wobbly"}),
        r"transitions.t1.condition.kind: must be one of",
    ),
    (_set("state", ["cart_pos", "cart_pos"]), r"state\[1\]: duplicate name 'cart_pos'"),
    (_set("places.P0.tokens", 0), r"places: no place holds an initial token"),
    (_set("places.PF_success.role", "normal"), r"places: no terminal place with role 'success'"),
    (_set("places.P1.role", "terminal"), r"places.P1.role: must be one of"),
    (_set("places.P0.tokens", -1), r"places.P0.tokens: must be >= 0, got -1"),
    (_set("transitions.t1.form", "ballistic"), r"transitions.t1.form: must be one of"),
    (_set("transitions.t1.duration", -0.5), r"transitions.t1.duration: must be in \(0, inf\)"),
    (_set("transitions.t1.inputs", ["PF_fail"]), r"place 'PF_fail' is terminal"),
    (_set("transitions.t1.speed", 3), r"transitions.t1.speed: unknown field"),
    (_set("transitions.t1.inputs", _DELETE), r"transitions.t1.inputs: missing"),
    (_set("transitions.t1.inputs", []), r"transitions.t1.inputs: a transition needs at least one"),
    (_set("transitions.t1.inputs", [{"P1": 0}]), r"transitions.t1.inputs.P1: must be >= 1"),
    (_set("transitions.P1", {"inputs": ["P0"]}), r"transitions.P1: name already used by a place"),
    (_set("transitions.t1.priority", 0.5), r"transitions.t1.priority: expected an integer"),
    (_set("format_version", 9), r"format_version: this compskill reads version 1, got 9"),
    (_set("name", _DELETE), r"name: missing"),
    (_set("places", {}), r"places: expected a non-empty mapping"),
    (_set("audit", [{"action": "explode", "target": "t1", "reason": "r"}]), r"audit\[0\].action"),
    (_set("colour", "red"), r"\(top level\).colour: unknown field"),
]


@pytest.mark.parametrize(("edit", "message"), MALFORMED)
def test_each_malformed_file_gets_its_own_message(tmp_path, edit, message):
    d = _base()
    edit(d)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    with pytest.raises(SkillFileError, match=message) as info:
        load_skill(path)
    assert str(path) in str(info.value)
    assert check_skill_file(path) == info.value.problems


def test_every_problem_is_reported_at_once():
    d = _base()
    for edit, _ in (MALFORMED[0], MALFORMED[1], MALFORMED[2], MALFORMED[9]):
        edit(d)
    with pytest.raises(SkillFileError) as info:
        skill_from_dict(d)
    problems = info.value.problems
    assert len(problems) == 4
    assert "4 problems" in str(info.value)


def test_duplicate_names_in_yaml_are_reported_with_lines():
    text = skill_file("pendulum_swingup").read_text()
    text = text.replace("  P2: {description: balancing upright}", "  P2: {}\n  P1: {}")
    with pytest.raises(SkillFileError, match=r"places.P1: duplicate name \(lines \d+ and \d+\)"):
        loads_skill(text)


@pytest.mark.parametrize(
    ("text", "message"),
    [("", "the file is empty"), ("a: [1,", "not valid YAML"), ("- 1", "expected a mapping")],
)
def test_not_a_skill_file(text, message):
    with pytest.raises(SkillFileError, match=message):
        loads_skill(text)


@pytest.mark.parametrize("name", ["nunchaku_flip", "pendulum_swingup"])
def test_round_trip(tmp_path, name):
    skill = load_skill(skill_file(name))
    save_skill(skill, tmp_path / "a.yaml")
    again = load_skill(tmp_path / "a.yaml")
    assert again == skill
    save_skill(again, tmp_path / "b.yaml")
    assert (tmp_path / "a.yaml").read_text() == (tmp_path / "b.yaml").read_text()


@settings(max_examples=25)  # each example parses a whole file
@given(skills())
def test_yaml_round_trip_of_random_skills(skill):
    assert loads_skill(dump_skill(skill)) == skill


def test_round_trip_after_adaptation_keeps_prototypes_and_audit(tmp_path):
    skill = load_skill(skill_file("nunchaku_flip"))
    net = skill.net
    rng = np.random.default_rng(3)
    states = rng.normal(20.0, 2.0, size=(5, len(net.state_names)))
    adapt_transition(
        net,
        "t2",
        kappa=0.3,
        floor=0.5,
        states=states,
        weights=rng.uniform(0, 1, 5),
        reason="release too early",
        trial=4,
    )
    adapt_transition(net, "t1", kappa=0.5, floor=0.1, states=[], weights=[], reason="r", trial=4)
    add_transition(net, "t9", inputs=["P2"], outputs=["P1"], reason="recovery", fire_prob=0.5)
    path = save_skill(skill, tmp_path / "adapted.yaml")
    again = load_skill(path)
    assert again == skill
    assert again.net.audit == net.audit and len(net.audit) == 5
    assert again.net.initial_fire_probs.tolist() == net.initial_fire_probs.tolist()


def test_invalid_skill_is_never_written(tmp_path):
    good = load_skill(skill_file("pendulum_swingup")).net
    net = AdaptivePetriNet(good.places, good.transitions, good.pre, good.post, good.initial_marking)
    bad = SkillDefinition("no_success", net)  # every place is "normal": no success place
    target = tmp_path / "out" / "skill.yaml"
    with pytest.raises(SkillFileError, match="no terminal place with role 'success'"):
        save_skill(bad, target)
    assert not target.parent.exists()  # not even the folder is created


def test_dict_copy_is_not_mutated_by_loading():
    d = _base()
    before = copy.deepcopy(d)
    skill_from_dict(d)
    assert d == before


def test_shipped_skills_have_no_structural_warnings():
    for name in skill_names():
        assert skill_warnings(load_skill(skill_file(name))) == []


def test_structural_warnings_name_dead_ends_and_unreachable_nodes():
    d = _base()
    d["places"]["P9"] = {}  # unreachable and a dead end
    d["transitions"]["t9"] = {"inputs": ["P9"], "outputs": ["PF_fail"]}
    d["transitions"]["t5"]["outputs"] = ["P3"]  # a new dead end
    d["places"]["P3"] = {}
    warnings = skill_warnings(skill_from_dict(d))
    assert warnings == [
        "places.P9: not reachable from the initially marked places",
        "places.P3: no transition leaves this normal place, so a token there ends the skill as "
        "neither success nor failure (give it role success or failure?)",
        "transitions.t9: can never be enabled (its input places are not reachable)",
    ]
