"""The practice loop (steps 5-12): trials in batches, graded, credited and learned from.

Each batch runs with the skill as it stands (and, for exploring rhythms, one rhythm drawn by
Thompson sampling); its trials are then learned from in trial order: the critic grades each
(step 5), an optional human callback may override the grade (step 6); the demonstrations'
weights move (step 11: each batch runs one searched mix of the styles' weights,
``credit.search``, or the trial is attributed to the demonstrations that shaped it and their
weights move, the per-trial credit); a failure adapts the net (Eq. (3)/(4), recovery
transitions; steps 7-9) and, with ``policies.add_trial_data``, a success joins the policies'
data (step 10). The policies are refitted (hyperparameters kept) after every ``window`` trials
(``PracticeConfig.refit``, default): each version of the policies is graded over the window
it ran, a refit that grades worse than the best version so far is rolled back, and the skill
returned holds the best version's policies, so practice never returns policies that grade
worse than those it was given (or, with ``refit="batch"``, after every batch but the last).
Practice stops once the graded success rate over the last ``window`` trials reaches
``target`` (step 12) or the budget runs out; the exploring policies then keep their best arm.
Reactive policies may explore around their mean and learn a correction
(:mod:`compskill.learning.policy_search`). A mentor who watches a trial may also relabel it
(``relabel``): its own controls on the robot's states, on the steps it would have moved
otherwise; these join the data of the policies of the transitions relabelled (with
``policies.relabel_weight``), so the next refit moves them towards the mentor's law where the
robot's own motion went (the data aggregation of DAgger; the demonstrations
alone show the mentor's states, not the robot's).

Adaptations are applied between batches in trial order, so results do not depend on the number
of workers, and a run resumed from a checkpoint reaches the same result.
"""

from __future__ import annotations

import dataclasses
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from compskill.data import DemoSet
from compskill.evaluation import Evaluation
from compskill.learning.adaptation import (
    adapt_on_failure,
    policy_transitions,
    switching_transitions,
)
from compskill.learning.bandit import prob_better
from compskill.learning.config import LearnerConfig
from compskill.learning.credit import attribute, credit_trial
from compskill.learning.evaluate import demo_weight_by_style
from compskill.learning.fitting import DemoFitter
from compskill.learning.policy_search import ResidualSearch
from compskill.learning.state import PracticeState, TrialRecord
from compskill.learning.trials import run_trials, trial_seeds
from compskill.petri import SkillDefinition, set_duration
from compskill.runtime.executor import TrialResult
from compskill.runtime.primitives import get_primitive

__all__ = ["HumanCallback", "Practice", "RelabelCallback", "check_relabelled"]

HumanCallback = Callable[[int, TrialResult, Evaluation], "Evaluation | None"]
#: ``relabel(trial_index, trial)``: the trial with the mentor's controls on the steps it
#: relabels and ``transition`` -1 on the others (:func:`check_relabelled`), or None.
RelabelCallback = Callable[[int, TrialResult], "TrialResult | None"]


def check_relabelled(relabelled: Any, trial: TrialResult) -> TrialResult:
    """``relabelled`` if it is a valid relabelling of ``trial``, else a clear error.

    A relabelling keeps the trial's states and length; its ``transition`` marks each step it
    relabels with the trial's own transition there and every other step -1, and its controls
    are finite on the relabelled steps (the others are not read).

    Raises
    ------
    TypeError
        If ``relabelled`` is not a TrialResult.
    ValueError
        If it changes the states, the length or the controls' width, marks a step with a
        transition the trial did not run there, or has non-finite relabelled controls.
    """
    if not isinstance(relabelled, TrialResult):
        raise TypeError(f"relabel: expected a TrialResult or None, got {type(relabelled).__name__}")
    if relabelled.states.shape != trial.states.shape or not np.array_equal(
        relabelled.states, trial.states
    ):
        raise ValueError("relabel: the relabelled trial's states must be the trial's own")
    if relabelled.controls.shape != trial.controls.shape:
        raise ValueError(
            f"relabel: controls: expected shape {trial.controls.shape}, "
            f"got {relabelled.controls.shape}"
        )
    tr = np.asarray(relabelled.transition)
    if tr.shape != trial.transition.shape:
        raise ValueError(
            f"relabel: transition: expected shape {trial.transition.shape}, got {tr.shape}"
        )
    marked = tr >= 0
    if np.any(tr[marked] != trial.transition[marked]) or np.any(tr[~marked] != -1):
        raise ValueError(
            "relabel: transition: expected the trial's own transition on each relabelled "
            "step and -1 on the others"
        )
    if not np.isfinite(relabelled.controls[marked]).all():
        raise ValueError("relabel: controls: expected finite values on the relabelled steps")
    return relabelled


