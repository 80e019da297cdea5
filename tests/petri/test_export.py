"""PNML round trips and plain-net import, Graphviz DOT, the matplotlib PNG and its layout."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from petri_strategies import nets, skills

from compskill.learning.tasks import skill_file
from compskill.petri import (
    SkillFileError,
    adapt_transition,
    load_skill,
    skill_from_dict,
)
from compskill.petri._layout import layers, positions
from compskill.petri.draw import draw_net, write_png
from compskill.petri.export import (
    PNML_NS,
    PTNET_TYPE,
    from_pnml,
    read_pnml,
    to_dot,
    to_pnml,
    write_pnml,
)

NS = {"p": PNML_NS}

PLAIN = """<?xml version="1.0"?>
<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">
  <net id="other_tool_net" type="http://www.pnml.org/version-2009/grammar/ptnet">
    <name><text>made elsewhere</text></name>
    <page id="pg1">
      <place id="start"><name><text>start</text></name>
        <initialMarking><text>2</text></initialMarking>
        <graphics><position x="10" y="10"/></graphics></place>
      <place id="middle"/>
      <place id="done"/>
      <place id="Failed"/>
      <transition id="go"><toolspecific tool="other" version="3"/></transition>
      <transition id="finish"/>
      <transition id="abort"/>
      <arc id="a1" source="start" target="go"><inscription><text>2</text></inscription></arc>
      <arc id="a2" source="go" target="middle"/>
      <page id="nested">
        <arc id="a3" source="middle" target="finish"/>
        <arc id="a4" source="finish" target="done"/>
        <arc id="a5" source="middle" target="abort"/>
        <arc id="a6" source="abort" target="Failed"/>
      </page>
    </page>
  </net>
