"""The composite learner on a fast toy task (tests/learning/toy.py)."""

import json

import numpy as np
import pytest

from compskill.learning.learner import Learner, LearnerConfig, evaluate_skill
from compskill.learning.skill import LearnedSkill
from compskill.learning.trials import trial_seeds

from . import toy


def _learner(**kw):
    cfg = dict(
        max_trials=8, batch_size=4, workers=1, n_subset=40, stride=2, window=4, max_fit_points=80
    )
    cfg.update(kw)
    return Learner(toy.skill(), toy.demos(), toy.TASK, LearnerConfig.from_dict(cfg))


def test_learns_policies_and_critic_from_demonstrations():
    learner = _learner()
    skill = learner.learn_from_demonstrations()
    assert set(skill.policies) == {"drive"}
    assert 1 <= len(skill.policies["drive"].gp.subset_indices_) <= 40  # stops at numerical rank
    result = evaluate_skill(skill, trial_seeds(5, 6), workers=1)
    assert result["success_rate"] >= 5 / 6
    assert result["critic_accuracy"] >= 5 / 6


def test_practice_is_deterministic_and_independent_of_workers():
    a, b = _learner(), _learner(workers=2)
    a.practise()
    b.practise()
    ra = [r.to_dict() for r in a.records]
    rb = [r.to_dict() for r in b.records]
    for x in ra + rb:
        x["extra"] = {}
    assert ra == rb
    json.dumps(ra)  # records are JSON lines


def test_weak_robot_adapts_and_adds_recovery():
    # toy.WEAK: trials end through the stop motion t3 from P2; the learner adds a way back.
    learner = Learner(
        toy.skill(),
        toy.demos(),
        toy.WEAK,
        LearnerConfig.from_dict(
            dict(
                max_trials=8,
                batch_size=4,
                workers=1,
                n_subset=40,
                stride=2,
                window=4,
                max_fit_points=80,
                recovery_after=2,
            )
        ),
    )
    skill = learner.practise()
    assert not any(r.truth_success for r in learner.records[:2])
    assert "r_P2_P1" in skill.net.transitions
    assert skill.net.inputs("r_P2_P1") == {"P2": 1} and skill.net.outputs("r_P2_P1") == {"P1": 1}
    reasons = [rec.reason for rec in skill.net.audit]
    assert any("no way out of P2" in r for r in reasons)
    assert "recover_P2" in skill.policies


def test_human_override_replaces_the_grade():
    learner = _learner(max_trials=4)
    calls = []

    def human(i, trial, ev):
        calls.append(i)
        return type(ev)(0.0, False, 0.0, ev.transition_scores)

    learner.practise(human=human)
    assert calls == [0, 1, 2, 3]
    assert all(r.graded_by == "human" and not r.graded_success for r in learner.records)


def test_saved_skill_runs_identically(tmp_path):
    learner = _learner(max_trials=4)
    skill = learner.practise()
    skill.save(tmp_path / "skill")
    back = LearnedSkill.load(tmp_path / "skill")
    seeds = trial_seeds(11, 3)
    one = evaluate_skill(skill, seeds, workers=1)["results"]
    two = evaluate_skill(back, seeds, workers=1)["results"]
    for x, y in zip(one, two, strict=True):
        np.testing.assert_array_equal(x.states, y.states)
        np.testing.assert_array_equal(x.controls, y.controls)


def test_config_and_inputs_are_validated():
    with pytest.raises(ValueError, match="kappa: must be in"):
        LearnerConfig.from_dict(dict(kappa=1.5))
    demos = toy.demos()
    demos.state_names = ["a", "b"]
    with pytest.raises(ValueError, match=r"demos\.state_names"):
        Learner(toy.skill(), demos, toy.TASK)


