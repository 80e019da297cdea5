"""The nunchaku flipping challenge as a learner task (``"nunchaku"``).

:data:`NUNCHAKU` tells the composite learner how to practise the Fig. 5 skill
(``nunchaku_flip``) on ``compskill/NunchakuFlip-v0``: the observation's names, which sensed
variables each policy reads, the safety limits derived from the robot body and the ground-truth
judge (:class:`NunchakuJudge`) that reads the environment's ``info``.

Policy inputs
    J1 and J5 are held by the planar model (their commands are ignored), so ``q1, q5, dq1, dq5``
    carry nothing and are left out; the actuator torques ``tau1..tau6`` are left out because the
    velocity servos' effort echoes the last command (a regression that reads it learns to repeat
    it, see :class:`~compskill.learning.tasks.TaskSpec`). The swing and the release read the arm
    and the wrist's in-plane load (the swing phase is in the wrist force, measured-facts.md); the
    phases after the release add the touch sensors and the finger closure.
Safety
    The controls are clipped to the robot's action range (joint velocity caps, hand command in
    [0, 1]). A trial stops when a moving joint (J2, J3, J4, J6) comes within 0.05 rad of its
    +-3.05 rad range, or turns faster than 1.5 times its speed cap (the servos overshoot their
    cap by 15-20 % under load; beyond 1.5x the physics has gone wrong). The fist's workspace box
    of the mentor (:data:`compskill.tasks.nunchaku._kinematics.WORKSPACE`) is not a bound here: the
    fist's position is not a state variable (it is a function of the sensed joint angles, which
    :class:`~compskill.runtime.safety.SafetyLimits` cannot express).
Waiting
    While the net waits in a place with no action running, the robot holds its joints still and
    keeps the hand closed (``idle_control``): with the default zeros, a wait in P1 (the swing's
    termination fired and neither t1 nor t2 holds) opened the hand and dropped the stick within
    60 ms. A wait in P2 (the stick in flight) then closes the hand, which the post-release
    policies must override. While the net waits after the swing-up (``continue_motion``),
    the swing goes on instead, as the skill file's self-looping t1 keeps swinging until t2
    fires: with the joints held still, a release whose Bernoulli draw of lambda_2 failed at
    the swing's end never came (the held arm leaves the release's condition within a few
    milliseconds; 16 of 100 evaluation trials of the main job timed out so), while a swing
    that goes on brings the arm back into it.
Release trigger
    Eq. (4) learns the release's (t2's) condition on the angles and speeds of J2-J4 and the
    in-plane wrist load (``condition_inputs``), not on ``wrist_force`` alone, which the skill
    file's threshold reads: that force exceeds 20 N in the first millisecond of motion and is
    inside its learned band at rest (``docs/nunchaku_lfd.md``).
Release motion
    The contextual release policy predicts the mentor's plan parameters (release and close
    delays, fist-pose knots: :class:`~compskill.tasks.nunchaku.primitive.NunchakuPlanPrimitive`)
    and tracks them on the sensed joint angles, in place of controls at knots.
Transition order
    The mentor labels its demonstrations with the transition names ``t0..t8`` in numerical
    order, while the skill file lists its transitions in the order of Fig. 5 (``t0, t1, t2, t6,
    t3, t4, t7, t5, t8``); :func:`align_demos` relabels a demonstration set to the skill's order
    (the learner compares the two lists and indexes by position).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from compskill.learning.tasks import TaskSpec
from compskill.runtime.safety import SafetyLimits

if TYPE_CHECKING:
    from compskill.data import DemoSet
from compskill.tasks.nunchaku._names import CAMERA_OBSERVATION_NAMES, OBSERVATION_NAMES

__all__ = [
    "CATCH_INPUTS",
    "JOINT_MARGIN",
    "NUNCHAKU",
    "NUNCHAKU_VISION",
    "SPEED_FACTOR",
    "NunchakuJudge",
    "align_demos",
]

#: Distance (rad) from the joints' +-3.05 rad range at which a trial stops.
JOINT_MARGIN = 0.05
#: A trial stops when a joint turns faster than this factor times its speed cap.
SPEED_FACTOR = 1.5
#: Joints that move in the planar model (J1 and J5 are held).
_MOVING = (2, 3, 4, 6)
_JOINT_RANGE = 3.05

_ARM = (*(f"q{j}" for j in _MOVING), *(f"dq{j}" for j in _MOVING))
_WRIST_PLANE = ("wrist_fx", "wrist_fz", "wrist_ty", "wrist_force")
_TOUCH = ("touch_fingers", "touch_palm", "touch_back")
#: Variables of the release's learned condition (Eq. (4)): the wrist force alone is above the
#: skill file's threshold at rest and at every swing, while the moving joints' angles and speeds
#: with the in-plane wrist load mark the phase at which the mentor released.
_RELEASE_TRIGGER = (
    *(f"q{j}" for j in _MOVING[:3]),
    *(f"dq{j}" for j in _MOVING[:3]),
    *_WRIST_PLANE,
)


class NunchakuJudge:
    """Ground truth of a nunchaku trial from the environment's ``info`` (metrics only).

    Success is the environment's own verdict (``info["success"]``: flipped >= 300 deg, rolled
    over the back of the fist, caught and held). A trial that the net or the safety layer ended
    before the environment named a failure gets a name from how far it came:
    ``"not_released"`` (stick 1 never left the hand), ``"not_caught"`` (released, no catch yet)
    or ``"not_held"`` (caught, hold not complete).
    """

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Start a new trial."""
        self._success = False
        self._failure: str | None = None
        self._max_flip = 0.0
        self._back_peak = 0.0
        self._t_release: float | None = None
        self._t_catch: float | None = None
        self._t = 0.0

    def update(self, info: Mapping[str, Any], t: float) -> None:
        """Read one tick's ``info`` (the tick that ended at time ``t``)."""
        self._t = float(t)
        if info.get("success"):
            self._success = True
        if info.get("failure") and self._failure is None:
            self._failure = str(info["failure"])
        self._max_flip = max(self._max_flip, float(info.get("max_flip", 0.0) or 0.0))
        self._back_peak = max(self._back_peak, float(info.get("back_peak", 0.0) or 0.0))
        if info.get("t_release") is not None:
            self._t_release = float(info["t_release"])
        if info.get("t_catch") is not None:
            self._t_catch = float(info["t_catch"])

    def result(self) -> dict[str, Any]:
        """``success``, ``failure`` (named), ``max_flip_deg``, ``back_peak``, release/catch times.

        Returns
        -------
        dict
        """
        success = self._success and self._failure is None
        failure = None
        if not success:
            if self._failure is not None:
                failure = self._failure
            elif self._t_release is None:
                failure = "not_released"
            elif self._t_catch is None:
                failure = "not_caught"
            else:
                failure = "not_held"
        return {
            "success": success,
            "failure": failure,
            "max_flip_deg": float(np.rad2deg(self._max_flip)),
            "back_peak": self._back_peak,
            "t_release": self._t_release,
            "t_catch": self._t_catch,
            "duration_s": self._t,
        }


