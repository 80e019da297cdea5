"""Motion primitives: contextual policies whose transition parameters drive a motion.

A contextual policy (the second policy form beside the paper's per-tick GP of Eq. (8), for
short ballistic phases) maps the state at which its transition fires to the parameters
``theta`` of that transition's motion, once, and then executes the motion they describe. The
default form, :class:`~compskill.runtime.policy.ContextualPolicy`, takes ``theta`` to be the
controls at fixed knots and interpolates them in time. A :class:`MotionPrimitive` gives
``theta`` another meaning: the parameters of a motion that a controller tracks on the sensed
state, such as the nunchaku mentor's release plan (release and close delays and fist-pose
knots, :mod:`compskill.tasks.nunchaku.primitive`). The knots form cannot carry a motion
whose timing must be exact to a millisecond, because it interpolates the hand command between
knots 30-40 ms apart (``docs/nunchaku_lfd.md``).

The demonstrations must record the parameters they used: a demonstration's
``extras[primitive.extras_key]`` holds them at the step where the transition started (the
learner's training rows), and the executor writes the parameters a policy chose into the
trial's ``extras`` under the same key, so that successful trials can join the data.

A primitive is found by reference, ``"module:attr"`` of a :class:`MotionPrimitive` subclass
or instance, which a task names and a learned skill stores, so that any worker process (forked,
spawned or on a Ray node) finds it by importing it; primitives registered in this process by
name (:func:`register_primitive`) are found too.
"""

from __future__ import annotations

import importlib
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence

import numpy as np

from compskill._validation import check_int

__all__ = [
    "Motion",
    "MotionPrimitive",
    "PrimitivePolicy",
    "get_primitive",
    "primitive_names",
    "register_primitive",
]

#: ``motion(x, tau) -> control``: a started motion, called every tick.
Motion = Callable[[np.ndarray, float], np.ndarray]


class MotionPrimitive(ABC):
    """A motion family of fixed parameter names.

    Subclasses set :attr:`name`, :attr:`param_names`, :attr:`extras_key` and
    :attr:`n_controls` and implement :meth:`start`.
    """

    #: Registry name (stored in a learned skill).
    name: str = ""
    #: Names of the parameters, in order.
    param_names: tuple[str, ...] = ()
    #: Key of ``Demonstration.extras`` / ``TrialResult.extras`` that carries the parameters.
    extras_key: str = ""
    #: Length of the control vector the motion returns.
    n_controls: int = 0

    @property
    def exemplar_key(self) -> str:
        """Key of ``TrialResult.extras`` holding an exploring policy's drawn exemplar."""
        return f"{self.extras_key}_exemplar"

    @property
    def n_params(self) -> int:
        """Number of parameters."""
        return len(self.param_names)

    def check_params(self, theta: np.ndarray) -> np.ndarray:
        """``theta`` as a float vector of :attr:`n_params` finite numbers.

        Raises
        ------
        ValueError
            If its shape is wrong or a value is not finite.
        """
        theta = np.asarray(theta, dtype=float).reshape(-1)
        if theta.shape != (self.n_params,):
            raise ValueError(
                f"theta: expected {self.n_params} parameters of primitive {self.name!r} "
                f"({list(self.param_names)}), got shape {theta.shape}"
            )
        if not np.all(np.isfinite(theta)):
            raise ValueError(f"theta: expected finite parameters of primitive {self.name!r}")
        return theta

    @abstractmethod
    def start(self, theta: np.ndarray, x: np.ndarray, state_names: Sequence[str]) -> Motion:
        """The motion of parameters ``theta`` started from the full sensed state ``x``."""


_PRIMITIVES: dict[str, MotionPrimitive] = {}


def register_primitive(primitive: MotionPrimitive) -> None:
    """Make ``primitive`` available to :func:`get_primitive` by its name.

    Raises
    ------
    TypeError
        If it is not a :class:`MotionPrimitive`.
    ValueError
        If its name, parameter names, extras key or control count is missing.
    """
    if not isinstance(primitive, MotionPrimitive):
        raise TypeError(f"primitive: expected a MotionPrimitive, got {type(primitive).__name__}")
    if not primitive.name or not primitive.extras_key or not primitive.param_names:
        raise ValueError(
            "primitive: expected a non-empty name, extras_key and param_names, got "
            f"{primitive.name!r}, {primitive.extras_key!r}, {primitive.param_names!r}"
        )
    check_int(primitive.n_controls, "primitive.n_controls", low=1)
    _PRIMITIVES[primitive.name] = primitive


def primitive_names() -> list[str]:
    """Names of the registered primitives."""
    return sorted(_PRIMITIVES)