def test_demonstrations_in_another_transition_order_are_relabelled():
    demos = toy.demos()
    order = ["t3", "t1", "t0", "t2"]
    shuffled = demos.relabel(order)
    assert shuffled.transition_names == order
    assert set(np.unique(shuffled[0].transition)) == {1}  # t1 is index 1 in the new order
    learner = Learner(
        toy.skill(), shuffled, toy.TASK, LearnerConfig.from_dict(dict(max_fit_points=80))
    )
    assert learner.demos.transition_names == ["t0", "t1", "t2", "t3"]
    np.testing.assert_array_equal(learner.demos[0].transition, demos[0].transition)
    with pytest.raises(ValueError, match="expected a permutation"):
        demos.relabel(["t0", "t1"])


def test_task_idle_control_reaches_the_executor():
    from compskill.learning.tasks import TaskSpec

    spec = TaskSpec(**{**toy.TASK.__dict__, "name": "reach-idle", "idle_control": (0.25,)})
    learner = Learner(
        toy.skill(), toy.demos(), spec, LearnerConfig.from_dict(dict(max_fit_points=80))
    )
    skill = learner.learn_from_demonstrations()
    from compskill.learning.tasks import register_task

    register_task(spec)
    ex = skill.executor()
    assert ex._idle(None, 0.0).tolist() == [0.25]


def test_task_condition_inputs_name_the_variables_of_eq4():
    from compskill.learning.tasks import TaskSpec

    base = Learner(
        toy.skill(), toy.demos(), toy.TASK, LearnerConfig.from_dict(dict(max_fit_points=80))
    )
    learned = base.learn_from_demonstrations().net.condition("t1")
    assert learned.to_dict() == {"kind": "always"}  # no variables: nothing for Eq. (4) to learn
    spec = TaskSpec(**{**toy.TASK.__dict__, "condition_inputs": {"t1": ("pos", "vel")}})
    learner = Learner(
        toy.skill(), toy.demos(), spec, LearnerConfig.from_dict(dict(max_fit_points=80))
    )
    cond = learner.learn_from_demonstrations().net.condition("t1").to_dict()
    assert cond["kind"] == "prototype" and cond["vars"] == ["pos", "vel"]
    for bad, match in [({"t9": ("pos",)}, "names transitions"), ({"t2": ("nope",)}, "t2")]:
        spec = TaskSpec(**{**toy.TASK.__dict__, "condition_inputs": bad})
        with pytest.raises(ValueError, match=match):
            Learner(toy.skill(), toy.demos(), spec)


def test_learn_conditions_names_the_transitions_eq4_learns():
    from compskill.learning.tasks import TaskSpec

    spec = TaskSpec(**{**toy.TASK.__dict__, "condition_inputs": {"t1": ("pos", "vel")}})

    def learned(which):
        cfg = LearnerConfig.from_dict(dict(max_fit_points=80, learn_conditions=which))
        skill = Learner(toy.skill(), toy.demos(), spec, cfg).learn_from_demonstrations()
        return skill.net.condition("t1").to_dict()["kind"]

    assert learned(("t1",)) == "prototype"
    assert learned(("t2",)) == "always"  # t1 not named: its condition stays
    assert learned(False) == "always"
    with pytest.raises(ValueError, match=r"policies\.learn_conditions: expected transitions"):
        learned(("t9",))
    with pytest.raises(TypeError, match=r"policies\.learn_conditions: expected a bool or"):
        LearnerConfig.from_dict(dict(learn_conditions="t1"))


def test_knots_per_contextual_policy():
    from compskill.petri import skill_from_dict

    d = toy.skill().to_dict()
    d["transitions"]["t1"]["form"] = "contextual"
    contextual = skill_from_dict(d)
    for n_knots, expected in [(6, 6), ({"drive": 7}, 7), ({"default": 5}, 5), ({"x": 3}, 10)]:
        cfg = LearnerConfig.from_dict(dict(max_fit_points=80, n_knots=n_knots))
        skill = Learner(contextual, toy.demos(), toy.TASK, cfg).learn_from_demonstrations()
        assert len(skill.policies["drive"].knot_times) == expected, n_knots
    with pytest.raises(ValueError, match=r"n_knots\['drive'\]"):
        LearnerConfig.from_dict(dict(n_knots={"drive": 1}))
    with pytest.raises(TypeError, match="n_knots: expected policy names"):
        LearnerConfig.from_dict(dict(n_knots={3: 4}))


