"""The settings a skill's trials run with, apart from its net and policies.

:class:`RuntimeSettings` holds every option of :class:`~compskill.runtime.executor.SkillExecutor`
that shapes a trial (the decision period, the trial length, the idle control, which motions go
on while the net waits, the environment's reset options) and the
:class:`~compskill.runtime.safety.SafetyLimits` of the safety layer. A learned skill saves them
beside its net, so that a reloaded skill runs the trials it was practised and evaluated with
(:class:`compskill.learning.LearnedSkill`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from compskill._validation import as_float_array, check_real
from compskill.runtime.safety import SafetyLimits

__all__ = ["RuntimeSettings"]

_FIELDS = (
    "decision_period",
    "max_seconds",
    "idle_control",
    "continue_motion",
    "reset_options",
    "safety",
)


@dataclass(frozen=True)
class RuntimeSettings:
    """The executor options a skill's trials run with.

    Parameters
    ----------
    decision_period : float, default 0.01
        Seconds between decision epochs while the net waits in a place.
    max_seconds : float, default 30.0
        Trial length limit in seconds.
    idle_control : tuple of float, optional
        The control while no action runs (``None``: the task's, zeros where it has none).
    continue_motion : bool or tuple of str, default False
        Whether (or for which policies) an action's motion goes on while the net waits.
    reset_options : dict, optional
        The ``env.reset(options=...)`` of every trial (JSON-serialisable to be saved;
        ``None``: the task's).
    safety : SafetyLimits, optional
        The safety layer's limits (``None``: the task's limits of the environment at hand).

    Raises
    ------
    ValueError
        If ``decision_period`` or ``max_seconds`` is not a positive number.
    TypeError
        If ``continue_motion`` is neither a bool nor policy names, ``reset_options`` not a
        mapping, or ``safety`` not a ``SafetyLimits``.
    """

    decision_period: float = 0.01
    max_seconds: float = 30.0
    idle_control: tuple[float, ...] | None = None
    continue_motion: bool | tuple[str, ...] = False
    reset_options: dict[str, Any] | None = None
    safety: SafetyLimits | None = None

    def __post_init__(self) -> None:
        for name in ("decision_period", "max_seconds"):
            value = check_real(getattr(self, name), name, low=0.0, low_open=True)
            object.__setattr__(self, name, value)
        if self.idle_control is not None:
            idle = as_float_array(self.idle_control, "idle_control", ndim=1)
            object.__setattr__(self, "idle_control", tuple(float(v) for v in idle))
        motion = self.continue_motion
        if not isinstance(motion, bool):
            if not isinstance(motion, (list, tuple)) or not all(isinstance(p, str) for p in motion):
                raise TypeError(
                    f"continue_motion: expected a bool or a list of policy names, got {motion!r}"
                )
            object.__setattr__(self, "continue_motion", tuple(motion))
        if self.reset_options is not None:
            if not isinstance(self.reset_options, Mapping):
                raise TypeError(
                    f"reset_options: expected a mapping or None, got {self.reset_options!r}"
                )
            object.__setattr__(self, "reset_options", dict(self.reset_options))
        if self.safety is not None and not isinstance(self.safety, SafetyLimits):
            raise TypeError(
                f"safety: expected SafetyLimits or None, got {type(self.safety).__name__}"
            )

    def executor_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`compskill.learning.skill.build_executor`; a setting left
        ``None`` is left out, so the task's own applies."""
        return {name: getattr(self, name) for name in _FIELDS if getattr(self, name) is not None}

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable form (floats round-trip exactly)."""
        out = {name: getattr(self, name) for name in _FIELDS}
        out["idle_control"] = None if self.idle_control is None else list(self.idle_control)
        if not isinstance(self.continue_motion, bool):
            out["continue_motion"] = list(self.continue_motion)
        out["safety"] = None if self.safety is None else self.safety.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RuntimeSettings:
        """Inverse of :meth:`to_dict`.

        Raises
        ------
        ValueError
            If ``data`` has a key that is not a setting, or misses one.
        """
        unknown = sorted(set(data) - set(_FIELDS))
        missing = [name for name in _FIELDS if name not in data]
        if unknown or missing:
            raise ValueError(
                f"runtime settings: expected the keys {list(_FIELDS)}, got unknown {unknown} "
                f"and missing {missing}"
            )
        motion = data["continue_motion"]
        return cls(
            decision_period=data["decision_period"],
            max_seconds=data["max_seconds"],
            idle_control=data["idle_control"],
            continue_motion=motion if isinstance(motion, bool) else tuple(motion),
            reset_options=data["reset_options"],
            safety=None if data["safety"] is None else SafetyLimits.from_dict(data["safety"]),
        )
