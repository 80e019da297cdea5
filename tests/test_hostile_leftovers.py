"""Issue 17's leftovers: run-folder and trace files read by a bare JSON reader, outputs that
cannot be written, complex numbers given as real ones. Each is refused with a message naming
the file (and the line) or the field, exit 2 from the command, no traceback, nothing written."""

from __future__ import annotations

import json
import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from compskill._io import json_lines, read_json, read_jsonl
from compskill.cli import main

#: JSON nested five million deep (10 MB): past the JSON reader, which raised RecursionError.
DEEP = "[" * 5_000_000 + "]" * 5_000_000


def _tree(root: Path) -> dict[str, bytes | None]:
    """Every path under ``root`` and its bytes (None for a folder)."""
    return {
        p.relative_to(root).as_posix(): None if p.is_dir() else p.read_bytes()
        for p in sorted(root.rglob("*"))
    }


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


# -- the tasks' report hooks and main jobs ---------------------------------------------------
def _run_folder(root: Path, task: str = "pendulum") -> Path:
    """The files of a run folder that the report reads first (no skill is ever loaded)."""
    run = root / "run"
    (run / "skill").mkdir(parents=True)
    (run / "skill" / "learned.json").write_text("{}")
    (run / "config.json").write_text(json.dumps({"task": task, "demos": "d.h5", "learner": {}}))
    (run / "summary.json").write_text(json.dumps({"task": task, "trials": 0}))
    (run / "trials.jsonl").write_text("")
    return run


def test_the_nunchaku_report_names_a_damaged_config_or_summary_and_writes_nothing(tmp_path):
    from compskill.tasks.nunchaku.report import write_nunchaku_media, write_report_markdown

    run = _run_folder(tmp_path, "nunchaku")
    (run / "config.json").write_text(DEEP)
    before = _tree(run)
    with pytest.raises(ValueError, match=r"config\.json: JSON nested too deeply"):
        write_nunchaku_media(run, video=False)
    (run / "summary.json").write_bytes(b'{"task": "nunchaku\xff"}')
    with pytest.raises(ValueError, match=r"summary\.json: not UTF-8"):
        write_report_markdown(run)
    (run / "summary.json").write_text('{"task": "nunchaku"}')  # not evaluated by the main job
    with pytest.raises(ValueError, match=r"summary\.json: missing eval_trials"):
        write_report_markdown(run)
    assert set(_tree(run)) == set(before)  # no report.md, no plots


@pytest.mark.parametrize(
    ("line", "message"),
    [
        (DEEP, r"evaluation\.jsonl: line 2: not valid JSON \(nested too deeply\)"),
        ('{"skill": "learned", "success": true}', r"evaluation\.jsonl: line 2: missing seed"),
    ],
    ids=["nested", "no-seed"],
)
def test_the_pendulum_report_names_a_damaged_evaluation_not_a_rendering_failure(
    tmp_path, capsys, line, message
):
    from compskill.tasks.pendulum.report import write_pendulum_media

    run = _run_folder(tmp_path)
    ok = '{"skill": "learned", "success": true, "seed": 3}'
    (run / "evaluation.jsonl").write_text(ok + "\n" + line + "\n")
    with pytest.raises(ValueError, match=message):
        write_pendulum_media(run, video=True)
    assert "videos skipped" not in capsys.readouterr().err
    assert not (run / "videos").exists()


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda r: (r / "summary.json").write_text(DEEP), r"summary\.json: JSON nested too deep"),
        (
            lambda r: (r / "evaluation.jsonl").write_text('{"skill": 1}\n' + DEEP + "\n"),
            r"evaluation\.jsonl: line 2: not valid JSON",
        ),
        (
            lambda r: (r / "trials.jsonl").write_bytes(b'{"trial": "\xff"}\n'),
            r"trials\.jsonl: line 1: not UTF-8",
        ),
        (lambda r: (r / "config.json").write_text(DEEP), r"config\.json: JSON nested too deeply"),
    ],
    ids=["summary", "evaluation", "trials", "config"],
)
def test_compskill_report_refuses_a_damaged_run_file_before_writing_a_plot(
    tmp_path, capsys, damage, message
):
    import re

    run = _run_folder(tmp_path)
    damage(run)
    before = _tree(run)
    assert main(["report", str(run)]) == 2
    err = capsys.readouterr().err
    assert re.search(f"compskill report: .*{message}", err), err
    assert "Traceback" not in err
    assert _tree(run) == before  # no plots folder, nothing changed