def _gain_learner(**kw):
    cfg = dict(max_trials=8, batch_size=4, workers=1, window=4, max_fit_points=80)
    cfg.update(kw)
    return Learner(
        toy.contextual_skill(), toy.primitive_demos(), toy.PRIMITIVE, LearnerConfig.from_dict(cfg)
    )


def test_contextual_policy_predicts_a_primitives_parameters(tmp_path):
    learner = _gain_learner()
    skill = learner.learn_from_demonstrations()
    pm = skill.policies["drive"]
    assert pm.primitive == "toy_gain" and pm.knot_times is None
    # trained on the successful (gain 12) demonstrations: the predicted gain is theirs
    assert pm.gp.predict(np.array([[0.0, 0.0]]))[0, 0] == pytest.approx(12.0, abs=0.5)
    seeds = trial_seeds(5, 4)
    result = evaluate_skill(skill, seeds, workers=1)
    assert result["success_rate"] == 1.0
    trial = result["results"][0]
    chosen = trial.extras["gain"]
    assert chosen.shape == (len(trial.times), 1)
    start = int(np.flatnonzero(trial.transition == 1)[0])
    assert np.isfinite(chosen[start, 0]) and np.isnan(np.delete(chosen[:, 0], start)).all()
    skill.save(tmp_path / "skill")
    again = LearnedSkill.load(tmp_path / "skill")
    assert again.policies["drive"].primitive == "toy_gain"
    rerun = evaluate_skill(again, seeds, workers=1)["results"]
    assert [r.states.tolist() for r in rerun] == [r.states.tolist() for r in result["results"]]


def test_successful_trials_join_a_primitives_data():
    # refitted after every batch but the last (the skill returned is the one its last batch
    # ran): a window of 8 lets the first batch's refit happen
    learner = _gain_learner(add_trial_data=True, refit="batch", window=8, max_trials=12)
    learner.learn_from_demonstrations()
    n_demo_rows = len(learner.skill.policies["drive"].gp.X_train_)
    learner.practise()
    assert sum(r.graded_success for r in learner.records) >= 1
    assert len(learner.skill.policies["drive"].gp.X_train_) > n_demo_rows


def test_primitive_needs_its_parameters_in_the_demonstrations():
    import dataclasses

    from compskill.data import DemoSet

    demos = toy.primitive_demos()
    bare = DemoSet(
        demos.task,
        demos.state_names,
        demos.control_names,
        demos.transition_names,
        [dataclasses.replace(d, extras={}) for d in demos],
    )
    learner = Learner(
        toy.contextual_skill(),
        bare,
        toy.PRIMITIVE,
        LearnerConfig.from_dict(dict(max_fit_points=80)),
    )
    with pytest.raises(ValueError, match=r"extras\['gain'\]: expected an array of shape \(T, 1\)"):
        learner.learn_from_demonstrations()
    from compskill.learning.tasks import TaskSpec

    spec = TaskSpec(**{**toy.TASK.__dict__, "primitives": {"drive": "no_such_primitive"}})
    with pytest.raises(ValueError, match="unknown motion primitive 'no_such_primitive'"):
        Learner(toy.contextual_skill(), demos, spec)


