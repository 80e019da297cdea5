"""Learning from a copy of a demonstration set that went out to another format and back gives
the same learned skill as learning from the original, seed for seed."""

import numpy as np
import pytest

from compskill.data.exchange import demo_sets_equal
from compskill.data.formats import FORMATS, export_demos, import_demos
from compskill.learning.learner import Learner, LearnerConfig

from . import toy

_CONFIG = dict(
    max_trials=8, batch_size=4, workers=1, n_subset=40, stride=2, window=4, max_fit_points=80
)


def _learn(demos):
    learner = Learner(toy.skill(), demos, toy.TASK, LearnerConfig.from_dict(_CONFIG))
    learner.learn_from_demonstrations()
    learner.practise()
    return learner


def _record(r):
    return (
        r.seed,
        r.truth_success,
        r.graded_success,
        r.success_prob,
        r.score,
        r.transition_scores,
        r.outcome,
        r.fired,
    )


@pytest.fixture(scope="module")
def original():
    return _learn(toy.demos())


@pytest.mark.slow
@pytest.mark.parametrize("fmt", FORMATS)
def test_learning_from_an_imported_copy_is_the_same(tmp_path, original, fmt):
    out = tmp_path / ("d.hdf5" if fmt == "robomimic" else fmt)
    copy = import_demos(export_demos(toy.demos(), fmt, out), fmt, task=toy.TASK)
    assert demo_sets_equal(toy.demos(), copy) == []
    learner = _learn(copy)
    for name, policy in original.skill.policies.items():
        np.testing.assert_array_equal(learner.skill.policies[name].gp.alpha_, policy.gp.alpha_)
    np.testing.assert_array_equal(learner.demo_weights, original.demo_weights)
    assert [_record(r) for r in learner.records] == [_record(r) for r in original.records]
    assert learner.learned() == original.learned()


def test_primitive_extras_with_nan_round_trip(tmp_path):
    demos = toy.primitive_demos(4)
    assert np.isnan(demos[0].extras["gain"]).any()
    for fmt in FORMATS:
        out = tmp_path / ("d.hdf5" if fmt == "robomimic" else fmt)
        assert demo_sets_equal(demos, import_demos(export_demos(demos, fmt, out), fmt)) == []
