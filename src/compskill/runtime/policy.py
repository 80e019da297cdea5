"""Transition policies: the one interface through which the executor drives the robot.

docs/design.md ("Policies: two forms") fixes two forms, both regressions from state to control:

* **reactive** (the paper's Eq. (8)): the control at every tick is a function of the current
  sensed state, ``u = f(x)``. Right for feedback phases (swinging, balancing).
* **contextual**: when the transition fires, a regression maps the state at that moment to the
  parameters of the whole motion (here: the control at ``K`` knots over the action's horizon);
  the executor then tracks that motion, ``u(tau) = interp(tau; knots)``. Right for short
  ballistic phases (release, catch) where per-step imitation fails.

The executor sees both alike: ``start(x, t)`` when the transition fires, then
``__call__(x, tau) -> u`` every tick, ``tau`` the time since the start. Calls run at 1 kHz: they
do no validation and reuse preallocated buffers (the returned array is overwritten by the next
call).
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from compskill._validation import as_float_array, check_int

__all__ = [
    "ContextualPolicy",
    "FunctionPolicy",
    "HoldPolicy",
    "ReactivePolicy",
    "ResidualReactivePolicy",
    "TransitionPolicy",
]


@runtime_checkable
class TransitionPolicy(Protocol):
    """What the executor calls: ``start`` when the transition fires, then once per tick."""

    n_controls: int

    def start(self, x: np.ndarray, t: float) -> None:
        """The transition fired at time ``t`` in state ``x``."""

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        """The control at time ``tau`` since the start, in state ``x``."""


def _indices(input_index: Sequence[int] | None, name: str) -> np.ndarray | None:
    if input_index is None:
        return None
    idx = np.asarray(input_index)
    if idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer) or len(idx) == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D sequence of column indices, got {idx}")
    return idx.astype(np.intp)


class ReactivePolicy:
    """``u = f(x[input_index])`` every tick (Eq. (8)).

    Parameters
    ----------
    f : callable
        Maps a 1-D input of shape (m,) to a control of shape (n_controls,), e.g. a compiled GP.
    n_controls : int
    input_index : sequence of int, optional
        Columns of the state the regression reads (default: all).
    """

    form = "reactive"

    def __init__(
        self,
        f: Callable[[np.ndarray], np.ndarray],
        n_controls: int,
        input_index: Sequence[int] | None = None,
    ) -> None:
        self.f = f
        self.n_controls = check_int(n_controls, "n_controls", low=1)
        self.input_index = _indices(input_index, "input_index")

    def start(self, x: np.ndarray, t: float) -> None:
        """Reactive policies keep no state between ticks."""

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        return self.f(x if self.input_index is None else x[self.input_index])


class ResidualReactivePolicy(ReactivePolicy):
    """A reactive policy with a learned gain and a correction in random features of its kernel.

    ``u = (1 + g) f(x) + cos(q W + b) C`` with ``q = (x - x_mean) / denom``: ``f`` is the GP
    fitted on the demonstrations (Eq. (8)), ``g`` a gain per control and the last term a
    linear function of ``D`` random Fourier features of the GP's squared-exponential kernel
    (Eq. (5); Rahimi and Recht, 2007), so that a random ``C`` is a draw of a smooth function
    with the kernel's length scales. Practice explores and learns ``g`` and ``C``
    (:mod:`compskill.learning.policy_search`, PoWER's reward-weighted update); a trial that
    explores runs its own (``tries``, by trial seed), every other trial the learned ones.
    Written by hand: no library evaluates such a correction cheaply enough for a 1 kHz loop
    (this adds three small products per tick).

    Parameters
    ----------
    f, n_controls, input_index
        As for :class:`ReactivePolicy`.
    x_mean, denom : array-like of shape (m,)
        The features' input offset and scale (the GP's standardisation times its length
        scale).
    W : array-like of shape (m, D)
    b : array-like of shape (D,)
    C : array-like of shape (D, n_controls)
        The learned weights of the features.
    g : array-like of shape (n_controls,)
        The learned gain.
    tries : dict of int to (g, C), optional
        Gain and weights to run instead of ``g`` and ``C`` in the trials of these seeds
        (exploration).

    Attributes
    ----------
    explored : float
        1 in a trial that runs explored weights (its seed is in ``tries``), else 0.
    """

    def __init__(
        self,
        f: Callable[[np.ndarray], np.ndarray],
        n_controls: int,
        input_index: Sequence[int] | None = None,
        *,
        x_mean: Sequence[float],
        denom: Sequence[float],
        W: np.ndarray,
        b: Sequence[float],
        C: np.ndarray,
        g: Sequence[float],
        tries: dict[int, tuple[np.ndarray, np.ndarray]] | None = None,
    ) -> None:
        super().__init__(f, n_controls, input_index)
        self.x_mean = as_float_array(x_mean, "x_mean", ndim=1)
        m = len(self.x_mean)
        self.denom = as_float_array(denom, "denom", shape=(m,))
        if np.any(self.denom <= 0):
            raise ValueError(f"denom: expected positive numbers, got {self.denom}")
        self.W = as_float_array(W, "W", ndim=2)
        if self.W.shape[0] != m:
            raise ValueError(f"W: expected {m} rows (one per input), got {self.W.shape}")
        D = self.W.shape[1]
        self.b = as_float_array(b, "b", shape=(D,))
        self.C = as_float_array(C, "C", shape=(D, self.n_controls))
        self.g = as_float_array(g, "g", shape=(self.n_controls,))
        self.tries = {
            int(k): (
                as_float_array(v[0], f"tries[{k}] gain", shape=(self.n_controls,)),
                as_float_array(v[1], f"tries[{k}] weights", shape=(D, self.n_controls)),
            )
            for k, v in (tries or {}).items()
        }
        self.explored = 0.0
        self._C, self._gain = self.C, 1.0 + self.g
        self._q = np.empty(m)
        self._phase = np.empty(D)
        self._u = np.empty(self.n_controls)

    def choose(self, seed: int) -> None:
        """Start the trial of ``seed``: its explored gain and weights if it has some, else the
        learned ones."""
        tried = self.tries.get(int(seed))
        self.explored = 0.0 if tried is None else 1.0
        g, self._C = (self.g, self.C) if tried is None else tried
        self._gain = 1.0 + g

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        z = x if self.input_index is None else x[self.input_index]
        u = np.multiply(self.f(z), self._gain, out=self._u)
        q = np.subtract(z, self.x_mean, out=self._q)
        np.divide(q, self.denom, out=q)
        phase = np.dot(q, self.W, out=self._phase)
        np.add(phase, self.b, out=phase)
        np.cos(phase, out=phase)
        return np.add(u, phase @ self._C, out=self._u)


class ContextualPolicy:
    """At the start, ``theta = g(x_start)``: the control at knots; then interpolate in time.

    Parameters
    ----------
    g : callable
        Maps the (selected) state at the start, shape (m,), to ``K * n_controls`` numbers: the
        control at each knot, knot-major (``theta.reshape(K, n_controls)``).
    knot_times : array-like of shape (K,)
        Increasing times since the start of the knots; the control is linearly interpolated
        between them and held after the last.
    n_controls : int
    input_index : sequence of int, optional
        Columns of the state ``g`` reads (default: all).
    """

    form = "contextual"

    def __init__(
        self,
        g: Callable[[np.ndarray], np.ndarray],
        knot_times: Sequence[float],
        n_controls: int,
        input_index: Sequence[int] | None = None,
    ) -> None:
        self.g = g
        self.knot_times = as_float_array(knot_times, "knot_times", ndim=1)
        if len(self.knot_times) < 1 or np.any(np.diff(self.knot_times) <= 0):
            raise ValueError("knot_times: expected a non-empty strictly increasing sequence")
        self.n_controls = check_int(n_controls, "n_controls", low=1)
        self.input_index = _indices(input_index, "input_index")
        self._knots = np.zeros((len(self.knot_times), self.n_controls))
        self._steps = np.zeros((max(len(self.knot_times) - 1, 0), self.n_controls))
        self._out = np.zeros(self.n_controls)
        # plain floats for the per-tick look-up (bisect on a list: a fifth of searchsorted's
        # cost on a 300-knot swing)
        self._kt = self.knot_times.tolist()
        self._dt = np.diff(self.knot_times).tolist()

    def start(self, x: np.ndarray, t: float) -> None:
        """Plan the motion from the state at which the transition fired."""
        theta = self.g(x if self.input_index is None else x[self.input_index])
        self._knots[:] = np.reshape(theta, self._knots.shape)
        np.subtract(self._knots[1:], self._knots[:-1], out=self._steps)

    @property
    def knots(self) -> np.ndarray:
        """The planned control at each knot, shape (K, n_controls) (a copy)."""
        return self._knots.copy()

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        kt = self._kt
        if tau <= kt[0]:
            self._out[:] = self._knots[0]
        elif tau >= kt[-1]:
            self._out[:] = self._knots[-1]
        else:
            i = bisect.bisect_left(kt, tau) - 1
            a = (tau - kt[i]) / self._dt[i]
            np.multiply(self._steps[i], a, out=self._out)
            self._out += self._knots[i]
        return self._out


class HoldPolicy:
    """A constant control, for instantaneous or waiting transitions (e.g. start of motion)."""

    form = "hold"

    def __init__(self, value: Sequence[float]) -> None:
        self._value = as_float_array(value, "value", ndim=1, copy=True)
        self.n_controls = len(self._value)

    def start(self, x: np.ndarray, t: float) -> None:
        """Nothing to plan."""

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        return self._value


class FunctionPolicy:
    """Wrap a plain function ``f(x, tau) -> u`` (scripted controllers, tests)."""

    form = "function"

    def __init__(self, f: Callable[[np.ndarray, float], np.ndarray], n_controls: int) -> None:
        self.f = f
        self.n_controls = check_int(n_controls, "n_controls", low=1)

    def start(self, x: np.ndarray, t: float) -> None:
        """Nothing to plan."""

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        return np.asarray(self.f(x, tau), dtype=float)