def test_compskill_report_on_a_folder_without_a_skill_says_it_is_not_a_run(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "not a run folder (no skill/learned.json)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_compskill_demo_names_a_damaged_summary_and_exits_2(tmp_path, capsys, monkeypatch):
    """The pendulum's main job, its recording, learning, evaluation and plots replaced by
    stand-ins: the summary it reads back is damaged."""
    import compskill.learning.report as report
    import compskill.learning.run as run_module
    import compskill.tasks.pendulum.mentor as mentor

    class Demos(list):
        successes = ()

        def save(self, path):
            Path(path).write_bytes(b"")

    def evaluate(out, *args, **kwargs):
        (Path(out) / "summary.json").write_text(DEEP)

    learner = SimpleNamespace(records=[], learned=lambda: False)
    monkeypatch.setattr(mentor, "record_demos", lambda *a, **k: Demos())
    monkeypatch.setattr(run_module, "learn_run", lambda *a, **k: learner)
    monkeypatch.setattr(run_module, "evaluate_run", evaluate)
    monkeypatch.setattr(report, "write_report", lambda *a, **k: [])
    out = tmp_path / "demo"
    argv = ["demo", "--task", "pendulum", "--out", str(out), "--workers", "1", "--no-video"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"compskill demo: {out / 'summary.json'}: JSON nested too deeply" in err
    assert "Traceback" not in err
    assert (out / "summary.json").read_text() == DEEP  # not rewritten


# -- firing traces ---------------------------------------------------------------------------
def _trace_text() -> str:
    from compskill.petri.trace import FiringTrace

    trace = FiringTrace(["A", "B"], ["t"], ["x"])
    trace.record(0.0, "start", "t", [0, 0], [0.5])
    trace.record(1.0, "complete", "t", [0, 1], [np.nan])
    return trace.to_jsonl()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (lambda t: DEEP + "\n" + t, r"trace: line 1: not valid JSON \(nested too deeply\)"),
        (lambda t: t + DEEP + "\n", r"trace: line 4: not valid JSON \(nested too deeply\)"),
        (lambda t: t + '{"time": 2.0, "event": "start"\n', r"trace: line 4: not valid JSON"),
        (lambda t: t.replace("\n", "\n\n", 1) + "[1]\n", r"trace: line 5: expected a JSON obj"),
        (lambda t: t + '{"time": 2.0}\n', r"trace: line 4: missing 'state'"),
        (lambda t: t.replace('"places": ["A", "B"]', '"places": 7'), r"line 1: places: exp"),
        (lambda t: t.replace(', "state_names": ["x"]', ""), r"line 1: state_names: expected"),
        (lambda t: "", r"trace: empty, expected a header line"),
    ],
    ids=["deep-header", "deep-event", "truncated", "list", "no-state", "places", "names", "empty"],
)
def test_a_damaged_trace_names_its_line(text, message):
    from compskill.petri.trace import FiringTrace

    with pytest.raises(ValueError, match=message):
        FiringTrace.from_jsonl(text(_trace_text()))


def test_a_trace_file_that_is_not_utf8_names_the_file_and_the_line(tmp_path):
    from compskill.petri.trace import FiringTrace

    path = tmp_path / "episode.jsonl"
    path.write_bytes(_trace_text().encode() + b'{"event": "\xff"}\n')
    with pytest.raises(ValueError, match=r"episode\.jsonl: line 4: not UTF-8"):
        FiringTrace.load(path)
    path.write_text(_trace_text() + DEEP + "\n")
    with pytest.raises(ValueError, match=r"episode\.jsonl: line 4: not valid JSON"):
        FiringTrace.load(path)
    with pytest.raises(FileNotFoundError, match=r"absent\.jsonl: no such file"):
        FiringTrace.load(tmp_path / "absent.jsonl")
    with pytest.raises(TypeError, match="trace: expected text, got bytes"):
        FiringTrace.from_jsonl(b"{}")
    assert FiringTrace.from_jsonl(_trace_text()).to_jsonl() == _trace_text()  # NaN included


