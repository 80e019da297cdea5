"""The nunchaku release as a motion primitive: the mentor's plan, tracked on the robot's senses.

From the moment the release transition (t2) fires, the mentor follows a *plan* of 14 numbers
(:data:`compskill.tasks.nunchaku._plan.PLAN_NAMES`, recorded in each demonstration's
``extras["plan_params"]`` from its trigger step on): the delay after which the hand opens, the
delay after which it cups (the mentor cups on the flip angle, which the robot cannot sense, and
records the delay instead), and four fist-pose knots (x, z offsets and pitch) that a cubic
spline joins to the fist's pose and speed at the trigger. :class:`NunchakuPlanPrimitive` runs
such a plan on the robot: the fist reference through the analytic inverse kinematics, tracked
by the mentor's position loop on the *sensed* joint angles, within 0.95 times the robot's
joint speed limits (the mentor's margin); the hand opens at the release delay, cups at the
close delay (:data:`~compskill.tasks.nunchaku._plan.READY`) and grips :data:`GRIP_AFTER`
seconds later, since the robot cannot sense the catch (the mentor grips 0.25 s after it, and
its catches came 39-171 ms after the cupping).

Measured (``docs/nunchaku_lfd.md``): each demonstration's own plan from its own trigger state
catches 7 of 8 on the robot; the knots form of a contextual policy, even on the mentor's own
commands, caught 2 of 8 with 10 knots.

The plan follower is the mentor's own (:class:`compskill.tasks.nunchaku._plan.Plan`): the
robot executes the mentor's representation of the motion, from its own senses.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from compskill.runtime.primitives import Motion, MotionPrimitive
from compskill.tasks.nunchaku._model import BodyLimits
from compskill.tasks.nunchaku._plan import PLAN_NAMES, READY, Plan

__all__ = ["GRIP_AFTER", "NunchakuPlanPrimitive"]

#: Seconds from the cupping of the hand to the full grip.
GRIP_AFTER = 0.45
_DT = 1e-3


class NunchakuPlanPrimitive(MotionPrimitive):
    """The mentor's release plan from the sensed state at t2's start (module docstring).

    Parameters
    ----------
    speed_fraction : float, default 0.95
        Fraction of the robot's joint speed limits the tracking may command.
    """

    name = "nunchaku_plan"
    param_names = ("release_delay", "close_delay", *PLAN_NAMES[2:])
    extras_key = "plan_params"
    n_controls = 7

    def __init__(self, speed_fraction: float = 0.95) -> None:
        self.caps = BodyLimits().velocity_caps * float(speed_fraction)

    def start(self, theta: np.ndarray, x: np.ndarray, state_names: Sequence[str]) -> Motion:
        """The plan ``theta`` from the state ``x`` (which must hold ``q1..q6``, ``dq1..dq6``).

        Raises
        ------
        ValueError
            If the state names lack a joint angle or speed.
        """
        names = list(state_names)
        try:
            qi = [names.index(f"q{j}") for j in range(1, 7)]
            dqi = [names.index(f"dq{j}") for j in range(1, 7)]
        except ValueError:
            raise ValueError(
                f"state_names: the nunchaku plan needs q1..q6 and dq1..dq6, got {names}"
            ) from None
        theta = self.check_params(theta)
        qi = np.array(qi)  # an index array: a list is converted at every tick's x[qi]
        plan = Plan(theta, x[qi], x[dqi])
        release, close = float(plan.theta[0]), float(theta[1])
        caps = self.caps
        out = np.zeros(7)

        def motion(x: np.ndarray, tau: float) -> np.ndarray:
            out[:6] = plan.command_at(x[qi], round(tau / _DT), caps)
            if tau < release:
                out[6] = 1.0
            elif tau < close:
                out[6] = 0.0
            elif tau < close + GRIP_AFTER:
                out[6] = READY
            else:
                out[6] = 1.0
            return out

        return motion
