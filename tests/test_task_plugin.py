"""A task outside compskill (tests/plugin_task/reach_plugin: env, mentor, skill file, TaskSpec)
runs through the whole CLI by ``--task reach_plugin.task:TASK``, with spawned workers (record,
run) that find it only by that reference, and no file under src/ naming it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

PLUGIN = Path(__file__).parent / "plugin_task"
SRC = Path(__file__).parents[1] / "src"
REF = "reach_plugin.task:TASK"


def _compskill(cwd: Path, *argv: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(PLUGIN), str(SRC)])}
    return subprocess.run(
        [sys.executable, "-m", "compskill", *argv],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def _ok(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_no_file_under_src_names_the_plugin():
    package = SRC / "compskill"  # not the install's metadata, which copies the README
    named = [p for p in package.rglob("*") if p.is_file() and b"reach_plugin" in p.read_bytes()]
    assert named == []


@pytest.mark.slow
def test_a_users_task_records_learns_runs_and_reports_through_the_cli(tmp_path):
    spawn = ("--workers", "2", "--start-method", "spawn")
    out = _ok(
        _compskill(tmp_path, "record", "--task", REF, "-n", "12", "-s", "0", "-o", "d.h5", *spawn)
    )
    assert "12 demonstrations of 'reach_plugin.task:TASK'" in out
    skill = str(PLUGIN / "reach_plugin" / "reach.yaml")
    _ok(
        _compskill(
            tmp_path, "learn", skill, "d.h5", "--task", REF, "-o", "run",
            "--max-trials", "4", "--batch-size", "4", "--no-progress",
        )
    )  # fmt: skip
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["task"] == REF
    _ok(_compskill(tmp_path, "run", "run", "--trials", "6", "--seed", "1", "--no-progress", *spawn))
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["task"] == REF and summary["eval_trials"] == 6
    assert 0.0 <= summary["eval_success_rate"] <= 1.0
    report = _ok(_compskill(tmp_path, "report", "run", "--no-video"))
    assert "eval_success_rate" in report
    assert any((tmp_path / "run" / "plots").glob("*.png"))
    # the task's own report hook ran after the generic plots, with the options given
    hooked = json.loads((tmp_path / "run" / "reach_report.json").read_text())
    assert hooked == {"trials": 4, "video": False}
    assert "reach_report.json" in report


def test_an_unimportable_reference_is_named(tmp_path):
    proc = _compskill(tmp_path, "record", "--task", "reach_plugin.absent:TASK", "-n", "1",
                      "-s", "0", "-o", "d.h5")  # fmt: skip
    assert proc.returncode == 2
    assert "reach_plugin.absent" in proc.stderr and "cannot import" in proc.stderr
    assert not (tmp_path / "d.h5").exists()