def _mixed_gain_demos():
    """Successful demonstrations of two gains: 12 reaches the goal on the robot, 2.5 does not
    (the mentor's body was quicker), and failed ones of gain 1 for the critic."""
    import dataclasses

    from compskill.data import DemoSet

    base = toy.primitive_demos(12)
    out = []
    for i, d in enumerate(base):
        if i % 3 == 0:  # the weak, failed demonstrations
            out.append(d)
            continue
        gain = 12.0 if i % 3 == 1 else 2.5
        extras = np.full((len(d.times), 1), np.nan)
        extras[0] = gain
        style = "strong" if gain == 12.0 else "soft"
        out.append(dataclasses.replace(d, extras={"gain": extras}, style=style))
    return DemoSet(base.task, base.state_names, base.control_names, base.transition_names, out)


def test_exploring_primitive_tries_demonstrations_and_keeps_the_best():
    demos = _mixed_gain_demos()
    cfg = LearnerConfig.from_dict(
        dict(
            max_trials=24, batch_size=4, workers=1, window=30, max_fit_points=80, explore=("drive",)
        )
    ).replace({"credit": {"search": False}})  # the per-trial credit of the tried exemplars
    learner = Learner(toy.contextual_skill(), demos, toy.PRIMITIVE, cfg)
    lfd = learner.learn_from_demonstrations()
    assert lfd.runtime_policies()["drive"].exemplars is None  # the LfD skill predicts
    learned = learner.practise(human=_truth_grade)
    soft = [i for i, d in enumerate(demos) if d.style == "soft"]
    strong = [i for i, d in enumerate(demos) if d.style == "strong"]
    # every trial tried a successful demonstration (its last start's, if a recovery restarted)
    tries = learner.exploration.plans["drive"].bandit.tries
    assert tries.sum() == 24 and tries[[i for i, d in enumerate(demos) if not d.success]].sum() == 0
    rate = {k: tries[v, 0].sum() / tries[v].sum() for k, v in (("soft", soft), ("strong", strong))}
    assert rate["soft"] < 0.5 < rate["strong"]
    assert learner.demo_weights[soft].max() < 0.5 < 1.5 < learner.demo_weights[strong].min()
    # Thompson sampling tries the gain that works more often than the one that does not
    assert tries[strong].sum() > tries[soft].sum()
    best = learner.best_tried("drive")
    assert demos[best].style == "strong"
    # the learned policy is the best demonstration's and its successful trials'
    pm = learned.policies["drive"]
    assert set(pm.subset_sources) <= {best} | set(range(len(demos), len(demos) + 24))
    assert pm.gp.predict(np.zeros((1, 2)))[0, 0] == pytest.approx(12.0, abs=1e-6)
    assert learned.runtime_policies()["drive"].exemplars is None
    again = Learner(toy.contextual_skill(), demos, toy.PRIMITIVE, cfg)
    again.practise(human=_truth_grade)
    assert np.array_equal(again.exploration.plans["drive"].bandit.tries, tries)
    assert np.array_equal(again.demo_weights, learner.demo_weights)


def _truth_grade(index, trial, ev):
    from compskill.evaluation import Evaluation

    return Evaluation(
        success=trial.success,
        success_prob=float(trial.success),
        score=1.0 if trial.success else 0.0,
        transition_scores=dict(ev.transition_scores),
    )


def test_explore_is_validated():
    with pytest.raises(TypeError, match=r"exploration\.policies: expected a tuple of policy names"):
        LearnerConfig.from_dict(dict(explore="drive"))
    with pytest.raises(
        ValueError, match=r"exploration\.policies: \[.drive.\] are neither motion-primitive"
    ):
        Learner(
            toy.skill(), toy.demos(), toy.TASK, LearnerConfig.from_dict(dict(explore=("drive",)))
        )


