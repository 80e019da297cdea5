"""A Beta-Bernoulli bandit with Thompson sampling, shared by every search of practice.

Each arm ``i`` holds its graded successes ``s_i`` and failures ``f_i`` (fractional counts
allowed); its Thompson draw is ``theta_i ~ Beta(a0 + s_i, b0 + f_i)`` and the largest draw
wins. The prior is Beta(1, 1), or, with a pooled prior of strength ``S > 0``, ``a0 = S p``,
``b0 = S (1 - p)`` where ``p = (1 + sum s) / (2 + sum (s + f))`` is the Laplace-smoothed
success rate of all the arms' tries so far. :func:`best_arm` is the tried arm of the highest
Beta(1 + s, 1 + f) posterior mean. Used by the rhythms and plans of
:mod:`compskill.learning.exploration` and the gain arms of
:mod:`compskill.learning.policy_search`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.special import betaln

from compskill._validation import check_int, check_real

__all__ = ["ThompsonBandit", "best_arm", "prob_better"]


def best_arm(tries: np.ndarray) -> int | None:
    """The tried arm with the highest Beta(1 + s, 1 + f) posterior mean.

    Parameters
    ----------
    tries : ndarray of shape (n_arms, 2)
        Each arm's graded ``[successes, failures]``.

    Returns
    -------
    int or None
        The arm (ties: the one tried most, then the first), or None if no arm was tried.
    """
    n = tries.sum(axis=1)
    if not n.sum():
        return None
    mean = np.where(n > 0, (1.0 + tries[:, 0]) / (2.0 + n), -1.0)
    return int(np.lexsort((-n, -mean))[0])


def prob_better(successes: int, failures: int, than_successes: int, than_failures: int) -> float:
    """``P(p > q)`` for ``p ~ Beta(1 + successes, 1 + failures)`` and ``q ~ Beta(1 +
    than_successes, 1 + than_failures)``: how sure the graded counts make it that the first
    arm's success rate is the higher.

    Exact for integer counts: with ``p ~ Beta(a, b)``, ``q ~ Beta(c, d)``,
    ``P(p > q) = sum_{i=0}^{a-1} B(c + i, b + d) / ((b + i) B(1 + i, b) B(c, d))`` (the
    standard closed form for two Beta variables, summed in log space).

    Raises
    ------
    TypeError, ValueError
        If a count is not an integer >= 0.
    """
    a, b, c, d = (
        1 + check_int(v, name, low=0)
        for v, name in (
            (successes, "successes"),
            (failures, "failures"),
            (than_successes, "than_successes"),
            (than_failures, "than_failures"),
        )
    )
    i = np.arange(a)
    log_terms = betaln(c + i, b + d) - np.log(b + i) - betaln(1 + i, b) - betaln(c, d)
    return float(np.clip(np.exp(log_terms).sum(), 0.0, 1.0))


class ThompsonBandit:
    """A Beta-Bernoulli bandit with Thompson sampling (see the module docstring).

    Parameters
    ----------
    n_arms : int
        Number of arms.
    prior_strength : float, default 0.0
        Strength ``S`` of the pooled Beta prior; 0 gives every arm Beta(1, 1).

    Attributes
    ----------
    tries : ndarray of shape (n_arms, 2)
        Each arm's graded ``[successes, failures]``.

    Raises
    ------
    ValueError
        If ``n_arms`` < 1 or ``prior_strength`` < 0.
    """

    def __init__(self, n_arms: int, prior_strength: float = 0.0) -> None:
        check_int(n_arms, "n_arms", low=1)
        check_real(prior_strength, "prior_strength", low=0.0)
        self.prior_strength = float(prior_strength)
        self.tries = np.zeros((int(n_arms), 2))

    @property
    def n_arms(self) -> int:
        """Number of arms."""
        return len(self.tries)

    def record(self, arm: int, success: bool) -> None:
        """Count one graded try of ``arm``.

        Raises
        ------
        IndexError
            If ``arm`` is not in ``[0, n_arms)``.
        """
        if not 0 <= int(arm) < self.n_arms:
            raise IndexError(f"arm: expected an index in [0, {self.n_arms}), got {arm!r}")
        self.tries[int(arm), 0 if success else 1] += 1

    def posterior(self, arms: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Beta parameters ``(alpha, beta)`` of the arms' Thompson draws.

        Parameters
        ----------
        arms : ndarray of int, shape (n,), optional
            The arms to draw among, repeats allowed (default: every arm); the pooled prior
            is taken over these rows.

        Returns
        -------
        alpha, beta : ndarray of shape (n,)
        """
        tries = self.tries if arms is None else self.tries[np.asarray(arms, dtype=int)]
        a0, b0 = 1.0, 1.0
        if self.prior_strength > 0:
            p = (1.0 + tries[:, 0].sum()) / (2.0 + tries.sum())
            a0, b0 = self.prior_strength * p, self.prior_strength * (1.0 - p)
        return a0 + tries[:, 0], b0 + tries[:, 1]

    def draw(self, rng: np.random.Generator) -> int:
        """One Thompson draw over every arm: the arm with the largest Beta sample."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
        return int(np.argmax(rng.beta(*self.posterior())))

    def best(self) -> int | None:
        """The best tried arm (:func:`best_arm`), or None if none was tried."""
        return best_arm(self.tries)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict (:meth:`from_dict` restores it exactly)."""
        return {"prior_strength": self.prior_strength, "tries": self.tries.tolist()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ThompsonBandit:
        """The bandit :meth:`to_dict` wrote."""
        tries = np.array(d["tries"], dtype=float).reshape(-1, 2)
        out = cls(len(tries), d["prior_strength"])
        out.tries = tries
        return out
