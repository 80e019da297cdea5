"""Run folders reused, damaged or fed the wrong data: refused with exit 2 and a message naming
the file, nothing written, no existing file touched without --force, never a silent restart."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import pytest

from compskill.cli import main
from compskill.data import DemoSet
from compskill.learning.checkpoint import checkpoint_wall_s
from compskill.learning.learner import LearnerConfig
from compskill.learning.run import learn_run

from . import toy
from .test_checkpoint import CONFIG, _records

QUICK = ["--max-trials", "4", "--batch-size", "4", "--workers", "1", "--no-progress"]


class _Stop(Exception):
    """Interrupts a run from its progress callback."""


def _stop_at_6(rec):
    if rec.trial == 5:  # in the second batch: the checkpoint after 4 trials is written
        raise _Stop


def _snapshot(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """The toy skill file and demonstration files: the reach's, one of another task, one
    without a failure."""
    root = tmp_path_factory.mktemp("inputs")
    (root / "reach.yaml").write_text(toy.SKILL)
    demos = toy.demos()
    demos.save(root / "demos.h5")
    DemoSet("pendulum", demos.state_names, demos.control_names, demos.transition_names,
            list(demos)).save(root / "other_task.h5")  # fmt: skip
    DemoSet("reach", demos.state_names, demos.control_names, demos.transition_names,
            list(demos.successes)).save(root / "no_failure.h5")  # fmt: skip
    return root


def _learn_cli(inputs: Path, out: Path, *extra: str, demos: str = "demos.h5") -> int:
    argv = ["learn", str(inputs / "reach.yaml"), str(inputs / demos), "--task", "reach"]
    return main([*argv, "-o", str(out), *QUICK, *extra])


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """A toy run stopped in its second batch (checkpoint after 4 trials, trial data saved)."""
    run = tmp_path_factory.mktemp("interrupted") / "run"
    config = LearnerConfig.from_dict(CONFIG)
    with pytest.raises(_Stop):  # the strong robot: successful trials join the policies' data
        learn_run(toy.skill(), toy.demos(), toy.TASK, run, config=config, progress=_stop_at_6)
    assert any((run / "trial_data").glob("*.npz"))
    return run


def test_an_existing_run_is_refused_without_force_and_replaced_whole_with_it(
    tmp_path, inputs, capsys
):
    out = tmp_path / "run"
    assert _learn_cli(inputs, out) == 0
    # an evaluation adds its figures to the summary; stray files of the old run lie about
    assert main(["run", str(out), "--trials", "2", "--workers", "1", "--no-progress"]) == 0
    assert "eval_success_rate" in json.loads((out / "summary.json").read_text())
    (out / "trial_data").mkdir(exist_ok=True)
    (out / "trial_data" / "trial_99999.npz").write_bytes(b"stale")
    before = _snapshot(out)
    capsys.readouterr()
    assert _learn_cli(inputs, out) == 2
    err = capsys.readouterr().err
    assert f"{out} holds a run already" in err and "--force" in err and "Traceback" not in err
    assert _snapshot(out) == before
    # --force: the same run as in a fresh folder, nothing of the old one left
    assert _learn_cli(inputs, out, "--force") == 0
    fresh = tmp_path / "fresh"
    assert _learn_cli(inputs, fresh) == 0
    assert _records(out) == _records(fresh)
    assert not (out / "trial_data" / "trial_99999.npz").exists()
    assert not (out / "evaluation.jsonl").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert not {"eval_success_rate", "critic_accuracy", "lfd_only_success_rate"} & set(summary)


def test_an_output_that_is_a_file_or_holds_a_runs_files_is_refused(tmp_path, inputs, capsys):
    target = tmp_path / "results.txt"
    target.write_text("mine")
    assert _learn_cli(inputs, target) == 2
    assert f"{target} is a file, expected a run folder" in capsys.readouterr().err
    assert target.read_text() == "mine"
    half = tmp_path / "half"
    (half / "checkpoints").mkdir(parents=True)
    assert _learn_cli(inputs, half, "--force") == 2  # not a run compskill can tell: kept
    assert "holds files of a run (checkpoints) but no config.json" in capsys.readouterr().err
    assert (half / "checkpoints").is_dir()


@pytest.mark.parametrize(
    "demos, message",
    [
        ("other_task.h5", "task: the demonstrations are of task 'pendulum', expected 'reach'"),
        ("no_failure.h5", "the critic needs both successful and failed records"),
    ],
)
def test_demonstrations_the_learner_refuses_leave_nothing_behind(
    tmp_path, inputs, capsys, demos, message
):
    out = tmp_path / "run"
    assert _learn_cli(inputs, out, demos=demos) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def _resume(run: Path, capsys) -> tuple[int, str]:
    capsys.readouterr()
    code = main(["learn", "--resume", str(run), "--no-progress"])
    return code, capsys.readouterr().err


def _damaged(interrupted: Path, tmp_path: Path) -> Path:
    run = tmp_path / "run"
    shutil.copytree(interrupted, run)
    return run


def _checkpoint(run: Path) -> Path:
    return run / "checkpoints" / json.loads((run / "checkpoint.json").read_text())["folder"]


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: max(1, path.stat().st_size // 2)])


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda r: _truncate(_checkpoint(r) / "state.json"), r"state\.json: not valid JSON"),
        (lambda r: (_checkpoint(r) / "state.json").unlink(), r"state\.json is missing"),
        (lambda r: _truncate(r / "checkpoint.json"), r"checkpoint\.json: not valid JSON"),
        (
            lambda r: (r / "checkpoint.json").write_text('{"folder": "../../x", "n_trials": 4}'),
            r"folder: expected a checkpoint folder name like 'ckpt_00012', got '\.\./\.\./x'",
        ),
        (lambda r: _truncate(_checkpoint(r) / "critic.npz"), r"ckpt_00004: damaged skill"),
        (lambda r: _truncate(r / "lfd_skill" / "learned.json"), r"learned\.json: not valid JSON"),
        (
            lambda r: _truncate(next((r / "trial_data").glob("*.npz"))),
            r"trial_data/trial_\d{5}\.npz: damaged trial file",
        ),
        (
            lambda r: next((r / "trial_data").glob("*.npz")).unlink(),
            r"trial_data/trial_\d{5}\.npz: missing",
        ),
        (lambda r: _truncate(r / "config.json"), r"config\.json: not valid JSON"),
        (lambda r: (r / "config.json").write_text("{}"), r"config\.json: missing task"),
    ],
    ids=[
        "truncated-state",
        "deleted-state",
        "truncated-pointer",
        "pointer-outside-the-run",
        "truncated-critic",
        "truncated-lfd-skill",
        "truncated-trial-data",
        "deleted-trial-data",
        "truncated-config",
        "empty-config",
    ],
)
def test_a_damaged_checkpoint_is_named_and_never_restarted_silently(
    tmp_path, interrupted, capsys, damage, message
):
    import re

    run = _damaged(interrupted, tmp_path)
    damage(run)
    before = _snapshot(run)
    code, err = _resume(run, capsys)
    assert code == 2 and re.search(message, err), err
    assert "Traceback" not in err
    assert _snapshot(run) == before


def test_a_run_interrupted_before_its_first_checkpoint_says_it_starts_again(
    tmp_path, interrupted, capsys
):
    run = _damaged(interrupted, tmp_path)
    shutil.rmtree(run / "checkpoints")
    (run / "checkpoint.json").unlink()
    code, err = _resume(run, capsys)
    assert code == 0
    assert "has no checkpoint yet: learning from the demonstrations again" in err


def test_the_time_before_an_interruption_counts_in_learn_wall_s(tmp_path, interrupted):
    run = _damaged(interrupted, tmp_path)
    before = checkpoint_wall_s(run)
    assert before > 0.0
    learn_run(None, None, None, run, resume=True)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["resumed"] and summary["learn_wall_s"] > before


def _finished(inputs: Path, tmp_path: Path) -> Path:
    out = tmp_path / "run"
    assert _learn_cli(inputs, out) == 0
    return out


DEEP = "[" * 5000 + "]" * 5000


def test_deeply_nested_run_files_are_named_not_tracebacks(tmp_path, inputs, capsys):
    out = _finished(inputs, tmp_path)
    (out / "summary.json").write_text(DEEP)
    capsys.readouterr()
    # refused before any evaluation trial runs: nothing is written
    assert main(["run", str(out), "--trials", "2", "--workers", "1", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "summary.json: JSON nested too deeply" in err and "Traceback" not in err
    assert not (out / "evaluation.jsonl").exists()
    assert main(["report", str(out), "--no-video"]) == 2
    assert "summary.json: JSON nested too deeply" in capsys.readouterr().err
    (out / "summary.json").write_text("{}")  # report reads the summary first
    (out / "trials.jsonl").write_text('{"trial": 0}\n' + DEEP + "\n")
    assert main(["report", str(out), "--no-video"]) == 2
    assert "trials.jsonl: line 2: not valid JSON" in capsys.readouterr().err
