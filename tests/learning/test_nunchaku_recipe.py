"""The nunchaku learning recipe: the composite skill's forms, the learner's settings, the
mentor's grade of a trial and the selection of the demonstrations."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from compskill.data import Demonstration, DemoSet
from compskill.evaluation import Evaluation
from compskill.tasks.nunchaku.env import ACTION_NAMES, OBSERVATION_NAMES
from compskill.tasks.nunchaku.mentor import TRANSITION_NAMES
from compskill.tasks.nunchaku.recipe import (
    RELEASE_SECONDS,
    MentorGrade,
    composite_skill,
    learner_config,
    practice_demos,
)


def test_composite_skill_forms():
    skill = composite_skill()
    net = skill.net
    t1, t2 = net.transition_info("t1"), net.transition_info("t2")
    assert t1.form == "contextual" and t1.termination is None
    assert t2.duration == RELEASE_SECONDS
    assert net.condition("t2").describe() == "always"
    # eq4 keeps the skill file's t2 condition (learned from the trigger states)
    assert composite_skill("eq4").net.condition("t2").describe() != "always"
    with pytest.raises(ValueError, match="release: expected one of"):
        composite_skill("later")


def test_vision_skill_throws_until_the_camera_sees_the_flip_and_catches_by_feedback():
    from compskill.learning.tasks import get_task
    from compskill.tasks.nunchaku.spec import CATCH_INPUTS

    task = get_task("nunchaku_vision")
    skill = composite_skill(vision=True)
    net = skill.net
    assert skill.name == "nunchaku_flip_vision"
    assert list(net.state_names) == list(task.observation_names)  # the -v1 observation
    assert net.transitions == composite_skill().net.transitions  # the same net, Fig. 5
    t2, t4 = net.transition_info("t2"), net.transition_info("t4")
    assert net.condition("t2").describe() == "always" and t2.duration == RELEASE_SECONDS
    assert "stick1_angle" in t2.termination.variables()  # the throw ends at the seen flip
    assert t4.form == "reactive" and t4.policy == "regrasp"
    assert set(net.condition("t7").variables()) >= {"stick1_std", "stick1_x", "stick1_z"}
    assert task.policy_inputs["regrasp"] == CATCH_INPUTS
    assert set(CATCH_INPUTS) <= set(task.observation_names)
    cfg = learner_config(vision=True)
    assert cfg.policies.learn_conditions == ("t4",) and cfg.policies.sample_period == 0.002
    with pytest.raises(TypeError, match="vision"):
        composite_skill(vision="yes")
    with pytest.raises(TypeError, match="vision"):
        learner_config(vision=1)


def test_learner_config_defaults_and_overrides():
    cfg = learner_config()
    assert cfg.policies.one_rhythm == ("swing",) and cfg.exploration.policies == ("release",)
    assert cfg.practice.max_trials == 150 and cfg.practice.decision_period == 0.001
    assert not cfg.policies.learn_conditions
    # the per-trial credit and the critic alone, as for the README's nunchaku figures
    assert cfg.credit.search is False and cfg.critic.net_verdict is False
    assert learner_config(vision=True).credit.search is False
    cfg = learner_config(max_trials=7, seed=3, practice={"window": 5})
    assert cfg.practice.max_trials == 7 and cfg.seed == 3 and cfg.practice.window == 5
    assert cfg.adaptation.blame == "labelled"  # the recipe's own, kept
    with pytest.raises(ValueError, match="no_such_field: unknown setting"):
        learner_config(no_such_field=1)


def _trial(success: bool, flip: float):
    return SimpleNamespace(success=success, truth={"max_flip_deg": flip})


def test_mentor_grade_is_the_ground_truth_and_keeps_the_critic_verdict():
    grade = MentorGrade()
    critic_says = Evaluation(0.9, True, 0.8, {"t0": 0.1, "t1": 0.7, "t2": 0.9})
    ev = grade(0, _trial(False, 180.0), critic_says)
    assert not ev.success and ev.success_prob == 0.0
    assert ev.transition_scores == {"t1": 0.7, "t2": 0.5}  # t0 not graded, t2 the flip reached
    assert ev.score <= 0.5
    ev = grade(1, _trial(True, 400.0), Evaluation(0.2, False, 0.1, {"t2": 0.1}))
    assert ev.success and ev.score == 1.0 and ev.transition_scores == {"t2": 1.0}
    assert grade.critic_verdicts == [True, False]
    with pytest.raises(TypeError, match="ev: expected an Evaluation"):
        grade(2, _trial(True, 0.0), {"success": True})


def _demo(seed: int, style: str, success: bool) -> Demonstration:
    n = 5
    return Demonstration(
        times=np.arange(n) * 0.001,
        states=np.zeros((n, len(OBSERVATION_NAMES))),
        controls=np.zeros((n, len(ACTION_NAMES))),
        transition=np.zeros(n, dtype=np.int16),
        success=success,
        score=float(success),
        style=style,
        seed=seed,
    )


def test_practice_demos_keeps_the_styles_and_every_failure():
    raw = DemoSet(
        "nunchaku",
        list(OBSERVATION_NAMES),
        list(ACTION_NAMES),
        list(TRANSITION_NAMES),
        [
            _demo(1, "fast", True),
            _demo(2, "back_and_forth", True),
            _demo(3, "fast", False),
            _demo(4, "back_and_forth", True),
        ],
    )
    kept = practice_demos(raw)
    assert [d.seed for d in kept] == [2, 3, 4]
    assert kept.transition_names == list(composite_skill().net.transitions)
    assert len(raw) == 4  # the input is not changed
    assert [d.seed for d in practice_demos(raw, ("fast",))] == [1, 3]
    with pytest.raises(ValueError, match="styles: expected a non-empty subset"):
        practice_demos(raw, ("jerk",))
    with pytest.raises(TypeError, match="demos: expected a DemoSet"):
        practice_demos(list(raw))
