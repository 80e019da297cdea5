"""The composite learner: the paper's twelve-step algorithm (Section II).

1-2. The mentor's definition (a :class:`~compskill.petri.SkillDefinition`) and labelled
     demonstrations (a :class:`~compskill.data.DemoSet`) are given.
3.   :meth:`Learner.learn_from_demonstrations` fits, per policy, a GP on RRQR-conditioned data
     from the successful demonstrations weighted by their scores (:mod:`compskill.gp`), and
     learns the switching conditions from the states at which the mentor fired them (Eq. (4)).
4.   It fits the critic on all labelled demonstrations (:class:`~compskill.evaluation.Critic`).
5-6. :meth:`Learner.practise` runs trials in batches; the critic grades each one (a trial the
     net ended in a failure place, or the safety layer stopped, is a failure:
     ``critic.net_verdict``), and an optional ``human`` callback may override the grade (step 6).
7-9. On a graded failure, the weakest switching transition (lowest per-transition score among
     those that moved the token between places) is adapted: Eq. (3), and Eq. (4) once its
     lambda falls below the floor. When failures keep ending through the same stop-motion
     transition out of a place that was entered from another one, a recovery transition back
     to that earlier place is added, with its own policy (first trained on the data of the
     earlier place's policy, then on its own successful executions).
10-11. The policies are refitted on the demonstrations as they are weighted (hyperparameters
     kept, subset reselected, so the conditioned subset stays small), after every window of
     trials with rollback (``practice.refit``); with ``policies.add_trial_data`` a graded
     success's data joins them with the critic's score as weight. The demonstrations'
     weights: by default each batch runs one mix of the mentor's styles' weights, drawn by
     Thompson sampling on the graded successes, and the best mix is kept
     (``credit.search``); otherwise every trial is attributed to the demonstrations that
     shaped it, by the share of each demonstration in the GP kernel weights along the
     trial's states, and their weights move multiplicatively against a running baseline.
12.  The skill is learned once the graded success rate over the last ``window`` trials reaches
     ``target``, or the trial budget runs out.

Adaptations are applied between batches in trial order, so results do not depend on the number
of workers.

:class:`Learner` is the facade over one module per job: :mod:`~compskill.learning.fitting`
(steps 3-4), :mod:`~compskill.learning.practice` (5-12), :mod:`~compskill.learning.exploration`
(Thompson sampling of rhythms and plans), :mod:`~compskill.learning.adaptation` (7-9, Eq. (3)/(4)
and recovery transitions) and :mod:`~compskill.learning.credit` (11); what they change is one
:class:`~compskill.learning.state.PracticeState`, their settings one
:class:`~compskill.learning.config.LearnerConfig`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from compskill.data import DemoSet
from compskill.learning.config import LearnerConfig
from compskill.learning.evaluate import demo_weight_by_style, evaluate_skill
from compskill.learning.exploration import Exploration
from compskill.learning.fitting import DemoFitter
from compskill.learning.practice import HumanCallback, Practice, RelabelCallback
from compskill.learning.skill import LearnedSkill, task_settings
from compskill.learning.state import PracticeState, TrialRecord
from compskill.learning.tasks import TaskSpec, as_task, condition_input_names
from compskill.petri import SkillDefinition
from compskill.runtime.executor import TrialResult
from compskill.runtime.primitives import get_primitive

__all__ = [
    "HumanCallback",
    "Learner",
    "LearnerConfig",
    "RelabelCallback",
    "TrialRecord",
    "demo_weight_by_style",
    "evaluate_skill",
]


class Learner:
    """Composite learning of a skill from definition, demonstration and evaluation.

    The facade over the learner's parts: :class:`~compskill.learning.fitting.DemoFitter`
    (steps 3-4), :class:`~compskill.learning.practice.Practice` (steps 5-12, with
    :mod:`~compskill.learning.exploration`, :mod:`~compskill.learning.adaptation` and
    :mod:`~compskill.learning.credit`); everything they change is one
    :class:`~compskill.learning.state.PracticeState`, ``state``.

    Parameters
    ----------
    skill : SkillDefinition
        The mentor's definition (copied; the learner adapts its copy).
    demos : DemoSet
        Labelled demonstrations; their state names must equal the skill's.
    task : TaskSpec or str
        The environment to practise on.
    config : LearnerConfig, optional

    Raises
    ------
    ValueError
        If the demonstrations' names do not match the skill's, none succeeded, or the config
        names policies or transitions the skill or task lacks.
    """

    def __init__(
        self,
        skill: SkillDefinition,
        demos: DemoSet,
        task: TaskSpec | str,
        config: LearnerConfig | None = None,
    ) -> None:
        self.spec = as_task(task)
        self.config = config or LearnerConfig()
        if not isinstance(self.config, LearnerConfig):
            raise TypeError(f"config: expected a LearnerConfig, got {type(config).__name__}")
        if list(demos.state_names) != list(skill.state_names):
            raise ValueError(
                f"demos.state_names: expected the skill's {list(skill.state_names)}, "
                f"got {list(demos.state_names)}"
            )
        if sorted(demos.transition_names) == sorted(skill.net.transitions):
            # the same transitions listed in another order: index them as the skill does
            demos = demos.relabel(skill.net.transitions)
        else:
            raise ValueError(
                f"demos.transition_names: expected the skill's "
                f"{list(skill.net.transitions)}, got {list(demos.transition_names)}"
            )
        if len(demos.successes) == 0:
            raise ValueError(
                "demos: at least one successful demonstration is needed to learn "
                "the policies (step 3)"
            )
        unknown = sorted(set(self.spec.condition_inputs) - set(skill.net.transitions))
        if unknown:
            raise ValueError(
                f"task {self.spec.name!r}: condition_inputs names transitions {unknown} that the "
                f"skill does not have ({list(skill.net.transitions)})"
            )
        for name in self.spec.condition_inputs:
            condition_input_names(self.spec, name, skill.state_names)
        for primitive in self.spec.primitives.values():
            get_primitive(primitive)  # registered (a clear error otherwise)
        one_rhythm = self.config.policies.one_rhythm
        bad = [
            p
            for p in self.config.exploration.policies
            if p not in self.spec.primitives and p not in one_rhythm
        ]
        if bad:
            raise ValueError(
                f"exploration.policies: {bad} are neither motion-primitive policies of task "
                f"{self.spec.name!r} (its primitives: {sorted(self.spec.primitives)}) nor "
                f"one_rhythm policies ({list(one_rhythm)})"
            )
        self.definition = skill.copy()
        self.demos = demos
        seed_practice, seed_fit = np.random.SeedSequence(self.config.seed).spawn(2)
        self.fitter = DemoFitter(self.spec, demos, self.config, seed_fit)
        self.practice = Practice(self.fitter, self.definition, seed_practice)
        self.state = PracticeState(
            demo_weights=np.ones(len(demos)),
            exploration=Exploration(plans=self.fitter.plan_arms(), mixes=self.fitter.mix_arms()),
        )

    # ------------------------------------------------------------ the state, by name
    @property
    def skill(self) -> LearnedSkill | None:
        """The skill being practised (None before :meth:`learn_from_demonstrations`)."""
        return self.state.skill

    @property
    def lfd_skill(self) -> LearnedSkill | None:
        """The LfD-only skill (None before :meth:`learn_from_demonstrations`)."""
        return self.state.lfd_skill

    @property
    def records(self) -> list[TrialRecord]:
        """The practice trials so far, in order."""
        return self.state.records

    @property
    def demo_weights(self) -> np.ndarray:
        """The demonstrations' weights, shape (n_demos,)."""
        return self.state.demo_weights

    @property
    def exploration(self) -> Exploration:
        """The exploring policies' rhythms and plans, with their bandits."""
        return self.state.exploration

    def trial_data_items(self) -> list[tuple[int, TrialResult, float]]:
        """The successful trials so far: (trial index, trial, graded score)."""
        return list(self.state.trial_data)

    # ------------------------------------------------------------ steps 3-4
    def learn_from_demonstrations(self) -> LearnedSkill:
        """Steps 3 and 4: policies, switching conditions and the critic from the demonstrations.

        Returns
        -------
        LearnedSkill
            The LfD-only skill (also kept as ``lfd_skill``); practice starts from a copy.
        """
        state = self.state
        skill = self.definition.copy()
        net = skill.net
        which = self.config.policies.learn_conditions
        if which:
            self.fitter.learn_conditions(net, None if which is True else which)
        critic = self.fitter.fit_critic(net, skill.control_names)
        self.fitter.keep_one_rhythm(state, net)
        state.skill = None
        policies = self.fitter.fit_policies(state, net)
        meta = {"config": self.config.to_dict()}
        styles = [d.style for d in self.demos]
        state.skill = LearnedSkill(
            skill, self.spec.key, policies, critic, state.demo_weights.copy(), styles, meta
        )
        state.lfd_skill = LearnedSkill(
            skill.copy(),
            self.spec.key,
            dict(policies),
            critic,
            state.demo_weights.copy(),
            styles,
            {**meta, "stage": "lfd_only"},
        )
        # the settings practice runs the trials with go with the skills, so that a saved skill
        # runs its trials again on its own (LearnedSkill.settings)
        state.skill.settings = state.lfd_skill.settings = task_settings(
            self.spec, self.config.practice.decision_period
        )
        return state.skill

    # ------------------------------------------------------------ steps 5-12
    def practise(
        self,
        *,
        human: HumanCallback | None = None,
        progress: Callable[[TrialRecord], object] | None = None,
        after_batch: Callable[[Learner], object] | None = None,
        relabel: RelabelCallback | None = None,
    ) -> LearnedSkill:
        """Steps 5-12: practise until the success window reaches the target or the budget ends.

        Parameters
        ----------
        human : callable, optional
            ``human(trial_index, trial, critic_evaluation)`` may return an ``Evaluation`` that
            replaces the critic's grade (step 6), or ``None`` to keep it.
        progress : callable, optional
            Called with each :class:`TrialRecord` in order.
        after_batch : callable, optional
            Called with the learner after each batch's adaptations (for checkpoints).
        relabel : callable, optional
            ``relabel(trial_index, trial)`` may return the trial relabelled by the mentor: its
            own controls on the steps it would have moved otherwise, ``transition`` -1 on the
            other steps (:func:`~compskill.learning.practice.check_relabelled`), or None.
            Those steps join the data of their transitions' policies (weight
            ``policies.relabel_weight``) from the next refit on. Called on the trials
            ``human`` grades (the first ``critic.human_trials``).

        Returns
        -------
        LearnedSkill
        """
        if self.state.skill is None:
            self.learn_from_demonstrations()
        self.practice.run(
            self.state,
            human=human,
            progress=progress,
            after_batch=None if after_batch is None else (lambda: after_batch(self)),
            relabel=relabel,
        )
        return self.state.skill

    def learned(self) -> bool:
        """Step 12: the graded success rate over the last ``window`` trials reached ``target``."""
        return self.practice.learned(self.state)

    def best_rhythm(self, policy: str) -> int | None:
        """The rhythm of ``policy`` whose practice trials succeeded best (highest posterior
        mean; ties: the one tried most, then the first), or None if none was tried."""
        return self.state.exploration.best_rhythm(policy)

    def best_tried(self, policy: str) -> int | None:
        """The demonstration whose parameters succeeded best when ``policy`` tried them
        (highest Beta(1 + successes, 1 + failures) posterior mean among those tried; ties: the
        one tried most, then the first), or None if none was tried. With rhythms explored, under
        the rhythms in use (after practice: the kept ones)."""
        return self.state.exploration.best_plan(policy)