def test_one_rhythm_keeps_the_median_rhythm_and_its_duration():
    import dataclasses

    from compskill.data import DemoSet

    base = toy.demos(12)
    out = []
    for i, d in enumerate(base):
        steps = 60 if i in (1, 2) else (95 if i in (4, 5) else 100)  # 0.6 s, 0.95 s and 1 s
        tr = d.transition.copy()
        tr[steps:] = -1
        out.append(dataclasses.replace(d, transition=tr))
    demos = DemoSet(base.task, base.state_names, base.control_names, base.transition_names, out)
    cfg = LearnerConfig.from_dict(dict(max_fit_points=80, n_knots=5, one_rhythm=("drive",)))
    learner = Learner(toy.contextual_skill(), demos, toy.TASK, cfg)
    skill = learner.learn_from_demonstrations()
    ok = {i for i, d in enumerate(demos) if d.success}
    assert learner.state.rhythm_demos["drive"] == ok - {1, 2}
    assert skill.net.transition_info("t1").duration == pytest.approx(1.0)
    rec = skill.net.audit[-1]
    assert rec.action == "set_duration" and "2 rhythms" in rec.reason
    assert skill.policies["drive"].knot_times[-1] == pytest.approx(1.0)
    assert set(skill.policies["drive"].subset_sources) <= ok - {1, 2}
    with pytest.raises(ValueError, match="one_rhythm: 'drive' is not a contextual policy"):
        Learner(toy.skill(), demos, toy.TASK, cfg).learn_from_demonstrations()
    with pytest.raises(ValueError, match="motion primitive"):
        Learner(
            toy.contextual_skill(), toy.primitive_demos(), toy.PRIMITIVE, cfg
        ).learn_from_demonstrations()
    with pytest.raises(TypeError, match="one_rhythm: expected a tuple"):
        LearnerConfig.from_dict(dict(one_rhythm="drive"))


def test_condition_spread_from_all_trials_keeps_a_rebuilt_condition_wide():
    from compskill.evaluation import Evaluation
    from compskill.learning.tasks import TaskSpec
    from compskill.petri import set_fire_prob

    spec = TaskSpec(**{**toy.WEAK.__dict__, "condition_inputs": {"t1": ("pos", "vel")}})
    tolerance = {}
    for spread in ("successes", "all_trials"):
        cfg = LearnerConfig.from_dict(
            dict(max_fit_points=80, n_subset=40, stride=2, condition_spread=spread)
        )
        learner = Learner(toy.skill(), toy.demos(), spec, cfg)
        skill = learner.learn_from_demonstrations()
        trial = evaluate_skill(skill, trial_seeds(3, 1), workers=1)["results"][0]
        learner.state.fired_states["t1"] = [[-2.0, -3.0], [2.0, 3.0], [0.0, 0.0]]  # a wide spread
        set_fire_prob(skill.net, "t1", 0.2, reason="below the floor after the next decay")
        ev = Evaluation(0.0, False, 0.1, {"t1": 0.1})
        done = learner.practice.adapt(learner.state, 0, trial, ev)
        assert done[0].startswith("t1: condition rebuilt")
        tolerance[spread] = np.array(skill.net.condition("t1").tolerance)
    floor = 2.0 * np.std([[-2.0, -3.0], [2.0, 3.0], [0.0, 0.0]], axis=0)  # n_std 2
    assert np.all(tolerance["successes"] < floor)  # the demonstrations' alike states
    np.testing.assert_allclose(tolerance["all_trials"], floor)
    with pytest.raises(ValueError, match="condition_spread"):
        LearnerConfig.from_dict(dict(condition_spread="some"))


def test_best_tried_is_among_the_tried_ones():
    learner = _gain_learner(explore=("drive",))
    assert learner.best_tried("drive") is None
    tries = learner.exploration.plans["drive"].bandit.tries
    tries[1] = [0, 3]  # tried three times, never succeeded: still better than untried ones
    tries[4] = [1, 4]
    assert learner.best_tried("drive") == 4
    tries[7] = [1, 4]  # a tie in posterior mean: the one tried more, then the first
    tries[8] = [3, 9]  # (1 + 3) / (2 + 12) = (1 + 1) / (2 + 5)
    assert learner.best_tried("drive") == 8