</pnml>
"""


@pytest.mark.parametrize("name", ["nunchaku_flip", "pendulum_swingup"])
def test_pnml_round_trip_of_the_shipped_skills(name):
    skill = load_skill(skill_file(name))
    back, defaults = from_pnml(to_pnml(skill))
    assert back == skill and defaults == []


def test_pnml_keeps_descriptions_verbatim():
    skill = load_skill(skill_file("pendulum_swingup"))
    d = skill.to_dict()
    d["description"] = "  two\nlines <&> "
    d["places"]["P1"]["description"] = " swinging\t"
    d["transitions"]["t1"]["description"] = '"quoted" & spaced  '
    skill = skill_from_dict(d)
    assert from_pnml(to_pnml(skill))[0] == skill


def test_pnml_round_trip_after_adaptation(tmp_path):
    skill = load_skill(skill_file("nunchaku_flip"))
    states = np.random.default_rng(0).normal(21, 1, size=(4, len(skill.state_names)))
    adapt_transition(
        skill.net,
        "t2",
        kappa=0.2,
        floor=0.5,
        states=states,
        weights=[1, 1, 0, 2],
        reason="r",
        trial=3,
    )
    back, _ = read_pnml(write_pnml(skill, tmp_path / "a.pnml"))
    assert back == skill and len(back.net.audit) == 3


@settings(max_examples=25)  # each example parses a whole file
@given(skills())
def test_pnml_round_trip_of_random_skills(skill):
    back, defaults = from_pnml(to_pnml(skill))
    assert back == skill and defaults == []


def test_pnml_is_a_ptnet_with_markings_and_inscriptions():
    skill = load_skill(skill_file("pendulum_swingup"))
    root = ET.fromstring(to_pnml(skill))
    net = root.find("p:net", NS)
    assert net.get("type") == PTNET_TYPE
    p0 = net.find("p:page/p:place[@id='P0']", NS)
    assert p0.find("p:initialMarking/p:text", NS).text == "1"
    arcs = net.findall("p:page/p:arc", NS)
    assert len(arcs) == np.count_nonzero(skill.net.pre) + np.count_nonzero(skill.net.post)
    tool = net.find("p:page/p:transition[@id='t1']/p:toolspecific[@tool='compskill']", NS)
    assert tool.find("p:fire_prob", NS).text == "1.0"


def test_plain_pnml_imports_with_reported_defaults():
    skill, defaults = from_pnml(PLAIN)
    net = skill.net
    assert skill.name == "other_tool_net"
    assert net.initial_marking.tolist() == [2, 0, 0, 0]
    assert net.inputs("go") == {"start": 2}
    assert net.place_info("done").role == "success"
    assert net.place_info("Failed").role == "failure"
    assert net.place_info("middle").role == "normal"
    assert all(net.fire_prob(t) == 1.0 for t in net.transitions)
    assert net.transition_info("finish").policy == "finish"
    assert "no compskill data: no state or control variables declared" in defaults
    assert "transitions.go: fire_prob 1.0, condition always, policy 'go', form reactive" in defaults
    assert "places.done: sink place, role 'success'" in defaults
    assert "places.Failed: sink place, role 'failure'" in defaults


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda s: (
                s.replace('source="abort" target="Failed"', 'source="abort" target="start"')
                .replace('source="finish" target="done"', 'source="finish" target="start"')
                .replace('<place id="done"/>', "")
                .replace('<place id="Failed"/>', "")
            ),
            "no terminal place with role 'success'",
        ),
        (
            lambda s: s.replace('target="go"', 'target="middle"'),
            r"arcs.a1: must join a place and a transition",
        ),
        (
            lambda s: s.replace(
                "<text>2</text></initialMarking>", "<text>two</text></initialMarking>"
            ),
            r"places.start.initialMarking: expected an integer, got 'two'",
        ),
        (lambda s: s[:100], "not well-formed XML"),
        (
            lambda s: s.replace('<place id="middle"/>', '<place id="middle"/><place id="go"/>'),
            r"transitions.go: duplicate id",
        ),
        (lambda s: s.replace("<pnml", "<other").replace("</pnml>", "</other>"), "expected <pnml>"),
    ],
)
def test_bad_pnml_is_reported(edit, message):
    with pytest.raises(SkillFileError, match=message):
        from_pnml(edit(PLAIN))


def test_dot_lists_places_transitions_and_arcs():
    skill = load_skill(skill_file("nunchaku_flip"))
    dot = to_dot(skill)
    assert dot.startswith('digraph "nunchaku_flip" {') and dot.rstrip().endswith("}")
    assert '"P0" [shape=circle' in dot and 'label="P0\\n\u25cf"' in dot
    assert '"PF_success" [shape=doublecircle' in dot
    assert "\u03bb=0.9\\nwrist_force > 20" in dot
    n_arcs = sum(line.strip().endswith(";") and "->" in line for line in dot.splitlines())
    assert n_arcs == int(skill.net.pre.astype(bool).sum() + skill.net.post.astype(bool).sum())


def test_png_is_drawn_without_graphviz(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # no `dot` binary reachable
    path = write_png(load_skill(skill_file("nunchaku_flip")), tmp_path / "net.png")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_drawing_has_one_circle_per_place_and_one_bar_per_transition():
    from matplotlib.patches import Circle, Rectangle

    skill = load_skill(skill_file("pendulum_swingup"))
    fig = draw_net(skill, marking=[0, 0, 5, 0, 0])
    ax = fig.axes[0]
    rings = [p for p in ax.patches if isinstance(p, Circle) and p.get_radius() > 0.2]
    bars = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(rings) == 5 + 2  # terminal places have a second ring
    assert len(bars) == 6
    assert any(t.get_text() == "5" for t in ax.texts)  # more than three tokens: a number


@given(nets())
def test_layout_places_every_node_once_starting_from_marked_places(net):
    lay = layers(net)
    pos = positions(net)
    assert len(pos) == net.n_places + net.n_transitions == len(set(pos.values()))
    for p, m in zip(net.places, net.initial_marking, strict=True):
        if m > 0 and net.place_info(p).role == "normal":
            assert lay[("place", p)] == 0
