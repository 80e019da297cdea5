"""Plain-dict forms of places and transitions, shared by the skill file, PNML and the audit log."""

from __future__ import annotations

from typing import Any

from compskill.petri.apn import AdaptivePetriNet


def place_to_dict(net: AdaptivePetriNet, place: str) -> dict[str, Any]:
    """The skill-file form of ``place``: tokens, role and (if any) description."""
    info = net.place_info(place)
    out: dict[str, Any] = {"tokens": int(net.initial_marking[net.place_index(place)])}
    out["role"] = info.role
    if info.description:
        out["description"] = info.description
    return out


def _arcs(arcs: dict[str, int]) -> list[Any]:
    return [p if w == 1 else {p: w} for p, w in arcs.items()]


def transition_to_dict(net: AdaptivePetriNet, transition: str) -> dict[str, Any]:
    """The skill-file form of ``transition`` (fields at their defaults are left out)."""
    info = net.transition_info(transition)
    lam = net.fire_prob(transition)
    lam0 = float(net.initial_fire_probs[net.transition_index(transition)])
    out: dict[str, Any] = {
        "inputs": _arcs(net.inputs(transition)),
        "outputs": _arcs(net.outputs(transition)),
        "policy": info.policy,
        "form": info.form,
        "fire_prob": lam,
    }
    if lam0 != lam:
        out["initial_fire_prob"] = lam0
    out["condition"] = net.condition(transition).to_dict()
    if info.duration is not None:
        out["duration"] = info.duration
    if info.termination is not None:
        out["termination"] = info.termination.to_dict()
    if info.priority != 0:
        out["priority"] = info.priority
    if info.description:
        out["description"] = info.description
    return out