def test_blame_labelled_never_adapts_an_unlabelled_transition():
    from compskill.evaluation import Evaluation
    from compskill.learning.adaptation import weakest_transition

    learner = Learner(
        toy.skill(), toy.demos(), toy.TASK, LearnerConfig.from_dict(dict(max_fit_points=80))
    )
    skill = learner.learn_from_demonstrations()
    trial = evaluate_skill(skill, trial_seeds(3, 1), workers=1)["results"][0]
    ev = Evaluation(0.0, False, 0.1, {"t0": 0.05, "t1": 0.4})  # t0 has no mentor label
    assert skill.critic.labelled_transitions_ == ("t1",)
    # the start of motion, lowest and unlabelled
    assert weakest_transition(skill.net, trial, ev) == "t0"
    assert weakest_transition(skill.net, trial, ev, skill.critic.labelled_transitions_) == "t1"
    with pytest.raises(ValueError, match="blame"):
        LearnerConfig.from_dict(dict(blame="everything"))


def test_human_grades_the_first_trials_and_the_critic_learns_from_them():
    learner = _learner(max_trials=8, window=30, human_trials=4, refit_critic=True)
    learner.learn_from_demonstrations()
    lfd = learner.lfd_skill
    calls = []

    def human(i, trial, ev):
        calls.append(i)
        return _truth_grade(i, trial, ev)

    learner.practise(human=human)
    assert calls == [0, 1, 2, 3]
    assert [r.graded_by for r in learner.records] == ["human"] * 4 + ["critic"] * 4
    # refitted on the demonstrations and the four graded trials; the LfD skill's is unchanged
    assert learner.skill.critic is not lfd.critic
    assert [i for i, _, _ in learner.state.graded] == [0, 1, 2, 3]
    trials = [t for _, t, _ in learner.state.graded]
    again = type(lfd.critic)(
        lfd.critic.state_names, lfd.critic.control_names, lfd.critic.transition_names
    ).fit(
        list(learner.demos.demos) + trials,
        success=[d.success for d in learner.demos] + [t.success for t in trials],
        score=[d.score for d in learner.demos] + [1.0 if t.success else 0.0 for t in trials],
        transition_scores=[d.transition_scores for d in learner.demos]
        + [
            {k: v for k, v in ev.transition_scores.items() if k in lfd.critic.labelled_transitions_}
            for _, _, ev in learner.state.graded
        ],
    )
    x = trials[0]
    assert learner.skill.critic.evaluate(x) == again.evaluate(x)
    # without refit_critic the human's grades are not kept and the critic stays
    plain = _learner(max_trials=4, human_trials=2)
    plain.practise(human=human)
    assert plain.state.graded == [] and plain.skill.critic is plain.lfd_skill.critic


def test_human_trials_and_refit_critic_are_validated():
    with pytest.raises(ValueError, match=r"critic\.human_trials"):
        LearnerConfig.from_dict(dict(human_trials=-1))
    with pytest.raises(TypeError, match=r"critic\.refit"):
        LearnerConfig.from_dict(dict(refit_critic="yes"))


def _two_rhythm_demos():
    """Seven ``jerky`` reaches in 0.5 s, with pushes the robot's actuator (limit 3) cannot
    give, and five ``smooth`` ones in 1.5 s within it; every one succeeds on the mentor's
    body."""
    from compskill.data import Demonstration, DemoSet

    out = []
    for i in range(12):
        jerky = i < 7
        env = toy.Reach(limit=10.0)
        obs, _ = env.reset(seed=i)
        X, U = [], []
        for _ in range(50 if jerky else 150):
            u = np.array(
                [(40.0 if jerky else 3.0) * (1.0 - obs[0]) - (6.0 if jerky else 1.5) * obs[1]]
            )
            X.append(obs)
            U.append(u)
            obs, *_ = env.step(u)
        n = len(X)
        assert env.s[0] > 0.8
        out.append(
            Demonstration(
                times=np.arange(n) * env.dt,
                states=np.array(X),
                controls=np.array(U),
                transition=np.ones(n, dtype=int),
                success=True,
                score=0.9,
                style="jerky" if jerky else "smooth",
                seed=i,
                transition_scores={"t1": 0.9},
            )
        )
    # a failure for the critic
    out.append(toy.demonstrate(12, 1.0, "smooth"))
    return DemoSet("reach", ["pos", "vel"], ["push"], ["t0", "t1", "t2", "t3"], out)