# -- outputs that cannot be written ----------------------------------------------------------
def _record_argv(out: Path) -> list[str]:
    return ["record", "pendulum", "--demos", "2", "--seed", "0", "-o", str(out), "--no-progress"]


def _toy_recorder(calls: list[int]):
    """A recorder of tiny demonstrations (one success, one failure), counting its calls."""
    from compskill.data import Demonstration, DemoSet

    def record(n, seed, **kwargs):
        calls.append(n)
        demos = [
            Demonstration(np.arange(3.0), np.zeros((3, 1)), np.zeros((3, 1)), [0, 0, 0], ok, 1.0)
            for ok in (True, False)
        ]
        return DemoSet("toy", ["x"], ["u"], ["t0"], demos[:n])

    return record


@pytest.mark.skipif(
    not Path("/proc/self").is_dir() or os.access("/proc/self", os.W_OK),
    reason="needs a folder no user may create files in (Linux's /proc/self)",
)
def test_record_refuses_a_folder_it_may_not_write_in_before_recording(capsys, monkeypatch):
    from compskill.cli import record as record_cli

    calls: list[int] = []
    monkeypatch.setattr(record_cli, "load_recorder", lambda task: _toy_recorder(calls))
    out = Path("/proc/self/demos.h5")
    assert main(_record_argv(out)) == 2
    err = capsys.readouterr().err
    assert f"error: --output: cannot write {out}: /proc/self is not a folder this user" in err
    assert calls == [] and "Traceback" not in err


@pytest.mark.skipif(os.geteuid() == 0, reason="permissions do not bind root")
def test_record_refuses_a_read_only_folder_before_recording(tmp_path, capsys, monkeypatch):
    from compskill.cli import record as record_cli

    calls: list[int] = []
    monkeypatch.setattr(record_cli, "load_recorder", lambda task: _toy_recorder(calls))
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    try:
        assert main(_record_argv(locked / "sub" / "demos.h5")) == 2
        assert f"{locked} is not a folder this user may write in" in capsys.readouterr().err
        assert calls == [] and list(locked.iterdir()) == []
    finally:
        locked.chmod(0o755)


