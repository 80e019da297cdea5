"""The nunchaku learner task: spec, safety, judge, demonstration relabelling, one short run."""

from __future__ import annotations

import numpy as np
import pytest
from tests.nunchaku_demos import demonstration

from compskill.data import Demonstration, DemoSet
from compskill.learning import get_task, resolve_task
from compskill.learning.tasks import condition_input_names, policy_input_names
from compskill.petri.definition import load_skill
from compskill.runtime.executor import SkillExecutor
from compskill.runtime.policy import FunctionPolicy
from compskill.runtime.safety import SafetyLayer
from compskill.tasks.nunchaku.env import ACTION_NAMES, OBSERVATION_NAMES
from compskill.tasks.nunchaku.mentor import TRANSITION_NAMES
from compskill.tasks.nunchaku.spec import NUNCHAKU, NunchakuJudge, align_demos

# with pytest-xdist, on the worker that holds the shared recordings (tests/nunchaku_demos.py)
pytestmark = pytest.mark.xdist_group("nunchaku_demos")


@pytest.fixture(scope="module")
def skill():
    return load_skill(NUNCHAKU.skill)


@pytest.fixture(scope="module")
def env():
    e = NUNCHAKU.make_env()
    yield e
    e.close()


def test_registered_by_name_and_env_id():
    assert get_task("nunchaku") is NUNCHAKU
    assert resolve_task("compskill/NunchakuFlip-v0") is NUNCHAKU


def test_names_match_env_and_skill(skill, env):
    assert NUNCHAKU.observation_names == tuple(OBSERVATION_NAMES)
    assert list(skill.state_names) == list(OBSERVATION_NAMES)
    assert list(skill.control_names) == list(ACTION_NAMES)
    assert NUNCHAKU.max_seconds == pytest.approx(env.max_time)


def test_policy_inputs_are_sensed_and_leave_out_efforts(skill):
    policies = {skill.net.transition_info(j).policy for j in range(skill.net.n_transitions)}
    for name in policies:
        inputs = policy_input_names(NUNCHAKU, name)
        assert set(inputs) <= set(skill.state_names), name
        assert not [s for s in inputs if s.startswith("tau")], name
        # J1 and J5 are held by the planar model
        assert not {"q1", "q5", "dq1", "dq5"} & set(inputs), name


def test_release_condition_is_learned_on_the_swing_phase_not_the_force_alone(skill):
    names = condition_input_names(NUNCHAKU, "t2", skill.state_names)
    assert "wrist_force" in names and {"q2", "dq2", "wrist_fx", "wrist_fz"} <= set(names)
    assert not {"q1", "q5", "dq1", "dq5"} & set(names)
    assert set(NUNCHAKU.condition_inputs) <= set(skill.net.transitions)


def test_waiting_keeps_the_hand_closed(env):
    idle = np.asarray(NUNCHAKU.idle_control)
    assert idle.shape == env.action_space.shape
    assert idle[ACTION_NAMES.index("hand_cmd")] == 1.0
    assert not idle[:6].any()


def test_safety_limits_follow_the_robot_body(env, skill):
    limits = NUNCHAKU.safety(env)
    np.testing.assert_allclose(limits.control_low, env.action_space.low)
    np.testing.assert_allclose(limits.control_high, env.action_space.high)
    caps = env.physics.limits.velocity_caps
    lo, hi = limits.state_bounds["dq2"]
    assert hi == pytest.approx(1.5 * caps[1]) and lo == pytest.approx(-1.5 * caps[1])
    assert limits.state_bounds["q3"] == pytest.approx((-3.0, 3.0))
    layer = SafetyLayer(limits, skill.state_names, env.dt)
    x = np.zeros(len(skill.state_names))
    assert layer.check(x) is None
    x[skill.state_names.index("dq4")] = 2.0 * caps[3]
    assert "dq4" in layer.check(x)


