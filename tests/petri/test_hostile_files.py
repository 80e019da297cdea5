"""Skill and PNML files built to exhaust or confuse the loaders are refused with a named problem."""

from __future__ import annotations

import pytest
import yaml

from compskill.learning.tasks import skill_file
from compskill.petri import SkillFileError, load_skill, loads_skill
from compskill.petri.definition import MAX_YAML_DEPTH, MAX_YAML_NODES

BASE = skill_file("pendulum_swingup").read_text()


def _alias_bomb(levels: int, fan: int = 9) -> str:
    lines = [f"a0: &a0 [{', '.join(['x'] * fan)}]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * fan)}]" for i in range(1, levels + 1)]
    return "\n".join(lines) + "\n" + BASE


@pytest.mark.parametrize("levels", [6, 12, 40])
def test_an_alias_bomb_is_refused_by_the_size_it_would_expand_to(levels):
    with pytest.raises(SkillFileError, match=f"at most {MAX_YAML_NODES:,} are allowed"):
        loads_skill(_alias_bomb(levels))


def test_a_recursive_alias_is_refused():
    with pytest.raises(SkillFileError, match="recursive alias"):
        loads_skill("a: &a [1, *a]\n" + BASE)


@pytest.mark.parametrize(
    "text",
    [
        "x: " + "[" * 3000 + "]" * 3000 + "\n",
        "x: " + "{a: " * 3000 + "1" + "}" * 3000 + "\n",
        "".join(f"{'  ' * i}k{i}:\n" for i in range(200)) + "  " * 200 + "v\n",
    ],
    ids=["flow-sequences", "flow-mappings", "block-mappings"],
)
def test_deep_nesting_is_refused(text):
    with pytest.raises(SkillFileError, match=f"{MAX_YAML_DEPTH} levels"):
        loads_skill(text)


def test_brackets_inside_quotes_and_comments_do_not_count():
    deep = "[" * (MAX_YAML_DEPTH + 5)
    text = BASE + f"\ndescription_note: \"{deep}\"  # {deep}\nother: '{deep}'\n"
    with pytest.raises(SkillFileError) as err:
        loads_skill(text)
    assert "levels" not in str(err.value)  # refused for its unknown keys, not for nesting


def test_ordinary_anchors_still_load(tmp_path):
    d = yaml.safe_load(BASE)
    text = yaml.safe_dump(d, sort_keys=False)
    # the same condition written once and referred to twice
    cond = "{kind: above, var: pole_cos, value: 0.9}"
    text = text.replace("name: pendulum_swingup", f"name: pendulum_swingup\n_shared: &c {cond}", 1)
    path = tmp_path / "s.yaml"
    path.write_text(BASE)
    assert load_skill(path).net.transitions == loads_skill(BASE).net.transitions
    with pytest.raises(SkillFileError, match="_shared"):  # unknown key named, anchor read fine
        loads_skill(text)


@pytest.mark.parametrize(
    ("data", "hint"),
    [
        (BASE.replace("swing", "sw\xe9ng").encode("latin-1"), "byte 0xe9 at offset"),
        (BASE.encode("utf-16"), "UTF-16 byte-order mark"),
        (bytes(range(256)) * 4, "byte 0x80 at offset 128"),
    ],
    ids=["latin-1", "utf-16", "binary"],
)
@pytest.mark.parametrize("reader", ["skill", "pnml"])
def test_a_file_that_is_not_utf8_is_named(tmp_path, data, hint, reader):
    from compskill.petri.export import read_pnml

    path = tmp_path / f"bad.{'yaml' if reader == 'skill' else 'pnml'}"
    path.write_bytes(data)
    with pytest.raises(SkillFileError, match="not UTF-8 text") as err:
        (load_skill if reader == "skill" else read_pnml)(path)
    assert hint in str(err.value) and str(path) in str(err.value)


def test_an_astronomical_token_count_is_refused():
    d = yaml.safe_load(BASE)
    d["places"]["P0"]["tokens"] = 10**30
    with pytest.raises(SkillFileError, match=r"P0\.tokens: must be at most 1,000,000,000"):
        loads_skill(yaml.safe_dump(d))


def _chain_pnml(n: int, marking: str = "1") -> str:
    places = "".join(
        f'<place id="p{i}"><initialMarking><text>{marking if i == 0 else 0}</text>'
        "</initialMarking></place>"
        for i in range(n)
    )
    trans = "".join(f'<transition id="t{i}"/>' for i in range(n - 1))
    arcs = "".join(
        f'<arc id="a{i}" source="p{i}" target="t{i}"/><arc id="b{i}" source="t{i}" '
        f'target="p{i + 1}"/>'
        for i in range(n - 1)
    )
    return (
        '<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">'
        f"{places}{trans}{arcs}</page></net></pnml>"
    )


def test_a_pnml_net_beyond_the_size_limit_is_refused_before_it_is_built():
    from compskill.petri._schema import MAX_NODES
    from compskill.petri.export import from_pnml

    from_pnml(_chain_pnml(5))
    with pytest.raises(SkillFileError, match=f"at most {MAX_NODES:,} places"):
        from_pnml(_chain_pnml(MAX_NODES + 1))


def test_a_40_digit_pnml_marking_is_refused():
    from compskill.petri.export import from_pnml

    with pytest.raises(SkillFileError, match="initialMarking: expected an integer of at most"):
        from_pnml(_chain_pnml(4, marking="9" * 40))


def _with_final_marking(doc: str, place: str, count: str = "1") -> str:
    final = (
        f'<finalmarkings><marking><place idref="{place}"><text>{count}</text></place>'
        "</marking></finalmarkings>"
    )
    return doc.replace("</page></net>", f"</page>{final}</net>")


def test_a_pnml_final_marking_is_read_as_the_success_places():
    from compskill.petri.export import from_pnml

    skill, defaults = from_pnml(_with_final_marking(_chain_pnml(4), "p3"))
    assert skill.net.places == ("p0", "p1", "p2", "p3")
    assert skill.net.place_info("p3").role == "success"
    assert "places.p3: in the final marking, role 'success'" in defaults
    with pytest.raises(SkillFileError, match=r"finalmarkings\.nowhere: names no place"):
        from_pnml(_with_final_marking(_chain_pnml(4), "nowhere"))


def test_nesting_reached_through_aliases_counts():
    lines = ["a0: &a0 [x]"] + [f"a{i}: &a{i} [*a{i - 1}]" for i in range(1, MAX_YAML_DEPTH + 5)]
    with pytest.raises(SkillFileError, match="levels through its aliases"):
        loads_skill("\n".join(lines) + "\n" + BASE)
