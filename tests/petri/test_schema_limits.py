"""The skill file's limits on how many variables it names."""

from __future__ import annotations

import pytest

from compskill.petri import SkillFileError, _schema, loads_skill


def _skill(n_state: int, n_control: int = 1) -> str:
    state = ", ".join(f"x{i}" for i in range(n_state))
    control = ", ".join(f"u{i}" for i in range(n_control))
    return (
        "format: compskill-skill\nformat_version: 1\nname: s\n"
        f"state: [{state}]\ncontrol: [{control}]\n"
        "places: {P0: {tokens: 1}, P1: {role: success}}\n"
        "transitions: {t0: {inputs: [P0], outputs: [P1], "
        "condition: {kind: above, var: x0, value: 0.0}}}\n"
    )


def test_a_skill_naming_more_state_variables_than_the_limit_is_refused(monkeypatch):
    monkeypatch.setattr(_schema, "MAX_VARIABLES", 3)
    assert loads_skill(_skill(3)).state_names == ("x0", "x1", "x2")
    with pytest.raises(
        SkillFileError, match="state: a skill names at most 3 state variables, got 4"
    ):
        loads_skill(_skill(4))
    with pytest.raises(SkillFileError, match=r"control: .* at most 3 control variables, got 5"):
        loads_skill(_skill(2, n_control=5))


def test_duplicate_names_are_found_among_many():
    text = _skill(900).replace("x899]", "x899, x17]")
    with pytest.raises(SkillFileError, match=r"state\[900\]: duplicate name 'x17'") as info:
        loads_skill(text)
    assert len(info.value.problems) == 1