def test_judge_names_how_far_a_trial_came():
    judge = NunchakuJudge()
    judge.update({"success": False, "failure": None, "t_release": None}, 0.1)
    assert judge.result()["failure"] == "not_released"
    judge.update({"success": False, "failure": None, "t_release": 0.2, "max_flip": 1.0}, 0.3)
    res = judge.result()
    assert res["failure"] == "not_caught" and res["max_flip_deg"] == pytest.approx(57.29, 0.01)
    judge.update({"success": False, "failure": None, "t_release": 0.2, "t_catch": 0.8}, 0.9)
    assert judge.result()["failure"] == "not_held"
    judge.update({"success": True, "failure": None, "t_release": 0.2, "t_catch": 0.8}, 1.2)
    res = judge.result()
    assert res["success"] and res["failure"] is None and res["t_catch"] == pytest.approx(0.8)
    judge.reset()
    judge.update({"success": False, "failure": "dropped", "t_release": 0.2}, 0.5)
    res = judge.result()
    assert not res["success"] and res["failure"] == "dropped"


def test_align_demos_relabels_to_the_skill_order(skill):
    n = 9
    demo = Demonstration(
        times=np.arange(n) * 1e-3,
        states=np.zeros((n, len(OBSERVATION_NAMES))),
        controls=np.zeros((n, len(ACTION_NAMES))),
        transition=np.array([-1, 0, 1, 2, 3, 4, 5, 6, 8], dtype=np.int16),
        success=True,
        score=1.0,
        transition_scores={"t4": 0.9},
    )
    demos = DemoSet(
        "nunchaku", list(OBSERVATION_NAMES), list(ACTION_NAMES), list(TRANSITION_NAMES), [demo]
    )
    target = list(skill.net.transitions)
    assert target != list(TRANSITION_NAMES)  # the skill file lists them in Fig. 5's order
    out = align_demos(demos, target)
    assert out.transition_names == target
    names = [None if i < 0 else out.transition_names[i] for i in out[0].transition]
    assert names == [None, "t0", "t1", "t2", "t3", "t4", "t5", "t6", "t8"]
    with pytest.raises(ValueError, match="permutation"):
        align_demos(demos, target[:-1])


def test_short_run_of_a_hand_made_skill(skill, env):
    """A tiny skill (hold still, hand closed) on the nunchaku net for 0.3 s: the net starts
    t0 then the swing t1, nothing is released, the safety layer and the judge work."""
    hold = np.zeros(len(ACTION_NAMES))
    hold[-1] = 1.0
    policies = {
        name: FunctionPolicy(lambda x, tau: hold, len(ACTION_NAMES))
        for name in ("start_motion", "swing")
    }
    ex = SkillExecutor(
        skill.net.copy(),
        policies,
        env,
        NUNCHAKU.observation_names,
        safety=SafetyLayer(NUNCHAKU.safety(env), skill.state_names, env.dt),
        judge=NUNCHAKU.judge(),
        max_seconds=0.3,
    )
    res = ex.run(seed=3)
    assert res.stop_reason == "time limit"
    assert res.trace.fired()[:2] == ["t0", "t1"]
    assert not res.success and res.truth["failure"] == "not_released"
    assert np.all(res.controls[:, -1] == 1.0)
    assert np.isfinite(res.states).all()