def get_primitive(name: str) -> MotionPrimitive:
    """The primitive ``name``: a reference ``"module:attr"`` to a :class:`MotionPrimitive`
    subclass (instantiated without arguments) or instance, or a name registered in this
    process.

    Raises
    ------
    ValueError
        If the reference does not import or no primitive of that name is registered.
    TypeError
        If the reference is not a motion primitive.
    """
    if name in _PRIMITIVES:
        return _PRIMITIVES[name]
    if not isinstance(name, str) or ":" not in name:
        raise ValueError(
            f"primitive: unknown motion primitive {name!r}; expected 'module:attr' or one of "
            f"the registered {primitive_names()}"
        )
    module_name, _, attr = name.partition(":")
    try:
        found = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"primitive {name!r}: cannot import it ({exc})") from exc
    if isinstance(found, type) and issubclass(found, MotionPrimitive):
        found = found()
    if not isinstance(found, MotionPrimitive):
        raise TypeError(f"primitive {name!r}: expected a MotionPrimitive, got {found!r}")
    register_primitive(found)
    _PRIMITIVES[name] = found
    return found


class PrimitivePolicy:
    """At the start, ``theta = g(x_start)``; then the primitive's motion from that state.

    Parameters
    ----------
    g : callable
        Maps the (selected) state at the start, shape (m,), to the primitive's parameters.
    primitive : MotionPrimitive
    state_names : sequence of str
        Names of the full state vector the executor passes (the motion may read any of them).
    input_index : sequence of int, optional
        Columns of the state ``g`` reads (default: all).
    exemplars : array-like of shape (E, n_params), optional
        Exploration in practice: each start tries one row in place of ``g``'s prediction,
        chosen by Thompson sampling (the largest of one ``Beta(alpha_e, beta_e)`` draw per
        row), plus Gaussian noise of standard deviation ``noise``; the draws come from the
        generator given to :meth:`reset`.
    alpha, beta : array-like of shape (E,), optional
        The Beta parameters of each exemplar (default 1: uniform).
    noise : array-like of shape (n_params,), optional
        Standard deviation of the noise on each parameter (default none).

    Attributes
    ----------
    params : ndarray or None
        The parameters chosen at the last start (the executor records them in the trial's
        ``extras[primitive.extras_key]``).
    exemplar : int or None
        The exemplar drawn at the last start (recorded in ``extras[primitive.exemplar_key]``).
    """

    form = "contextual"

    def __init__(
        self,
        g: Callable[[np.ndarray], np.ndarray],
        primitive: MotionPrimitive,
        state_names: Sequence[str],
        input_index: Sequence[int] | None = None,
        *,
        exemplars: np.ndarray | None = None,
        alpha: np.ndarray | None = None,
        beta: np.ndarray | None = None,
        noise: np.ndarray | None = None,
    ) -> None:
        if not isinstance(primitive, MotionPrimitive):
            raise TypeError(
                f"primitive: expected a MotionPrimitive, got {type(primitive).__name__}"
            )
        self.g = g
        self.primitive = primitive
        self.extras_key = primitive.extras_key
        self.exemplar_key = primitive.exemplar_key
        self.n_controls = primitive.n_controls
        self.state_names = tuple(state_names)
        self.input_index = None if input_index is None else np.asarray(input_index, dtype=np.intp)
        self.exemplars = self.alpha = self.beta = self.noise = None
        if exemplars is not None:
            ex = np.asarray(exemplars, dtype=float)
            if ex.ndim != 2 or ex.shape[0] < 1 or ex.shape[1] != primitive.n_params:
                raise ValueError(
                    f"exemplars: expected shape (E >= 1, {primitive.n_params}), got {ex.shape}"
                )
            ab = []
            for name, v in (("alpha", alpha), ("beta", beta)):
                v = np.ones(len(ex)) if v is None else np.asarray(v, dtype=float)
                if v.shape != (len(ex),) or not np.all(v > 0):
                    raise ValueError(f"{name}: expected {len(ex)} positive numbers, got {v}")
                ab.append(v)
            sd = np.zeros(primitive.n_params) if noise is None else np.asarray(noise, float)
            if sd.shape != (primitive.n_params,) or np.any(sd < 0):
                raise ValueError(
                    f"noise: expected {primitive.n_params} non-negative deviations, got {sd}"
                )
            self.exemplars, self.noise = ex, sd
            self.alpha, self.beta = ab
        self.params: np.ndarray | None = None
        self.exemplar: int | None = None
        self._rng: np.random.Generator | None = None
        self._motion: Motion | None = None

    def reset(self, rng: np.random.Generator) -> None:
        """Start a trial: the generator of this trial's exemplar draws."""
        self._rng = rng

    def start(self, x: np.ndarray, t: float) -> None:
        """Choose the parameters from the state at which the transition fired."""
        if self.exemplars is None:
            theta = self.g(x if self.input_index is None else x[self.input_index])
        else:
            if self._rng is None:
                raise RuntimeError("PrimitivePolicy: exploring needs reset(rng) before start()")
            self.exemplar = int(np.argmax(self._rng.beta(self.alpha, self.beta)))
            theta = self.exemplars[self.exemplar] + self.noise * self._rng.standard_normal(
                len(self.noise)
            )
        self.params = self.primitive.check_params(theta)
        self._motion = self.primitive.start(self.params, x, self.state_names)

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        if self._motion is None:
            raise RuntimeError("PrimitivePolicy: call start() before the first control")
        return self._motion(x, tau)
