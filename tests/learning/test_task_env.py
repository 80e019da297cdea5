"""A task's environment as trials see it: wrappers kept on request, reset options on every trial."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import register, registry

from compskill.learning.tasks import HoldJudge, TaskSpec
from compskill.petri import loads_skill
from compskill.runtime.executor import SkillExecutor
from compskill.runtime.safety import SafetyLimits

SKILL = """
format: compskill-skill
format_version: 1
name: wait
state: [pos]
control: [v]
places:
  P0: {tokens: 1}
  P1: {}
  PF_ok: {role: success}
transitions:
  t0: {inputs: [P0], outputs: [P1], policy: none}
  t1: {inputs: [P1], outputs: [PF_ok], policy: hold, duration: 0.05}
"""


class Line(gym.Env):
    """pos' = v at 100 Hz, starting at ``options["start"]`` (default 0)."""

    dt = 0.01

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (1,), dtype=np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = float((options or {}).get("start", 0.0))
        return np.array([self.pos]), {}

    def step(self, action):
        self.pos += float(action[0]) * self.dt
        return np.array([self.pos]), 0.0, False, False, {}


class GoalInfo(gym.Wrapper):
    """Ground truth from a wrapper: ``info["at_goal"]``."""

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        return obs, r, term, trunc, {**info, "at_goal": self.env.unwrapped.pos > 0.5}


ENV_ID = "compskill-test/LineWithGoalInfo-v0"
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point=lambda: GoalInfo(Line()))


def _task(**kw) -> TaskSpec:
    return TaskSpec(
        name="line",
        env_id=ENV_ID,
        env_kwargs={},
        observation_names=("pos",),
        policy_inputs={"default": ("pos",)},
        skill="",
        safety=lambda env: SafetyLimits([-1.0], [1.0]),
        judge=lambda: HoldJudge("at_goal", 0.0),
        max_seconds=1.0,
        **kw,
    )


def _executor(spec: TaskSpec) -> SkillExecutor:
    return SkillExecutor(
        loads_skill(SKILL).net,
        {},
        spec.make_env(),
        spec.observation_names,
        judge=spec.judge(),
        reset_options=spec.reset_options,
    )


def _trial(spec: TaskSpec):
    return _executor(spec).run(0)


def test_the_judge_reads_a_wrappers_info_when_the_task_keeps_wrappers():
    start = {"start": 0.9}
    assert isinstance(_task().make_env(), Line)
    assert not _trial(_task(reset_options=start)).success  # the wrapper's info was stripped
    kept = _task(reset_options=start, unwrap=False)
    assert isinstance(kept.make_env(), gym.Wrapper)
    assert _trial(kept).success


def test_reset_options_reach_the_trial_and_a_run_may_override_them():
    ex = _executor(_task(reset_options={"start": 0.9}, unwrap=False))
    assert ex.run(0).success
    assert not ex.run(0, reset_options={"start": 0.0}).success


def test_a_tasks_hooks_import_by_module_and_function_and_name_what_is_wrong():
    import dataclasses

    import pytest

    from compskill.learning.report import write_plots
    from compskill.learning.tasks import get_task

    spec = get_task("pendulum")
    from compskill.tasks.pendulum.mentor import record_demos

    assert spec.hook("record") is record_demos
    assert dataclasses.replace(spec, report="").hook("report") is None
    assert (
        dataclasses.replace(spec, report="compskill.learning.report:write_plots").hook("report")
        is write_plots
    )
    with pytest.raises(ValueError, match="field_name: expected 'record' or 'report'"):
        spec.hook("demo")
    with pytest.raises(ValueError, match="report: expected 'module:function', got 'nocolon'"):
        dataclasses.replace(spec, report="nocolon").hook("report")
    with pytest.raises(ImportError, match=r"report: module compskill\.absent_module is missing"):
        dataclasses.replace(spec, report="compskill.absent_module:f").hook("report")
    with pytest.raises(ImportError, match="has no function 'absent'"):
        dataclasses.replace(spec, report="compskill.learning.report:absent").hook("report")
