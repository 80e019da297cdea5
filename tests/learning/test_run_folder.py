"""Self-contained skills and run folders: a saved skill replays its evaluation in a fresh
process, a moved run folder resumes and evaluates, a changed demonstration file is refused."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from compskill.learning.learner import LearnerConfig
from compskill.learning.run import evaluate_run, learn_run, load_records
from compskill.learning.skill import LearnedSkill, task_settings
from compskill.learning.tasks import TaskSpec
from compskill.petri import skill_from_dict

from . import toy
from .test_checkpoint import CONFIG as CHECKPOINT_CONFIG
from .test_checkpoint import _records

ROOT = Path(__file__).parent.parent.parent
# a decision period far from the executor's 10 ms default, so that it decides the trials
CONFIG = {**CHECKPOINT_CONFIG, "max_trials": 8, "decision_period": 0.25}
EVAL = dict(trials=6, seed=1, workers=1)


def _coasting_skill():
    """The reach whose stop motion t3 never fires: after the drive the net waits in P2 until
    the coasting robot passes 0.8 (t2), so the decision period sets each trial's end."""
    d = toy.skill().to_dict()
    d["transitions"]["t3"]["condition"] = {"kind": "above", "var": "pos", "value": 5.0}
    return skill_from_dict(d)


def _learn(run: Path, demos: Path, **kw):
    return learn_run(
        _coasting_skill(), demos, toy.WEAK, run, config=LearnerConfig.from_dict(CONFIG), **kw
    )


class _Stop(Exception):
    """Interrupts a run from its progress callback."""


def _stop_at_6(rec):
    if rec.trial == 5:  # the sixth trial, in the second batch: one checkpoint is written
        raise _Stop


@pytest.fixture(scope="module")
def demos_file(tmp_path_factory):
    return toy.demos().save(tmp_path_factory.mktemp("demos") / "reach.h5")


@pytest.fixture(scope="module")
def reference(tmp_path_factory, demos_file):
    run = tmp_path_factory.mktemp("reference") / "run"
    _learn(run, demos_file)
    evaluate_run(run, **EVAL)
    return run


def _rows(run, skill="learned"):
    rows = load_records(run, "evaluation.jsonl")
    return [(r["seed"], r["success"], r["duration_s"]) for r in rows if r["skill"] == skill]


