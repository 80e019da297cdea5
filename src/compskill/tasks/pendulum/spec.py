"""The pendulum swing-up as a learner task (``"pendulum"``).

:data:`PENDULUM` tells the composite learner how to practise ``pendulum_swingup`` on
``compskill/PendulumSwingUp-v0``: the observation's names, which sensed variables each policy
reads, the safety limits (the actuator's force limit, the rail) and the ground-truth judge
(the pole held upright for :data:`~compskill.tasks.pendulum.mentor.HOLD_SECONDS`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from compskill.learning.tasks import HoldJudge, TaskSpec
from compskill.runtime.safety import SafetyLimits

__all__ = ["PENDULUM"]


def _pendulum_safety(env: Any) -> SafetyLimits:
    lim = float(env.force_limit)
    rail = float(env.rail_limit)
    return SafetyLimits([-lim], [lim], state_bounds={"cart_pos": (-0.95 * rail, 0.95 * rail)})


def _pendulum_judge() -> HoldJudge:
    from compskill.tasks.pendulum.mentor import HOLD_SECONDS

    return HoldJudge("upright", HOLD_SECONDS)


PENDULUM = TaskSpec(
    name="pendulum",
    env_id="compskill/PendulumSwingUp-v0",
    env_kwargs={"max_episode_seconds": 20.0},
    observation_names=("cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel", "effort"),
    # Swinging needs the pole's height (cos) and speed; balancing near upright reads the small
    # angle (sin) instead, cos being about 1 there and carrying only noise.
    policy_inputs={
        "default": ("cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel"),
        "swing": ("cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel"),
        "balance": ("cart_pos", "cart_vel", "pole_sin", "pole_vel"),
    },
    skill=str(Path(__file__).with_name("pendulum_swingup.yaml")),
    safety=_pendulum_safety,
    judge=_pendulum_judge,
    max_seconds=20.0,
    record="compskill.tasks.pendulum.mentor:record_demos",
    demo="compskill.tasks.pendulum.demo",
    report="compskill.tasks.pendulum.report:write_pendulum_media",
)
