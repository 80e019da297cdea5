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
    # the per-trial credit, as for the README's nunchaku figures; the net's verdict
    assert cfg.credit.search is False and cfg.critic.net_verdict is True
    assert cfg.practice.refit == "batch"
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


def _catch_trial(net, rng, n=60):
    """A synthetic trial of the camera's net: t2 for 20 steps, then t4 (the camera ready from
    step 25 on), the states random within the swing's range."""
    from compskill.petri.trace import FiringTrace
    from compskill.runtime.executor import TrialResult

    names, transitions = list(net.state_names), list(net.transitions)
    x = rng.uniform(-1.0, 1.0, (n, len(names)))
    x[:, names.index("cam_ready")] = (np.arange(n) >= 25).astype(float)
    tr = np.full(n, -1, dtype=np.int16)
    tr[:20] = transitions.index("t2")
    tr[20:] = transitions.index("t4")
    return TrialResult(
        times=np.arange(n) * 0.001,
        states=x,
        controls=rng.uniform(-1.0, 1.0, (n, 7)),
        transition=tr,
        trace=FiringTrace.for_net(net),
        outcome=None,
        stop_reason=None,
        truth={"success": False},
        seed=0,
    )


def test_mentor_relabel_gives_its_tracking_law_on_what_the_robot_saw():
    import math

    from compskill.learning.practice import check_relabelled
    from compskill.tasks.nunchaku._kinematics import hand_fk, hand_state
    from compskill.tasks.nunchaku._plan import READY
    from compskill.tasks.nunchaku._tracking import stick_state_from_view
    from compskill.tasks.nunchaku.recipe import MentorRelabel
    from compskill.tasks.nunchaku.spec import CATCH_INPUTS

    net = composite_skill(vision=True).net
    names, transitions = list(net.state_names), list(net.transitions)
    trial = _catch_trial(net, np.random.default_rng(0))
    relabel = MentorRelabel(transitions, names)
    out = check_relabelled(relabel(0, trial), trial)
    t4 = transitions.index("t4")
    assert np.array_equal(np.flatnonzero(out.transition == t4), np.arange(25, 60))
    assert np.all(out.transition[:25] == -1)
    assert np.array_equal(out.controls[:25], trial.controls[:25])
    assert np.all(out.controls[25:, 6] == READY)
    col = [names.index(n) for n in CATCH_INPUTS[:6]]
    qi = [names.index(f"q{j}") for j in range(1, 7)]
    dqi = [names.index(f"dq{j}") for j in range(1, 7)]
    a = names.index("stick1_angle")
    x = trial.states
    a0 = x[0, a]
    target = a0 + math.copysign(2 * math.pi, x[25, a] - a0)
    for n in (25, 40, 59):
        # the fist's state from the encoders, checked against the forward kinematics
        h = 1e-6
        q, dq = x[n, qi], x[n, dqi]
        pose = hand_fk(q)
        rate = (hand_fk(q + h * dq) - hand_fk(q - h * dq)) / (2 * h)
        hand = np.concatenate([pose, rate])
        np.testing.assert_allclose(hand_state(q, dq), hand, atol=1e-6)
        stick = stick_state_from_view(x[n, col], hand)
        expected = relabel._tracker.command(q, stick, target)
        np.testing.assert_allclose(out.controls[n, :6], expected, atol=1e-4)
    # J1 and J5 are held; the commands are within the tracker's caps
    assert np.all(out.controls[25:, [0, 4]] == 0.0)
    assert np.all(np.abs(out.controls[25:, :6]) <= relabel._tracker.caps + 1e-12)


def test_mentor_relabel_leaves_a_trial_without_a_catch_and_checks_its_net():
    from compskill.tasks.nunchaku.recipe import MentorRelabel

    net = composite_skill(vision=True).net
    names, transitions = list(net.state_names), list(net.transitions)
    trial = _catch_trial(net, np.random.default_rng(1))
    trial.transition[20:] = transitions.index("t7")  # the stick lost: no catch to relabel
    assert MentorRelabel(transitions, names)(0, trial) is None
    with pytest.raises(ValueError, match=r"transitions: expected the camera net's t4"):
        MentorRelabel([t for t in transitions if t != "t4"], names)
    with pytest.raises(
        ValueError, match=r"state_names: the mentor's relabelling needs \['cam_ready'\]"
    ):
        MentorRelabel(transitions, [n for n in names if n != "cam_ready"])
    with pytest.raises(TypeError, match="trial: expected a TrialResult"):
        MentorRelabel(transitions, names)(0, {"states": []})
