"""The composite learner: the paper's twelve-step algorithm (Section II).

1-2. The mentor's definition (a :class:`~compskill.petri.SkillDefinition`) and labelled
     demonstrations (a :class:`~compskill.data.DemoSet`) are given.
3.   :meth:`Learner.learn_from_demonstrations` fits, per policy, a GP on RRQR-conditioned data
     from the successful demonstrations weighted by their scores (:mod:`compskill.gp`), and
     learns the switching conditions from the states at which the mentor fired them (Eq. (4)).
4.   It fits the critic on all labelled demonstrations (:class:`~compskill.evaluation.Critic`).
5-6. :meth:`Learner.practise` runs trials in batches; the critic grades each one, and an
     optional ``human`` callback may override the grade (step 6).
7-9. On a graded failure, the weakest switching transition (lowest per-transition score among
     those that moved the token between places) is adapted: Eq. (3), and Eq. (4) once its
     lambda falls below the floor. When failures keep ending through the same stop-motion
     transition out of a place that was entered from another one, a recovery transition back
     to that earlier place is added, with its own policy (first trained on the data of the
     earlier place's policy, then on its own successful executions).
10-11. On a graded success, the trial's data joins the policies' data with the critic's score as
     weight, and the policies are refitted after the batch (hyperparameters kept, subset
     reselected, so the conditioned subset stays small).
     Every trial is attributed to the demonstrations that shaped it, by the share of each
     demonstration in the GP kernel weights along the trial's states; the demonstration
     weights then move multiplicatively: down after failures, up after successes.
12.  The skill is learned once the graded success rate over the last ``window`` trials reaches
     ``target``, or the trial budget runs out.

Adaptations are applied between batches in trial order, so results do not depend on the number
of workers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from compskill._validation import check_choice, check_int, check_real
from compskill.data import DemoSet
from compskill.learning.evaluate import demo_weight_by_style, evaluate_skill
from compskill.learning.exploration import Exploration
from compskill.learning.fitting import DemoFitter
from compskill.learning.practice import HumanCallback, Practice
from compskill.learning.skill import LearnedSkill
from compskill.learning.state import PracticeState, TrialRecord
from compskill.learning.tasks import TaskSpec, as_task, condition_input_names
from compskill.petri import SkillDefinition
from compskill.runtime.executor import TrialResult
from compskill.runtime.primitives import get_primitive

__all__ = [
    "HumanCallback",
    "Learner",
    "LearnerConfig",
    "TrialRecord",
    "demo_weight_by_style",
    "evaluate_skill",
]


@dataclass
class LearnerConfig:
    """Settings of the composite learner (defaults suit 1 kHz data).

    Parameters
    ----------
    n_subset : int
        Conditioned points per reactive policy (RRQR target size m).
    max_fit_points : int
        Hyperparameters are fitted on at most this many points.
    ard : bool
        One length scale per input (beyond the isotropic Eq. (5)).
    stride : int
        Keep every ``stride``-th recorded step as a candidate (before RRQR).
    n_knots : int or dict of str to int
        Knots of a contextual policy's motion; a dict gives them per policy name, its key
        ``"default"`` (else 10) serving the other policies (a 1.5 s swing-up needs hundreds
        of knots where a 0.15 s release needs ten).
    kappa, floor : float
        Eq. (3) decay factor and the lambda level below which Eq. (4) rebuilds a condition.
    condition_n_std : float
        Tolerance of learned prototype conditions, in weighted standard deviations.
    blame : {"scored", "labelled"}
        Which transitions a failure can be blamed on (step 7-8): every switching transition
        that ran and has a graded score, or only those the mentor's labels scored (the
        critic's ``labelled_transitions_``): a transition without labels, such as the start
        of motion, has a score model fitted to the overall score on a segment that is the
        same in successes and failures, and the lowest such score says nothing.
    condition_spread : {"successes", "all_trials"}
        Where an Eq. (4) rebuild in practice takes its tolerance from: the weighted spread of
        the successful trials' firing states alone, or at least ``condition_n_std`` times the
        spread of every practice trial's firing states of that transition. A box as narrow as
        a handful of alike successes may never hold again where the robot actually is (the
        nunchaku's release then never fires); the center is Eq. (4)'s either way.
    window, target : int, float
        Stop when the graded success rate over the last ``window`` trials reaches ``target``.
    max_trials, batch_size : int
        Trial budget; trials run in parallel batches of this size.
    demo_lr : float
        Learning rate of the demonstration weights.
    credit : {"style", "demo"}
        Credit trials to the mentor's styles (all demonstrations of a style share one weight)
        or to each demonstration.
    min_demo_weight, max_demo_weight : float
        Bounds of a demonstration's weight (the mean weight is kept at 1).
    recovery_after : int
        Failures through the same dead end before a recovery transition is added.
    learn_conditions : bool
        Learn the switching conditions from the demonstrations (step 3).
    add_trial_data : bool
        Successful trials join the policies' data (step 10-11).
    explore : tuple of str
        Motion-primitive policies (:attr:`TaskSpec.primitives`) that explore in practice by
        trying the demonstrations' parameters: each start in a practice trial executes, in
        place of the GP's prediction, one demonstration's recorded parameters, chosen by
        Thompson sampling on the graded successes of the trials that tried each one (a
        Beta(1 + successes, 1 + failures) draw per demonstration, the largest wins); the trial
        is credited to the demonstration of its last start. The LfD-only skill predicts with
        the GP of every demonstration; after practice the policy is the GP of the
        demonstration with the highest posterior success and the successful trials that tried
        it alone (a GP over many demonstrations of a ballistic
        release averages their plans, and an average of plans catches nothing).
        A ``one_rhythm`` policy named here explores rhythms instead: its demonstrations'
        executions are split into rhythms within each style of the mentor, and each batch of
        practice trials runs one rhythm (its demonstrations' motion, for its median
        duration), chosen by Thompson sampling on the graded successes of the trials that ran
        each; the trials are credited to that rhythm's demonstrations (so a style whose
        motions fail on the robot loses weight); after practice the policy keeps the best
        rhythm, with the successful trials that ran it. The LfD-only skill keeps the median
        rhythm. While rhythms are explored, the exploring primitives count their tries per
        rhythm in use and keep the best under the kept rhythm.
    explore_prior : float
        Strength of a pooled prior of the Thompson draws. 0: every demonstration (rhythm)
        starts from Beta(1, 1), so while successes are rare an untried one (mean 1/2) is
        drawn over one that caught once in five; s > 0: Beta(s p, s (1 - p)) before its own
        tries, with p the Laplace-smoothed success rate of all the policy's tries so far
        (for a primitive, under the rhythms in use).
    explore_noise : float
        Gaussian noise on the tried parameters, as a fraction of each parameter's standard
        deviation over the demonstrations.
    one_rhythm : tuple of str
        Contextual policies (controls at knots) learned from the demonstrations of one rhythm:
        their executions are grouped by duration (split where consecutive durations differ by
        more than ``rhythm_gap`` seconds), only the group holding the median duration trains
        the policy, and its transitions run for that group's median duration (logged as
        ``set_duration``). An average over rhythms is no rhythm: the nunchaku mentor's
        swing-ups take one of three pumping rhythms, and the mean command of one reaches the
        trigger from every start where the mean of all reaches it from none.
    rhythm_gap : float
        Seconds between consecutive execution durations that separate two rhythms.
    human_trials : int or None
        The practice trials that the ``human`` callback of :meth:`Learner.practise` sees: the
        first ``human_trials`` of them (None: every one); the critic alone grades the others.
    refit_critic : bool
        After each batch in which the human graded trials, refit the critic (step 4 again) on
        the demonstrations and every practice trial the human graded, with the human's grades
        as labels (success, score, and the scores of the transitions the demonstrations'
        labels score). The mentor's labels of the robot's own trials teach the critic what
        the robot's successes and failures look like, which the mentor's own motions need not
        show (a critic fitted on the nunchaku mentor's attempts alone took the robot's missed
        catches for catches).
    decision_period : float
        Seconds between decision epochs while waiting in a place.
    workers : int or None
        Worker processes (None: all cores).
    seed : int
        Experiment seed (split with ``SeedSequence.spawn``).
    """

    n_subset: int = 200
    max_fit_points: int = 400
    ard: bool = False
    stride: int = 10
    n_knots: int | dict[str, int] = 10
    gp_noise: float = 0.1
    kappa: float = 0.7
    floor: float = 0.3
    condition_n_std: float = 2.0
    condition_spread: str = "successes"
    blame: str = "scored"
    window: int = 20
    target: float = 0.9
    max_trials: int = 150
    batch_size: int = 4
    demo_lr: float = 0.3
    credit: str = "style"
    min_demo_weight: float = 0.02
    max_demo_weight: float = 5.0
    recovery_after: int = 2
    learn_conditions: bool = True
    add_trial_data: bool = True
    explore: tuple[str, ...] = ()
    explore_prior: float = 0.0
    explore_noise: float = 0.0
    one_rhythm: tuple[str, ...] = ()
    rhythm_gap: float = 0.15
    human_trials: int | None = None
    refit_critic: bool = False
    decision_period: float = 0.01
    workers: int | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        check_int(self.n_subset, "n_subset", low=1)
        check_int(self.max_fit_points, "max_fit_points", low=2)
        check_int(self.stride, "stride", low=1)
        if isinstance(self.n_knots, dict):
            for name, k in self.n_knots.items():
                if not isinstance(name, str):
                    raise TypeError(f"n_knots: expected policy names as keys, got {name!r}")
                check_int(k, f"n_knots[{name!r}]", low=2)
        else:
            check_int(self.n_knots, "n_knots", low=2)
        check_real(self.gp_noise, "gp_noise", low=0.0, low_open=True)
        check_real(self.kappa, "kappa", low=0.0, high=1.0, low_open=True, high_open=True)
        check_real(self.floor, "floor", low=0.0, high=1.0)
        check_real(self.condition_n_std, "condition_n_std", low=0.0, low_open=True)
        check_choice(self.condition_spread, "condition_spread", ("successes", "all_trials"))
        check_choice(self.blame, "blame", ("scored", "labelled"))
        check_int(self.window, "window", low=1)
        check_real(self.target, "target", low=0.0, high=1.0)
        check_int(self.max_trials, "max_trials", low=0)
        check_int(self.batch_size, "batch_size", low=1)
        check_real(self.demo_lr, "demo_lr", low=0.0)
        check_choice(self.credit, "credit", ("style", "demo"))
        check_real(self.min_demo_weight, "min_demo_weight", low=0.0, low_open=True)
        check_real(self.max_demo_weight, "max_demo_weight", low=self.min_demo_weight)
        check_int(self.recovery_after, "recovery_after", low=1)
        if isinstance(self.explore, str) or not all(isinstance(p, str) for p in self.explore):
            raise TypeError(f"explore: expected a tuple of policy names, got {self.explore!r}")
        self.explore = tuple(self.explore)
        check_real(self.explore_noise, "explore_noise", low=0.0)
        check_real(self.explore_prior, "explore_prior", low=0.0)
        if isinstance(self.one_rhythm, str) or not all(isinstance(p, str) for p in self.one_rhythm):
            raise TypeError(
                f"one_rhythm: expected a tuple of policy names, got {self.one_rhythm!r}"
            )
        self.one_rhythm = tuple(self.one_rhythm)
        check_real(self.rhythm_gap, "rhythm_gap", low=0.0, low_open=True)
        if self.human_trials is not None:
            check_int(self.human_trials, "human_trials", low=0)
        if not isinstance(self.refit_critic, bool):
            raise TypeError(f"refit_critic: expected a bool, got {self.refit_critic!r}")
        check_real(self.decision_period, "decision_period", low=0.0, low_open=True)
        if self.workers is not None:
            check_int(self.workers, "workers", low=1)
        check_int(self.seed, "seed", low=0)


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
        bad = [
            p
            for p in self.config.explore
            if p not in self.spec.primitives and p not in self.config.one_rhythm
        ]
        if bad:
            raise ValueError(
                f"explore: {bad} are neither motion-primitive policies of task "
                f"{self.spec.name!r} (its primitives: {sorted(self.spec.primitives)}) nor "
                f"one_rhythm policies ({list(self.config.one_rhythm)})"
            )
        self.definition = skill.copy()
        self.demos = demos
        seed_practice, seed_fit = np.random.SeedSequence(self.config.seed).spawn(2)
        self.fitter = DemoFitter(self.spec, demos, self.config, seed_fit)
        self.practice = Practice(self.fitter, self.definition, seed_practice)
        self.state = PracticeState(
            demo_weights=np.ones(len(demos)),
            exploration=Exploration(plans=self.fitter.plan_arms()),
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
        if self.config.learn_conditions:
            self.fitter.learn_conditions(net)
        critic = self.fitter.fit_critic(net, skill.control_names)
        self.fitter.keep_one_rhythm(state, net)
        state.skill = None
        policies = self.fitter.fit_policies(state, net)
        meta = {"config": asdict(self.config)}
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
        return state.skill

    # ------------------------------------------------------------ steps 5-12
    def practise(
        self,
        *,
        human: HumanCallback | None = None,
        progress: Callable[[TrialRecord], object] | None = None,
        after_batch: Callable[[Learner], object] | None = None,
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
