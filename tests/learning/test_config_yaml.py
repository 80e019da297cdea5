"""The learner's settings file is read within a skill file's YAML limits."""

from __future__ import annotations

import pytest

from compskill.learning.config import LearnerConfig, load_config
from compskill.petri import definition


def test_an_alias_bomb_in_a_setting_is_refused_before_its_message_expands_it(tmp_path):
    lines = ["seed:\n  - &l0 [x, x, x, x, x, x, x, x, x]\n"]
    lines += [f"  - &l{k} [{', '.join([f'*l{k - 1}'] * 9)}]\n" for k in range(1, 8)]
    path = tmp_path / "bomb.yaml"
    path.write_text("".join(lines))
    with pytest.raises(ValueError, match="through its aliases") as info:
        load_config(path)
    assert str(path) in str(info.value) and len(str(info.value)) < 500


def test_a_settings_file_over_the_node_limit_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(definition, "MAX_YAML_NODES", 40)
    path = tmp_path / "long.yaml"
    path.write_text("practice: {max_trials: 3}\nseed:\n" + "".join(f"- {i}\n" for i in range(100)))
    with pytest.raises(ValueError, match=r"long\.yaml.*\n.*more than 40 nodes"):
        load_config(path)


def test_a_settings_file_not_utf8_is_named(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("seed: 1  # caf\xe9\n".encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin1\.yaml(.|\n)*not UTF-8 text: byte 0xe9"):
        load_config(path)


def test_an_empty_or_comment_only_file_gives_the_base(tmp_path):
    base = LearnerConfig.from_dict({"seed": 4})
    for text in ("", "# nothing here\n"):
        path = tmp_path / "empty.yaml"
        path.write_text(text)
        assert load_config(path, base=base) == base