def test_the_saved_skill_alone_replays_the_evaluation_in_a_fresh_process(reference):
    script = (
        "import json, sys\n"
        f"sys.path.insert(0, {str(ROOT)!r})\n"
        "import tests.learning.toy\n"
        "from compskill.learning.skill import LearnedSkill\n"
        "out = {}\n"
        "for folder, seeds in json.loads(sys.argv[1]).items():\n"
        "    ex = LearnedSkill.load(folder).executor()\n"
        "    out[folder] = [(s, (r := ex.run(s)).success, r.duration) for s in seeds]\n"
        "print(json.dumps(out))\n"
    )
    wanted = {
        str(reference / "skill"): _rows(reference),
        str(reference / "lfd_skill"): _rows(reference, "lfd_only"),
    }
    seeds = {folder: [s for s, *_ in rows] for folder, rows in wanted.items()}
    proc = subprocess.run(
        [sys.executable, "-c", script, json.dumps(seeds)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    got = json.loads(proc.stdout)
    for folder, rows in wanted.items():
        assert [tuple(r) for r in got[folder]] == rows


def test_the_skill_keeps_the_settings_its_trials_ran_with(reference):
    skill = LearnedSkill.load(reference / "skill")
    s = skill.settings
    assert s.decision_period == 0.25 and s.max_seconds == toy.WEAK.max_seconds
    assert s.idle_control is None and s.continue_motion is False and s.reset_options == {}
    assert s.safety.control_high.tolist() == [0.8]  # the weak robot's actuator
    seed, _, duration = _rows(reference)[0]
    assert skill.executor().run(seed).duration == duration
    # the 10 ms default ends the wait in P2 sooner: the saved period is what decided the trial
    assert skill.executor(decision_period=0.01).run(seed).duration < duration
    spec = TaskSpec(**{**toy.WEAK.__dict__, "reset_options": {"start": 0.5}})
    assert task_settings(spec, 0.25).reset_options == {"start": 0.5}


def test_a_skill_saved_without_settings_loads_with_the_old_defaults(reference, tmp_path):
    folder = shutil.copytree(reference / "skill", tmp_path / "skill")
    meta = json.loads((folder / "learned.json").read_text())
    del meta["settings"]
    (folder / "learned.json").write_text(json.dumps(meta))
    skill = LearnedSkill.load(folder)
    assert skill.settings is None and skill.executor_kwargs() == {}
    ex = skill.executor()
    assert ex.decision_period == 0.01 and ex.max_seconds == toy.WEAK.max_seconds
    meta["settings"] = {"decision_period": 0.25}
    (folder / "learned.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"settings: .*missing"):
        LearnedSkill.load(folder)


def test_skill_is_a_deprecated_alias_of_definition(reference):
    skill = LearnedSkill.load(reference / "skill")
    with pytest.warns(DeprecationWarning, match="LearnedSkill.definition"):
        assert skill.skill is skill.definition
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert skill.net is skill.definition.net


def test_a_moved_run_folder_resumes_and_evaluates(tmp_path, reference, demos_file):
    outside = shutil.copy(demos_file, tmp_path / "reach.h5")
    with pytest.raises(_Stop):
        _learn(tmp_path / "cut", Path(outside), progress=_stop_at_6)
    cfg = json.loads((tmp_path / "cut" / "config.json").read_text())
    assert cfg["demos"] == "demos.h5" and len(cfg["demos_sha256"]) == 64
    Path(outside).unlink()  # the run keeps its own copy
    moved = Path(shutil.move(tmp_path / "cut", tmp_path / "elsewhere" / "run"))
    learn_run(None, None, None, moved, resume=True)
    assert _records(moved) == _records(reference)
    evaluate_run(moved, **EVAL)
    assert load_records(moved, "evaluation.jsonl") == load_records(reference, "evaluation.jsonl")


def test_demonstrations_inside_the_run_folder_are_not_copied(tmp_path, demos_file):
    run = tmp_path / "run"
    (run / "data").mkdir(parents=True)
    shutil.copy(demos_file, run / "data" / "reach.h5")
    learn_run(
        _coasting_skill(),
        run / "data" / "reach.h5",
        toy.WEAK,
        run,
        config=LearnerConfig.from_dict({**CONFIG, "max_trials": 0}),
    )
    assert json.loads((run / "config.json").read_text())["demos"] == "data/reach.h5"
    assert not (run / "demos.h5").exists()


def test_a_changed_or_missing_demonstration_file_is_refused(tmp_path, reference, capsys):
    from compskill.cli import main

    run = shutil.copytree(reference, tmp_path / "run")
    demos = run / "demos.h5"
    demos.write_bytes(demos.read_bytes() + b"\0")
    with pytest.raises(ValueError, match=r"demos\.h5 is not the one the run learned from: sha256"):
        learn_run(None, None, None, run, resume=True)
    with pytest.raises(ValueError, match=r"expected [0-9a-f]{64}"):
        evaluate_run(run, **EVAL)
    assert main(["run", str(run), "--trials", "2", "--workers", "1", "--no-progress"]) == 2
    assert "sha256" in capsys.readouterr().err
    demos.unlink()
    with pytest.raises(FileNotFoundError, match=r"demos\.h5 is missing \(expected sha256"):
        learn_run(None, None, None, run, resume=True)
    assert main(["learn", "--resume", str(run), "--no-progress"]) == 2
    assert "is missing" in capsys.readouterr().err


def test_an_old_run_folder_with_an_absolute_path_and_no_hash_still_works(
    tmp_path, reference, demos_file
):
    run = shutil.copytree(reference, tmp_path / "run")
    cfg = json.loads((run / "config.json").read_text())
    cfg["demos"] = str(Path(demos_file).resolve())
    del cfg["demos_sha256"]
    (run / "config.json").write_text(json.dumps(cfg))
    (run / "demos.h5").unlink()
    for folder in ("skill", "lfd_skill"):  # skills saved before their settings were
        meta = json.loads((run / folder / "learned.json").read_text())
        del meta["settings"]
        (run / folder / "learned.json").write_text(json.dumps(meta))
    evaluate_run(run, **EVAL)  # the run's decision period, from its config
    assert load_records(run, "evaluation.jsonl") == load_records(reference, "evaluation.jsonl")
    learn_run(None, None, None, run, resume=True)
    assert _records(run) == _records(reference)
