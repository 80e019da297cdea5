"""Checkpoints: an interrupted run (also by kill -9) resumes to the uninterrupted result."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from compskill.learning.checkpoint import has_checkpoint
from compskill.learning.learner import LearnerConfig
from compskill.learning.run import learn_run, load_records, summarise

from . import toy

HERE = Path(__file__).parent
CONFIG = dict(
    max_trials=24,
    batch_size=4,
    workers=1,
    n_subset=40,
    stride=2,
    window=30,
    max_fit_points=80,
    recovery_after=2,
)


def _records(run):
    rows = load_records(run)
    for r in rows:
        r["extra"] = {}
    return rows


def _learn(run, **kw):
    return learn_run(
        toy.skill(), toy.demos(), toy.WEAK, run, config=LearnerConfig.from_dict(CONFIG), **kw
    )


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    run = tmp_path_factory.mktemp("reference")
    _learn(run)
    return run


def test_resume_after_an_exception_matches_the_uninterrupted_run(tmp_path, reference):
    class Stop(Exception):
        pass

    def stop_at_10(rec):
        if rec.trial == 9:
            raise Stop

    with pytest.raises(Stop):
        _learn(tmp_path, progress=stop_at_10)
    assert has_checkpoint(tmp_path)
    assert json.loads((tmp_path / "checkpoint.json").read_text())["n_trials"] == 8
    learn_run(None, None, None, tmp_path, resume=True)
    assert _records(tmp_path) == _records(reference)
    a = (tmp_path / "skill" / "skill.yaml").read_text()
    assert a == (reference / "skill" / "skill.yaml").read_text()


def test_resume_after_kill_9(tmp_path, reference):
    root = str(HERE.parent.parent)
    script = (
        f"import sys; sys.path.insert(0, {root!r})\n"
        "from tests.learning import toy\n"
        "from compskill.learning.learner import LearnerConfig\n"
        "from compskill.learning.run import learn_run\n"
        f"cfg = LearnerConfig.from_dict({CONFIG!r})\n"
        "def slow(rec):\n"
        "    import time; time.sleep(0.05)\n"
        f"learn_run(toy.skill(), toy.demos(), toy.WEAK, {str(tmp_path)!r}, config=cfg,\n"
        "          progress=slow)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script], env={**os.environ})
    deadline = time.time() + 120
    pointer = tmp_path / "checkpoint.json"
    while time.time() < deadline:
        if pointer.exists() and json.loads(pointer.read_text())["n_trials"] >= 8:
            break
        if proc.poll() is not None:
            pytest.fail(f"the learning process ended early with {proc.returncode}")
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = json.loads(pointer.read_text())["n_trials"]
    assert 8 <= done < CONFIG["max_trials"]
    learn_run(None, None, None, tmp_path, resume=True)
    assert _records(tmp_path) == _records(reference)


def test_resume_needs_a_run_folder(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a run folder to resume"):
        learn_run(None, None, None, tmp_path, resume=True)


def test_cli_resume_continues_the_run(tmp_path, reference, capsys):
    from compskill.cli import main

    class Stop(Exception):
        pass

    def stop_at_6(rec):
        if rec.trial == 5:
            raise Stop

    with pytest.raises(Stop):
        _learn(tmp_path, progress=stop_at_6)
    assert main(["learn", "--resume", str(tmp_path), "--no-progress"]) == 0
    assert "learned:" in capsys.readouterr().out
    assert _records(tmp_path) == _records(reference)
    assert main(["learn", "--resume", str(tmp_path / "nope"), "--no-progress"]) == 2
    assert "not a run folder" in capsys.readouterr().err


def test_saved_trial_data_keep_the_parameters_a_primitive_chose(tmp_path):
    import numpy as np

    from compskill.learning.checkpoint import _load_trial, _save_trial
    from compskill.learning.learner import Learner, evaluate_skill
    from compskill.learning.trials import trial_seeds

    learner = Learner(
        toy.contextual_skill(),
        toy.primitive_demos(),
        toy.PRIMITIVE,
        LearnerConfig.from_dict(dict(max_fit_points=80)),
    )
    trial = evaluate_skill(learner.learn_from_demonstrations(), trial_seeds(1, 1), workers=1)[
        "results"
    ][0]
    _save_trial(tmp_path / "t.npz", trial, 0.7)
    again, weight = _load_trial(tmp_path / "t.npz")
    assert weight == 0.7 and list(again.extras) == ["gain"]
    np.testing.assert_array_equal(again.extras["gain"], trial.extras["gain"])


class _Stop(Exception):
    pass


def _whole_and_resumed(tmp_path, learn, stop_after, **resume_kw):
    """``learn`` uninterrupted into ``whole``; then into ``cut``, interrupted after trial
    ``stop_after``, and resumed. Returns both learners, having checked that their records
    match."""

    def stop(rec):
        if rec.trial == stop_after:
            raise _Stop

    whole = learn(tmp_path / "whole")
    with pytest.raises(_Stop):
        learn(tmp_path / "cut", progress=stop)
    resumed = learn_run(None, None, None, tmp_path / "cut", resume=True, **resume_kw)
    assert _records(tmp_path / "cut") == _records(tmp_path / "whole")
    assert _state(resumed) == _state(whole)  # the whole practice state, not only the records
    return whole, resumed


def _state(learner):
    """The learner's practice state as JSON, without the trials' wall-clock times."""
    state = learner.state.to_json()
    for r in state["records"]:
        r["extra"] = {}
    return state


@pytest.mark.parametrize("search", [True, False])
def test_resume_keeps_an_exploring_policys_tries(tmp_path, search):
    # two successful styles: their weights searched per batch, or credited per trial (the
    # nunchaku recipe's way)
    from .test_learner import _mixed_gain_demos

    config = LearnerConfig.from_dict({**CONFIG, "max_trials": 12, "explore": ("drive",)})
    config = config.replace({"credit": {"search": search}})

    def learn(run, **kw):
        return learn_run(
            toy.contextual_skill(), _mixed_gain_demos(), toy.PRIMITIVE, run, config=config, **kw
        )

    whole, resumed = _whole_and_resumed(tmp_path, learn, 5)
    assert (
        resumed.exploration.plans["drive"].bandit.tries
        == whole.exploration.plans["drive"].bandit.tries
    ).all()
    assert resumed.best_tried("drive") == whole.best_tried("drive")


def test_resume_refits_the_critic_on_the_same_graded_trials(tmp_path):
    from .test_learner import _truth_grade

    config = LearnerConfig.from_dict(
        {**CONFIG, "max_trials": 12, "human_trials": 6, "refit_critic": True}
    )

    def learn(run, **kw):
        return learn_run(
            toy.skill(), toy.demos(), toy.TASK, run, config=config, human=_truth_grade, **kw
        )

    whole, resumed = _whole_and_resumed(tmp_path, learn, 4, human=_truth_grade)
    assert [i for i, _, _ in resumed.state.graded] == [i for i, _, _ in whole.state.graded]
    x = whole.state.graded[-1][1]
    assert resumed.skill.critic.evaluate(x) == whole.skill.critic.evaluate(x)
    assert len(list((tmp_path / "cut" / "graded_trials").glob("*.npz"))) == 6


def test_resume_keeps_the_rhythm_exploration(tmp_path):
    from .test_learner import _truth_grade, _two_rhythm_demos

    config = LearnerConfig.from_dict(
        dict(
            **{
                **CONFIG,
                "max_trials": 16,
                "n_knots": 8,
                "one_rhythm": ("drive",),
                "explore": ("drive",),
            }
        )
    )

    def learn(run, **kw):
        return learn_run(
            toy.contextual_skill(),
            _two_rhythm_demos(),
            toy.TASK,
            run,
            config=config,
            human=_truth_grade,
            **kw,
        )

    whole, resumed = _whole_and_resumed(tmp_path, learn, 8, human=_truth_grade)
    assert np.array_equal(
        resumed.exploration.rhythms["drive"].bandit.tries,
        whole.exploration.rhythms["drive"].bandit.tries,
    )
    assert resumed.best_rhythm("drive") == whole.best_rhythm("drive")
    d = resumed.skill.net.transition_info("t1").duration
    assert d == whole.skill.net.transition_info("t1").duration


def test_resume_keeps_the_policy_versions_and_the_reactive_search(tmp_path):
    # windows of 8 trials: the policies are refitted (or rolled back) twice, and the reactive
    # policy explores and learns its correction (policy_search) throughout
    config = LearnerConfig.from_dict({**CONFIG, "window": 8}).replace(
        {"exploration": {"reactive": True}}
    )
    assert config.exploration.explores("drive") and config.practice.refit == "window"

    def learn(run, **kw):
        return learn_run(toy.skill(), toy.demos(), toy.WEAK, run, config=config, **kw)

    whole, resumed = _whole_and_resumed(tmp_path, learn, 9)
    assert len(whole.state.versions) == 3
    assert {v["outcome"] for v in whole.state.versions} <= {"champion", "rolled back"}
    assert whole.state.exploration.residuals["drive"].tries  # every trial's weights are kept
    for a, b in zip(
        whole.skill.policies["drive"].residual.values(),
        resumed.skill.policies["drive"].residual.values(),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)


def test_resume_keeps_the_searched_style_mixes_and_the_gain_arms(tmp_path):
    # two successful styles (so the styles' weights are searched per batch) and a reactive
    # policy that searches gain arms per trial
    demos = toy.demos()
    for i, d in enumerate(demos):
        if d.success and i % 2:
            d.style = "strong2"
    config = LearnerConfig.from_dict({**CONFIG, "window": 8}).replace(
        {
            "credit": {"search": True},
            "exploration": {"reactive": True, "scale": 0.0, "gains": [-0.3, 0.3]},
        }
    )

    def learn(run, **kw):
        return learn_run(toy.skill(), demos, toy.WEAK, run, config=config, **kw)

    whole, resumed = _whole_and_resumed(tmp_path, learn, 9)
    saved = json.loads((tmp_path / "whole" / "config.json").read_text())["learner"]
    assert LearnerConfig.from_saved(saved) == config  # what a run saves comes back whole
    mixes = whole.state.exploration.mixes
    assert mixes is not None and len(set(mixes.of_trial.values())) > 1
    # the summary gives the kept mix's weights, whichever mix the last trial ran
    kept = mixes.weights(mixes.bandit.best(), ["strong", "strong2"])
    trials = tmp_path / "whole" / "trials.jsonl"
    rows = [json.loads(line) for line in trials.read_text().splitlines()]
    rows[-1]["demo_weight_by_style"] = {"strong": 0.3, "strong2": 1.0}  # another mix
    trials.write_text("".join(json.dumps(r) + "\n" for r in rows))
    summary = summarise(tmp_path / "whole")
    assert summary["demo_weight_by_style"] == {"strong": kept[0], "strong2": kept[1]}
    assert summary["style_mix"] == mixes.describe(mixes.bandit.best())
    assert resumed.state.exploration.mixes.to_dict() == mixes.to_dict()
    np.testing.assert_array_equal(resumed.skill.demo_weights, whole.skill.demo_weights)
    a = whole.state.exploration.residuals["drive"].to_dict()
    assert resumed.state.exploration.residuals["drive"].to_dict() == a


def test_load_learner_gives_the_checkpointed_state_and_writes_nothing(tmp_path, reference):
    from compskill.learning.run import load_learner

    before = sorted((p.name, p.stat().st_mtime_ns) for p in reference.rglob("*"))
    learner = load_learner(reference)
    assert sorted((p.name, p.stat().st_mtime_ns) for p in reference.rglob("*")) == before
    saved = json.loads((reference / "checkpoint.json").read_text())
    assert len(learner.records) == saved["n_trials"]
    assert [r.to_dict() for r in learner.records] == [
        json.loads(line) for line in (reference / "trials.jsonl").read_text().splitlines()
    ]
    with pytest.raises(FileNotFoundError, match="not a run folder"):
        load_learner(tmp_path)
