"""A contextual release policy whose target is the mentor's plan (study code, not the library).

At the start of t2 a GP maps the sensed state to the 14 plan parameters the mentor recorded
(``extras["plan_params"]`` at its trigger: release delay, close delay, four fist-pose knots),
and the motion is tracked as the mentor's plan follower does (cubic fist-pose spline through
the knots, analytic inverse kinematics, a position loop), here on the *sensed* joint angles.
The hand opens at the release delay, cups at the close delay and grips ``GRIP_AFTER`` seconds
later (the robot cannot sense the catch; the mentor grips 0.25 s after it, and its catches
came 39-171 ms after the cupping).

``docs/nunchaku_lfd.md`` measures this form through the net (``study_nunchaku_lfd.py``). It
reuses the mentor's plan representation (:class:`compskill.mentors._nunchaku_plan.Plan`), which
is why it lives beside the studies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from compskill.envs.nunchaku import OBSERVATION_NAMES
from compskill.gp import GPPolicy
from compskill.mentors._nunchaku_plan import READY, Plan

#: Seconds from the cupping of the hand to the full grip.
GRIP_AFTER = 0.45
_DT = 1e-3
_Q = [OBSERVATION_NAMES.index(f"q{j}") for j in range(1, 7)]
_DQ = [OBSERVATION_NAMES.index(f"dq{j}") for j in range(1, 7)]


class PlanPolicy:
    """The executor-facing policy: plan at ``start``, track it on every tick."""

    form = "contextual_plan"
    n_controls = 7

    def __init__(self, gp: Any, input_index: list[int], caps: np.ndarray) -> None:
        self.gp = gp
        self.input_index = list(input_index)
        self.caps = np.asarray(caps, dtype=float)
        self.theta: np.ndarray | None = None
        self._plan: Plan | None = None
        self._out = np.zeros(7)

    def start(self, x: np.ndarray, t: float) -> None:
        self.theta = self.gp.predict(x[self.input_index][None, :])[0]
        self._plan = Plan(self.theta, x[_Q], x[_DQ])

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        self._out[:6] = self._plan.command_at(x[_Q], round(tau / _DT), self.caps)
        release, close = float(self.theta[0]), float(self.theta[1])
        if tau < release:
            hand = 1.0
        elif tau < close:
            hand = 0.0
        elif tau < close + GRIP_AFTER:
            hand = READY
        else:
            hand = 1.0
        self._out[6] = hand
        return self._out


class FixedPlan:
    """One plan for every state (``predict`` as the GP's): a demonstration's, held fixed."""

    def __init__(self, theta: np.ndarray) -> None:
        self.theta = np.asarray(theta, dtype=float)

    def predict(self, X: np.ndarray) -> np.ndarray:
        return np.repeat(self.theta[None, :], len(X), axis=0)


@dataclass
class PlanPolicyModel:
    """Stands in for a :class:`compskill.learning.skill.PolicyModel` in ``LearnedSkill``."""

    name: str
    inputs: tuple[str, ...]
    gp: Any  # GPPolicy or FixedPlan
    caps: np.ndarray
    form: str = "contextual_plan"
    n_controls: int = 7
    knot_times: Any = None

    def runtime(self, state_names) -> PlanPolicy:
        names = list(state_names)
        return PlanPolicy(self.gp, [names.index(s) for s in self.inputs], self.caps)


def fit_plan_policy(demos: list, inputs: tuple[str, ...], caps: np.ndarray, seed: int):
    """The GP from the sensed state at each demonstration's trigger to its plan parameters."""
    cols = [OBSERVATION_NAMES.index(s) for s in inputs]
    X = np.array([d.states[int(d.metadata["trigger_step"]), cols] for d in demos])
    Y = np.array([d.extras["plan_params"][int(d.metadata["trigger_step"])] for d in demos])
    w = np.array([max(d.score, 1e-3) for d in demos])
    gp = GPPolicy(noise=0.1, conditioning="none", random_state=seed).fit(X, Y, sample_weight=w)
    return PlanPolicyModel("release", tuple(inputs), gp, np.asarray(caps, dtype=float))
