"""Exploration in practice: Thompson sampling over the demonstrations' ways of moving.

One bandit, :class:`~compskill.learning.bandit.ThompsonBandit`, serves both kinds of
exploration of the learner:

* **Rhythms** (:class:`RhythmArms`): a contextual policy's demonstrations are split into
  rhythms by the duration of their executions (within each style of the mentor,
  :func:`split_rhythms`); each batch of practice trials runs one rhythm, drawn by Thompson
  sampling on the graded successes of the trials that ran each.
* **Plans** (:class:`PlanArms`): a motion-primitive policy executes, at each start in a
  practice trial, one demonstration's recorded parameters in place of the GP's prediction;
  the worker draws the demonstration from the Beta posteriors the learner hands it. With
  rhythms explored, a plan's tries are also counted per rhythm in use (a plan that works after
  one rhythm need not after another).
* **Mixes** (:class:`MixArms`, ``credit.search``): the weights of the mentor's styles in the
  policies' regression data; each batch of practice trials runs the policies refitted on one
  mix, drawn by Thompson sampling on the graded successes of the trials that ran each.

Each arm ``i`` holds its graded successes ``s_i`` and failures ``f_i``; its Thompson draw is
``theta_i ~ Beta(a0 + s_i, b0 + f_i)`` and the largest draw wins. The prior is Beta(1, 1), or,
with a pooled prior of strength ``S > 0``, ``a0 = S p``, ``b0 = S (1 - p)`` where
``p = (1 + sum s) / (2 + sum (s + f))`` is the Laplace-smoothed success rate of all the arms'
tries so far. After practice each exploring policy keeps its best arm: the highest
Beta(1 + s, 1 + f) posterior mean among the tried arms (ties: the one tried most, then the
first).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from compskill._validation import check_real
from compskill.learning.bandit import ThompsonBandit, best_arm
from compskill.learning.policy_search import ResidualSearch

__all__ = [
    "Exploration",
    "MixArms",
    "PlanArms",
    "RhythmArms",
    "ThompsonBandit",
    "best_arm",
    "split_rhythms",
]


@dataclass
class RhythmArms:
    """Rhythm exploration of one contextual policy.

    Attributes
    ----------
    demos : list of list of int
        Each rhythm's demonstrations (indices into the demonstration set).
    seconds : list of float
        Each rhythm's median execution duration.
    current : int
        The rhythm in use.
    bandit : ThompsonBandit
        One arm per rhythm.
    of_trial : dict of int to int
        The rhythm each practice trial ran.
    """

    demos: list[list[int]]
    seconds: list[float]
    current: int
    bandit: ThompsonBandit
    of_trial: dict[int, int] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict."""
        return {
            "demos": self.demos,
            "seconds": self.seconds,
            "current": self.current,
            "bandit": self.bandit.to_dict(),
            "of_trial": {str(k): v for k, v in self.of_trial.items()},
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RhythmArms:
        """The arms :meth:`to_dict` wrote."""
        return cls(
            [list(map(int, g)) for g in d["demos"]],
            [float(s) for s in d["seconds"]],
            int(d["current"]),
            ThompsonBandit.from_dict(d["bandit"]),
            {int(k): int(v) for k, v in d["of_trial"].items()},
        )


@dataclass
class PlanArms:
    """Plan exploration of one motion-primitive policy; its arms are the demonstrations.

    Attributes
    ----------
    bandit : ThompsonBandit
        Tries over every practice trial, one arm per demonstration.
    by_rhythm : dict of str to ThompsonBandit
        Tries under each combination of rhythms in use (key e.g. ``"swing=1"``).
    exemplars : ndarray of shape (n_rows, n_params) or None
        The demonstrations' recorded parameters that a trial may execute (None until fitted).
    sources : ndarray of int, shape (n_rows,) or None
        The demonstration of each exemplar.
    noise : ndarray of shape (n_params,) or None
        Standard deviation of the Gaussian noise on a tried exemplar.
    tried_by : dict of int to list of int
        The demonstrations each practice trial tried, in order.
    """

    bandit: ThompsonBandit
    by_rhythm: dict[str, ThompsonBandit] = field(default_factory=dict)
    exemplars: np.ndarray | None = None
    sources: np.ndarray | None = None
    noise: np.ndarray | None = None
    tried_by: dict[int, list[int]] = field(default_factory=dict)

    def under(self, key: str) -> ThompsonBandit:
        """The tries under the rhythms ``key`` (the pooled bandit when ``key`` is empty)."""
        if not key:
            return self.bandit
        if key not in self.by_rhythm:
            self.by_rhythm[key] = ThompsonBandit(self.bandit.n_arms, self.bandit.prior_strength)
        return self.by_rhythm[key]

    def runtime(self, key: str) -> dict[str, np.ndarray]:
        """The worker's exploration: exemplars, sources, noise and the Beta posteriors of
        each exemplar under the rhythms ``key``."""
        alpha, beta = self.under(key).posterior(self.sources)
        return {
            "exemplars": self.exemplars,
            "sources": self.sources,
            "noise": self.noise,
            "alpha": alpha,
            "beta": beta,
        }

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict."""
        arrays = {"exemplars": self.exemplars, "sources": self.sources, "noise": self.noise}
        return {
            "bandit": self.bandit.to_dict(),
            "by_rhythm": {k: b.to_dict() for k, b in self.by_rhythm.items()},
            **{k: None if v is None else v.tolist() for k, v in arrays.items()},
            "tried_by": {str(k): v for k, v in self.tried_by.items()},
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PlanArms:
        """The arms :meth:`to_dict` wrote."""

        def arr(v: Any) -> np.ndarray | None:
            return None if v is None else np.array(v)

        return cls(
            ThompsonBandit.from_dict(d["bandit"]),
            {k: ThompsonBandit.from_dict(b) for k, b in d["by_rhythm"].items()},
            arr(d["exemplars"]),
            arr(d["sources"]),
            arr(d["noise"]),
            {int(k): list(map(int, v)) for k, v in d["tried_by"].items()},
        )


@dataclass
class MixArms:
    """The styles' weights in the policies' data, searched as the arms of a bandit.

    Arm 0 weighs every style 1 (the demonstrations as labelled); each further arm scales one
    style's weight by one of the ``cuts`` (say 0.3: that style's demonstrations count 0.3 as
    much as the others'), so the bandit asks, with the trials themselves, which of the
    mentor's ways of moving the robot should learn from: the paper's "avoids learning from
    demonstrations featuring this move because of a low success rate during the trial runs"
    (Section IV), as a controlled comparison rather than a share of credit per trial.

    Attributes
    ----------
    styles : list of str
        The mentor's styles among the successful demonstrations (sorted).
    factors : ndarray of shape (n_arms, n_styles)
        Each arm's weight of each style.
    current : int
        The arm in use.
    bandit : ThompsonBandit
        One arm per mix.
    of_trial : dict of int to int
        The arm each practice trial ran.
    """

    styles: list[str]
    factors: np.ndarray
    current: int
    bandit: ThompsonBandit
    of_trial: dict[int, int] = field(default_factory=dict)

    @classmethod
    def create(cls, styles: Sequence[str], cuts: Sequence[float], prior: float = 0.0) -> MixArms:
        """Arms for ``styles``: every style 1, then each style times each of ``cuts``.

        Raises
        ------
        ValueError
            If fewer than two distinct styles are given, or a cut is not in (0, 1).
        """
        names = sorted(set(styles))
        if len(names) < 2:
            raise ValueError(f"styles: a mix needs at least two styles, got {names}")
        rows = [np.ones(len(names))]
        for i in range(len(names)):
            for j, c in enumerate(cuts):
                check_real(c, f"cuts[{j}]", low=0.0, high=1.0, low_open=True, high_open=True)
                row = np.ones(len(names))
                row[i] = float(c)
                rows.append(row)
        return cls(names, np.array(rows), 0, ThompsonBandit(len(rows), prior))

    def weights(self, arm: int, demo_styles: Sequence[str]) -> np.ndarray:
        """Each demonstration's weight under ``arm`` (a style not among ``styles``: 1).

        Raises
        ------
        IndexError
            If ``arm`` is not an arm.
        """
        if not 0 <= int(arm) < len(self.factors):
            raise IndexError(f"arm: expected an index in [0, {len(self.factors)}), got {arm!r}")
        by_style = dict(zip(self.styles, self.factors[int(arm)], strict=True))
        return np.array([float(by_style.get(s, 1.0)) for s in demo_styles])

    def describe(self, arm: int) -> str:
        """``"forceful=0.3, gentle=1"`` for ``arm``."""
        return ", ".join(f"{s}={w:g}" for s, w in zip(self.styles, self.factors[arm], strict=True))

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict."""
        return {
            "styles": list(self.styles),
            "factors": self.factors.tolist(),
            "current": self.current,
            "bandit": self.bandit.to_dict(),
            "of_trial": {str(k): v for k, v in self.of_trial.items()},
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MixArms:
        """The arms :meth:`to_dict` wrote.

        Raises
        ------
        ValueError
            If the factors are not one positive row per arm and one column per style.
        """
        factors = np.array(d["factors"], dtype=float)
        bandit = ThompsonBandit.from_dict(d["bandit"])
        styles = [str(s) for s in d["styles"]]
        if (
            factors.shape != (bandit.n_arms, len(styles))
            or not np.all(np.isfinite(factors))
            or np.any(factors <= 0)
        ):
            raise ValueError(
                f"mixes.factors: expected positive numbers of shape ({bandit.n_arms}, "
                f"{len(styles)}), got shape {factors.shape}"
            )
        return cls(
            styles,
            factors,
            int(d["current"]),
            bandit,
            {int(k): int(v) for k, v in d["of_trial"].items()},
        )


@dataclass
class Exploration:
    """Everything practice explores: rhythms and plans by policy, and whether it is over.

    Attributes
    ----------
    rhythms : dict of str to RhythmArms
        The exploring contextual policies' rhythms.
    plans : dict of str to PlanArms
        The exploring motion-primitive policies' plans.
    residuals : dict of str to ResidualSearch
        The exploring reactive policies' learned corrections and their tries
        (:mod:`compskill.learning.policy_search`).
    mixes : MixArms or None
        The styles' weights searched (``credit.search``), or None.
    settled : bool
        Practice is over: the exploring policies keep their best arm.
    """

    rhythms: dict[str, RhythmArms] = field(default_factory=dict)
    plans: dict[str, PlanArms] = field(default_factory=dict)
    settled: bool = False
    residuals: dict[str, ResidualSearch] = field(default_factory=dict)
    mixes: MixArms | None = None

    def rhythm_key(self) -> str:
        """The rhythms in use, e.g. ``"swing=1"`` (empty when no policy explores rhythms)."""
        return ",".join(f"{p}={r.current}" for p, r in sorted(self.rhythms.items()))

    def plan_tries(self, policy: str) -> ThompsonBandit:
        """``policy``'s tries under the rhythms in use (every try when none are explored).

        Raises
        ------
        KeyError
            If ``policy`` does not explore plans.
        """
        if policy not in self.plans:
            raise KeyError(f"policy: {policy!r} does not explore plans ({sorted(self.plans)})")
        return self.plans[policy].under(self.rhythm_key())

    def best_plan(self, policy: str) -> int | None:
        """The demonstration whose plan ``policy`` tried best under the rhythms in use (over
        every try while none was tried under them), or None if ``policy`` explores no plans or
        tried none."""
        if policy not in self.plans:
            return None
        tries = self.plan_tries(policy).tries
        return best_arm(tries if tries.sum() else self.plans[policy].bandit.tries)

    def best_rhythm(self, policy: str) -> int | None:
        """The rhythm of ``policy`` whose trials succeeded best, or None if none was tried or
        ``policy`` explores no rhythms."""
        arms = self.rhythms.get(policy)
        return None if arms is None else arms.bandit.best()

    def fitted_plans(self) -> dict[str, PlanArms]:
        """The plan-exploring policies whose exemplars are known (fitted at least once)."""
        return {k: v for k, v in self.plans.items() if v.exemplars is not None}

    def count_rhythms(self, index: int, success: bool) -> None:
        """Credit the rhythms in use with trial ``index``'s grade."""
        for arms in self.rhythms.values():
            arms.bandit.record(arms.current, success)
            arms.of_trial[index] = arms.current

    def count_mix(self, index: int, success: bool) -> None:
        """Credit the mix in use (if one is searched) with trial ``index``'s grade."""
        if self.mixes is not None:
            self.mixes.bandit.record(self.mixes.current, success)
            self.mixes.of_trial[index] = self.mixes.current

    def count_plans(self, index: int, drawn: dict[str, np.ndarray], success: bool) -> None:
        """Credit each policy's last tried demonstration with trial ``index``'s grade.

        Parameters
        ----------
        index : int
            The trial.
        drawn : dict of str to ndarray of shape (n_steps, 1)
            By policy, the exemplar row each step executed (NaN where none).
        success : bool
            The trial's graded success.
        """
        key = self.rhythm_key()
        for name, arms in self.fitted_plans().items():
            rows = drawn.get(name)
            if rows is None or not np.isfinite(rows[:, 0]).any():
                continue
            srcs = [int(arms.sources[int(j)]) for j in rows[np.isfinite(rows[:, 0]), 0]]
            arms.bandit.record(srcs[-1], success)
            if key:
                arms.under(key).record(srcs[-1], success)
            arms.tried_by[index] = srcs

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict."""
        return {
            "rhythms": {k: v.to_dict() for k, v in self.rhythms.items()},
            "plans": {k: v.to_dict() for k, v in self.plans.items()},
            "settled": self.settled,
            "residuals": {k: v.to_dict() for k, v in self.residuals.items()},
            "mixes": None if self.mixes is None else self.mixes.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Exploration:
        """The exploration :meth:`to_dict` wrote."""
        return cls(
            {k: RhythmArms.from_dict(v) for k, v in d["rhythms"].items()},
            {k: PlanArms.from_dict(v) for k, v in d["plans"].items()},
            bool(d["settled"]),
            {k: ResidualSearch.from_dict(v) for k, v in d.get("residuals", {}).items()},
            None if d.get("mixes") is None else MixArms.from_dict(d["mixes"]),
        )


def split_rhythms(
    runs: Sequence[tuple[float, int]], styles: Sequence[str], gap: float
) -> list[list[tuple[float, int]]]:
    """Group executions into rhythms by duration, within each style.

    Parameters
    ----------
    runs : sequence of (float, int)
        Each execution's duration in seconds and its demonstration's index.
    styles : sequence of str
        The style of each execution's demonstration (one per run; all equal: one group).
    gap : float
        Seconds between consecutive sorted durations that separate two rhythms.

    Returns
    -------
    list of list of (float, int)
        The rhythms, by style (sorted) then duration, each sorted by duration.

    Raises
    ------
    ValueError
        If ``runs`` and ``styles`` differ in length or ``gap`` is not positive.
    """
    if len(runs) != len(styles):
        raise ValueError(f"styles: expected one per run ({len(runs)}), got {len(styles)}")
    check_real(gap, "gap", low=0.0, low_open=True)
    by_style: dict[str, list[tuple[float, int]]] = {}
    for run, style in zip(runs, styles, strict=True):
        by_style.setdefault(style, []).append(run)
    groups: list[list[tuple[float, int]]] = []
    for style in sorted(by_style):
        part = sorted(by_style[style])
        groups.append([part[0]])
        for prev, cur in itertools.pairwise(part):
            if cur[0] - prev[0] > gap:
                groups.append([])
            groups[-1].append(cur)
    return groups