def _nunchaku_safety(env: Any) -> SafetyLimits:
    """Safety limits of the robot body ``env`` (a ``NunchakuFlipEnv``)."""
    caps = np.asarray(env.physics.limits.velocity_caps, dtype=float)
    bounds: dict[str, tuple[float, float]] = {}
    for j in _MOVING:
        lim = _JOINT_RANGE - JOINT_MARGIN
        bounds[f"q{j}"] = (-lim, lim)
        bounds[f"dq{j}"] = (-SPEED_FACTOR * caps[j - 1], SPEED_FACTOR * caps[j - 1])
    return SafetyLimits.from_box(env.action_space, state_bounds=bounds)


def _nunchaku_judge() -> NunchakuJudge:
    return NunchakuJudge()


#: The robot's environment for the learner: 5 s trials; ``info`` holds the outcome the judge
#: reads, not the ground-truth state of every tick (``NunchakuFlipEnv``'s ``info_detail``:
#: that state costs about an eighth of a step).
_ENV_KWARGS = {"max_time": 5.0, "info_detail": "outcome"}

#: The nunchaku task (``max_seconds`` equals the environment's default ``max_time``, 5 s).
NUNCHAKU = TaskSpec(
    name="nunchaku",
    env_id="compskill/NunchakuFlip-v0",
    env_kwargs=_ENV_KWARGS,
    observation_names=tuple(OBSERVATION_NAMES),
    policy_inputs={
        "default": (*_ARM, "hand_closure"),
        "start_motion": (*_ARM, "hand_closure"),
        "swing": (*_ARM, *_WRIST_PLANE),
        "release": (*_ARM, *_WRIST_PLANE),
        "back_palm_contact": (*_ARM, *_WRIST_PLANE, *_TOUCH),
        "regrasp": (*_ARM, "hand_closure", *_WRIST_PLANE, *_TOUCH),
        "stop_motion": (*_ARM, "hand_closure", "touch_fingers"),
    },
    skill=str(Path(__file__).with_name("nunchaku_flip.yaml")),
    safety=_nunchaku_safety,
    judge=_nunchaku_judge,
    max_seconds=5.0,
    record="compskill.tasks.nunchaku.mentor:record_demos",
    condition_inputs={"t2": _RELEASE_TRIGGER},
    primitives={"release": "compskill.tasks.nunchaku.primitive:NunchakuPlanPrimitive"},
    idle_control=(0.0,) * 6 + (1.0,),
    continue_motion=("swing",),
    demo="compskill.tasks.nunchaku.demo",
    report="compskill.tasks.nunchaku.report:write_nunchaku_media",
)