#: Mixes into the rhythm draws' stream, beside the experiment seed and the batch's first trial.
RHYTHM_STREAM = 0x5EED
#: Mixes into the reactive policies' exploration stream (features, then tries by trial index).
SEARCH_STREAM = 0x5EA4
#: Stream of the experiment seed for the mixes of the styles' weights tried per batch.
MIX_STREAM = 0x5EAB
#: How likely a version graded on less than a window must make it that its success rate
#: beats the champion's before it replaces the champion (:meth:`Practice._close_version`).
SHORT_VERSION_CONFIDENCE = 0.9


def failed_by_net(trial: TrialResult) -> bool:
    """Whether the net itself ended ``trial`` as a failure: it reached a failure place, or the
    safety layer stopped it (``CriticConfig.net_verdict``)."""
    return trial.outcome == "failure" or (trial.stop_reason or "").startswith("unsafe")


class Practice:
    """Steps 5-12 on a :class:`PracticeState`.

    Parameters
    ----------
    fitter : DemoFitter
        Refits the policies (and the critic) as practice goes.
    definition : SkillDefinition
        The mentor's definition (whose net indexes the demonstrations' transitions).
    seed : numpy.random.SeedSequence
        The practice trials' seeds come from it by trial index.
    """

    def __init__(
        self, fitter: DemoFitter, definition: SkillDefinition, seed: np.random.SeedSequence
    ) -> None:
        if not isinstance(seed, np.random.SeedSequence):
            raise TypeError(f"seed: expected a numpy.random.SeedSequence, got {seed!r}")
        self.fitter = fitter
        self.definition = definition
        self.seed = seed

    @property
    def config(self) -> LearnerConfig:
        """The learner's settings."""
        return self.fitter.config

    @property
    def demos(self) -> DemoSet:
        """The demonstrations."""
        return self.fitter.demos

    def run(
        self,
        state: PracticeState,
        *,
        human: HumanCallback | None = None,
        progress: Callable[[TrialRecord], Any] | None = None,
        after_batch: Callable[[], Any] | None = None,
        relabel: RelabelCallback | None = None,
    ) -> None:
        """Practise until :meth:`learned` or the trial budget ends (``state`` changes).

        ``human`` grades and ``relabel`` relabels the trials the mentor watches (the first
        ``critic.human_trials``, every one if None).

        Raises
        ------
        ValueError
            If ``state`` holds no skill yet (step 3 comes first).
        """
        if state.skill is None:
            raise ValueError("state.skill: learn from the demonstrations first (step 3)")
        cfg = self.config.practice
        seeds = trial_seeds(self.seed, cfg.max_trials)
        if (
            cfg.refit == "window"
            and len(state.records) < cfg.max_trials
            and not self.learned(state)
        ):
            self._version(state)  # the policies given (or a resumed run's) run on
        # (a run resumed after it was learned, but before it was saved, is over)
        while len(state.records) < cfg.max_trials and not self.learned(state):
            start = len(state.records)
            batch = seeds[start : start + cfg.batch_size]
            for policy in state.exploration.rhythms:
                # each batch practises one rhythm, drawn by Thompson sampling
                gen = np.random.default_rng([self.config.seed, RHYTHM_STREAM, start])
                self.use_rhythm(
                    state,
                    policy,
                    state.exploration.rhythms[policy].bandit.draw(gen),
                    f"practice trials {start}-{start + len(batch) - 1} try this rhythm "
                    "(Thompson sampling)",
                )
            mixes = state.exploration.mixes
            if mixes is not None and not state.exploration.settled:
                # each batch runs the policies refitted on one mix of the styles' weights
                gen = np.random.default_rng([self.config.seed, MIX_STREAM, start])
                self.use_mix(state, mixes.bandit.draw(gen))
            indices = list(range(start, start + len(batch)))
            self.draw_tries(state, indices, batch)
            results = run_trials(
                self.payload(state, indices),
                self.fitter.spec.key,
                batch,
                workers=cfg.workers,
                decision_period=cfg.decision_period,
            )
            for k, (seed, trial) in enumerate(zip(batch, results, strict=True)):
                self.learn_from_trial(state, start + k, seed, trial, human, progress, relabel)
            if self.config.critic.refit and len(state.graded) > state.critic_fitted_on:
                # the mentor graded some of this batch: its labels refit the critic (step 4)
                state.skill.critic = self.fitter.fit_critic(
                    state.skill.net,
                    self.definition.control_names,
                    state.graded,
                    state.lfd_skill.critic.labelled_transitions_,
                )
                state.critic_fitted_on = len(state.graded)
            done = self.learned(state) or len(state.records) >= cfg.max_trials
            if cfg.refit == "batch":
                if not done:  # the skill returned is the one its last batch ran and graded
                    self._refit(state)
            elif done or (
                len(state.records) - self._version(state)["first_trial"] >= cfg.window
                and cfg.max_trials - len(state.records) >= cfg.window
            ):
                # (a refit too late for a whole window of its own would go ungraded: the
                # running version goes on to the end of the budget instead)
                self._close_version(state, refit=not done)
            if after_batch is not None:
                after_batch()
            if done:
                break
        if cfg.refit == "window" and state.versions and state.versions[-1]["outcome"] is None:
            # a version still open here ran no trial of its own: nothing to grade
            if len(state.records) > state.versions[-1]["first_trial"]:
                self._close_version(state, refit=False)
            else:
                state.versions.pop()
        exploration = state.exploration
        searched = exploration.fitted_plans() or exploration.rhythms or exploration.mixes
        if searched and not exploration.settled:
            # practice is over: the exploring policies keep their best arm
            exploration.settled = True
            for policy in exploration.rhythms:
                best = exploration.best_rhythm(policy)
                if best is not None:
                    self.use_rhythm(state, policy, best, "practice is over: the best tried rhythm")
            mixes = exploration.mixes
            if mixes is not None and mixes.bandit.best() is not None:
                best = mixes.bandit.best()
                self.use_mix(state, best, refit=False)
                state.skill.meta["style_mixes"] = [
                    {
                        "mix": mixes.describe(i),
                        "successes": float(s),
                        "failures": float(f),
                        "kept": i == best,
                    }
                    for i, (s, f) in enumerate(mixes.bandit.tries)
                ]
            state.skill.policies = self.fitter.fit_policies(state, state.skill.net)
            state.skill.demo_weights = state.demo_weights.copy()

    def _refit(self, state: PracticeState) -> None:
        """Refit the policies on what practice learned (hyperparameters kept)."""
        for search in state.exploration.residuals.values():
            search.update(self.config.exploration.n_best)
        # the demonstration weights (and the trial data) moved: refit, hyperparameters kept
        state.skill.policies = self.fitter.fit_policies(state, state.skill.net)
        state.skill.demo_weights = state.demo_weights.copy()

    @staticmethod
    def _version(state: PracticeState) -> dict[str, Any]:
        """The version of the policies now running (the demonstrations' own at first)."""
        if not state.versions or state.versions[-1]["outcome"] is not None:
            first = len(state.records)
            number = len(state.versions)
            state.versions.append(
                {
                    "version": number,
                    "first_trial": first,
                    "trials": 0,
                    "successes": 0,
                    "outcome": None,
                }
            )
        return state.versions[-1]

    def _close_version(self, state: PracticeState, *, refit: bool) -> None:
        """Grade the running version over its trials; keep it as the champion if it grades at
        least as well as the champion, else roll the policies back to the champion's (which
        then run the next window); then refit if ``refit`` and the version was kept. A version
        that ran less than a window (practice stopped early in it) replaces the champion only
        if its grades also make a higher success rate likely, at least
        :data:`SHORT_VERSION_CONFIDENCE` (:func:`~compskill.learning.bandit.prob_better`): 4
        graded successes of 4 against 17 of 20 are not enough (0.60; on a new user's task such
        a version, kept, lost 0.11 and 0.19 on fresh seeds), 8 of 8 against 15 of 20 are
        (0.91; on pendulum set 15 that version gives 0.95, its champion 0.83)."""
        v = self._version(state)
        ran = state.records[v["first_trial"] :]
        v["trials"] = len(ran)
        v["successes"] = int(sum(r.graded_success for r in ran))
        champ = state.champion
        rate = (1.0 + v["successes"]) / (2.0 + v["trials"])
        if champ is not None and champ["version"] == v.get("runs", v["version"]):
            # the champion ran again (after a rollback): its grades pool
            champ["trials"] += v["trials"]
            champ["successes"] += v["successes"]
            v["outcome"] = "champion"
            kept = True
        elif champ is None or (
            rate >= (1.0 + champ["successes"]) / (2.0 + champ["trials"])
            and (
                v["trials"] >= self.config.practice.window
                or prob_better(
                    v["successes"],
                    v["trials"] - v["successes"],
                    champ["successes"],
                    champ["trials"] - champ["successes"],
                )
                >= SHORT_VERSION_CONFIDENCE
            )
        ):
            state.champion = {
                "version": v["version"],
                "trials": v["trials"],
                "successes": v["successes"],
            }
            state.champion_policies = dict(state.skill.policies)
            v["outcome"] = "champion"
            kept = True
        else:
            v["outcome"] = "rolled back"
            self._roll_back(state, v)
            kept = False
        if refit and kept:
            self._refit(state)
            self._version(state)
        elif refit:  # the champion runs the next window
            self._version(state)["runs"] = state.champion["version"]

    def _roll_back(self, state: PracticeState, v: dict[str, Any]) -> None:
        """Put the champion's policies back (a policy the champion did not have, such as an
        added recovery's, stays); the audit lands in the skill's meta."""
        champ = state.champion
        current = state.skill.policies
        restored = {n: state.champion_policies.get(n, pm) for n, pm in current.items()}
        for name, pm in restored.items():
            search = state.exploration.residuals.get(name)
            if search is not None and pm.residual is not None:
                search.C = np.array(pm.residual["C"], dtype=float)
                search.g = np.array(pm.residual["g"], dtype=float)
        state.skill.policies = restored
        audit = state.skill.meta.setdefault("rollbacks", [])
        short = v["trials"] < self.config.practice.window
        audit.append(
            f"after trial {len(state.records) - 1}: version {v['version']} graded "
            f"{v['successes']}/{v['trials']}, "
            + (
                f"less than a window and not {SHORT_VERSION_CONFIDENCE:g} likely better than"
                if short
                else "below"
            )
            + f" the champion version {champ['version']} "
            f"({champ['successes']}/{champ['trials']}): its policies rolled back"
        )

    def learned(self, state: PracticeState) -> bool:
        """Step 12: the graded success rate over the last ``window`` trials reached ``target``."""
        w, target = self.config.practice.window, self.config.practice.target
        if len(state.records) < w:
            return False
        return float(np.mean([r.graded_success for r in state.records[-w:]])) >= target

    def use_rhythm(self, state: PracticeState, policy: str, g: int, why: str) -> None:
        """Train ``policy`` on rhythm ``g``'s demonstrations (and the successful trials that
        ran it) and run its transitions for that rhythm's median duration."""
        rhythm = state.exploration.rhythms[policy]
        if g == rhythm.current:
            return
        rhythm.current = g
        state.rhythm_demos[policy] = set(rhythm.demos[g])
        net = state.skill.net
        seconds = rhythm.seconds[g]
        style = self.demos[rhythm.demos[g][0]].style
        for j in policy_transitions(net).get(policy, []):
            set_duration(
                net,
                net.transitions[j],
                seconds,
                reason=f"{why}: rhythm {g} of {policy!r} ({len(rhythm.demos[g])} "
                f"{style} demonstrations, median {seconds:.3f} s)",
            )
        # the knots span the new rhythm's executions: fit afresh (hyperparameters kept)
        state.skill.policies.pop(policy, None)
        state.skill.policies = self.fitter.fit_policies(state, net)

    def use_mix(self, state: PracticeState, arm: int, *, refit: bool = True) -> None:
        """Weigh the demonstrations by mix ``arm`` of the styles' weights and (``refit``)
        refit the policies on them, hyperparameters kept (a rollback may have put back
        policies fitted on another mix, so the refit is made even when the arm is the one in
        use)."""
        mixes = state.exploration.mixes
        mixes.current = int(arm)
        state.demo_weights = mixes.weights(arm, [d.style for d in self.demos])
        if refit:
            state.skill.policies = self.fitter.fit_policies(state, state.skill.net)
            state.skill.demo_weights = state.demo_weights.copy()

    def payload(self, state: PracticeState, batch: Sequence[int] = ()) -> dict[str, Any]:
        """The skill's payload for the workers, with the exploring policies' plans attached,
        and the weights the exploring reactive policies run in the trials ``batch`` (indices)."""
        payload = state.skill.payload()
        policies = dict(payload["policies"])
        key = state.exploration.rhythm_key()
        for name, arms in state.exploration.fitted_plans().items():
            if name in policies:
                policies[name] = replace(policies[name], exploration=arms.runtime(key))
        searches = state.exploration.residuals
        for name in self.reactive_explorers(state):
            if name in policies and name in searches:
                tries = searches[name].seeds(batch)
                policies[name] = replace(policies[name], exploration={"tries": tries})
        return {**payload, "policies": policies}

    def reactive_explorers(self, state: PracticeState) -> list[str]:
        """The reactive GP policies that explore around their mean in this practice."""
        if state.exploration.settled:
            return []
        cfg = self.config.exploration
        return sorted(
            name
            for name, pm in state.skill.policies.items()
            if pm.form == "reactive" and pm.primitive is None and cfg.explores(name)
        )

    def draw_tries(self, state: PracticeState, indices: list[int], seeds: list[int]) -> None:
        """Choose, for each trial of a batch, whether it explores and each exploring reactive
        policy's weights (:mod:`compskill.learning.policy_search`), from the experiment seed
        by trial index."""
        cfg = self.config.exploration
        searches = state.exploration.residuals
        names = self.reactive_explorers(state)
        if not names:
            return
        for name in names:
            if name not in searches:
                pm = state.skill.policies[name]
                key = zlib.crc32(name.encode())
                gen = np.random.default_rng([self.config.seed, SEARCH_STREAM, key])
                searches[name] = ResidualSearch.create(
                    pm.gp, pm.n_controls, cfg.scale, cfg.gain, gen, gains=cfg.gains
                )
                state.skill.policies[name] = replace(pm, residual=searches[name].residual())
        for index, seed in zip(indices, seeds, strict=True):
            gen = np.random.default_rng([self.config.seed, SEARCH_STREAM, index])
            explore = bool(gen.random() >= cfg.exploit)
            for name in names:
                searches[name].draw(index, seed, explore, gen)

    def _reward_tries(
        self, state: PracticeState, index: int, trial: TrialResult, ev: Evaluation
    ) -> dict[str, dict[str, Any]]:
        """Each exploring reactive policy's reward for trial ``index``: its graded success
        plus the critic's mean score of the policy's transitions (None where none ran)."""
        out = {}
        net = state.skill.net
        by_policy = policy_transitions(net)
        for name, search in state.exploration.residuals.items():
            t = search.tries.get(index)
            if t is None:
                continue
            js = by_policy.get(name, [])
            ran = bool(np.isin(trial.transition, js).any())
            scores = [
                ev.transition_scores[net.transitions[j]]
                for j in js
                if net.transitions[j] in ev.transition_scores
            ]
            reward = float(ev.success) + (float(np.mean(scores)) if scores else 0.0)
            search.reward(index, reward if ran else None)
            out[name] = {"explored": t["explored"], "reward": t["reward"]}
        return out

    def _keep_firing_states(self, state: PracticeState, trial: TrialResult) -> None:
        """Every switching transition's firing states in ``trial`` (``condition_spread``)."""
        net = state.skill.net
        for j in switching_transitions(net):
            t = net.transitions[j]
            if t not in trial.trace.transitions:  # added to the net after this trial ran
                continue
            for x in trial.trace.states_at(t):
                state.fired_states.setdefault(t, []).append(np.asarray(x, float).tolist())

    def _drawn_plans(self, state: PracticeState, trial: TrialResult) -> dict[str, np.ndarray]:
        """By exploring primitive policy, the exemplar row each step of ``trial`` executed."""
        out = {}
        for name in state.exploration.fitted_plans():
            key = get_primitive(self.fitter.spec.primitives[name]).exemplar_key
            if key in trial.extras:
                out[name] = trial.extras[key]
        return out

    def adapt(
        self, state: PracticeState, index: int, trial: TrialResult, ev: Evaluation
    ) -> list[str]:
        """Steps 7-9 on failed trial ``index`` with the learner's settings
        (:func:`~compskill.learning.adaptation.adapt_on_failure`); returns what changed."""
        return adapt_on_failure(
            state,
            index,
            trial,
            ev,
            self.config.adaptation,
            definition_net=self.definition.net,
            demos=self.demos,
            condition_vars=self.fitter.condition_vars,
        )

    def learn_from_trial(
        self,
        state: PracticeState,
        index: int,
        seed: int,
        trial: TrialResult,
        human: HumanCallback | None = None,
        progress: Callable[[TrialRecord], Any] | None = None,
        relabel: RelabelCallback | None = None,
    ) -> TrialRecord:
        """Grade trial ``index`` (steps 5-6), credit the demonstrations, adapt or keep its data;
        a trial the mentor watches (``critic.human_trials``) it may also ``relabel``.

        Returns
        -------
        TrialRecord
            The trial's record (also appended to ``state.records``).
        """
        cfg = self.config
        t0 = time.perf_counter()
        ev = state.skill.critic.evaluate(trial)
        graded_by = "critic"
        overruled = cfg.critic.net_verdict and ev.success and failed_by_net(trial)
        if overruled:  # the critic took a trial the net ended as a failure for a success
            ev = dataclasses.replace(ev, success=False)
        limit = cfg.critic.human_trials
        watched = limit is None or index < limit
        if human is not None and watched:
            override = human(index, trial, ev)
            if override is not None:
                ev, graded_by = override, "human"
                if cfg.critic.refit:
                    state.graded.append((index, trial, ev))
        n_relabelled = 0
        if relabel is not None and watched:
            fixed = relabel(index, trial)
            if fixed is not None:
                fixed = check_relabelled(fixed, trial)
                n_relabelled = int((fixed.transition >= 0).sum())
            if n_relabelled:
                state.relabelled.append((index, fixed, cfg.policies.relabel_weight))
        exploration = state.exploration
        exploration.count_plans(index, self._drawn_plans(state, trial), bool(ev.success))
        if not exploration.settled:
            exploration.count_rhythms(index, bool(ev.success))
            exploration.count_mix(index, bool(ev.success))
        if cfg.adaptation.condition_spread == "all_trials":
            self._keep_firing_states(state, trial)
        if exploration.mixes is None:  # (a searched mix is credited by its bandit instead)
            share = attribute(
                state.skill,
                trial,
                len(self.demos),
                lambda policy, names: self.fitter.input_index(state, policy, names),
                exploration={
                    k: {"sources": v.sources} for k, v in exploration.fitted_plans().items()
                },
            )
            credit_trial(state, self.demos, share, float(ev.success) + ev.score, cfg.credit)
        if ev.success:
            # kept for Eq. (4) in any case; joins the policies' data if add_trial_data
            state.trial_data.append((index, trial, max(ev.score, 1e-3)))
            actions = ["added to the policy data"] if cfg.policies.add_trial_data else []
        else:
            actions = self.adapt(state, index, trial, ev)
        net = state.skill.net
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
            demo_weight_by_style=demo_weight_by_style(state.demo_weights, self.demos),
            graded_by=graded_by,
            explored=self._reward_tries(state, index, trial, ev),
            extra={
                "learn_s": time.perf_counter() - t0,
                "failed_by_net": bool(overruled),
                "relabelled_steps": n_relabelled,
            },
        )
        state.records.append(rec)
        if progress is not None:
            progress(rec)
        return rec
