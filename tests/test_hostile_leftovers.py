"""Issue 17's leftovers: run-folder and trace files read by a bare JSON reader. Each is
refused with a message naming the file (and the line) or the field, exit 2 from the command, no
traceback, nothing written."""

from __future__ import annotations

import pytest

from compskill._io import json_lines, read_json, read_jsonl

#: JSON nested five million deep (10 MB): past the JSON reader, which raised RecursionError.
DEEP = "[" * 5_000_000 + "]" * 5_000_000


# -- the JSON and JSON Lines readers ---------------------------------------------------------
@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b'{"a": 1}\n' + DEEP.encode() + b"\n", r"x\.jsonl: line 2: not valid JSON \(nested"),
        (b'{"a": 1}\n\n{"a": "\xff"}\n', r"x\.jsonl: line 3: not UTF-8 \(byte 17\)"),
        (b'{"a": 1}\n{"a": \n', r"x\.jsonl: line 2: not valid JSON \(Expecting value"),
        (b'{"a": ' + b"7" * 5000 + b"}\n", r"x\.jsonl: line 1: not valid JSON \(Exceeds"),
        (b'{"a": 1}\n[1, 2]\n', r"x\.jsonl: line 2: expected a JSON object, got list"),
        (b'{"a": 1}\n{"b": 2}\n', r"x\.jsonl: line 2: missing a"),
    ],
    ids=["nested-5-million-deep", "not-utf8", "truncated", "5000-digit-integer", "list", "key"],
)
def test_a_damaged_json_lines_file_is_named_with_its_line(tmp_path, data, message):
    path = tmp_path / "x.jsonl"
    path.write_bytes(data)
    with pytest.raises(ValueError, match=message):
        read_jsonl(path, keys=("a",))


def test_json_lines_count_every_line_and_split_at_newlines_only(tmp_path):
    path = tmp_path / "x.jsonl"
    path.write_text('\n{"a": "x\u2028y"}\r\n\n[1]\n', encoding="utf-8")
    assert read_jsonl(path) == [{"a": "x\u2028y"}, [1]]
    assert json_lines(path.read_text(encoding="utf-8"), "x") == [(2, {"a": "x\u2028y"}), (4, [1])]
    with pytest.raises(TypeError, match="x: expected text, got bytes"):
        json_lines(b"{}", "x")
    with pytest.raises(TypeError, match="keys: expected a tuple of names"):
        read_jsonl(path, keys=["a"])
    with pytest.raises(FileNotFoundError, match=r"absent\.jsonl: no such file"):
        read_jsonl(tmp_path / "absent.jsonl")


def test_a_json_file_with_an_integer_too_long_to_read_is_named(tmp_path):
    path = tmp_path / "config.json"
    path.write_text('{"task": ' + "7" * 5000 + "}")
    with pytest.raises(ValueError, match=r"config\.json: not valid JSON \(Exceeds the limit"):
        read_json(path)


def test_a_run_record_that_is_not_utf8_is_named_with_its_line(tmp_path):
    from compskill.learning.run import load_records

    (tmp_path / "trials.jsonl").write_bytes(b'{"trial": 0}\n{"trial": "\xe9"}\n')
    with pytest.raises(ValueError, match=r"trials\.jsonl: line 2: not UTF-8"):
        load_records(tmp_path)
    (tmp_path / "trials.jsonl").write_text('{"trial": 0}\n7\n')
    with pytest.raises(ValueError, match=r"trials\.jsonl: line 2: expected a JSON object, got int"):
        load_records(tmp_path)
