"""Practice that moves a reactive GP policy: PoWER in random features of the GP's kernel.

Step 11 of the paper weights up the data of the successful trials, but a reactive policy that
only ever runs its mean never tries anything else, so its data can only confirm it. Here a
reactive policy explores around its mean and learns from what worked:

* **The search space.** The policy runs ``u = (1 + g) f(x) + phi(x) C``: ``f`` is the GP fitted
  on the demonstrations (Eq. (8)), ``g`` a gain per control, ``phi`` are ``D`` random Fourier
  features of the GP's own squared-exponential kernel (Eq. (5); Rahimi and Recht, 2007) and
  ``C`` (``D`` by the number of controls) their weights; ``g`` and ``C`` are 0 at first. The
  gain moves the whole learned motion at once (more or less force than the demonstrations
  averaged); a random ``C`` is a draw of a smooth function with the kernel's length scales.
  Both are structured exploration in the space of policies (as PoWER perturbs a motion
  primitive's parameters), not white noise per tick, which the robot's dynamics would
  average away.
* **Exploring.** Each practice trial explores (with probability ``1 - exploit``) with its own
  ``g_i = g + N(0, gain^2)`` and ``C_i = C + eps_i``, ``eps_i ~ N(0, s^2)`` per entry, where
  ``s`` makes the correction's standard deviation ``scale`` times the GP prior's; the other
  trials run ``g`` and ``C`` themselves and grade the skill as it stands. The draws come
  from the experiment seed by trial index.
* **Gains as arms** (``exploration.gains``). Where the success is not smooth in the gain (on
  the pendulum's sets it is not: ``docs/practice.md``), a Gaussian step around ``g`` stalls
  between a good gain and a bad one. Given a list of gains, an exploring trial instead runs
  one of them, drawn by Thompson sampling (Beta posteriors on each arm's rewards, a reward
  ``R`` in [0, 2] counting ``R / 2`` successes and ``1 - R / 2`` failures, so the critic's
  per-transition scores still credit the policy), and after each refit ``g`` becomes the arm
  of the best posterior mean (:func:`~compskill.learning.bandit.best_arm`); the trials
  that do not explore run it, and count for it.
* **Learning (reward-weighted regression).** Each trial gives each explored policy a reward
  ``R = graded success + the critic's mean score of the policy's transitions`` in that
  trial, so a trial that failed later still credits a policy whose transitions did their part
  (per-transition credit). After each batch, PoWER's update (Kober and Peters, 2009) moves the
  weights to the reward-weighted mean of the best ``n_best`` trials so far (importance
  sampling over every try): ``C <- C + sum_i R_i (C_i - C) / sum_i R_i``, and so ``g``.

The demonstrations' GP stays as fitted (credit still reweights its data); trial data do not
join an exploring policy's GP, whose improvement is the correction. Every try (its weights,
its seed, whether it explored, its reward) is part of the practice state and is
checkpointed, so a resumed run reaches the same result.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from compskill._validation import check_int, check_real
from compskill.learning.bandit import best_arm

__all__ = ["N_FEATURES", "ResidualSearch", "check_residual"]

#: Random features ``D`` of a policy's correction.
N_FEATURES = 64


def check_residual(
    residual: dict[str, Any], n_inputs: int, n_controls: int, name: str = "residual"
) -> dict[str, np.ndarray]:
    """``residual`` (``x_mean``, ``denom``, ``W``, ``b``, ``C``, ``g``) as float arrays of
    consistent shapes for a policy of ``n_inputs`` inputs and ``n_controls`` controls.

    Raises
    ------
    ValueError
        If a part is missing, not finite, or of the wrong shape (the message names it).
    """
    keys = ("x_mean", "denom", "W", "b", "C", "g")
    if not isinstance(residual, dict) or set(residual) != set(keys):
        got = sorted(residual) if isinstance(residual, dict) else type(residual).__name__
        raise ValueError(f"{name}: expected the parts {list(keys)}, got {got}")
    out = {}
    for k in keys:
        try:
            out[k] = np.asarray(residual[k], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name}.{k}: expected numbers") from None
        if not np.all(np.isfinite(out[k])):
            raise ValueError(f"{name}.{k}: expected finite numbers")
    D = out["b"].shape[0] if out["b"].ndim == 1 else -1
    shapes = {
        "x_mean": (n_inputs,),
        "denom": (n_inputs,),
        "W": (n_inputs, D),
        "b": (D,),
        "C": (D, n_controls),
        "g": (n_controls,),
    }
    for k, shape in shapes.items():
        if out[k].shape != shape or D < 1:
            raise ValueError(f"{name}.{k}: expected shape {shape}, got {out[k].shape}")
    if np.any(out["denom"] <= 0):
        raise ValueError(f"{name}.denom: expected positive numbers")
    return out


def _check_arms(gains: Any) -> np.ndarray:
    """``gains`` as a float array of distinct gains > -1 with 0 among them (or empty)."""
    arms = np.asarray(gains, dtype=float).reshape(-1)
    if len(arms) and (
        not np.all(np.isfinite(arms))
        or np.any(arms <= -1.0)
        or not np.any(arms == 0.0)
        or len(np.unique(arms)) != len(arms)
    ):
        raise ValueError(f"gains: expected distinct numbers > -1 with 0 among them, got {arms}")
    return arms


@dataclass
class ResidualSearch:
    """One reactive policy's correction and its tries (see the module docstring).

    Attributes
    ----------
    x_mean, denom : ndarray of shape (m,)
        The features' input offset and scale.
    W : ndarray of shape (m, D)
    b : ndarray of shape (D,)
        The random features ``cos(((x - x_mean) / denom) W + b)``.
    C : ndarray of shape (D, k)
        The learned weights.
    g : ndarray of shape (k,)
        The learned gain.
    sd : ndarray of shape (k,)
        Standard deviation of each explored weight, by control.
    sd_gain : float
        Standard deviation of the explored gain.
    arms : ndarray of shape (n_arms,)
        The gains searched as a bandit (empty: ``g`` explores by Gaussian steps).
    tries : dict of int to dict
        By trial index: ``seed``, ``g`` and ``C`` (what it ran), ``explored`` (bool),
        ``arm`` (the index of the gain it ran among ``arms``, or None) and ``reward`` (None
        until graded, or when none of the policy's transitions ran).
    """

    x_mean: np.ndarray
    denom: np.ndarray
    W: np.ndarray
    b: np.ndarray
    C: np.ndarray
    g: np.ndarray
    sd: np.ndarray
    sd_gain: float
    arms: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tries: dict[int, dict[str, Any]] = field(default_factory=dict)

    @classmethod
    def create(
        cls,
        gp: Any,
        n_controls: int,
        scale: float,
        gain: float,
        rng: np.random.Generator,
        n_features: int = N_FEATURES,
        gains: tuple[float, ...] | np.ndarray = (),
    ) -> ResidualSearch:
        """A search around fitted GP ``gp`` with gain and weights 0 and features drawn from
        ``rng``; ``gain`` is the explored gain's standard deviation, ``gains`` the arms of a
        gain bandit instead (each > -1, 0 among them; empty: none).

        The features are those of ``gp``'s kernel ``sigma^2 exp(-|z - z'|^2 / l^2)`` on its
        standardised inputs ``z``: with ``q = z / l``, ``W ~ N(0, 2 I)`` (the kernel's spectral
        density) and ``b ~ U(0, 2 pi)``; ``cos(q W + b)`` has variance 1/2 per feature, so
        ``sd = scale * sigma * y_scale * sqrt(2 / D)`` gives the explored correction the
        standard deviation ``scale`` times the prior's, control by control.
        """
        check_int(n_controls, "n_controls", low=1)
        check_real(scale, "scale", low=0.0)
        check_real(gain, "gain", low=0.0)
        D = check_int(n_features, "n_features", low=1)
        arms = _check_arms(gains)
        x_mean = np.asarray(gp.X_mean_, dtype=float).copy()
        m = len(x_mean)
        denom = np.asarray(gp.X_scale_, dtype=float) * np.broadcast_to(
            np.asarray(gp.length_scale_, dtype=float), (m,)
        )
        amplitude = float(gp.sigma_) * np.broadcast_to(
            np.asarray(gp.y_scale_, dtype=float), (n_controls,)
        )
        return cls(
            x_mean=x_mean,
            denom=np.array(denom, dtype=float),
            W=rng.normal(0.0, np.sqrt(2.0), size=(m, D)),
            b=rng.uniform(0.0, 2.0 * np.pi, size=D),
            C=np.zeros((D, n_controls)),
            g=np.zeros(n_controls),
            sd=scale * amplitude * np.sqrt(2.0 / D),
            sd_gain=float(gain),
            arms=arms,
        )

    def arm_counts(self) -> np.ndarray:
        """Each gain arm's graded ``[successes, failures]``, shape (n_arms, 2): a try of reward
        ``R`` counts ``R / 2`` and ``1 - R / 2``."""
        counts = np.zeros((len(self.arms), 2))
        for t in self.tries.values():
            if t.get("arm") is not None and t["reward"] is not None:
                r = min(float(t["reward"]) / 2.0, 1.0)
                counts[int(t["arm"])] += (r, 1.0 - r)
        return counts

    def _arm_of(self, g: np.ndarray) -> int | None:
        hit = np.flatnonzero(np.all(np.isclose(g[None, :], self.arms[:, None]), axis=1))
        return int(hit[0]) if len(hit) else None

    def draw(self, index: int, seed: int, explore: bool, rng: np.random.Generator) -> None:
        """Trial ``index``'s gain and weights: ``g`` and ``C``, plus draws from ``rng`` if it
        explores (the gain: a Thompson draw among the arms, when there are arms)."""
        g, C = self.g.copy(), self.C.copy()
        if explore:
            if len(self.arms):
                counts = self.arm_counts()
                theta = rng.beta(1.0 + counts[:, 0], 1.0 + counts[:, 1])
                g = np.full_like(g, self.arms[int(np.argmax(theta))])
            else:
                g += self.sd_gain * rng.standard_normal(g.shape)
            if np.any(self.sd):
                C += self.sd * rng.standard_normal(C.shape)
        self.tries[int(index)] = {
            "seed": int(seed),
            "g": g,
            "C": C,
            "explored": bool(explore),
            "arm": self._arm_of(g) if len(self.arms) else None,
            "reward": None,
        }

    def reward(self, index: int, value: float | None) -> None:
        """Trial ``index``'s reward (>= 0; None: the policy did not run in it)."""
        if value is not None:
            value = check_real(value, "reward", low=0.0)
        self.tries[int(index)]["reward"] = value

    def update(self, n_best: int) -> bool:
        """PoWER: move ``C`` (and ``g``, without arms) to the reward-weighted mean of the best
        ``n_best`` tries; with arms, ``g`` becomes the arm of the best posterior mean.

        Returns
        -------
        bool
            Whether ``g`` or ``C`` changed.
        """
        check_int(n_best, "n_best", low=1)
        g_old = self.g.copy()
        if len(self.arms):
            best_gain = best_arm(self.arm_counts())
            if best_gain is not None:
                self.g = np.full_like(self.g, self.arms[best_gain])
        graded = [(t["reward"], -i) for i, t in self.tries.items() if t["reward"]]
        if not graded:
            return bool(np.any(self.g != g_old))
        best = [self.tries[-i] for _, i in sorted(graded, reverse=True)[:n_best]]
        R = np.array([t["reward"] for t in best])
        if not len(self.arms):
            self.g = self.g + sum(t["reward"] * (t["g"] - self.g) for t in best) / R.sum()
        step_C = sum(t["reward"] * (t["C"] - self.C) for t in best) / R.sum()
        self.C = self.C + step_C
        return bool(np.any(self.g != g_old) or np.any(step_C))

    def seeds(self, indices: list[int]) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """The gain and weights the explored trials among ``indices`` run, by trial seed."""
        out = {}
        for i in indices:
            t = self.tries.get(int(i))
            if t is not None and t["explored"]:
                out[t["seed"]] = (t["g"], t["C"])
        return out

    def residual(self) -> dict[str, np.ndarray]:
        """The learned correction (``x_mean``, ``denom``, ``W``, ``b``, ``C``, ``g``)."""
        return {
            "x_mean": self.x_mean,
            "denom": self.denom,
            "W": self.W,
            "b": self.b,
            "C": self.C.copy(),
            "g": self.g.copy(),
        }

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict (floats round-trip exactly through JSON)."""
        return {
            "x_mean": self.x_mean.tolist(),
            "denom": self.denom.tolist(),
            "W": self.W.tolist(),
            "b": self.b.tolist(),
            "C": self.C.tolist(),
            "g": self.g.tolist(),
            "sd": self.sd.tolist(),
            "sd_gain": self.sd_gain,
            "arms": self.arms.tolist(),
            "tries": {
                str(i): {**t, "g": t["g"].tolist(), "C": t["C"].tolist()}
                for i, t in self.tries.items()
            },
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ResidualSearch:
        """The search :meth:`to_dict` wrote.

        Raises
        ------
        ValueError
            If its arrays are malformed (the message names the part).
        KeyError
            If a part is missing.
        """
        parts = {k: d[k] for k in ("x_mean", "denom", "W", "b", "C", "g")}
        m = len(np.atleast_1d(parts["x_mean"]))
        k = len(np.atleast_1d(parts["g"]))
        r = check_residual(parts, m, k, "residual search")
        return cls(
            **r,
            sd=np.array(d["sd"], dtype=float),
            sd_gain=float(d["sd_gain"]),
            arms=_check_arms(d.get("arms", ())),  # saved before gain arms existed: none
            tries={
                int(i): {
                    **t,
                    "g": np.array(t["g"], dtype=float),
                    "C": np.array(t["C"], dtype=float),
                }
                for i, t in d["tries"].items()
            },
        )
