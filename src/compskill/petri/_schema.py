"""The skill file's schema: plain dict <-> (AdaptivePetriNet, names), collecting every problem.

See :mod:`compskill.petri.definition` for the file format.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from compskill.petri._audit import AdaptationRecord
from compskill.petri._parse import check_name, integer, parse_condition, real, unknown_keys
from compskill.petri._serial import place_to_dict, transition_to_dict
from compskill.petri.apn import AdaptivePetriNet
from compskill.petri.net import FORMS, ROLES, PlaceInfo, TransitionInfo

FORMAT = "compskill-skill"
FORMAT_VERSION = 1

TOP_FIELDS = (
    "format",
    "format_version",
    "name",
    "description",
    "state",
    "control",
    "places",
    "transitions",
    "audit",
)
PLACE_FIELDS = ("tokens", "role", "description")
#: A skill net holds at most this many places, and as many transitions: its matrices are
#: dense (places x transitions), and a robot skill's net has tens of nodes.
MAX_NODES = 1_000
#: ... and names at most this many state variables, and as many control variables (a robot's
#: state vector has tens; every condition looks its variables up among them).
MAX_VARIABLES = 1_000
TRANSITION_FIELDS = (
    "inputs",
    "outputs",
    "policy",
    "form",
    "fire_prob",
    "initial_fire_prob",
    "condition",
    "duration",
    "termination",
    "priority",
    "description",
)


def _names_list(value: Any, path: str, errors: list[str]) -> list[str]:
    if value is None:
        return []
    if not isinstance(value, list):
        errors.append(f"{path}: expected a list of names, got {value!r}")
        return []
    out: list[str] = []
    seen: set[str] = set()
    for i, v in enumerate(value):
        name = check_name(v, f"{path}[{i}]", errors)
        if name is None:
            continue
        if name in seen:
            errors.append(f"{path}[{i}]: duplicate name {name!r}")
            continue
        out.append(name)
        seen.add(name)
    return out


def _text(value: Any, path: str, errors: list[str]) -> str:
    if value is None:
        return ""
    if not isinstance(value, str):
        errors.append(f"{path}: expected text, got {value!r}")
        return ""
    return value


def _arcs(value: Any, path: str, errors: list[str], places: dict[str, Any]) -> dict[str, int]:
    """Parse ``[P1, {P2: 2}]`` or ``{P1: 1, P2: 2}`` into ``{place: weight}``."""
    if value is None:
        return {}
    if isinstance(value, str):
        value = [value]
    if isinstance(value, dict):
        items = list(value.items())
    elif isinstance(value, list):
        items = []
        for i, v in enumerate(value):
            if isinstance(v, str):
                items.append((v, 1))
            elif isinstance(v, dict) and len(v) == 1:
                items.append(next(iter(v.items())))
            else:
                errors.append(f"{path}[{i}]: expected a place name or {{place: weight}}, got {v!r}")
    else:
        errors.append(f"{path}: expected a list of places or a mapping place -> weight")
        return {}
    out: dict[str, int] = {}
    for p, w in items:
        if p not in places:
            errors.append(f"{path}: unknown place {p!r} (declared places: {sorted(places)})")
            continue
        w = integer(w, f"{path}.{p}", errors, low=1)
        if w is not None:
            out[p] = out.get(p, 0) + w
    return out


def _parse_place(name: str, obj: Any, errors: list[str]) -> dict[str, Any]:
    path = f"places.{name}"
    if obj is None:
        obj = {}
    if not isinstance(obj, dict):
        errors.append(f"{path}: expected a mapping with tokens/role/description, got {obj!r}")
        return {"tokens": 0, "role": "normal", "description": ""}
    unknown_keys(obj, PLACE_FIELDS, path, errors)
    tokens = integer(obj.get("tokens", 0), f"{path}.tokens", errors, low=0)
    role = obj.get("role", "normal")
    if role not in ROLES:
        errors.append(f"{path}.role: must be one of {list(ROLES)}, got {role!r}")
        role = "normal"
    return {
        "tokens": tokens or 0,
        "role": role,
        "description": _text(obj.get("description"), f"{path}.description", errors),
    }


def _parse_transition(
    name: str, obj: Any, errors: list[str], places: dict[str, dict], state: list[str]
) -> dict[str, Any] | None:
    path = f"transitions.{name}"
    if not isinstance(obj, dict):
        errors.append(f"{path}: expected a mapping with at least 'inputs', got {obj!r}")
        return None
    n0 = len(errors)
    unknown_keys(obj, TRANSITION_FIELDS, path, errors)
    if "inputs" not in obj:
        errors.append(f"{path}.inputs: missing (a transition needs at least one input place)")
    ins = _arcs(obj.get("inputs"), f"{path}.inputs", errors, places)
    if "inputs" in obj and not ins and obj.get("inputs") in (None, [], {}):
        errors.append(f"{path}.inputs: a transition needs at least one input place, got none")
    for p in ins:
        if places[p]["role"] != "normal":
            errors.append(
                f"{path}.inputs: place {p!r} is terminal (role {places[p]['role']!r}) "
                "and cannot be an input"
            )
    outs = _arcs(obj.get("outputs"), f"{path}.outputs", errors, places)
    policy = obj.get("policy", name)
    if not isinstance(policy, str) or not policy:
        errors.append(f"{path}.policy: expected a policy name, got {policy!r}")
    form = obj.get("form", "reactive")
    if form not in FORMS:
        errors.append(f"{path}.form: must be one of {list(FORMS)}, got {form!r}")
    lam = real(obj.get("fire_prob", 1.0), f"{path}.fire_prob", errors, low=0.0, high=1.0)
    lam0 = lam
    if "initial_fire_prob" in obj:
        lam0 = real(
            obj["initial_fire_prob"], f"{path}.initial_fire_prob", errors, low=0.0, high=1.0
        )
    cond = parse_condition(obj.get("condition"), f"{path}.condition", errors, state)
    duration = None
    if obj.get("duration") is not None:
        duration = real(obj["duration"], f"{path}.duration", errors, low=0.0, low_open=True)
    term = None
    if obj.get("termination") is not None:
        term = parse_condition(obj["termination"], f"{path}.termination", errors, state)
    priority = integer(obj.get("priority", 0), f"{path}.priority", errors)
    desc = _text(obj.get("description"), f"{path}.description", errors)
    if len(errors) > n0:
        return None
    info = TransitionInfo(policy, form, duration, term, priority, desc)
    return {"inputs": ins, "outputs": outs, "lam": lam, "lam0": lam0, "cond": cond, "info": info}


def net_from_dict(obj: Any, errors: list[str]) -> tuple[dict[str, Any], AdaptivePetriNet | None]:
    """Parse a skill file's dict; return its header fields and the net (None on problems)."""
    head: dict[str, Any] = {"name": "", "description": "", "control": []}
    if not isinstance(obj, dict):
        errors.append(f"(top level): expected a mapping, got {type(obj).__name__}")
        return head, None
    unknown_keys(obj, TOP_FIELDS, "(top level)", errors)
    fmt = obj.get("format", FORMAT)
    if fmt != FORMAT:
        errors.append(f"format: must be {FORMAT!r}, got {fmt!r}")
    ver = obj.get("format_version", FORMAT_VERSION)
    if ver != FORMAT_VERSION:
        errors.append(f"format_version: this compskill reads version {FORMAT_VERSION}, got {ver!r}")
    if "name" not in obj:
        errors.append("name: missing (the skill's name)")
    else:
        head["name"] = check_name(obj["name"], "name", errors) or ""
    head["description"] = _text(obj.get("description"), "description", errors)
    for what in ("state", "control"):
        names = obj.get(what)
        if isinstance(names, list) and len(names) > MAX_VARIABLES:
            errors.append(
                f"{what}: a skill names at most {MAX_VARIABLES:,} {what} variables, "
                f"got {len(names):,}"
            )
            return head, None
    state = _names_list(obj.get("state"), "state", errors)
    head["control"] = _names_list(obj.get("control"), "control", errors)

    places_obj = obj.get("places")
    trans_obj = obj.get("transitions")
    for what, nodes in (("places", places_obj), ("transitions", trans_obj)):
        if isinstance(nodes, dict) and len(nodes) > MAX_NODES:
            errors.append(
                f"{what}: a skill net holds at most {MAX_NODES:,} {what}, got {len(nodes):,}"
            )
            return head, None
    places: dict[str, dict] = {}
    if not isinstance(places_obj, dict) or not places_obj:
        errors.append(f"places: expected a non-empty mapping name -> place, got {places_obj!r}")
    else:
        for name, p in places_obj.items():
            if check_name(name, f"places.{name}", errors) is not None:
                places[name] = _parse_place(name, p, errors)
        if places and sum(p["tokens"] for p in places.values()) == 0:
            errors.append("places: no place holds an initial token (set 'tokens: 1' on the start)")
        if places and not any(p["role"] == "success" for p in places.values()):
            errors.append("places: no terminal place with role 'success'")

    trans: dict[str, dict] = {}
    if not isinstance(trans_obj, dict) or not trans_obj:
        errors.append(
            f"transitions: expected a non-empty mapping name -> transition, got {trans_obj!r}"
        )
    else:
        for name, t in trans_obj.items():
            if check_name(name, f"transitions.{name}", errors) is None:
                continue
            if name in places:
                errors.append(f"transitions.{name}: name already used by a place")
                continue
            parsed = _parse_transition(name, t, errors, places, state)
            if parsed is not None:
                trans[name] = parsed

    audit = []
    audit_obj = obj.get("audit") or []
    if not isinstance(audit_obj, list):
        errors.append(f"audit: expected a list of records, got {audit_obj!r}")
    else:
        for i, rec in enumerate(audit_obj):
            try:
                audit.append(AdaptationRecord.from_dict(rec, f"audit[{i}]"))
            except ValueError as exc:
                errors.append(str(exc))
    if errors:
        return head, None
    pnames, tnames = list(places), list(trans)
    pre = np.zeros((len(pnames), len(tnames)), dtype=np.int64)
    post = np.zeros_like(pre)
    for j, t in enumerate(tnames):
        for p, w in trans[t]["inputs"].items():
            pre[pnames.index(p), j] = w
        for p, w in trans[t]["outputs"].items():
            post[pnames.index(p), j] = w
    net = AdaptivePetriNet(
        pnames,
        tnames,
        pre,
        post,
        [places[p]["tokens"] for p in pnames],
        fire_probs=[trans[t]["lam"] for t in tnames],
        initial_fire_probs=[trans[t]["lam0"] for t in tnames],
        conditions=[trans[t]["cond"] for t in tnames],
        state_names=state,
        place_info={p: PlaceInfo(places[p]["role"], places[p]["description"]) for p in pnames},
        transition_info={t: trans[t]["info"] for t in tnames},
        audit=audit,
    )
    return head, net


def net_to_dict(
    net: AdaptivePetriNet, name: str, description: str, control: list[str]
) -> dict[str, Any]:
    """The skill-file dict of a net (inverse of `net_from_dict`)."""
    out: dict[str, Any] = {"format": FORMAT, "format_version": FORMAT_VERSION, "name": name}
    if description:
        out["description"] = description
    out["state"] = list(net.state_names)
    out["control"] = list(control)
    out["places"] = {p: place_to_dict(net, p) for p in net.places}
    out["transitions"] = {t: transition_to_dict(net, t) for t in net.transitions}
    out["audit"] = [r.to_dict() for r in net.audit]
    return out
