"""The nunchaku flip's learning recipe: the skill's forms, the learner's settings, the mentor's
grade of a practice trial and the demonstrations the policies learn from.

These are the choices that the studies measured (``docs/nunchaku_lfd.md`` for the forms,
``docs/nunchaku_practice.md`` for practice); ``compskill demo`` (the main job) and
``experiments/nunchaku_practice.py`` both build on them.

* :func:`composite_skill`: the mentor's net ``nunchaku_flip`` (Fig. 5) with t1 (the swing-up)
  one contextual motion from the state at its start, started once, and t2 (the release) the
  contextual motion primitive ``nunchaku_plan`` run for :data:`RELEASE_SECONDS`; with
  ``release="end"`` t2 fires as the swing-up ends until practice rebuilds its condition by
  Eq. (4).
* :func:`learner_config`: t1 learned from the demonstrations of one rhythm
  (``PolicyConfig.one_rhythm``), t2's plan explored by Thompson sampling over the demonstrated
  plans (``ExplorationConfig.policies``), the net deciding every millisecond.
* :class:`MentorGrade`: step 6's human evaluation, simulated: the mentor watches a trial and
  grades it from the ground truth, as it labels its demonstrations.
* :class:`MentorRelabel`: the mentor's other help in practice, simulated: on the robot's own
  feedback catches (t4 of the camera's net), the command its tracking law would have given on
  what the robot saw, the data aggregation of DAgger (``Learner.practise``'s ``relabel``).
* :func:`practice_demos`: the successful demonstrations of the styles the policies learn from,
  every failed one, and the failures among the mentor's mistimed attempts (for the critic).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from compskill.data import DemoSet
from compskill.evaluation import Evaluation
from compskill.learning.config import (
    AdaptationConfig,
    CreditConfig,
    CriticConfig,
    ExplorationConfig,
    LearnerConfig,
    PolicyConfig,
    PracticeConfig,
)
from compskill.petri import SkillDefinition, skill_from_dict
from compskill.petri.definition import load_skill
from compskill.runtime.executor import TrialResult
from compskill.tasks.nunchaku._kinematics import hand_state
from compskill.tasks.nunchaku._model import BodyLimits
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._plan import READY
from compskill.tasks.nunchaku._tracking import CatchTracker, stick_state_from_view, zone_depth
from compskill.tasks.nunchaku.spec import CATCH_INPUTS, NUNCHAKU, NUNCHAKU_VISION, align_demos

__all__ = [
    "RELEASE_SECONDS",
    "MentorGrade",
    "MentorRelabel",
    "composite_skill",
    "learner_config",
    "practice_demos",
]

#: Seconds t2's planned release runs: the plan's 0.8 s horizon, the cupping and the grip.
RELEASE_SECONDS = 1.5
#: The release moments: t2's condition learned by Eq. (4) from the mentor's trigger states
#: (``"eq4"``), or ``always`` (``"end"``: t2 fires as the swing-up ends; practice rebuilds it).
RELEASES = ("eq4", "end")


def composite_skill(release: str = "end", *, vision: bool = False) -> SkillDefinition:
    """The nunchaku skill with the forms the LfD study found to work (module docstring).

    Parameters
    ----------
    release : {"end", "eq4"}, default "end"
        When t2 fires before practice: as the swing-up ends (its condition ``always``), or by
        the condition the skill file gives (learned from the trigger states by Eq. (4)).
    vision : bool, default False
        The skill ``nunchaku_flip_vision`` of the task ``nunchaku_vision`` (the camera's
        estimate in the state, t2 throwing until the camera sees a 240 deg flip, t4 a reactive
        feedback catch) instead of ``nunchaku_flip``; the same changes to t1 and t2.

    Returns
    -------
    SkillDefinition
        A new definition (the built-in skill file is not changed).
    """
    if release not in RELEASES:
        raise ValueError(f"release: expected one of {RELEASES}, got {release!r}")
    if not isinstance(vision, bool):
        raise TypeError(f"vision: expected a bool, got {vision!r}")
    d = load_skill((NUNCHAKU_VISION if vision else NUNCHAKU).skill).to_dict()
    t1 = d["transitions"]["t1"]
    t1["form"] = "contextual"
    # started once: the skill file's self-loop on the wrist force fires at the first
    # millisecond of motion (docs/nunchaku_lfd.md)
    t1["condition"] = {"kind": "not", "of": {"kind": "place_elapsed", "seconds": 0.3}}
    t1.pop("termination", None)
    t2 = d["transitions"]["t2"]
    t2["duration"] = RELEASE_SECONDS
    if release == "end":
        t2["condition"] = {"kind": "always"}
    return skill_from_dict(d, source=f"{d['name']} (composite, release at {release})")


def learner_config(*, vision: bool = False, **overrides: Any) -> LearnerConfig:
    """The learner's settings for :func:`composite_skill`; ``overrides`` (nested or flat, as
    :meth:`LearnerConfig.from_dict` reads them) replace any of them.

    With ``vision`` (the skill ``composite_skill(vision=True)``), Eq. (4) learns t4's
    condition from the estimate at which the mentor began to track the stick (the other
    conditions as below), and the reactive policies keep a sample every 2 ms
    (``sample_period``): the feedback catch lasts 100-130 ms a demonstration.

    ``n_knots`` 300 for the swing (one motion of 1.5 s); ``one_rhythm`` and ``explore`` as the
    module docstring says; Eq. (4) at 3 standard deviations, at least those of every trial's
    firing states (``condition_spread="all_trials"``); failures blamed on the transitions the
    mentor labelled; conditions not learned from the demonstrations (t2 starts from
    ``always``); decisions every millisecond (a Bernoulli draw of lambda_2 that fails delays
    the release by one decision period, and the catch's margin is about 5 ms); 150 practice
    trials at most, 95 % over the last 30 to call the skill learned, the policies refitted
    after every batch on the demonstrations and the successful trials (``practice.refit``
    ``"batch"``, not the learner's default: by graded windows the camera's skill gave
    0.75 / 0.24 / 0.38 / 0.13 on demonstration seeds 2027-2030, against 0.60 / 0.29 / 0.71 /
    0.10, ``docs/nunchaku_feedback.md``); the styles credited per trial (``credit.search``
    off, not the learner's default); a trial the safety layer stopped, or whose net reached a
    failure place, graded a failure whatever the critic says (``critic.net_verdict``, the
    learner's default: with the critic alone a camera run kept a swing rhythm whose unsafe
    stops the critic took for successes, and caught in none of 100 evaluation trials).

    Raises
    ------
    ValueError
        If an override names no setting.
    """
    if not isinstance(vision, bool):
        raise TypeError(f"vision: expected a bool, got {vision!r}")
    recipe = LearnerConfig(
        policies=PolicyConfig(
            n_knots={"swing": 300, "default": 10},
            one_rhythm=("swing",),
            learn_conditions=("t4",) if vision else False,
            sample_period=0.002 if vision else 0.01,
            add_trial_data=True,  # as when the README's nunchaku figures were measured
        ),
        exploration=ExplorationConfig(policies=("release",)),
        # the per-trial credit of the styles, as when the README's nunchaku figures were
        # measured (the default, searched mixes: measured on the pendulum); the net's verdict
        # (the default) overrules the critic on trials the safety layer stopped
        credit=CreditConfig(search=False),
        critic=CriticConfig(net_verdict=True),
        adaptation=AdaptationConfig(
            condition_n_std=3.0, condition_spread="all_trials", blame="labelled"
        ),
        # refitted after every batch, as when the README's nunchaku figures were measured
        # (by graded windows with rollback, the default, the camera's skill gained on one
        # demonstration seed of four and lost on two: docs/nunchaku_feedback.md)
        practice=PracticeConfig(
            max_trials=150, window=30, target=0.95, decision_period=0.001, refit="batch"
        ),
    )
    return recipe.replace(overrides)


class MentorGrade:
    """Step 6, simulated: the mentor watches each practice trial and grades it from the
    ground truth, as it labels its demonstrations: success, and for the release (t2) the flip
    the stick reached over the full turn; the start of motion (t0) is not graded, and the
    critic's grades of the other transitions stand.

    Pass an instance as ``human`` to :meth:`Learner.practise` or :func:`learn_run`.
    ``critic_verdicts`` keeps the critic's success verdict of every trial graded, to compare
    the critic with the ground truth.
    """

    def __init__(self) -> None:
        self.critic_verdicts: list[bool] = []

    def __call__(self, index: int, trial: Any, ev: Evaluation) -> Evaluation:
        if not isinstance(ev, Evaluation):
            raise TypeError(f"ev: expected an Evaluation, got {type(ev).__name__}")
        self.critic_verdicts.append(bool(ev.success))
        scores = dict(ev.transition_scores)
        scores.pop("t0", None)
        if "t2" in scores:
            flip = float(trial.truth.get("max_flip_deg") or 0.0)
            scores["t2"] = 1.0 if trial.success else min(0.99, flip / 360.0)
        return Evaluation(
            success_prob=float(trial.success),
            success=bool(trial.success),
            score=1.0 if trial.success else min(ev.score, 0.5),
            transition_scores=scores,
        )


class MentorRelabel:
    """The mentor relabels the robot's feedback catches (``Learner.practise``'s ``relabel``).

    Watching a practice trial of the camera's net (``composite_skill(vision=True)``), the
    mentor shows the robot, on every step of its regrasp (t4), what it would have commanded
    there: its tracking law (:class:`~compskill.tasks.nunchaku._tracking.CatchTracker`, the law
    of its feedback demonstrations: the capture zone on the stick, velocity feed-forward, gain
    30/s, within 0.95 of the robot's joint speed limits) on what the robot's camera and filter
    gave at that step (:func:`~compskill.tasks.nunchaku._tracking.stick_state_from_view`, the
    fist from the robot's joint encoders), aiming, as it does, for a full turn from the stick's
    held angle (the estimate at t2's start); the hand cupped (``READY``), as in its own catches.
    Steps at which the camera has no estimate yet (``cam_ready`` 0) are left out.

    The demonstrations show the catch only in the states the mentor's own throws lead to; on
    the robot's flights a GP learned from them alone catches no more often than the open-loop
    plan, and learned from the robot's flights so labelled, as often as the law itself
    (``docs/nunchaku_feedback.md``: 55 and 74 of 100).

    Parameters
    ----------
    transitions : sequence of str
        The net's transition names, in its order (the trials' ``transition`` indexes them).
    state_names : sequence of str
        The net's state names (the trials' ``states`` columns); they must hold
        :data:`~compskill.tasks.nunchaku.spec.CATCH_INPUTS`, ``dq1..dq6`` and ``cam_ready``.
    """

    def __init__(self, transitions: Sequence[str], state_names: Sequence[str]) -> None:
        names, trs = list(state_names), list(transitions)
        for t in ("t2", "t4"):
            if t not in trs:
                raise ValueError(f"transitions: expected the camera net's {t}, got {trs}")
        self.t2, self.t4 = trs.index("t2"), trs.index("t4")
        needed = [*CATCH_INPUTS[:6], *(f"q{j}" for j in range(1, 7))]
        needed += [*(f"dq{j}" for j in range(1, 7)), "cam_ready"]
        missing = [n for n in needed if n not in names]
        if missing:
            raise ValueError(f"state_names: the mentor's relabelling needs {missing}")
        self._view = np.array([names.index(n) for n in CATCH_INPUTS[:6]])
        self._q = np.array([names.index(f"q{j}") for j in range(1, 7)])
        self._dq = np.array([names.index(f"dq{j}") for j in range(1, 7)])
        self._ready = names.index("cam_ready")
        self._angle = names.index("stick1_angle")
        # the law of the mentor's feedback demonstrations, on the robot's body
        self._tracker = CatchTracker(
            BodyLimits().velocity_caps * 0.95, zone_depth(NunchakuPhysics())
        )

    def __call__(self, index: int, trial: TrialResult) -> TrialResult | None:
        """The trial relabelled on its t4 steps, or None if t4 never ran with an estimate."""
        if not isinstance(trial, TrialResult):
            raise TypeError(f"trial: expected a TrialResult, got {type(trial).__name__}")
        x = trial.states
        steps = np.flatnonzero((trial.transition == self.t4) & (x[:, self._ready] > 0.5))
        held = np.flatnonzero(trial.transition == self.t2)
        if not len(steps) or not len(held):
            return None
        a0 = float(x[held[0], self._angle])
        target = a0 + math.copysign(2.0 * math.pi, float(x[steps[0], self._angle]) - a0)
        controls = trial.controls.copy()
        for n in steps:
            hand = hand_state(x[n, self._q].tolist(), x[n, self._dq].tolist())
            stick = stick_state_from_view(x[n, self._view], hand)
            controls[n, :6] = self._tracker.command(x[n, self._q], stick, target)
            controls[n, 6] = READY
        transition = np.full_like(trial.transition, -1)
        transition[steps] = self.t4
        return dataclasses.replace(trial, controls=controls, transition=transition)


def practice_demos(
    demos: DemoSet,
    styles: Sequence[str] = ("back_and_forth",),
    *,
    mistimed_ms: Sequence[int] = (),
    workers: int | None = None,
    transition_names: Sequence[str] | None = None,
) -> DemoSet:
    """The demonstrations the composite learner learns from.

    Parameters
    ----------
    demos : DemoSet
        The mentor's nunchaku demonstrations (``record_demos``).
    styles : sequence of str, default ("back_and_forth",)
        Styles whose successful demonstrations train the policies; the others are left out
        (the ``fast`` swing-ups cannot be executed by the robot: docs/nunchaku_lfd.md).
    mistimed_ms : sequence of int, default ()
        Release shifts of the mentor's mistimed attempts of the kept successes; their failures
        join the set (labelled failures for the critic).
    workers : int, optional
        Processes for the mistimed attempts.
    transition_names : sequence of str, optional
        Relabel the set to this order (default: :func:`composite_skill`'s).

    Returns
    -------
    DemoSet
        A new set; ``demos`` is not changed.
    """
    from compskill.tasks.nunchaku.mentor import mistimed_attempts

    if not isinstance(demos, DemoSet):
        raise TypeError(f"demos: expected a DemoSet, got {type(demos).__name__}")
    styles = tuple(styles)
    known = sorted({d.style for d in demos})
    if not styles or any(s not in known for s in styles):
        raise ValueError(f"styles: expected a non-empty subset of {known}, got {list(styles)}")
    names = (
        list(transition_names)
        if transition_names is not None
        else list(composite_skill().net.transitions)
    )
    aligned = align_demos(demos, names)
    keep = [d for d in aligned if not d.success or d.style in styles]
    keep += [a for a in mistimed_attempts(keep, mistimed_ms, workers=workers) if not a.success]
    return DemoSet(
        aligned.task, aligned.state_names, aligned.control_names, aligned.transition_names, keep
    )
