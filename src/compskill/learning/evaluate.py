"""Evaluating a learned skill without learning, and summaries of demonstration weights."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from compskill.data import DemoSet
from compskill.learning.skill import LearnedSkill
from compskill.learning.trials import run_trials
from compskill.runtime.executor import TrialResult

__all__ = ["demo_weight_by_style", "evaluate_skill"]


def demo_weight_by_style(weights: np.ndarray, demos: DemoSet) -> dict[str, float]:
    """Mean weight of the successful (policy-training) demonstrations of each style."""
    out: dict[str, list[float]] = {}
    for w, d in zip(weights, demos, strict=True):
        if d.success:
            out.setdefault(d.style, []).append(float(w))
    return {s: float(np.mean(v)) for s, v in sorted(out.items())}


def evaluate_skill(
    skill: LearnedSkill,
    seeds: Sequence[int],
    *,
    workers: int | None = None,
    env_overrides: Mapping[str, Any] | None = None,
    decision_period: float | None = None,
    progress: Callable[[int, TrialResult], Any] | None = None,
) -> dict[str, Any]:
    """Run the skill once per seed without learning; success rate and critic accuracy.

    The trials run with the skill's own settings (:attr:`LearnedSkill.settings`; without
    them, the task's and a 10 ms decision period). ``decision_period`` overrides the skill's.
    With ``env_overrides`` (a changed robot or world) the safety limits are the task's limits
    of the changed environment, not the saved ones.

    Returns
    -------
    dict
        ``success_rate``, ``trials``, ``critic_accuracy`` (the critic's verdict against ground
        truth), ``failures`` (count per named failure), ``results`` (the TrialResults).
    """
    kwargs = {"decision_period": 0.01, **skill.executor_kwargs()}
    if decision_period is not None:
        kwargs["decision_period"] = decision_period
    if env_overrides:
        kwargs.pop("safety", None)
    results = run_trials(
        skill.payload(),
        skill.task,
        seeds,
        workers=workers,
        env_overrides=env_overrides,
        progress=progress,
        **kwargs,
    )
    truth = np.array([r.success for r in results])
    graded = np.array([skill.critic.evaluate(r).success for r in results])
    failures: dict[str, int] = {}
    for r in results:
        if not r.success:
            key = str(r.truth.get("failure"))
            failures[key] = failures.get(key, 0) + 1
    return {
        "success_rate": float(truth.mean()) if len(truth) else 0.0,
        "trials": len(results),
        "critic_accuracy": float(np.mean(truth == graded)) if len(truth) else 0.0,
        "failures": failures,
        "results": results,
    }
