"""The audit log of an adaptive Petri net: one record per adaptation."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

__all__ = ["ACTIONS", "AdaptationRecord"]

ACTIONS = (
    "decay",
    "update_condition",
    "reset_fire_prob",
    "set_fire_prob",
    "set_condition",
    "set_duration",
    "add_place",
    "drop_place",
    "add_transition",
    "drop_transition",
)


def _plain(value: Any, name: str) -> Any:
    try:
        return json.loads(json.dumps(value))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected a JSON-serialisable value, got {value!r}") from exc


@dataclass(frozen=True)
class AdaptationRecord:
    """One entry of the audit log.

    Parameters
    ----------
    action : str
        What was done, one of `ACTIONS` (for example ``"decay"`` for Eq. (3)).
    target : str
        The place or transition it was done to.
    reason : str
        Why, in the caller's words (for example ``"trial 12 failed; t2 scored 0.1"``).
    old, new : JSON-serialisable
        The value before and after (a float, a condition's dict form, or a structural dict).
    trial : int or None
        Index of the trial that caused it, if any.
    """

    action: str
    target: str
    reason: str
    old: Any = None
    new: Any = None
    trial: int | None = None

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            raise ValueError(f"action: must be one of {list(ACTIONS)}, got {self.action!r}")
        if not isinstance(self.target, str) or not self.target:
            raise ValueError(f"target: expected a non-empty name, got {self.target!r}")
        if not isinstance(self.reason, str):
            raise TypeError(f"reason: expected a string, got {self.reason!r}")
        if self.trial is not None and (
            isinstance(self.trial, bool) or not isinstance(self.trial, int) or self.trial < 0
        ):
            raise ValueError(f"trial: expected an integer >= 0 or None, got {self.trial!r}")
        object.__setattr__(self, "old", _plain(self.old, "old"))
        object.__setattr__(self, "new", _plain(self.new, "new"))

    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form for YAML and PNML."""
        return {
            "action": self.action,
            "target": self.target,
            "reason": self.reason,
            "old": self.old,
            "new": self.new,
            "trial": self.trial,
        }

    @classmethod
    def from_dict(cls, obj: Any, path: str = "audit") -> AdaptationRecord:
        """Inverse of `to_dict`.

        Raises
        ------
        ValueError
            If a field is missing, unknown or invalid; the message starts with ``path``.
        """
        if not isinstance(obj, dict):
            raise ValueError(f"{path}: expected a mapping, got {obj!r}")
        allowed = ("action", "target", "reason", "old", "new", "trial")
        extra = sorted(set(obj) - set(allowed))
        if extra:
            raise ValueError(f"{path}.{extra[0]}: unknown field (expected one of {list(allowed)})")
        for key in ("action", "target", "reason"):
            if key not in obj:
                raise ValueError(f"{path}.{key}: missing")
        try:
            return cls(
                obj["action"],
                obj["target"],
                obj["reason"],
                obj.get("old"),
                obj.get("new"),
                obj.get("trial"),
            )
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}.{exc}") from exc