#: What the feedback catch (t4 of ``nunchaku_flip_vision``) reads: the camera's estimate of
#: stick 1 relative to the fist and the moving joints' angles and speeds, from which the fist's
#: own pose and motion follow (a previous study of the project: a reactive GP on these imitates
#: the mentor's tracking law).
CATCH_INPUTS: tuple[str, ...] = (
    *(f"stick1_{k}" for k in ("x", "z", "angle", "vx", "vz", "rate")),
    *_ARM,
)

#: The nunchaku seen by a camera (issue 16): ``compskill/NunchakuFlip-v1`` (the paper's senses
#: and the camera's estimate of the sticks), the skill ``nunchaku_flip_vision`` (t2 throws
#: until the camera sees a 240 deg flip, t4 catches by feedback on the estimate, t7 stops on a
#: lost stick), the mentor's demonstrations caught by feedback
#: (``record_demos(catch="feedback")``); Eq. (4) learns t4's condition on the estimated flip
#: angle and rate. Everything else is :data:`NUNCHAKU`'s.
NUNCHAKU_VISION = TaskSpec(
    name="nunchaku_vision",
    env_id="compskill/NunchakuFlip-v1",
    env_kwargs=_ENV_KWARGS,
    observation_names=(*OBSERVATION_NAMES, *CAMERA_OBSERVATION_NAMES),
    policy_inputs={**NUNCHAKU.policy_inputs, "regrasp": CATCH_INPUTS},
    skill=str(Path(__file__).with_name("nunchaku_flip_vision.yaml")),
    safety=_nunchaku_safety,
    judge=_nunchaku_judge,
    max_seconds=5.0,
    record="compskill.tasks.nunchaku.mentor:record_feedback_demos",
    condition_inputs={"t2": _RELEASE_TRIGGER, "t4": ("stick1_angle", "stick1_rate")},
    primitives=dict(NUNCHAKU.primitives),
    idle_control=NUNCHAKU.idle_control,
    continue_motion=NUNCHAKU.continue_motion,
)


def align_demos(demos: DemoSet, transition_names: Sequence[str]) -> DemoSet:
    """The same demonstrations labelled with ``transition_names``' order of transitions.

    Parameters
    ----------
    demos : DemoSet
        Demonstrations whose ``transition`` arrays index ``demos.transition_names``.
    transition_names : sequence of str
        The target order (for the learner: ``list(skill.net.transitions)``); the same names
        as the set's, in any order.

    Returns
    -------
    DemoSet
        A new set (states, controls and labels shared, transition indices remapped; ``-1``
        stays ``-1``).

    Raises
    ------
    ValueError
        If the two name lists are not permutations of each other.
    """
    return demos.relabel(transition_names)