def _rhythm_config(**kw):
    """24 trials in batches of 4, the ``drive`` policy exploring its rhythms."""
    cfg = dict(max_trials=24, batch_size=4, workers=1, window=30, max_fit_points=80, n_knots=8)
    return LearnerConfig.from_dict(dict(**cfg, one_rhythm=("drive",), **kw))


def test_exploring_rhythms_weights_down_the_style_the_robot_cannot_execute():
    demos = _two_rhythm_demos()
    # the per-trial credit of the style whose rhythm ran
    cfg = _rhythm_config(explore=("drive",)).replace({"credit": {"search": False}})
    learner = Learner(toy.contextual_skill(), demos, toy.TASK, cfg)
    lfd = learner.learn_from_demonstrations()
    rhythms = learner.exploration.rhythms["drive"]
    styles = [demos[r[0]].style for r in rhythms.demos]
    assert styles == ["jerky", "smooth"]
    assert rhythms.seconds == pytest.approx([0.5, 1.5], abs=0.011)
    # the LfD-only skill keeps the median rhythm: the jerky one
    assert lfd.net.transition_info("t1").duration == pytest.approx(0.5, abs=0.011)
    learned = learner.practise(human=_truth_grade)
    tries = learner.exploration.rhythms["drive"].bandit.tries
    assert tries.sum() == 24 and tries[0, 0] == 0  # the jerky rhythm never reaches
    assert tries[1, 0] > 0 and tries[1].sum() > tries[0].sum()
    assert learner.best_rhythm("drive") == 1
    assert learned.net.transition_info("t1").duration == pytest.approx(1.5, abs=0.011)
    smooth = [i for i, d in enumerate(demos) if d.style == "smooth" and d.success]
    assert set(learned.policies["drive"].subset_sources) <= set(smooth) | set(range(13, 13 + 24))
    w = learner.records[-1].demo_weight_by_style
    assert w["jerky"] < 1.0 < w["smooth"]
    # each batch ran one rhythm; the trials' data of the other rhythm never trained this one
    ran = [learner.exploration.rhythms["drive"].of_trial[r.trial] for r in learner.records]
    assert all(len(set(ran[k : k + 4])) == 1 for k in range(0, 24, 4))
    again = Learner(toy.contextual_skill(), demos, toy.TASK, cfg)
    again.practise(human=_truth_grade)
    assert np.array_equal(again.exploration.rhythms["drive"].bandit.tries, tries)


def test_pooled_exploration_prior_starts_every_arm_at_the_pooled_success_rate():
    demos = _mixed_gain_demos()
    cfg = dict(max_trials=12, batch_size=4, workers=1, window=30, max_fit_points=80)
    uniform = Learner(
        toy.contextual_skill(),
        demos,
        toy.PRIMITIVE,
        LearnerConfig.from_dict(dict(**cfg, explore=("drive",))),
    )
    pooled = Learner(
        toy.contextual_skill(),
        demos,
        toy.PRIMITIVE,
        LearnerConfig.from_dict(dict(**cfg, explore=("drive",), explore_prior=4.0)),
    )
    for learner in (uniform, pooled):
        learner.practise(human=_truth_grade)
    tries = pooled.exploration.plans["drive"].bandit.tries
    p = (1.0 + tries[:, 0].sum()) / (2.0 + tries.sum())
    ex = pooled.practice.payload(pooled.state)["policies"]["drive"].exploration
    src = ex["sources"]
    np.testing.assert_allclose(ex["alpha"], 4.0 * p + tries[src, 0])
    np.testing.assert_allclose(ex["beta"], 4.0 * (1.0 - p) + tries[src, 1])
    ex = uniform.practice.payload(uniform.state)["policies"]["drive"].exploration
    t = uniform.exploration.plans["drive"].bandit.tries[ex["sources"]]
    np.testing.assert_allclose(ex["alpha"], 1.0 + t[:, 0])
    with pytest.raises(ValueError, match=r"exploration\.prior"):
        LearnerConfig.from_dict(dict(explore_prior=-1.0))


