"""Skill files built to exhaust the loader are refused with a named problem, not run."""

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
