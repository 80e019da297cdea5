"""The TaskSpec compskill finds by ``gym_pendulum_task.task:TASK`` (this folder's parent on
``PYTHONPATH``)."""

from __future__ import annotations

from pathlib import Path

from gymnasium.envs.registration import register, registry

from compskill.learning.tasks import HoldJudge, TaskSpec
from compskill.runtime.safety import SafetyLimits

ENV_ID = "gym-pendulum-task/HangingPendulum-v0"
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="gym_pendulum_task.env:HangingPendulum")

#: Seconds the pendulum must stay upright at the end of a trial.
HOLD_SECONDS = 2.0


def safety(env) -> SafetyLimits:
    return SafetyLimits([-env.max_torque], [env.max_torque])


def judge() -> HoldJudge:
    return HoldJudge("upright", HOLD_SECONDS)


TASK = TaskSpec(
    name="gym_pendulum",
    env_id=ENV_ID,
    env_kwargs={},
    observation_names=("cos", "sin", "vel"),
    policy_inputs={"default": ("cos", "sin", "vel")},
    skill=str(Path(__file__).with_name("pendulum.yaml")),
    safety=safety,
    judge=judge,
    max_seconds=10.0,
    record="gym_pendulum_task.mentor:record_demos",
)