def test_a_plan_explored_under_explored_rhythms_is_counted_and_kept_per_rhythm():
    # t1 (drive) explores two rhythms batch by batch, t4 (kick) one demonstrated gain per trial
    demos = toy.two_part_demos()
    cfg = _rhythm_config(explore=("drive", "kick"))
    learner = Learner(toy.two_part_skill(), demos, toy.TWO_PART, cfg)
    learner.learn_from_demonstrations()
    seconds = learner.exploration.rhythms["drive"].seconds
    assert sorted(seconds) == pytest.approx([0.4, 1.2], abs=0.011)
    learned = learner.practise(human=_truth_grade)
    by_rhythm = {k: b.tries for k, b in learner.exploration.plans["kick"].by_rhythm.items()}
    pooled = learner.exploration.plans["kick"].bandit.tries
    assert pooled.sum() == 24 and len(by_rhythm) == 2
    np.testing.assert_array_equal(sum(by_rhythm.values()), pooled)
    # each trial's grade went to the table of the rhythm its batch ran
    ran = [learner.exploration.rhythms["drive"].of_trial[r.trial] for r in learner.records]
    for g in set(ran):
        assert by_rhythm[f"drive={g}"].sum() == ran.count(g)
    # the skill keeps the best rhythm and, under it, the best plan by that rhythm's trials alone
    kept = learner.best_rhythm("drive")
    table = by_rhythm[f"drive={kept}"]
    mean = (1 + table[:, 0]) / (2 + table.sum(axis=1))
    best = learner.best_tried("kick")
    assert table[best].sum() > 0 and mean[best] == mean[table.sum(axis=1) > 0].max()
    assert set(learned.policies["kick"].subset_sources) <= {best} | set(range(12, 12 + 24))
    again = Learner(toy.two_part_skill(), demos, toy.TWO_PART, cfg)
    again.practise(human=_truth_grade)
    again_by_rhythm = again.exploration.plans["kick"].by_rhythm
    assert again_by_rhythm.keys() == by_rhythm.keys()
    for key, t in by_rhythm.items():
        np.testing.assert_array_equal(again_by_rhythm[key].tries, t)


def test_evaluation_seeds_are_a_stream_of_their_own():
    from compskill.learning.run import evaluation_seeds

    seeds = evaluation_seeds(1, 20)
    assert seeds == evaluation_seeds(1, 20) and len(set(seeds)) == 20
    assert seeds[:5] == evaluation_seeds(1, 5)
    assert evaluation_seeds(2, 20) != seeds
    with pytest.raises(ValueError, match="trials"):
        evaluation_seeds(1, 0)
    with pytest.raises(ValueError, match="seed"):
        evaluation_seeds(-1, 5)


def test_skills_from_the_python_api_carry_their_runtime_settings(tmp_path):
    learner = _learner(decision_period=0.25)
    skill = learner.learn_from_demonstrations()
    assert skill.settings.decision_period == 0.25
    assert learner.lfd_skill.settings == skill.settings
    skill.save(tmp_path / "s")
    assert LearnedSkill.load(tmp_path / "s").executor().decision_period == 0.25
