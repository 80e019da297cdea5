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

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from compskill._validation import check_choice, check_int, check_real
from compskill.data import DemoSet
from compskill.evaluation import Critic, Evaluation
from compskill.gp import GPPolicy
from compskill.learning.adaptation import (
    add_recovery,
    attribute,
    policy_transitions,
    switching_transitions,
    update_demo_weights,
)
from compskill.learning.evaluate import demo_weight_by_style, evaluate_skill
from compskill.learning.policy_data import (
    PolicyData,
    contextual_rows,
    primitive_rows,
    reactive_rows,
    segments,
)
from compskill.learning.skill import LearnedSkill, PolicyModel
from compskill.learning.tasks import (
    TaskSpec,
    as_task,
    condition_input_names,
    input_index,
    policy_input_names,
)
from compskill.learning.trials import run_trials, trial_seeds
from compskill.petri import (
    SkillDefinition,
    adapt_transition,
    prototype_variables,
    set_duration,
    update_condition,
)
from compskill.runtime.executor import TrialResult
from compskill.runtime.primitives import MotionPrimitive, get_primitive

__all__ = ["Learner", "LearnerConfig", "TrialRecord", "demo_weight_by_style", "evaluate_skill"]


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


@dataclass
class TrialRecord:
    """One practice trial as the learner saw it (one line of ``trials.jsonl``)."""

    trial: int
    seed: int
    truth_success: bool
    truth_failure: str | None
    graded_success: bool
    success_prob: float
    score: float
    transition_scores: dict[str, float]
    outcome: str | None
    stop_reason: str | None
    duration_s: float
    fired: list[str]
    adaptations: list[str]
    fire_probs: dict[str, float]
    conditions: dict[str, str]
    demo_weight_by_style: dict[str, float]
    graded_by: str = "critic"
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict."""
        return asdict(self)


def _best_arm(tries: np.ndarray) -> int | None:
    """The arm (row of ``[successes, failures]``) with the highest Beta(1 + successes,
    1 + failures) posterior mean among those tried; ties: the one tried most, then the first;
    None if none was tried."""
    n = tries.sum(axis=1)
    if not n.sum():
        return None
    mean = np.where(n > 0, (1.0 + tries[:, 0]) / (2.0 + n), -1.0)
    return int(np.lexsort((-n, -mean))[0])


HumanCallback = Callable[[int, TrialResult, Evaluation], "Evaluation | None"]


class Learner:
    """Composite learning of a skill from definition, demonstration and evaluation.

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
        If the demonstrations' names do not match the skill's.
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
        # practice-time exploration of the primitive policies in config.explore, by policy:
        # the demonstrations' parameters and their sources, and each demonstration's graded
        # [successes, failures] when tried
        self._exploration: dict[str, dict[str, np.ndarray]] = {}
        self._tries: dict[str, np.ndarray] = {
            p: np.zeros((len(demos), 2))
            for p in self.config.explore
            if p not in self.config.one_rhythm
        }
        # rhythm exploration of the one_rhythm policies in config.explore, by policy: the
        # rhythms (demonstration indices and median seconds), the one in use, each rhythm's
        # graded [successes, failures] and the rhythm each practice trial ran
        self._rhythms: dict[str, dict[str, Any]] = {}
        self._rhythm_tries: dict[str, np.ndarray] = {}
        self._rhythm_of_trial: dict[int, dict[str, int]] = {}
        # the exploring primitive policies' tries per rhythm key (see _tries_now)
        self._tries_by_rhythm: dict[str, dict[str, np.ndarray]] = {}
        # trial -> policy -> the demonstrations it tried, in order
        self._tried_by: dict[int, dict[str, list[int]]] = {}
        self._settled = False  # practice over: exploring policies keep their best try
        # every practice trial's firing states, by switching transition (condition_spread)
        self._fired_states: dict[str, list[list[float]]] = {}
        # demonstrations of the kept rhythm, by policy in config.one_rhythm
        self._rhythm_demos: dict[str, set[int]] = {}
        self.definition = skill.copy()
        self.demos = demos
        self.demo_weights = np.ones(len(demos))
        # successful trials (trial index, trial, graded score): Eq. (4)'s firing states, and
        # the policies' data when config.add_trial_data
        self._trial_data: list[tuple[int, TrialResult, float]] = []
        self._data_policies: dict[str, list[str]] = {}  # policy -> policies whose data it uses
        self._dead_ends: dict[str, list[int]] = {}
        self.records: list[TrialRecord] = []
        self.skill: LearnedSkill | None = None
        self.lfd_skill: LearnedSkill | None = None
        self._hyper: dict[str, dict[str, Any]] = {}
        self._baseline: float | None = None
        # practice trials the human graded (trial index, trial, the human's Evaluation), the
        # critic's extra training records when config.refit_critic; and how many of them the
        # current critic was fitted on
        self._graded: list[tuple[int, TrialResult, Evaluation]] = []
        self._critic_fitted_on = 0
        ss = np.random.SeedSequence(self.config.seed)
        self._seed_practice, self._seed_fit = ss.spawn(2)

    # ================================================================ step 3-4
    def _training_indices(self, policy: str, net) -> list[int]:
        """The transitions whose executions train ``policy``."""
        by_policy = policy_transitions(net)
        return sorted(
            {j for n in self._data_policies.get(policy, [policy]) for j in by_policy.get(n, [])}
        )

    def _records_for(self, policy: str, net) -> tuple[list, list[float], list[int], list[int]]:
        """Records, weights and source ids training ``policy`` and its transitions' indices."""
        indices = self._training_indices(policy, net)
        recs, weights, sources = [], [], []
        kept = self._rhythm_demos.get(policy)
        for i, demo in enumerate(self.demos):
            if kept is not None and i not in kept:
                continue
            if demo.success and self.demo_weights[i] * demo.score > 0:
                recs.append(demo)
                weights.append(float(self.demo_weights[i] * max(demo.score, 1e-3)))
                sources.append(i)
        rhythm = self._rhythms.get(policy)
        for k, (index, trial, w) in enumerate(
            self._trial_data if self.config.add_trial_data else []
        ):
            if (
                rhythm is not None
                and self._rhythm_of_trial.get(index, {}).get(policy) != (rhythm["current"])
            ):
                continue  # a success of another rhythm: not this rhythm's motion
            recs.append(trial)
            weights.append(w)
            sources.append(len(self.demos) + k)
        return recs, weights, sources, indices

    def _condition_vars(self, net, j: int) -> tuple[str, ...] | None:
        """Variables of transition ``j``'s learned condition (the task's, else the condition's)."""
        return condition_input_names(self.spec, net.transitions[j], net.state_names)

    def _inputs(self, policy: str) -> str:
        """The policy whose input variables ``policy`` uses (a recovery: its source's)."""
        return self._data_policies.get(policy, [policy])[0]

    def _input_index(self, policy: str, state_names: Sequence[str]) -> np.ndarray:
        """State columns ``policy`` reads."""
        return input_index(self.spec, self._inputs(policy), state_names)

    def _primitive(self, policy: str) -> MotionPrimitive | None:
        """The motion primitive ``policy`` predicts the parameters of (a recovery: its
        source's), or None."""
        name = self.spec.primitives.get(self._inputs(policy))
        return None if name is None else get_primitive(name)

    def _fit_policy(self, name: str, net, form: str, knot_times: np.ndarray | None) -> PolicyModel:
        recs, weights, sources, indices = self._records_for(name, net)
        idx = self._input_index(name, net.state_names)
        primitive = self._primitive(name) if form == "contextual" else None
        if primitive is not None:
            data = primitive_rows(
                recs,
                weights,
                indices,
                idx,
                primitive.extras_key,
                primitive.n_params,
                sources=sources,
            )
        elif form == "contextual":
            data = contextual_rows(recs, weights, indices, idx, knot_times, sources=sources)
            if len(data) == 1 and name in self._rhythms:
                data = PolicyData.concat([data, data])  # a rhythm of one demonstration
        else:
            data = reactive_rows(
                recs, weights, indices, idx, stride=self.config.stride, sources=sources
            )
        if len(data) < 2:
            raise ValueError(
                f"policy {name!r}: fewer than 2 training rows in the "
                f"demonstrations (transitions {indices})"
            )
        if primitive is not None and name in self.config.explore:
            demo_rows = data.source < len(self.demos)
            self._exploration[name] = {
                "exemplars": data.U[demo_rows].copy(),
                "sources": data.source[demo_rows].copy(),
                "noise": self.config.explore_noise * data.U[demo_rows].std(axis=0),
            }
            if self._settled:
                data = self._best_tried(name, data)
                if len(data) == 1:  # the demonstration alone: a GP needs two rows
                    data = PolicyData.concat([data, data])
        gp = self._make_gp(name, data, form)
        gp.fit(data.X, data.U, sample_weight=data.weight)
        self._hyper.setdefault(
            name,
            {
                "sigma": float(gp.sigma_),
                "length_scale": gp.length_scale_,
                "noise": float(gp.noise_),
            },
        )
        k = recs[0].controls.shape[1]
        return PolicyModel(
            name,
            form,
            policy_input_names(self.spec, self._inputs(name)),
            gp,
            k,
            None if knot_times is None or primitive is not None else np.asarray(knot_times),
            data.source[gp.subset_indices_],
            None if primitive is None else primitive.name,
        )

    def _make_gp(self, name: str, data: PolicyData, form: str) -> GPPolicy:
        seed = int(self._seed_fit.generate_state(1)[0]) + len(self._hyper)
        m = min(self.config.n_subset, len(data))
        base = dict(
            noise=self.config.gp_noise,
            random_state=seed,
            max_fit_points=self.config.max_fit_points,
            ard=self.config.ard,
        )
        if form == "contextual" or m == len(data):
            base.update(conditioning="none")
        else:
            # Selection on the noise-free kernel (the paper's RRQR): measured on the pendulum's
            # demonstrations (40 demonstrations, 3 seeds, 40 trials each), the LfD-only
            # success was 0.90/0.78/0.75 with it against 0.70/0.73/0.63 with noisy selection.
            base.update(n_subset=m, conditioning="rrqr", noisy_selection=False)
        if name in self._hyper:  # refits keep the first fit's hyperparameters
            base.update(optimize=False, **self._hyper[name])
        return GPPolicy(**base)

    def _n_knots(self, policy: str) -> int:
        k = self.config.n_knots
        if isinstance(k, dict):
            return int(k.get(policy, k.get("default", 10)))
        return int(k)

    def _knot_times(self, net, indices: Sequence[int], policy: str) -> np.ndarray:
        durations = []
        kept = self._rhythm_demos.get(policy)
        for i, demo in enumerate(self.demos):
            if not demo.success or (kept is not None and i not in kept):
                continue
            durations += [
                (s.stop - s.start) * float(np.median(np.diff(demo.times)))
                for s in segments(demo.transition, indices, 0)
            ]
        horizon = float(np.percentile(durations, 90)) if durations else 1.0
        return np.linspace(0.0, horizon, self._n_knots(policy))

    def _keep_one_rhythm(self, net) -> None:
        """``config.one_rhythm``: keep each named policy's demonstrations of the median
        rhythm and run its transitions for that rhythm's median duration."""
        by_policy = policy_transitions(net)
        for policy in self.config.one_rhythm:
            indices = by_policy.get(policy)
            if not indices or {net.transition_info(j).form for j in indices} != {"contextual"}:
                contextual = sorted(
                    p
                    for p, js in by_policy.items()
                    if all(net.transition_info(j).form == "contextual" for j in js)
                )
                raise ValueError(
                    f"one_rhythm: {policy!r} is not a contextual policy of the skill "
                    f"(contextual ones: {contextual})"
                )
            if self._primitive(policy) is not None:
                raise ValueError(
                    f"one_rhythm: {policy!r} predicts a motion primitive's parameters; "
                    "a rhythm is a property of controls at knots"
                )
            runs = []  # (duration s, demonstration index)
            for i, demo in enumerate(self.demos):
                if demo.success:
                    dt = float(np.median(np.diff(demo.times)))
                    runs += [
                        ((s.stop - s.start) * dt, i) for s in segments(demo.transition, indices, i)
                    ]
            if not runs:
                continue
            explore = policy in self.config.explore
            # an exploring policy's rhythms are split within each style of the mentor (one
            # rhythm: one way of moving), the others' over every demonstration
            by_style: dict[str, list[tuple[float, int]]] = {}
            for d, i in runs:
                by_style.setdefault(self.demos[i].style if explore else "", []).append((d, i))
            groups = []
            for style in sorted(by_style):
                part = sorted(by_style[style])
                groups.append([part[0]])
                for prev, cur in itertools.pairwise(part):
                    if cur[0] - prev[0] > self.config.rhythm_gap:
                        groups.append([])
                    groups[-1].append(cur)
            median = float(np.median([d for d, _ in runs]))
            # the rhythm whose durations span the median (else the nearest one)
            group = min(groups, key=lambda g: max(g[0][0] - median, median - g[-1][0], 0.0))
            self._rhythm_demos[policy] = {i for _, i in group}
            seconds = float(np.median([d for d, _ in group]))
            if explore:
                self._rhythms[policy] = {
                    "demos": [sorted({i for _, i in g}) for g in groups],
                    "seconds": [float(np.median([d for d, _ in g])) for g in groups],
                    "current": groups.index(group),
                }
                self._rhythm_tries[policy] = np.zeros((len(groups), 2))
            spans = ", ".join(f"{g[0][0]:.2f}-{g[-1][0]:.2f} s ({len(g)})" for g in groups)
            for j in indices:
                set_duration(
                    net,
                    net.transitions[j],
                    seconds,
                    reason=f"one rhythm of {policy!r}: the demonstrations' executions fall into "
                    f"{len(groups)} rhythms by duration ({spans}); kept the {len(group)} of the "
                    f"median duration, run for their median {seconds:.3f} s",
                )

    def _fit_policies(self, net) -> dict[str, PolicyModel]:
        policies: dict[str, PolicyModel] = {}
        for name, indices in policy_transitions(net).items():
            forms = {net.transition_info(j).form for j in indices}
            form = "contextual" if "contextual" in forms else "reactive"
            train = self._training_indices(name, net)
            if not any(segments(d.transition, train, 0) for d in self.demos.successes):
                continue
            old = self.skill.policies.get(name) if self.skill is not None else None
            knots = (
                old.knot_times
                if old is not None
                else (
                    self._knot_times(net, indices, name)
                    if form == "contextual" and self._primitive(name) is None
                    else None
                )
            )
            policies[name] = self._fit_policy(name, net, form, knots)
        return policies

    def learn_from_demonstrations(self) -> LearnedSkill:
        """Steps 3 and 4: policies, switching conditions and the critic from the demonstrations.

        Returns
        -------
        LearnedSkill
            The LfD-only skill (also kept as ``lfd_skill``); practice starts from a copy.
        """
        skill = self.definition.copy()
        net = skill.net
        if self.config.learn_conditions:
            for j in switching_transitions(net):
                if not net.condition(j).variables() and self._condition_vars(net, j) is None:
                    continue
                states, weights = [], []
                for i, demo in enumerate(self.demos.successes):
                    for seg in segments(demo.transition, [j], i):
                        states.append(demo.states[seg.start])
                        weights.append(demo.score)
                if len(states) >= 3:
                    update_condition(
                        net,
                        net.transitions[j],
                        np.array(states),
                        np.array(weights),
                        vars=self._condition_vars(net, j),
                        n_std=self.config.condition_n_std,
                        reason=f"learned from the firing states of {len(states)} successful "
                        "demonstrations (Eq. (4))",
                    )
        critic = self._fit_critic(skill, [])
        self._keep_one_rhythm(net)
        self.skill = None
        policies = self._fit_policies(net)
        self.skill = LearnedSkill(
            skill,
            self.spec.key,
            policies,
            critic,
            self.demo_weights.copy(),
            [d.style for d in self.demos],
            {"config": asdict(self.config)},
        )
        self.lfd_skill = LearnedSkill(
            skill.copy(),
            self.spec.key,
            dict(policies),
            critic,
            self.demo_weights.copy(),
            self.skill.demo_styles,
            {"config": asdict(self.config), "stage": "lfd_only"},
        )
        return self.skill

    def _fit_critic(self, skill: SkillDefinition, graded: Sequence[tuple]) -> Critic:
        """Step 4: the critic from the demonstrations' labels and, for ``refit_critic``, the
        human's grades of the practice trials in ``graded``."""
        critic = Critic(skill.state_names, skill.control_names, skill.net.transitions)
        if not graded:
            return critic.fit(self.demos.demos)
        demos = list(self.demos.demos)
        labelled = set(self.lfd_skill.critic.labelled_transitions_)
        return critic.fit(
            demos + [trial for _, trial, _ in graded],
            success=[d.success for d in demos] + [bool(ev.success) for _, _, ev in graded],
            score=[d.score for d in demos] + [float(ev.score) for _, _, ev in graded],
            transition_scores=[dict(d.transition_scores) for d in demos]
            + [
                {t: v for t, v in ev.transition_scores.items() if t in labelled}
                for _, _, ev in graded
            ],
        )

    # ================================================================ step 5-12
    def _firing_states(self, transition: str) -> tuple[np.ndarray, np.ndarray]:
        """Recorded states s_i^j at which ``transition`` fired, with weights w_j, for Eq. (4).

        From the successful trials (weights: their graded scores); while fewer than three such
        states exist, from the successful demonstrations (weights: score times demonstration
        weight), so that a condition can be rebuilt early in practice.
        """
        states, weights = [], []
        for _, trial, w in self._trial_data:
            s = trial.trace.states_at(transition)
            if len(s):
                states.append(s)
                weights += [w] * len(s)
        if sum(len(s) for s in states) < 3:
            j = (
                self.definition.net.transition_index(transition)
                if transition in self.definition.net.transitions
                else None
            )
            states, weights = [], []
            for i, demo in enumerate(self.demos):
                if not demo.success or j is None:
                    continue
                for seg in segments(demo.transition, [j], i):
                    states.append(demo.states[seg.start][None, :])
                    weights.append(demo.score * self.demo_weights[i])
        if not states:
            return np.zeros((0, len(self.definition.state_names))), np.zeros(0)
        return np.concatenate(states), np.array(weights, dtype=float)

    def _weakest(self, trial: TrialResult, ev: Evaluation) -> str | None:
        """The switching transition that ran in ``trial`` with the lowest graded score (among
        the mentor-labelled ones with ``config.blame="labelled"``)."""
        net = self.skill.net
        switching = {net.transitions[j] for j in switching_transitions(net)}
        ran = set(trial.trace.fired())
        if self.config.blame == "labelled":
            switching &= set(self.skill.critic.labelled_transitions_)
        scored = {t: s for t, s in ev.transition_scores.items() if t in switching and t in ran}
        return min(scored, key=scored.__getitem__) if scored else None

    def _adapt_on_failure(self, index: int, trial: TrialResult, ev: Evaluation) -> list[str]:
        net = self.skill.net
        done = []
        weakest = self._weakest(trial, ev)
        if weakest is not None:
            scored = ev.transition_scores
            states, weights = self._firing_states(weakest)
            can_rebuild = len(states) >= 3
            floor = self.config.floor if can_rebuild else 0.0
            extra = {}
            fired = np.array(self._fired_states.get(weakest, []))
            if self.config.condition_spread == "all_trials" and len(fired) >= 3:
                j = net.transition_index(weakest)
                names = prototype_variables(net, j, self._condition_vars(net, j))
                cols = [list(net.state_names).index(v) for v in names]
                spread = self.config.condition_n_std * fired[:, cols].std(axis=0)
                extra["min_tolerance"] = np.maximum(spread, 1e-3)
            out = adapt_transition(
                net,
                weakest,
                kappa=self.config.kappa,
                floor=floor,
                states=states,
                weights=weights,
                vars=self._condition_vars(net, net.transition_index(weakest)),
                n_std=self.config.condition_n_std,
                **extra,
                reason=f"trial {index} graded a failure (p={ev.success_prob:.2f}); {weakest} "
                f"scored lowest ({scored[weakest]:.2f})",
                trial=index,
            )
            lam = net.fire_prob(weakest)
            if out.condition_updated:
                done.append(f"{weakest}: condition rebuilt (Eq. 4), lambda reset to {lam:.2f}")
            else:
                done.append(f"{weakest}: lambda -> {lam:.3f} (Eq. 3)")
        added = add_recovery(
            self.skill.net, index, trial, self._dead_ends, self.config.recovery_after
        )
        if added is not None:
            name, policy, source = added
            self._data_policies[policy] = [source, policy]
            done.append(f"added {name} (policy {policy}, first trained on {source}'s data)")
        return done

    def trial_data_items(self) -> list[tuple[int, TrialResult, float]]:
        """The successful trials so far: (trial index, trial, graded score)."""
        return list(self._trial_data)

    def practise(
        self,
        *,
        human: HumanCallback | None = None,
        progress: Callable[[TrialRecord], Any] | None = None,
        after_batch: Callable[[Learner], Any] | None = None,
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
        if self.skill is None:
            self.learn_from_demonstrations()
        cfg = self.config
        seeds = trial_seeds(self._seed_practice, cfg.max_trials)
        while len(self.records) < cfg.max_trials:
            start = len(self.records)
            batch = seeds[start : start + cfg.batch_size]
            for policy in self._rhythms:
                # each batch practises one rhythm, drawn by Thompson sampling
                self._use_rhythm(
                    policy,
                    self._draw_rhythm(policy, start),
                    f"practice trials {start}-{start + len(batch) - 1} try this rhythm "
                    "(Thompson sampling)",
                )
            results = run_trials(
                self._practice_payload(),
                self.spec.key,
                batch,
                workers=cfg.workers,
                decision_period=cfg.decision_period,
            )
            for k, (seed, trial) in enumerate(zip(batch, results, strict=True)):
                self._learn_from_trial(start + k, seed, trial, human, progress)
            if cfg.refit_critic and len(self._graded) > self._critic_fitted_on:
                # the mentor graded some of this batch: its labels refit the critic (step 4)
                self.skill.critic = self._fit_critic(self.skill.skill, self._graded)
                self._critic_fitted_on = len(self._graded)
            # the demonstration weights (and the trial data) moved: refit, hyperparameters kept
            self.skill.policies = self._fit_policies(self.skill.net)
            self.skill.demo_weights = self.demo_weights.copy()
            if after_batch is not None:
                after_batch(self)
            if self.learned():
                break
        if (self._exploration or self._rhythms) and not self._settled:
            # practice is over: the exploring policies keep the best tried demonstration
            # (rhythm)
            self._settled = True
            for policy in self._rhythms:
                best = self.best_rhythm(policy)
                if best is not None:
                    self._use_rhythm(policy, best, "practice is over: the best tried rhythm")
            self.skill.policies = self._fit_policies(self.skill.net)
        return self.skill

    def _draw_rhythm(self, policy: str, start: int) -> int:
        """Thompson sampling: a Beta draw per rhythm (the prior of :meth:`_prior` plus its
        graded successes and failures), from a stream of the experiment seed and the batch's
        first trial (resume-exact)."""
        tries = self._rhythm_tries[policy]
        a0, b0 = self._prior(tries)
        gen = np.random.default_rng([self.config.seed, 0x5EED, start])
        return int(np.argmax(gen.beta(a0 + tries[:, 0], b0 + tries[:, 1])))

    def _prior(self, tries: np.ndarray) -> tuple[float, float]:
        """The Beta prior of every arm's Thompson draw (``config.explore_prior``)."""
        s = self.config.explore_prior
        if s <= 0:
            return 1.0, 1.0
        p = (1.0 + tries[:, 0].sum()) / (2.0 + tries.sum())
        return s * p, s * (1.0 - p)

    def _use_rhythm(self, policy: str, g: int, why: str) -> None:
        """Train ``policy`` on rhythm ``g``'s demonstrations (and the successful trials that
        ran it) and run its transitions for that rhythm's median duration."""
        rhythm = self._rhythms[policy]
        if g == rhythm["current"]:
            return
        rhythm["current"] = g
        self._rhythm_demos[policy] = set(rhythm["demos"][g])
        net = self.skill.net
        seconds = rhythm["seconds"][g]
        style = self.demos[rhythm["demos"][g][0]].style
        for j in policy_transitions(net).get(policy, []):
            set_duration(
                net,
                net.transitions[j],
                seconds,
                reason=f"{why}: rhythm {g} of {policy!r} ({len(rhythm['demos'][g])} "
                f"{style} demonstrations, median {seconds:.3f} s)",
            )
        # the knots span the new rhythm's executions: fit afresh (hyperparameters kept)
        self.skill.policies.pop(policy, None)
        self.skill.policies = self._fit_policies(net)

    def best_rhythm(self, policy: str) -> int | None:
        """The rhythm of ``policy`` whose practice trials succeeded best (highest posterior
        mean; ties: the one tried most, then the first), or None if none was tried."""
        tries = self._rhythm_tries.get(policy)
        return None if tries is None else _best_arm(tries)

    def _practice_payload(self) -> dict[str, Any]:
        """The skill's payload with the exploring policies' tries attached."""
        payload = self.skill.payload()
        policies = dict(payload["policies"])
        for name, ex in self._exploration.items():
            if name in policies:
                tries = self._tries_now(name)[ex["sources"]]
                a0, b0 = self._prior(tries)
                policies[name] = replace(
                    policies[name],
                    exploration={**ex, "alpha": a0 + tries[:, 0], "beta": b0 + tries[:, 1]},
                )
        return {**payload, "policies": policies}

    def _rhythm_key(self) -> str:
        """The rhythms in use, e.g. ``"swing=1"`` (empty when no policy explores rhythms)."""
        return ",".join(f"{p}={r['current']}" for p, r in sorted(self._rhythms.items()))

    def _tries_now(self, policy: str) -> np.ndarray:
        """``policy``'s tries under the rhythms in use: a plan that catches after one rhythm
        need not after another, so with rhythms explored the counts are kept per rhythm."""
        if not self._rhythms:
            return self._tries[policy]
        by_key = self._tries_by_rhythm.setdefault(policy, {})
        return by_key.setdefault(self._rhythm_key(), np.zeros_like(self._tries[policy]))

    def best_tried(self, policy: str) -> int | None:
        """The demonstration whose parameters succeeded best when ``policy`` tried them
        (highest Beta(1 + successes, 1 + failures) posterior mean among those tried; ties: the
        one tried most, then the first), or None if none was tried. With rhythms explored, under
        the rhythms in use (after practice: the kept ones)."""
        if policy not in self._tries:
            return None
        tries = self._tries_now(policy)
        return _best_arm(tries if tries.sum() else self._tries[policy])

    def _best_tried(self, name: str, data: PolicyData) -> PolicyData:
        """``data`` restricted to the best tried demonstration and the successful trials that
        tried it alone."""
        best = self.best_tried(name)
        if best is None:
            return data
        keep = data.source == best
        for k, (index, _, _) in enumerate(self._trial_data if self.config.add_trial_data else []):
            if set(self._tried_by.get(index, {}).get(name, ())) == {best}:
                keep |= data.source == len(self.demos) + k
        return PolicyData(data.X[keep], data.U[keep], data.weight[keep], data.source[keep])

    def _keep_firing_states(self, trial: TrialResult) -> None:
        """Every switching transition's firing states in ``trial`` (``condition_spread``)."""
        for j in switching_transitions(self.skill.net):
            t = self.skill.net.transitions[j]
            if t not in trial.trace.transitions:  # added to the net after this trial ran
                continue
            for x in trial.trace.states_at(t):
                self._fired_states.setdefault(t, []).append(np.asarray(x, float).tolist())

    def _count_tries(self, index: int, trial: TrialResult, success: bool) -> None:
        """Credit each exploring policy's tried demonstration with the trial's grade (its last
        try, when a recovery restarted it: the try whose motion the trial ended with)."""
        for name, ex in self._exploration.items():
            drawn = trial.extras.get(get_primitive(self.spec.primitives[name]).exemplar_key)
            if drawn is None or not np.isfinite(drawn[:, 0]).any():
                continue
            srcs = [int(ex["sources"][int(j)]) for j in drawn[np.isfinite(drawn[:, 0]), 0]]
            self._tries[name][srcs[-1], 0 if success else 1] += 1
            if self._rhythms:
                self._tries_now(name)[srcs[-1], 0 if success else 1] += 1
            self._tried_by.setdefault(index, {})[name] = srcs

    def _learn_from_trial(self, index, seed, trial, human, progress) -> None:
        """Grade one trial (steps 5-6), credit the demonstrations, adapt or keep its data."""
        t0 = time.perf_counter()
        ev = self.skill.critic.evaluate(trial)
        graded_by = "critic"
        limit = self.config.human_trials
        if human is not None and (limit is None or index < limit):
            override = human(index, trial, ev)
            if override is not None:
                ev, graded_by = override, "human"
                if self.config.refit_critic:
                    self._graded.append((index, trial, ev))
        share = attribute(
            self.skill, trial, len(self.demos), self._input_index, exploration=self._exploration
        )
        self._count_tries(index, trial, bool(ev.success))
        if not self._settled:
            for policy, rhythm in self._rhythms.items():
                self._rhythm_tries[policy][rhythm["current"], 0 if ev.success else 1] += 1
                self._rhythm_of_trial.setdefault(index, {})[policy] = rhythm["current"]
        if self.config.condition_spread == "all_trials":
            self._keep_firing_states(trial)
        grade = float(ev.success) + ev.score
        b = self._baseline if self._baseline is not None else grade
        self._baseline = b + 0.1 * (grade - b)
        used = np.array([d.success for d in self.demos])
        groups = np.array([d.style for d in self.demos]) if self.config.credit == "style" else None
        self.demo_weights = update_demo_weights(
            self.demo_weights,
            used,
            share,
            grade - b,
            self.config.demo_lr,
            (self.config.min_demo_weight, self.config.max_demo_weight),
            groups,
        )
        if ev.success:
            # kept for Eq. (4) in any case; joins the policies' data if add_trial_data
            self._trial_data.append((index, trial, max(ev.score, 1e-3)))
            actions = ["added to the policy data"] if self.config.add_trial_data else []
        else:
            actions = self._adapt_on_failure(index, trial, ev)
        net = self.skill.net
        rec = TrialRecord(
            trial=index,
            seed=seed,
            truth_success=trial.success,
            truth_failure=trial.truth.get("failure"),
            graded_success=bool(ev.success),
            success_prob=ev.success_prob,
            score=ev.score,
            transition_scores=dict(ev.transition_scores),
            outcome=trial.outcome,
            stop_reason=trial.stop_reason,
            duration_s=trial.duration,
            fired=trial.trace.fired(),
            adaptations=actions,
            fire_probs={t: float(net.fire_prob(t)) for t in net.transitions},
            conditions={t: net.condition(t).describe() for t in net.transitions},
            demo_weight_by_style=demo_weight_by_style(self.demo_weights, self.demos),
            graded_by=graded_by,
            extra={"learn_s": time.perf_counter() - t0},
        )
        self.records.append(rec)
        if progress is not None:
            progress(rec)

    def learned(self) -> bool:
        """Step 12: the graded success rate over the last ``window`` trials reached ``target``."""
        w = self.config.window
        if len(self.records) < w:
            return False
        return float(np.mean([r.graded_success for r in self.records[-w:]])) >= self.config.target
