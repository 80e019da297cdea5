"""The mentor's search for a post-trigger plan with margin (cross-entropy method).

At the trigger the mentor snapshots the physics and searches, on its private copy of the model,
for the plan (:mod:`compskill.tasks.nunchaku._plan`) that flips and catches stick 1 *with
margin*. A candidate's robust score is::

    nominal rollout fails:   score(nominal) in [0, 1)
    nominal rollout catches: 1 + (number of perturbed rollouts that also catch) / 4
                               + 0.5 * best capture slack of the nominal rollout

over four perturbed open-loop replays of the nominal rollout's commands (what an imitator
would reproduce): the release 5 ms earlier, 5 ms later, and two draws of white noise on the
joint commands. The search does not stop at the first catch: it goes on until a candidate catches
under all four perturbations (score >= 2) or the budget is spent, and returns the best.

The search first scores every plan of the style's *library* (plans that caught in earlier,
longer searches from other swing-ups) from the current state, then runs the cross-entropy
method around the best of them: it samples a Gaussian population around a mean, keeps the
elites and refits the mean and the per-parameter spread (with a floor). All randomness comes
from the generator passed in.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._plan import (
    GRIP_DELAY,
    Plan,
    RolloutResult,
    plan_bounds,
    rollout,
    score,
)
from compskill.tasks.nunchaku._tracking import CatchTracker

__all__ = ["SearchResult", "robust_score", "search_plan"]

SHIFT_MS = 5
COMMAND_NOISE = 0.02  # rad/s, white, on every joint command
N_NOISE = 2  # noisy rollouts per candidate


@dataclass
class SearchResult:
    """The best plan found and how it scored."""

    theta: np.ndarray
    robust: float
    nominal: RolloutResult
    n_candidates: int
    n_rollouts: int
    perturbed_successes: int


def robust_score(
    ph: NunchakuPhysics,
    state: tuple,
    plan: Plan,
    caps: np.ndarray,
    rng: np.random.Generator,
    tracker: CatchTracker | None = None,
) -> tuple[float, RolloutResult, int, int]:
    """Robust score of one plan; returns ``(score, nominal, perturbed successes, rollouts)``.

    Without ``tracker`` the perturbed rollouts replay the nominal commands open loop, as an
    imitator would; with it (a catch by feedback) they run the plan and the tracker again, so
    the catch reacts to the shifted release and the noise as the mentor's would.
    """
    nominal = rollout(ph, state, plan, caps, hold=True, tracker=tracker)
    s = score(nominal, ph.rule.min_flip)
    if not nominal.success:
        return s, nominal, 0, 1
    if tracker is None:
        replay: dict[str, Any] = {
            "commands": nominal.commands,
            "close_step": nominal.close_step,
            "grip_step": nominal.catch_step + GRIP_DELAY,
        }
    else:
        replay = {"tracker": tracker}
    ok = 0
    for shift in (-SHIFT_MS, SHIFT_MS):
        ok += rollout(ph, state, plan, caps, release_shift=shift, **replay).success
    for _ in range(N_NOISE):
        ok += rollout(ph, state, plan, caps, noise=COMMAND_NOISE, rng=rng, **replay).success
    n_pert = 2 + N_NOISE
    return 1.0 + ok / n_pert + 0.5 * min(1.0, nominal.best_slack), nominal, ok, 1 + n_pert


def search_plan(
    ph: NunchakuPhysics,
    state: tuple,
    q0: np.ndarray,
    dq0: np.ndarray,
    caps: np.ndarray,
    library: np.ndarray,
    spread: np.ndarray,
    rng: np.random.Generator,
    *,
    budget: int = 120,
    population: int = 12,
    n_elite: int = 3,
    target: float | None = None,
    tracker: CatchTracker | None = None,
) -> SearchResult:
    """Search for the plan with the best robust score from a trigger snapshot.

    Parameters
    ----------
    ph : NunchakuPhysics
        The mentor's private copy of the physics.
    state : tuple
        Snapshot at the trigger.
    q0, dq0 : ndarray of shape (6,)
        Joint angles and speeds at the trigger.
    caps : ndarray of shape (6,)
        Joint command limits of the style.
    library : ndarray of shape (n_plans, n_params)
        Plans scored first; the best one is the initial mean.
    spread : ndarray of shape (n_params,)
        Initial standard deviations.
    rng : numpy.random.Generator
    budget : int, default 120
        Number of candidates after the library.
    population, n_elite : int
        Cross-entropy method sizes.
    target : float, optional
        Stop early once a candidate reaches this robust score (the maximum is 2.5).
    tracker : CatchTracker, optional
        Catch by feedback (:func:`~compskill.tasks.nunchaku._plan.rollout`): the search then
        shapes the throw for the tracker's catch.
    """
    lo, hi = plan_bounds()
    floor = 0.02 * (hi - lo)
    library = np.atleast_2d(np.asarray(library, dtype=float))
    if library.shape[0] == 0 or library.shape[1] != len(lo):
        raise ValueError(f"library: expected shape (n_plans >= 1, {len(lo)}), got {library.shape}")
    spread = np.asarray(spread, dtype=float).copy()
    n_roll = 0
    best: SearchResult | None = None

    def evaluate(thetas: np.ndarray) -> np.ndarray:
        nonlocal best, n_roll
        scores = np.empty(len(thetas))
        for i, th in enumerate(thetas):
            plan = Plan(th, q0, dq0)
            s, nominal, ok, used = robust_score(ph, state, plan, caps, rng, tracker)
            scores[i] = s
            n_roll += used
            if best is None or s > best.robust:
                best = SearchResult(plan.theta.copy(), s, nominal, 0, 0, ok)
        return scores

    lib = np.clip(library, lo, hi)
    lib_scores = evaluate(lib)
    n_done = len(lib)
    mean = lib[int(np.argmax(lib_scores))]
    while n_done < len(lib) + budget:
        if target is not None and best is not None and best.robust >= target:
            break
        size = min(population, len(lib) + budget - n_done)
        thetas = np.clip(mean + spread * rng.standard_normal((size, len(mean))), lo, hi)
        scores = evaluate(thetas)
        n_done += size
        elite = thetas[np.argsort(scores)[::-1][: min(n_elite, size)]]
        mean = elite.mean(axis=0)
        spread = np.maximum(0.7 * spread + 0.3 * elite.std(axis=0), floor)
    if best is None:  # unreachable: the library holds at least one plan
        raise RuntimeError("search_plan: no candidate was evaluated")
    best.n_candidates = n_done
    best.n_rollouts = n_roll
    return best