def test_record_names_a_save_that_fails_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    import errno

    import compskill.data.demos as demos_module
    from compskill.cli import record as record_cli

    def full_disk(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    calls: list[int] = []
    monkeypatch.setattr(record_cli, "load_recorder", lambda task: _toy_recorder(calls))
    monkeypatch.setattr(demos_module.h5py, "File", full_disk)
    out = tmp_path / "new" / "sub" / "demos.h5"
    assert main(_record_argv(out)) == 2
    err = capsys.readouterr().err
    assert f"error: --output: cannot write {out}: No space left on device" in err
    assert "the 2 demonstrations recorded are not saved" in err and "Traceback" not in err
    assert calls == [2] and list(tmp_path.iterdir()) == []  # no file, no temporary, no folder


@pytest.mark.parametrize("under", ["x.csv", "deeper/x.csv"])
def test_filter_refuses_an_output_under_a_file_naming_output_and_the_file(tmp_path, capsys, under):
    capture = tmp_path / "capture.csv"
    capture.write_text("t,a\n" + "".join(f"{i / 30:.4f},{i * 0.1:.2f}\n" for i in range(12)))
    (tmp_path / "blocker").write_text("a file\n")
    before = _tree(tmp_path)
    out = tmp_path / "blocker" / under
    argv = ["filter", str(capture), "-o", str(out), "--rate-in", "30", "--delay", "0.033"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    expected = f"compskill filter: error: --output: cannot write {out}: {tmp_path / 'blocker'}"
    assert f"{expected} is a file, not a folder" in err
    assert "Errno" not in err and "Traceback" not in err
    assert _tree(tmp_path) == before


# -- complex numbers given as real ones ------------------------------------------------------
@pytest.mark.parametrize(
    "value",
    [
        np.array([1.0 + 2.0j]),
        np.array([1.0 + 0.0j, 2.0]),  # a zero imaginary part is refused too
        [1.0, 2.0j],
        [[1.0, 2.0], [3.0, 4.0j]],
        np.complex64(1.0),
        1j,
        np.array([1.0, 1j], dtype=object),
    ],
    ids=["array", "zero-imaginary", "list", "nested-list", "numpy-scalar", "scalar", "objects"],
)
def test_as_float_array_refuses_complex_numbers_naming_the_field(value):
    import warnings

    from compskill._validation import as_float_array

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning: refused before numpy casts
        with pytest.raises(TypeError, match=r"^x: expected real numbers, got complex$"):
            as_float_array(value, "x")


def test_as_float_array_still_takes_real_numbers_and_names_other_junk():
    from compskill._validation import as_float_array

    assert as_float_array([1, 2.5], "x").tolist() == [1.0, 2.5]
    assert as_float_array(np.float32(3.0), "x", ndim=0) == 3.0
    with pytest.raises(TypeError, match="x: expected an array of numbers, got list"):
        as_float_array(["a"], "x")


def test_a_demonstration_with_complex_states_names_the_field():
    from compskill.data import Demonstration

    states = np.zeros((3, 1), dtype=complex)
    with pytest.raises(TypeError, match="states: expected real numbers, got complex"):
        Demonstration(np.arange(3.0), states, np.zeros((3, 1)), [0, 0, 0], True, 1.0)


def test_a_record_without_a_field_the_readers_use_is_a_named_error(tmp_path):
    from compskill.learning.run import RECORD_FIELDS, load_records

    good = {"trial": 0, "truth_success": True, "graded_success": False, "fire_probs": {},
            "demo_weight_by_style": {}, "transition_scores": {}}  # fmt: skip
    assert set(good) == set(RECORD_FIELDS["trials.jsonl"])
    (tmp_path / "trials.jsonl").write_text(json.dumps(good) + "\n")
    assert load_records(tmp_path) == [good]
    for field, bad in (("trial", None), ("truth_success", 1), ("fire_probs", [])):
        rec = {k: v for k, v in good.items() if k != field or bad is not None}
        if bad is not None:
            rec[field] = bad
        (tmp_path / "trials.jsonl").write_text(json.dumps(good) + "\n" + json.dumps(rec) + "\n")
        with pytest.raises(ValueError, match=rf"trials\.jsonl: line 2: field '{field}'"):
            load_records(tmp_path)
    (tmp_path / "evaluation.jsonl").write_text(json.dumps({"skill": "learned", "seed": 1}) + "\n")
    with pytest.raises(ValueError, match=r"line 1: field 'success': expected bool, missing"):
        load_records(tmp_path, "evaluation.jsonl")


def test_a_resume_removes_what_a_killed_session_was_writing(tmp_path):
    """kill -9 skips atomic_path's clean-up: its temporary stays beside the intact target."""
    from compskill._io import atomic_path, is_temporary, remove_stale_temporaries

    target = tmp_path / "skill" / "policies" / "balance.npz"
    with atomic_path(target) as tmp:
        assert is_temporary(tmp.name)  # the names atomic_path gives its temporaries
        tmp.write_bytes(b"new")
        left = tmp.parent / tmp.name.replace(tmp.name[-12:-4], "abcd1234")
        left.write_bytes(b"half")  # what a killed writer would have left
    assert target.read_bytes() == b"new"
    keep = [tmp_path / ".gitignore", tmp_path / "summary.json", tmp_path / ".x.12345678.yaml"]
    for p in keep:
        p.write_text("{}")
    assert remove_stale_temporaries(tmp_path) == [left]
    assert all(p.exists() for p in keep) and not left.exists() and target.exists()
    assert not is_temporary(".gitignore") and not is_temporary(".x.12345678.yaml")
    assert is_temporary(".trials.jsonl.k_3j2h1g.jsonl") and is_temporary(".state.12345678")
