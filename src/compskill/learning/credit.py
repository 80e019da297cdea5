"""Credit: which demonstrations shaped a trial, and how their weights move (step 11).

* :func:`attribute`: the share of each demonstration in shaping a trial, from the GP kernel
  weights (Eq. (6)) of its conditioned points along the trial's states, or from the
  demonstration whose plan an exploring policy drew.
* :func:`update_demo_weights`: ``w_g <- w_g exp(lr * (grade - baseline) * G * share_g)``,
  per demonstration or per style of the mentor, renormalised to a mean of 1 and bounded.
* :func:`credit_trial`: one trial's grade against the running baseline, applied to the
  demonstration weights of a :class:`~compskill.learning.state.PracticeState`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from compskill.data import DemoSet
from compskill.learning.adaptation import policy_transitions
from compskill.learning.config import CreditConfig
from compskill.learning.policy_data import segments
from compskill.learning.skill import LearnedSkill
from compskill.learning.state import PracticeState
from compskill.runtime.executor import TrialResult
from compskill.runtime.primitives import get_primitive

__all__ = ["attribute", "credit_trial", "update_demo_weights"]

#: Step size of the running baseline of the trials' grades.
BASELINE_RATE = 0.1


def attribute(
    skill: LearnedSkill,
    trial: TrialResult,
    n_demos: int,
    input_index: Callable[[str, Sequence[str]], np.ndarray],
    *,
    exploration: dict[str, dict[str, np.ndarray]] | None = None,
) -> np.ndarray:
    """Share of each demonstration in shaping ``trial``, shape (n_demos,).

    The share is that of each demonstration's conditioned points in the GP kernel weights at
    up to about 50 states of each policy's executions (for a contextual policy: the states at
    which it started), each state counting once. A policy that explored by drawing exemplars
    (``exploration``, see ``LearnerConfig.explore``) credits each of its starts to the
    demonstration whose parameters it drew (nothing when it drew a trial's). Sums to 1, or is
    all zeros when no policy ran.
    """
    net = skill.net
    total = np.zeros(n_demos)
    by_policy = policy_transitions(net)
    for name, pm in skill.policies.items():
        steps = np.flatnonzero(np.isin(trial.transition, by_policy.get(name, [])))
        if len(steps) == 0:
            continue
        if pm.form == "contextual":
            steps = np.array([s.start for s in segments(trial.transition, by_policy[name], 0)])
        ex = (exploration or {}).get(name)
        if ex is not None and pm.primitive is not None:
            drawn = trial.extras.get(get_primitive(pm.primitive).exemplar_key)
            if drawn is not None:
                for j in drawn[steps, 0]:
                    src = int(ex["sources"][int(j)]) if np.isfinite(j) else n_demos
                    if src < n_demos:
                        total[src] += 1.0
                continue
        steps = steps[:: max(1, len(steps) // 50)]
        idx = input_index(name, net.state_names)
        total += pm.shares(trial.states[steps][:, idx], n_demos) * len(steps)
    s = total.sum()
    return total / s if s > 0 else total


def update_demo_weights(
    weights: np.ndarray,
    used: np.ndarray,
    share: np.ndarray,
    advantage: float,
    lr: float,
    bounds: tuple[float, float],
    groups: np.ndarray | None = None,
) -> np.ndarray:
    """Credit assignment: ``w_g <- w_g exp(lr * advantage * G * share_g)`` for the used ones.

    ``advantage`` is the trial's grade minus a running baseline and ``share_g`` the trial's
    attribution to group ``g``: to each demonstration, or (``groups`` given) summed over the
    demonstrations of each group, the mentor's style tags; ``G`` is the number of used
    groups, so an even share moves nothing after the renormalisation. Against a baseline, a
    group gains weight only when the trials that lean on it do better than trials do on
    average; without one, the groups with the most conditioned points would gain from every
    success. Grouping by style pools the evidence of every demonstration of a style, where a
    weight per demonstration would random-walk on the noise of single trials. The used weights
    keep a mean of 1 and stay within ``bounds``; the others are left alone.

    Returns
    -------
    ndarray of shape (n_demos,)
        The new weights (a new array).
    """
    out = np.array(weights, dtype=float)
    if not share[used].any():
        return out
    if groups is None:
        groups = np.arange(len(out))
    labels = np.unique(groups[used])
    factor = np.ones(len(out))
    for g in labels:
        members = used & (groups == g)
        factor[members] = np.exp(lr * advantage * len(labels) * share[members].sum())
    w = out[used] * factor[used]
    w /= w.mean()
    out[used] = np.clip(w, *bounds)
    return out


def credit_trial(
    state: PracticeState,
    demos: DemoSet,
    share: np.ndarray,
    grade: float,
    config: CreditConfig,
) -> None:
    """Move ``state``'s demonstration weights by one trial's grade against the baseline.

    Parameters
    ----------
    state : PracticeState
        Its ``baseline`` and ``demo_weights`` are updated in place.
    demos : DemoSet
        The demonstrations (their success labels and styles).
    share : ndarray of shape (n_demos,)
        The trial's attribution (:func:`attribute`).
    grade : float
        The trial's grade (graded success plus score).
    config : CreditConfig
        Learning rate, bounds, and whether a style's demonstrations share one credit.

    Raises
    ------
    ValueError
        If ``share`` is not one value per demonstration.
    TypeError
        If ``config`` is not a CreditConfig.
    """
    if not isinstance(config, CreditConfig):
        raise TypeError(f"config: expected a CreditConfig, got {type(config).__name__}")
    share = np.asarray(share, dtype=float)
    if share.shape != (len(demos),):
        raise ValueError(f"share: expected shape ({len(demos)},), got {share.shape}")
    b = state.baseline if state.baseline is not None else grade
    state.baseline = b + BASELINE_RATE * (grade - b)
    used = np.array([d.success for d in demos])
    groups = np.array([d.style for d in demos]) if config.by == "style" else None
    state.demo_weights = update_demo_weights(
        state.demo_weights,
        used,
        share,
        grade - b,
        config.lr,
        (config.min_weight, config.max_weight),
        groups,
    )
