import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from compskill.data import Demonstration
from compskill.evaluation import (
    Critic,
    segment_feature_names,
    segment_features,
    trial_feature_names,
    trial_features,
)

STATES, CONTROLS, TRANSITIONS = ["angle", "vel"], ["force"], ["t0", "t1", "t2"]


def _record(rng, success):
    """A toy trial: the angle settles near 1 on success and drifts off on failure."""
    n = 600
    t = np.arange(n) * 1e-3
    end = 1.0 if success else rng.uniform(-1.0, 0.3)
    angle = np.linspace(-1.0, end, n) + rng.normal(0, 0.05, n)
    vel = np.gradient(angle, t) + rng.normal(0, 0.1, n)
    transition = np.array([1] * 300 + [2] * 300)
    score = rng.uniform(0.7, 1.0) if success else rng.uniform(0.0, 0.3)
    return Demonstration(
        times=t,
        states=np.c_[angle, vel],
        controls=rng.normal(size=(n, 1)),
        transition=transition,
        success=success,
        score=score,
        transition_scores={"t1": score, "t2": score},
    )


def _records(seed, n=30):
    rng = np.random.default_rng(seed)
    return [_record(rng, bool(i % 3)) for i in range(n)]


def test_critic_learns_success_and_score_from_labels():
    critic = Critic(STATES, CONTROLS, TRANSITIONS).fit(_records(0))
    test = _records(1)
    p = critic.success_probability(test)
    truth = np.array([r.success for r in test])
    assert np.mean((p >= 0.5) == truth) >= 0.9
    ev = critic.evaluate(test[1])
    assert 0.0 <= ev.score <= 1.0 and set(ev.transition_scores) == {"t1", "t2"}
    scores = np.array([critic.evaluate(r).score for r in test])
    assert np.corrcoef(scores, [r.score for r in test])[0, 1] > 0.7


def test_save_load_identical(tmp_path):
    critic = Critic(STATES, CONTROLS, TRANSITIONS).fit(_records(0))
    critic.save(tmp_path / "critic")
    back = Critic.load(tmp_path / "critic")
    for r in _records(2, 6):
        assert critic.evaluate(r) == back.evaluate(r)


def test_needs_both_classes():
    recs = [r for r in _records(0) if r.success]
    with pytest.raises(ValueError, match="needs both successful and failed"):
        Critic(STATES, CONTROLS, TRANSITIONS).fit(recs)


def test_unfitted_and_bad_columns():
    critic = Critic(STATES, CONTROLS, TRANSITIONS)
    with pytest.raises(RuntimeError, match="not fitted"):
        critic.evaluate(_records(0, 1)[0])
    bad = Critic(["a", "b", "c"], CONTROLS, TRANSITIONS)
    with pytest.raises(ValueError, match=r"records\[0\]: expected states with 3"):
        bad.fit(_records(0))


def test_weakest_transition():
    from compskill.evaluation import Evaluation

    ev = Evaluation(0.2, False, 0.3, {"t1": 0.8, "t2": 0.1})
    assert ev.weakest_transition() == "t2"
    assert Evaluation(0.2, False, 0.3, {}).weakest_transition() is None


@given(st.integers(1, 50), st.integers(1, 4), st.integers(1, 3), st.integers(0, 10_000))
def test_feature_lengths_match_names(n, d, k, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    tr = rng.integers(-1, 3, n)
    f = trial_features(t, rng.normal(size=(n, d)), rng.normal(size=(n, k)), tr, 3)
    names = trial_feature_names(
        [f"s{i}" for i in range(d)], [f"u{i}" for i in range(k)], ["a", "b", "c"]
    )
    assert f.shape == (len(names),) and np.all(np.isfinite(f))
    g = segment_features(t, rng.normal(size=(n, d)), rng.normal(size=(n, k)), tr, 1)
    assert g.shape == (len(segment_feature_names(["s"] * d, ["u"] * k)),)


def test_features_reject_mismatched_lengths():
    with pytest.raises(ValueError, match="expected 3 rows"):
        trial_features(np.arange(3.0), np.zeros((2, 1)), np.zeros((3, 1)), np.zeros(3, int), 1)


def test_critic_knows_which_transitions_the_mentor_labelled(tmp_path):
    import dataclasses

    records = [dataclasses.replace(r, transition_scores={"t2": r.score}) for r in _records(0)]
    critic = Critic(STATES, CONTROLS, TRANSITIONS).fit(records)
    assert critic.labelled_transitions_ == ("t2",)
    # t1 still gets a score (a model of the overall score), but it is not a label of its own
    assert set(critic.evaluate(records[1]).transition_scores) == {"t1", "t2"}
    critic.save(tmp_path / "critic")
    assert Critic.load(tmp_path / "critic").labelled_transitions_ == ("t2",)


def test_load_names_a_metadata_file_nested_past_the_json_reader(tmp_path):
    Critic(STATES, CONTROLS, TRANSITIONS).fit(_records(0)).save(tmp_path / "critic")
    (tmp_path / "critic.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ValueError, match=r"critic\.json: JSON nested too deeply"):
        Critic.load(tmp_path / "critic")
