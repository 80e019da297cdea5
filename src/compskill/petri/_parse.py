"""Error-collecting parsers shared by the skill-file loader and PNML import.

Each parser appends ``"<path>: <problem>"`` strings to ``errors`` instead of raising, so that a
loader can report every problem of a file at once. A parser returns ``None`` when it could not
build its value.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from numbers import Integral, Real
from typing import Any

from compskill.petri.conditions import (
    Above,
    AllOf,
    Always,
    AnyOf,
    Below,
    Between,
    Condition,
    Not,
    PlaceElapsed,
    PrototypeCondition,
    SkillElapsed,
    condition_kinds,
)

NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")


def check_name(value: Any, path: str, errors: list[str]) -> str | None:
    """A place, transition or variable name: an identifier-like string (PNML id, DOT id)."""
    if not isinstance(value, str) or not NAME_RE.match(value):
        errors.append(
            f"{path}: expected a name of letters, digits, '_', '-', '.' starting with a "
            f"letter or '_', got {value!r}"
        )
        return None
    return value


def real(
    value: Any,
    path: str,
    errors: list[str],
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> float | None:
    """A finite real number in ``[low, high]`` (``(low, high]`` with ``low_open``)."""
    if isinstance(value, bool) or not isinstance(value, Real):
        errors.append(f"{path}: expected a number, got {value!r}")
        return None
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range
        v = math.inf
    if not math.isfinite(v):
        shown = _shown_int(int(value)) if isinstance(value, Integral) else repr(value)
        errors.append(f"{path}: expected a finite number, got {shown}")
        return None
    if (low is not None and (v <= low if low_open else v < low)) or (high is not None and v > high):
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "(" if (low_open or low is None) else "["
        rb = ")" if high is None else "]"
        errors.append(f"{path}: must be in {lb}{lo}, {hi}{rb}, got {value!r}")
        return None
    return v


def _shown_int(v: int) -> str:
    """``v`` for a message: its digits, or how many digits it has when that is over 24
    (counted from its bits beyond Python's 4,300-digit limit on printing integers)."""
    if v.bit_length() >= 14_000:
        return f"an integer of {int(v.bit_length() * math.log10(2)) + 1} digits"
    digits = str(abs(v))
    return str(v) if len(digits) <= 24 else f"an integer of {len(digits)} digits"


#: The largest token count, arc weight or priority a net holds (its arrays are int64).
MAX_COUNT = 10**9


def integer(
    value: Any, path: str, errors: list[str], *, low: int | None = None, high: int = MAX_COUNT
) -> int | None:
    """An integer in ``[low, high]`` (``high`` defaults to :data:`MAX_COUNT`)."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        errors.append(f"{path}: expected an integer, got {value!r}")
        return None
    v = int(value)
    if low is not None and v < low:
        errors.append(f"{path}: must be >= {low}, got {v}")
        return None
    if abs(v) > high:
        errors.append(f"{path}: must be at most {high:,} in size, got {_shown_int(v)}")
        return None
    return v


def unknown_keys(obj: dict, allowed: Sequence[str], path: str, errors: list[str]) -> None:
    """Report keys of ``obj`` outside ``allowed``."""
    for key in obj:
        if key not in allowed:
            errors.append(f"{path}.{key}: unknown field (expected one of {sorted(allowed)})")


_FIELDS: dict[str, tuple[str, ...]] = {
    "always": (),
    "above": ("var", "value"),
    "below": ("var", "value"),
    "between": ("var", "low", "high"),
    "place_elapsed": ("seconds",),
    "skill_elapsed": ("seconds",),
    "all": ("of",),
    "any": ("of",),
    "not": ("of",),
    "prototype": ("vars", "center", "tolerance", "n_samples"),
}


def _var(value: Any, path: str, errors: list[str], state_names: Sequence[str] | None) -> str | None:
    if not isinstance(value, str) or not value:
        errors.append(f"{path}: expected a state variable name, got {value!r}")
        return None
    if state_names is not None and value not in state_names:
        errors.append(f"{path}: unknown state variable {value!r} (not declared under 'state')")
        return None
    return value


def parse_condition(
    obj: Any, path: str, errors: list[str], state_names: Sequence[str] | None = None
) -> Condition | None:
    """Parse the plain-dict form of a condition, collecting problems in ``errors``."""
    if obj is None:
        return Always()
    if not isinstance(obj, dict):
        errors.append(f"{path}: expected a mapping with a 'kind' field, got {obj!r}")
        return None
    kind = obj.get("kind")
    kinds = condition_kinds()
    if not isinstance(kind, str) or kind not in kinds:
        errors.append(f"{path}.kind: must be one of {sorted(kinds)}, got {kind!r}")
        return None
    fields = _FIELDS[kind]
    unknown_keys(obj, ("kind", *fields), path, errors)
    required = [f for f in fields if f != "n_samples"]
    missing = [f for f in required if f not in obj]
    for f in missing:
        errors.append(f"{path}.{f}: missing (required for kind {kind!r})")
    if missing:
        return None
    n0 = len(errors)
    if kind == "always":
        return Always()
    if kind in ("above", "below"):
        var = _var(obj["var"], f"{path}.var", errors, state_names)
        value = real(obj["value"], f"{path}.value", errors)
        if len(errors) > n0:
            return None
        return (Above if kind == "above" else Below)(var, value)
    if kind == "between":
        var = _var(obj["var"], f"{path}.var", errors, state_names)
        low = real(obj["low"], f"{path}.low", errors)
        high = real(obj["high"], f"{path}.high", errors)
        if len(errors) > n0:
            return None
        if low > high:
            errors.append(f"{path}: expected low <= high, got low={low:g}, high={high:g}")
            return None
        return Between(var, low, high)
    if kind in ("place_elapsed", "skill_elapsed"):
        seconds = real(obj["seconds"], f"{path}.seconds", errors, low=0.0)
        if seconds is None:
            return None
        return (PlaceElapsed if kind == "place_elapsed" else SkillElapsed)(seconds)
    if kind == "not":
        inner = parse_condition(obj["of"], f"{path}.of", errors, state_names)
        return None if inner is None else Not(inner)
    if kind in ("all", "any"):
        items = obj["of"]
        if not isinstance(items, list):
            errors.append(f"{path}.of: expected a list of conditions, got {items!r}")
            return None
        subs = [
            parse_condition(c, f"{path}.of[{i}]", errors, state_names) for i, c in enumerate(items)
        ]
        if len(errors) > n0:
            return None
        return (AllOf if kind == "all" else AnyOf)(tuple(subs))
    return _parse_prototype(obj, path, errors, state_names)


def _parse_prototype(
    obj: dict, path: str, errors: list[str], state_names: Sequence[str] | None
) -> PrototypeCondition | None:
    n0 = len(errors)
    lists = {}
    for f in ("vars", "center", "tolerance"):
        if not isinstance(obj[f], list) or not obj[f]:
            errors.append(f"{path}.{f}: expected a non-empty list, got {obj[f]!r}")
        else:
            lists[f] = obj[f]
    if len(errors) > n0:
        return None
    vars_ = [_var(v, f"{path}.vars[{i}]", errors, state_names) for i, v in enumerate(lists["vars"])]
    center = [real(v, f"{path}.center[{i}]", errors) for i, v in enumerate(lists["center"])]
    tol = [
        real(v, f"{path}.tolerance[{i}]", errors, low=0.0) for i, v in enumerate(lists["tolerance"])
    ]
    n_samples = integer(obj.get("n_samples", 0), f"{path}.n_samples", errors, low=0)
    if len(errors) > n0:
        return None
    m = len(vars_)
    for f, vals in (("center", center), ("tolerance", tol)):
        if len(vals) != m:
            errors.append(f"{path}.{f}: expected {m} values (one per var), got {len(vals)}")
    if len(set(vars_)) != m:
        errors.append(f"{path}.vars: names must be unique, got {vars_}")
    if len(errors) > n0:
        return None
    return PrototypeCondition(tuple(vars_), tuple(center), tuple(tol), n_samples=n_samples)
