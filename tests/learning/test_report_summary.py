"""summary_table names summary.json when it cannot be read."""

from __future__ import annotations

import json

import pytest

from compskill.learning.report import summary_table


def test_the_summary_table_of_a_run_folder(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"task": "pendulum", "trials": 3}))
    table = summary_table(tmp_path)
    assert "pendulum" in table and "trials" in table


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[" * 100_000 + "]" * 100_000, "JSON nested too deeply"),
        ('{"task": ', "not valid JSON"),
        ("[1, 2]", "expected a JSON object"),
    ],
)
def test_a_damaged_summary_is_a_value_error_naming_the_file(tmp_path, text, message):
    (tmp_path / "summary.json").write_text(text)
    with pytest.raises(ValueError, match=rf"summary\.json: {message}"):
        summary_table(tmp_path)
