"""The ball-in-a-cup task as compskill sees it: ``compskill_ball_in_cup.task:TASK``.

compskill finds it by name (``--task ball_in_cup``) through this package's entry point, or by
reference (``--task compskill_ball_in_cup.task:TASK``). Importing this module registers the
environment ``compskill/BallInCup-v0``, so that a worker process that imports the
task has the environment too.

Policy inputs
    Both policies read the cup's state and the camera's estimate of the ball; not the
    estimate's uncertainty or age, which say how good the estimate is, not what to do.
Safety
    The controls are clipped to the robot's motor range (the model's [-1, 1]); a trial stops
    if the cup leaves its joints' working range (``cup_x`` within 0.3 m of the springs' zero,
    where they need 6 N, more than the motors have; ``cup_z`` in (-0.4, 0.25) m, the cup
    hanging at rest at -0.064).
Judge
    dm_control's ``catch`` success (``info["in_cup"]``) held over the last
    :data:`~compskill_ball_in_cup.mentor.HOLD_SECONDS` of the trial.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gymnasium.envs.registration import register, registry

from compskill.learning.tasks import HoldJudge, TaskSpec
from compskill.runtime.safety import SafetyLimits
from compskill_ball_in_cup.env import OBSERVATION_NAMES

__all__ = ["ENV_ID", "TASK"]

ENV_ID = "compskill/BallInCup-v0"
if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="compskill_ball_in_cup.env:BallInCupEnv")

#: What the policies read (see the module docstring).
SENSED = ("cup_x", "cup_z", "cup_vx", "cup_vz", "ball_x", "ball_z", "ball_vx", "ball_vz")


def safety(env: Any) -> SafetyLimits:
    """The motors' range, and the cup in its joints' working range (``cup_x`` in (-0.3, 0.3),
    ``cup_z`` in (-0.4, 0.25) m from the springs' zero)."""
    lim = float(env.ctrl_limit)
    return SafetyLimits(
        [-lim, -lim], [lim, lim], state_bounds={"cup_x": (-0.3, 0.3), "cup_z": (-0.4, 0.25)}
    )


def judge() -> HoldJudge:
    """The ball in the cup (dm_control's criterion) over the last half second."""
    from compskill_ball_in_cup.mentor import HOLD_SECONDS

    return HoldJudge("in_cup", HOLD_SECONDS)


TASK = TaskSpec(
    name="ball_in_cup",
    env_id=ENV_ID,
    env_kwargs={},
    observation_names=OBSERVATION_NAMES,
    policy_inputs={"default": SENSED},
    # Eq. (4) learns when to start the catch on where the ball is and where it is going.
    condition_inputs={"t1": ("ball_x", "ball_z", "ball_vx", "ball_apex")},
    skill=str(Path(__file__).with_name("ball_in_cup.yaml")),
    safety=safety,
    judge=judge,
    max_seconds=10.0,
    record="compskill_ball_in_cup.mentor:record_demos",
    demo="compskill_ball_in_cup.demo",
    report="compskill_ball_in_cup.report:write_report",
)
