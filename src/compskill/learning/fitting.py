"""Learning from demonstration (steps 3-4): policies, switching conditions and the critic.

* Each policy is a GP (Eq. (5)-(8)) on the successful demonstrations' data, weighted by their
  scores times the demonstration weights, RRQR-conditioned (Eq. (9)-(10)) to at most
  ``n_subset`` points; refits keep the first fit's hyperparameters. The successful practice
  trials join the data when trial data is added (step 10-11).
* A switching transition's condition is learned, Eq. (4), from the states at which the mentor
  fired it in the successful demonstrations.
* The critic is fitted on every labelled demonstration (and, when refitted, on the trials the
  human graded).
* A one-rhythm policy learns from the demonstrations of one rhythm (:func:`split_rhythms`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from compskill.data import DemoSet
from compskill.evaluation import Critic, Evaluation
from compskill.gp import GPPolicy
from compskill.learning.adaptation import policy_transitions, switching_transitions
from compskill.learning.config import LearnerConfig
from compskill.learning.exploration import (
    MixArms,
    PlanArms,
    RhythmArms,
    ThompsonBandit,
    split_rhythms,
)
from compskill.learning.policy_data import (
    PolicyData,
    contextual_rows,
    primitive_rows,
    reactive_rows,
    segments,
)
from compskill.learning.skill import PolicyModel
from compskill.learning.state import PracticeState
from compskill.learning.tasks import (
    TaskSpec,
    condition_input_names,
    input_index,
    policy_input_names,
)
from compskill.petri import set_duration, update_condition
from compskill.runtime.executor import TrialResult
from compskill.runtime.primitives import MotionPrimitive, get_primitive

__all__ = ["DemoFitter"]


class DemoFitter:
    """Fits a skill's policies, conditions and critic from demonstrations (steps 3-4).

    The fitter holds the fixed inputs; what fitting records (hyperparameters, kept rhythms,
    the exploring policies' exemplars) goes into the :class:`PracticeState` passed to it.

    Parameters
    ----------
    spec : TaskSpec
        The task (its policy and condition inputs, its motion primitives).
    demos : DemoSet
        The labelled demonstrations.
    config : LearnerConfig
        The learner's settings.
    seed : numpy.random.SeedSequence
        Seeds the GPs' hyperparameter fits.

    Attributes
    ----------
    period : float
        The demonstrations' sample period in seconds (the median step), which turns
        :attr:`PolicyConfig.sample_period` into a stride in steps.

    Raises
    ------
    ValueError
        If the demonstrations' times do not increase.
    """

    def __init__(
        self, spec: TaskSpec, demos: DemoSet, config: LearnerConfig, seed: np.random.SeedSequence
    ) -> None:
        if not isinstance(seed, np.random.SeedSequence):
            raise TypeError(f"seed: expected a numpy.random.SeedSequence, got {seed!r}")
        if not isinstance(config, LearnerConfig):
            raise TypeError(f"config: expected a LearnerConfig, got {type(config).__name__}")
        self.spec = spec
        self.demos = demos
        self.config = config
        self.seed = seed
        steps = [float(np.median(np.diff(d.times))) for d in demos if len(d.times) > 1]
        self.period = float(np.median(steps)) if steps else 0.0
        if not self.period > 0:
            raise ValueError(
                f"demos: expected increasing times to read the sample period from, got a "
                f"median step of {self.period}"
            )

    # ------------------------------------------------------------ inputs
    def inputs(self, state: PracticeState, policy: str) -> str:
        """The policy whose input variables ``policy`` uses (a recovery: its source's)."""
        return state.data_policies.get(policy, [policy])[0]

    def input_index(
        self, state: PracticeState, policy: str, state_names: Sequence[str]
    ) -> np.ndarray:
        """State columns ``policy`` reads."""
        return input_index(self.spec, self.inputs(state, policy), state_names)

    def condition_vars(self, net: Any, j: int) -> tuple[str, ...] | None:
        """Variables of transition ``j``'s learned condition (the task's, else the condition's)."""
        return condition_input_names(self.spec, net.transitions[j], net.state_names)

    def primitive(self, state: PracticeState, policy: str) -> MotionPrimitive | None:
        """The motion primitive ``policy`` predicts the parameters of, or None."""
        name = self.spec.primitives.get(self.inputs(state, policy))
        return None if name is None else get_primitive(name)

    # ------------------------------------------------------------ data
    def training_indices(self, state: PracticeState, policy: str, net: Any) -> list[int]:
        """The transitions whose executions train ``policy``."""
        by_policy = policy_transitions(net)
        return sorted(
            {j for n in state.data_policies.get(policy, [policy]) for j in by_policy.get(n, [])}
        )

    def records_for(
        self, state: PracticeState, policy: str, net: Any
    ) -> tuple[list, list[float], list[int], list[int]]:
        """Records, weights and source ids training ``policy``, and its transitions' indices.

        Source ids below ``len(demos)`` are demonstrations; ``len(demos) + k`` is the k-th
        successful trial (when trial data is added), then come the trials the mentor
        relabelled (:attr:`PracticeState.relabelled`), whose steps train the policies of the
        transitions it relabelled.
        """
        indices = self.training_indices(state, policy, net)
        recs, weights, sources = [], [], []
        kept = state.rhythm_demos.get(policy)
        for i, demo in enumerate(self.demos):
            if kept is not None and i not in kept:
                continue
            if demo.success and state.demo_weights[i] * demo.score > 0:
                recs.append(demo)
                weights.append(float(state.demo_weights[i] * max(demo.score, 1e-3)))
                sources.append(i)
        rhythm = state.exploration.rhythms.get(policy)
        # a policy that searches learns from trials through its correction, not its data
        trial_data = [] if policy in state.exploration.residuals else self._trial_data(state)
        relabelled = [] if policy in state.exploration.residuals else state.relabelled
        for k, (index, trial, w) in enumerate([*trial_data, *relabelled]):
            if rhythm is not None and rhythm.of_trial.get(index) != rhythm.current:
                continue  # a trial of another rhythm: not this rhythm's motion
            recs.append(trial)
            weights.append(w)
            sources.append(len(self.demos) + k)
        return recs, weights, sources, indices

    def _trial_data(self, state: PracticeState) -> list[tuple[int, TrialResult, float]]:
        return state.trial_data if self.config.policies.add_trial_data else []

    def _best_plan_rows(self, state: PracticeState, name: str, data: PolicyData) -> PolicyData:
        """``data`` restricted to the best tried demonstration and the successful trials that
        tried it alone."""
        best = state.exploration.best_plan(name)
        if best is None:
            return data
        keep = data.source == best
        tried_by = state.exploration.plans[name].tried_by
        for k, (index, _, _) in enumerate(self._trial_data(state)):
            if set(tried_by.get(index, ())) == {best}:
                keep |= data.source == len(self.demos) + k
        return PolicyData(data.X[keep], data.U[keep], data.weight[keep], data.source[keep])

    # ------------------------------------------------------------ policies
    def fit_policy(
        self, state: PracticeState, name: str, net: Any, form: str, knot_times: Any
    ) -> PolicyModel:
        """Fit policy ``name`` of ``form`` (``"reactive"`` or ``"contextual"``).

        Raises
        ------
        ValueError
            If fewer than two training rows exist.
        """
        recs, weights, sources, indices = self.records_for(state, name, net)
        idx = self.input_index(state, name, net.state_names)
        primitive = self.primitive(state, name) if form == "contextual" else None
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
            if len(data) == 1 and name in state.exploration.rhythms:
                data = PolicyData.concat([data, data])  # a rhythm of one demonstration
        else:
            data = reactive_rows(
                recs,
                weights,
                indices,
                idx,
                stride=self.config.policies.stride(self.period),
                sources=sources,
            )
        if len(data) < 2:
            raise ValueError(
                f"policy {name!r}: fewer than 2 training rows in the "
                f"demonstrations (transitions {indices})"
            )
        plans = state.exploration.plans
        if primitive is not None and name in plans:
            demo_rows = data.source < len(self.demos)
            arms = plans[name]
            arms.exemplars = data.U[demo_rows].copy()
            arms.sources = data.source[demo_rows].copy()
            arms.noise = self.config.exploration.noise * data.U[demo_rows].std(axis=0)
            if state.exploration.settled:
                data = self._best_plan_rows(state, name, data)
                if len(data) == 1:  # the demonstration alone: a GP needs two rows
                    data = PolicyData.concat([data, data])
        gp = self._make_gp(state, name, data, form)
        gp.fit(data.X, data.U, sample_weight=data.weight)
        state.hyper.setdefault(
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
            policy_input_names(self.spec, self.inputs(state, name)),
            gp,
            k,
            None if knot_times is None or primitive is not None else np.asarray(knot_times),
            data.source[gp.subset_indices_],
            # the task's reference (module:attr), which any process can import
            None if primitive is None else self.spec.primitives[self.inputs(state, name)],
        )

    def _make_gp(self, state: PracticeState, name: str, data: PolicyData, form: str) -> GPPolicy:
        cfg = self.config.policies
        seed = int(self.seed.generate_state(1)[0]) + len(state.hyper)
        m = min(cfg.n_subset, len(data))
        base = dict(
            noise=cfg.gp_noise,
            random_state=seed,
            max_fit_points=cfg.max_fit_points,
            ard=cfg.ard,
        )
        if form == "contextual" or m == len(data):
            base.update(conditioning="none")
        else:
            # the paper's RRQR, on the noise-free kernel (docs/learning.md, step 3)
            base.update(n_subset=m, conditioning="rrqr", noisy_selection=False)
        if name in state.hyper:  # refits keep the first fit's hyperparameters
            base.update(optimize=False, **state.hyper[name])
        return GPPolicy(**base)

    def n_knots(self, policy: str) -> int:
        """Knots of contextual policy ``policy``'s motion."""
        k = self.config.policies.n_knots
        if isinstance(k, dict):
            return int(k.get(policy, k.get("default", 10)))
        return int(k)

    def knot_times(
        self, state: PracticeState, net: Any, indices: Sequence[int], policy: str
    ) -> np.ndarray:
        """Knot times, shape (n_knots,): up to the 90th percentile of the executions' durations."""
        durations = []
        kept = state.rhythm_demos.get(policy)
        for i, demo in enumerate(self.demos):
            if not demo.success or (kept is not None and i not in kept):
                continue
            durations += [
                (s.stop - s.start) * float(np.median(np.diff(demo.times)))
                for s in segments(demo.transition, indices, 0)
            ]
        horizon = float(np.percentile(durations, 90)) if durations else 1.0
        return np.linspace(0.0, horizon, self.n_knots(policy))

    def fit_policies(self, state: PracticeState, net: Any) -> dict[str, PolicyModel]:
        """Fit every policy with training data; a refit keeps each policy's knots."""
        policies: dict[str, PolicyModel] = {}
        for name, indices in policy_transitions(net).items():
            forms = {net.transition_info(j).form for j in indices}
            form = "contextual" if "contextual" in forms else "reactive"
            train = self.training_indices(state, name, net)
            if not any(segments(d.transition, train, 0) for d in self.demos.successes):
                continue
            old = state.skill.policies.get(name) if state.skill is not None else None
            knots = (
                old.knot_times
                if old is not None
                else (
                    self.knot_times(state, net, indices, name)
                    if form == "contextual" and self.primitive(state, name) is None
                    else None
                )
            )
            policies[name] = self.fit_policy(state, name, net, form, knots)
            search = state.exploration.residuals.get(name)
            if search is not None:  # the correction practice learned (policy_search)
                policies[name].residual = search.residual()
        return policies

    def keep_one_rhythm(self, state: PracticeState, net: Any) -> None:
        """Keep each one-rhythm policy's demonstrations of the median rhythm and run its
        transitions for that rhythm's median duration; an exploring one gets its rhythms'
        bandit (``state.exploration.rhythms``).

        Raises
        ------
        ValueError
            If a one-rhythm policy is not contextual or predicts a primitive's parameters.
        """
        by_policy = policy_transitions(net)
        for policy in self.config.policies.one_rhythm:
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
            if self.primitive(state, policy) is not None:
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
            explore = policy in self.config.exploration.policies
            # an exploring policy's rhythms are split within each style of the mentor (one
            # rhythm: one way of moving), the others' over every demonstration
            styles = [self.demos[i].style if explore else "" for _, i in runs]
            groups = split_rhythms(runs, styles, self.config.policies.rhythm_gap)
            median = float(np.median([d for d, _ in runs]))
            # the rhythm whose durations span the median (else the nearest one)
            group = min(groups, key=lambda g: max(g[0][0] - median, median - g[-1][0], 0.0))
            state.rhythm_demos[policy] = {i for _, i in group}
            seconds = float(np.median([d for d, _ in group]))
            if explore:
                state.exploration.rhythms[policy] = RhythmArms(
                    [sorted({i for _, i in g}) for g in groups],
                    [float(np.median([d for d, _ in g])) for g in groups],
                    groups.index(group),
                    ThompsonBandit(len(groups), self.config.exploration.prior),
                )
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

    def plan_arms(self) -> dict[str, PlanArms]:
        """Empty plan bandits for the exploring motion-primitive policies (arms: demos)."""
        return {
            p: PlanArms(ThompsonBandit(len(self.demos), self.config.exploration.prior))
            for p in self.config.exploration.policies
            if p not in self.config.policies.one_rhythm
        }

    def mix_arms(self) -> MixArms | None:
        """The styles' weights to search (``credit.search``), or None: not asked, or fewer
        than two styles among the successful demonstrations."""
        cfg = self.config.credit
        styles = {d.style for d in self.demos.successes}
        if not cfg.search or len(styles) < 2:
            return None
        return MixArms.create(sorted(styles), cfg.cuts, self.config.exploration.prior)

    # ------------------------------------------------------------ conditions and critic
    def learn_conditions(self, net: Any, only: Sequence[str] | None = None) -> None:
        """Eq. (4) on every switching transition with condition variables (or on those of
        ``only``): from the states at which the successful demonstrations fired it, weighted
        by their scores.

        Raises
        ------
        ValueError
            If ``only`` names a transition the net does not have.
        """
        if only is not None:
            unknown = [t for t in only if t not in net.transitions]
            if unknown:
                raise ValueError(
                    f"policies.learn_conditions: expected transitions of the net "
                    f"{list(net.transitions)}, got {unknown}"
                )
        for j in switching_transitions(net):
            if only is not None and net.transitions[j] not in only:
                continue
            if not net.condition(j).variables() and self.condition_vars(net, j) is None:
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
                    vars=self.condition_vars(net, j),
                    n_std=self.config.adaptation.condition_n_std,
                    reason=f"learned from the firing states of {len(states)} successful "
                    "demonstrations (Eq. (4))",
                )

    def fit_critic(
        self,
        net: Any,
        control_names: Sequence[str],
        graded: Sequence[tuple[int, TrialResult, Evaluation]] = (),
        labelled: Sequence[str] = (),
    ) -> Critic:
        """Step 4: the critic of ``net``'s transitions from the demonstrations' labels and the
        human's grades of the practice trials in ``graded`` (of their transition scores, those
        in ``labelled``)."""
        critic = Critic(net.state_names, tuple(control_names), net.transitions)
        if not graded:
            return critic.fit(self.demos.demos)
        demos = list(self.demos.demos)
        labelled = set(labelled)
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
