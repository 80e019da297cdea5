"""The mentor relabels practice trials (``Learner.practise``'s ``relabel``): its controls on the
robot's own states join the policies' data (DAgger's data aggregation)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compskill.learning.learner import Learner, LearnerConfig
from compskill.learning.practice import check_relabelled
from compskill.learning.run import learn_run

from . import toy
from .test_checkpoint import CONFIG as CHECKPOINT_CONFIG

# the checkpoint tests' small learner, 8 trials, refitted after every batch but the last
CONFIG = {**CHECKPOINT_CONFIG, "max_trials": 8, "refit": "batch"}
T1 = 1  # the toy net's t1 (the reach, policy "drive")
LAW_GAIN = 4.0  # the mentor's law here: push = 4 (1 - pos) - 2 vel (the demonstrations': 12)


def _law(x: np.ndarray) -> np.ndarray:
    return LAW_GAIN * (1.0 - x[:, 0]) - 2.0 * x[:, 1]


class LawRelabel:
    """Relabels every t1 step with :func:`_law`; remembers the trials it was asked about."""

    def __init__(self) -> None:
        self.asked: list[int] = []

    def __call__(self, index, trial):
        self.asked.append(index)
        steps = trial.transition == T1
        if not steps.any():
            return None
        controls = trial.controls.copy()
        controls[steps, 0] = _law(trial.states[steps])
        transition = np.full_like(trial.transition, -1)
        transition[steps] = T1
        return dataclasses.replace(trial, controls=controls, transition=transition)


def _learner(**settings) -> Learner:
    config = LearnerConfig.from_dict({**CONFIG, **settings})
    return Learner(toy.skill(), toy.demos(), toy.WEAK, config)


def _drive_error(learner: Learner) -> float:
    """RMS of the drive policy's command against the mentor's law over the relabelled steps."""
    pm = learner.skill.policies["drive"]
    errs = []
    for _, trial, _ in learner.state.relabelled:
        x = trial.states[trial.transition == T1]
        errs.append(pm.gp.predict(x)[:, 0] - _law(x))
    return float(np.sqrt(np.mean(np.concatenate(errs) ** 2)))


@pytest.fixture(scope="module")
def practised():
    """The toy reach practised with and without the mentor's relabelling (same seed)."""
    relabel = LawRelabel()
    with_it = _learner()
    with_it.practise(relabel=relabel)
    without = _learner()
    without.practise()
    return with_it, without, relabel


def test_the_relabelled_steps_pull_the_policy_towards_the_mentors_law(practised):
    with_it, without, _ = practised
    assert with_it.state.relabelled and not without.state.relabelled
    # the same relabelled states: the policy refitted on them is nearer the law
    without.state.relabelled = with_it.state.relabelled
    assert _drive_error(with_it) < 0.5 * _drive_error(without)


def test_relabelled_trials_are_recorded_and_kept_apart_from_the_trial_data(practised):
    with_it, _, relabel = practised
    indices = [i for i, _, _ in with_it.state.relabelled]
    assert indices == relabel.asked == list(range(CONFIG["max_trials"]))
    assert [r.extra["relabelled_steps"] for r in with_it.records] == [
        int((t.transition == T1).sum()) for _, t, _ in with_it.state.relabelled
    ]
    assert {w for _, _, w in with_it.state.relabelled} == {1.0}
    recs, weights, sources, _ = with_it.fitter.records_for(
        with_it.state, "drive", with_it.skill.net
    )
    # the trial data (none: the toy learner adds none), then the relabelled trials
    n = len(with_it.demos)
    assert not with_it.config.policies.add_trial_data
    tail = [(r, w) for r, w, s in zip(recs, weights, sources, strict=True) if s >= n]
    relabelled = [t for _, t, _ in with_it.state.relabelled]
    assert len(tail) == len(relabelled)
    assert all(r is t for (r, _), t in zip(tail, relabelled, strict=True))
    assert {w for _, w in tail} == {1.0}


def test_only_the_watched_trials_are_relabelled():
    relabel = LawRelabel()
    learner = _learner(human_trials=3, max_trials=4)
    learner.practise(relabel=relabel)
    assert relabel.asked == [0, 1, 2]
    assert [i for i, _, _ in learner.state.relabelled] == [0, 1, 2]
    assert learner.records[3].extra["relabelled_steps"] == 0


def test_relabel_weight_is_validated_and_used():
    with pytest.raises(ValueError, match=r"policies\.relabel_weight"):
        LearnerConfig.from_dict({"policies": {"relabel_weight": 0.0}})
    learner = _learner(max_trials=4, policies={"relabel_weight": 2.5})
    learner.practise(relabel=LawRelabel())
    assert {w for _, _, w in learner.state.relabelled} == {2.5}


def test_resume_keeps_the_relabelled_trials(tmp_path):
    from .test_checkpoint import _state

    config = LearnerConfig.from_dict(CONFIG)

    class Stop(Exception):
        pass

    def stop(rec):
        if rec.trial == 4:
            raise Stop

    def learn(run, **kw):
        return learn_run(
            toy.skill(), toy.demos(), toy.WEAK, run, config=config, relabel=LawRelabel(), **kw
        )

    whole = learn(tmp_path / "whole")
    with pytest.raises(Stop):
        learn(tmp_path / "cut", progress=stop)
    resumed = learn_run(None, None, None, tmp_path / "cut", resume=True, relabel=LawRelabel())
    assert _state(resumed) == _state(whole)
    for (i, a, _), (j, b, _) in zip(resumed.state.relabelled, whole.state.relabelled, strict=True):
        assert i == j
        assert np.array_equal(a.controls, b.controls)
        assert np.array_equal(a.transition, b.transition)
    files = sorted((tmp_path / "cut" / "relabelled_trials").glob("*.npz"))
    assert len(files) == len(whole.state.relabelled)


def _trial():
    learner = _learner(max_trials=4)
    learner.learn_from_demonstrations()
    return learner.skill.executor().run(3)


def test_check_relabelled_names_what_is_wrong():
    trial = _trial()
    good = LawRelabel()(0, trial)
    assert check_relabelled(good, trial) is good
    with pytest.raises(TypeError, match="relabel: expected a TrialResult or None, got dict"):
        check_relabelled({}, trial)
    bad_states = dataclasses.replace(good, states=good.states + 1.0)
    with pytest.raises(ValueError, match="states must be the trial's own"):
        check_relabelled(bad_states, trial)
    with pytest.raises(ValueError, match=r"controls: expected shape"):
        check_relabelled(dataclasses.replace(good, controls=good.controls[:, :0]), trial)
    other = good.transition.copy()
    other[other == T1] = 2
    with pytest.raises(ValueError, match="the trial's own transition on each relabelled step"):
        check_relabelled(dataclasses.replace(good, transition=other), trial)
    nan = good.controls.copy()
    nan[good.transition == T1] = np.nan
    with pytest.raises(ValueError, match="finite values on the relabelled steps"):
        check_relabelled(dataclasses.replace(good, controls=nan), trial)


def test_a_bad_relabelling_stops_practice_before_it_enters_the_data():
    learner = _learner(max_trials=4)

    def bad(index, trial):
        return dataclasses.replace(trial, states=trial.states[:1])

    with pytest.raises(ValueError, match="states must be the trial's own"):
        learner.practise(relabel=bad)
    assert learner.state.relabelled == []
