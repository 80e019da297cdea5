"""The safety layer between a policy and the robot: actuator limits and stop conditions.

Every control a policy produces passes through :meth:`SafetyLayer.filter` before it reaches the
robot: it is clipped to the actuator range and, when a rate limit is set, its change per control
period is bounded. Every sensed state passes through :meth:`SafetyLayer.check`, which names the
first variable outside its bounds; the executor then stops the trial (a stop-motion, Section IV).

Both calls run every control tick (1 kHz), so they work on preallocated arrays with no
validation, compiled (:mod:`compskill.runtime._compiled`: 0.5 us a call against 3.3 us in
NumPy); the constructor validates once.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from compskill._validation import as_float_array, check_real

__all__ = ["SafetyLayer", "SafetyLimits"]


@dataclass
class SafetyLimits:
    """Limits the safety layer enforces.

    Parameters
    ----------
    control_low, control_high : array-like of shape (k,)
        Actuator range of each control.
    max_rate : array-like of shape (k,), optional
        Largest change of each control per second (``None``: no rate limit).
    state_bounds : dict of str to (float, float)
        Bounds on named state variables; leaving them stops the trial.
    """

    control_low: np.ndarray
    control_high: np.ndarray
    max_rate: np.ndarray | None = None
    state_bounds: dict[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.control_low = as_float_array(self.control_low, "control_low", ndim=1)
        self.control_high = as_float_array(
            self.control_high, "control_high", shape=self.control_low.shape
        )
        if np.any(self.control_low > self.control_high):
            raise ValueError(
                f"control_low and control_high: expected low <= high, got "
                f"low={self.control_low.tolist()} high={self.control_high.tolist()}"
            )
        if self.max_rate is not None:
            self.max_rate = as_float_array(self.max_rate, "max_rate", shape=self.control_low.shape)
            if np.any(self.max_rate <= 0):
                raise ValueError(f"max_rate: must be > 0, got {self.max_rate.tolist()}")
        bounds = {}
        for name, pair in dict(self.state_bounds).items():
            lo, hi = (float(v) for v in pair)
            if not lo < hi:
                raise ValueError(f"state_bounds.{name}: expected low < high, got ({lo}, {hi})")
            bounds[str(name)] = (lo, hi)
        self.state_bounds = bounds

    @classmethod
    def from_box(cls, space, **kwargs) -> SafetyLimits:
        """Limits from a Gymnasium ``Box`` action space (its low and high)."""
        return cls(np.asarray(space.low, float), np.asarray(space.high, float), **kwargs)

    def to_dict(self) -> dict:
        """A JSON-serialisable form."""
        return {
            "control_low": self.control_low.tolist(),
            "control_high": self.control_high.tolist(),
            "max_rate": None if self.max_rate is None else self.max_rate.tolist(),
            "state_bounds": {k: list(v) for k, v in self.state_bounds.items()},
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> SafetyLimits:
        """Inverse of :meth:`to_dict`."""
        return cls(
            data["control_low"],
            data["control_high"],
            data.get("max_rate"),
            {k: tuple(v) for k, v in data.get("state_bounds", {}).items()},
        )


class SafetyLayer:
    """Clips controls and watches states at the control rate.

    Parameters
    ----------
    limits : SafetyLimits
    state_names : sequence of str
        Names of the state vector's components (bounds refer to them).
    dt : float
        Control period in seconds (for the rate limit).

    Raises
    ------
    ValueError
        If a bounded state variable is not among ``state_names``.
    """

    def __init__(self, limits: SafetyLimits, state_names: Sequence[str], dt: float) -> None:
        self.limits = limits
        self.dt = check_real(dt, "dt", low=0.0, low_open=True)
        names = list(state_names)
        unknown = sorted(set(limits.state_bounds) - set(names))
        if unknown:
            raise ValueError(f"state_bounds: unknown state variables {unknown}; known: {names}")
        self._names = list(limits.state_bounds)
        self._idx = np.array([names.index(n) for n in self._names], dtype=np.intp)
        self._lo = np.array([limits.state_bounds[n][0] for n in self._names])
        self._hi = np.array([limits.state_bounds[n][1] for n in self._names])
        self._low, self._high = limits.control_low, limits.control_high
        self._step = None if limits.max_rate is None else limits.max_rate * self.dt
        self._out = np.zeros_like(self._low)
        self._prev = np.zeros_like(self._low)
        self.n_clipped = 0
        from compskill.runtime import _compiled  # imports Numba

        self._clip, self._first_bad = _compiled.clip_control, _compiled.first_out_of_bounds
        self._rate_step = np.zeros_like(self._low) if self._step is None else self._step

    def reset(self, u0: np.ndarray | None = None) -> None:
        """Forget the previous control (the rate limit starts from ``u0``, default zeros)."""
        self._prev[:] = 0.0 if u0 is None else u0
        self.n_clipped = 0

    def filter(self, u: np.ndarray) -> np.ndarray:
        """Return the control clipped to the actuator range and rate limit.

        The returned array is reused on the next call: copy it to keep it.
        """
        # np.clip(a, lo, hi) is minimum(maximum(a, lo), hi), compiled (module docstring)
        u = np.asarray(u, dtype=np.float64)
        out = self._out
        if self._clip(
            u, self._prev, self._rate_step, self._step is not None, self._low, self._high, out
        ):
            self.n_clipped += 1
        return out

    def check(self, x: np.ndarray) -> str | None:
        """Name the first bounded state variable outside its bounds, or ``None`` if all hold."""
        if not len(self._idx):
            return None
        i = self._first_bad(np.asarray(x, dtype=np.float64), self._idx, self._lo, self._hi)
        if i < 0:
            return None
        v = x[self._idx[i]]
        return f"{self._names[i]}={v:.4g} outside [{self._lo[i]:.4g}, {self._hi[i]:.4g}]"
