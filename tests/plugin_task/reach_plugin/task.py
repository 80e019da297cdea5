"""The TaskSpec that compskill finds by ``reach_plugin.task:TASK``."""

from __future__ import annotations

from pathlib import Path

from gymnasium.envs.registration import register, registry

from compskill.learning.tasks import HoldJudge, TaskSpec
from compskill.runtime.safety import SafetyLimits

ENV_ID = "reach-plugin/Reach-v0"
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="reach_plugin.env:ReachEnv")


def safety(env) -> SafetyLimits:
    return SafetyLimits([-env.limit], [env.limit])


def judge() -> HoldJudge:
    return HoldJudge("at_goal", 0.0)


TASK = TaskSpec(
    name="reach",
    env_id=ENV_ID,
    env_kwargs={},
    observation_names=("pos", "vel"),
    policy_inputs={"default": ("pos", "vel")},
    skill=str(Path(__file__).with_name("reach.yaml")),
    safety=safety,
    judge=judge,
    max_seconds=3.0,
    record="reach_plugin.mentor:record_demos",
    report="reach_plugin.report:write_report",
)