def test_release_policy_tracks_the_mentors_plan(env, skill):
    from compskill.runtime.primitives import get_primitive
    from compskill.tasks.nunchaku._library import PLAN_LIBRARY
    from compskill.tasks.nunchaku._plan import READY
    from compskill.tasks.nunchaku.primitive import GRIP_AFTER, NunchakuPlanPrimitive

    assert NUNCHAKU.primitives == {
        "release": f"{NunchakuPlanPrimitive.__module__}:NunchakuPlanPrimitive"
    }
    prim = get_primitive(NUNCHAKU.primitives["release"])
    assert isinstance(prim, NunchakuPlanPrimitive) and prim.extras_key == "plan_params"
    theta = np.array(PLAN_LIBRARY[0], dtype=float)
    theta[0], theta[1] = 0.1, 0.3  # release after 0.1 s, cup after 0.3 s
    x, _ = env.reset(seed=3)
    motion = prim.start(theta, x, skill.state_names)
    hands = {tau: motion(x, tau)[6] for tau in (0.0, 0.099, 0.1, 0.299, 0.3, 0.3 + GRIP_AFTER)}
    assert list(hands.values()) == [1.0, 1.0, 0.0, 0.0, READY, 1.0]
    caps = env.physics.limits.velocity_caps
    for tau in np.linspace(0.0, 1.0, 11):
        assert np.all(np.abs(motion(x, tau)[:6]) <= 0.95 * caps + 1e-12)
    with pytest.raises(ValueError, match=r"q1\.\.q6"):
        prim.start(theta, x[:6], [f"dq{j}" for j in range(1, 7)])
    with pytest.raises(ValueError, match="expected 14 parameters"):
        prim.start(theta[:3], x, skill.state_names)


def test_trials_run_on_a_changed_nunchaku():
    from compskill.learning.trials import _env

    heavy = _env("nunchaku", {"nunchaku": {"stick_mass": 0.22, "chain_length": 0.11}})
    assert heavy.physics.params.stick_mass == 0.22 and heavy.physics.params.chain_length == 0.11
    assert _env("nunchaku", {"nunchaku": {"chain_length": 0.11, "stick_mass": 0.22}}) is heavy
    assert _env("nunchaku", {}).physics.params.stick_mass == 0.2


@pytest.mark.slow
def test_composite_nunchaku_learner_runs_end_to_end(tmp_path):
    """One rhythm's contextual swing-up, the planned release exploring the demonstrations'
    plans, practice graded by the critic, on three recorded demonstrations (about 15 s)."""
    from compskill.learning import LearnedSkill, Learner
    from compskill.tasks.nunchaku.mentor import mistimed
    from compskill.tasks.nunchaku.recipe import composite_skill, learner_config

    demos = [demonstration(s) for s in (3, 5, 8)]
    ok = [d for d in demos if d.success]
    assert len(ok) >= 2
    failed = [a for a in (mistimed(d, 30) for d in ok) if not a.success]
    raw = DemoSet(
        "nunchaku",
        list(OBSERVATION_NAMES),
        list(ACTION_NAMES),
        list(TRANSITION_NAMES),
        demos + failed,
    )
    skill_def = composite_skill()
    cfg = learner_config(
        n_knots={"swing": 100, "default": 10},
        max_trials=4,
        batch_size=4,
        workers=1,
        max_fit_points=100,
        n_subset=50,
        stride=50,
    )
    learner = Learner(skill_def, align_demos(raw, list(skill_def.net.transitions)), NUNCHAKU, cfg)
    lfd = learner.learn_from_demonstrations()
    assert lfd.net.audit[-1].action == "set_duration"
    assert lfd.policies["release"].primitive == NUNCHAKU.primitives["release"]
    assert len(lfd.policies["swing"].knot_times) == 100
    skill = learner.practise()
    tries = learner.exploration.plans["release"].bandit.tries
    assert tries.sum() == sum("t2" in r.fired for r in learner.records) >= 1
    assert learner.best_tried("release") is not None
    skill.save(tmp_path / "skill")
    again = LearnedSkill.load(tmp_path / "skill")
    assert again.policies["release"].primitive == NUNCHAKU.primitives["release"]
    assert again.runtime_policies()["release"].exemplars is None


def test_a_skill_saved_with_the_primitives_old_name_still_runs_in_a_fresh_process():
    """Skills saved before primitives travelled by reference name ``nunchaku_plan``."""
    import subprocess
    import sys

    code = (
        "from compskill.learning.skill import build_executor\n"
        "from compskill.learning.tasks import get_task\n"
        "from compskill.petri import load_skill\n"
        "from compskill.runtime.primitives import get_primitive\n"
        "build_executor('nunchaku', load_skill(get_task('nunchaku').skill).net, {})\n"
        "print(get_primitive('nunchaku_plan').extras_key)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "plan_params"
