"""Learning from definition: adaptive Petri nets and the mentor's skill files (Section II-A).

* :class:`PetriNet` (P, T, A, M0) and :class:`AdaptivePetriNet` (+ Lambda, C): the state
  equation Eq. (1), decisions by Eq. (2), timed actions as ``start``/``complete`` pairs;
* firing conditions (thresholds, time limits, logic, learned prototypes of Eq. (4)) with a
  compiled fast path for the control loop;
* adaptation (:mod:`compskill.petri.adapt`): Eq. (3) decay, Eq. (4) condition update, adding
  and dropping places and transitions, all in an audit log;
* the firing trace of an episode, and a reference discrete-event run of a net;
* skill files (YAML), PNML import/export, Graphviz DOT and PNG drawings.
"""

from compskill.petri._audit import ACTIONS, AdaptationRecord
from compskill.petri.adapt import (
    AdaptationOutcome,
    adapt_transition,
    add_place,
    add_transition,
    decay_fire_prob,
    drop_place,
    drop_transition,
    prototype_variables,
    set_condition,
    set_duration,
    set_fire_prob,
    update_condition,
)
from compskill.petri.apn import AdaptivePetriNet, Decision
from compskill.petri.conditions import (
    Above,
    AllOf,
    Always,
    AnyOf,
    Below,
    Between,
    CompiledCondition,
    Condition,
    Not,
    PlaceElapsed,
    PrototypeCondition,
    SkillElapsed,
    condition_from_dict,
)
from compskill.petri.definition import (
    SkillDefinition,
    SkillFileError,
    check_skill_file,
    dump_skill,
    load_skill,
    loads_skill,
    loads_yaml,
    save_skill,
    skill_from_dict,
    skill_warnings,
)
from compskill.petri.draw import draw_net, write_png
from compskill.petri.export import from_pnml, read_pnml, to_dot, to_pnml, write_dot, write_pnml
from compskill.petri.net import FORMS, ROLES, PetriNet, PlaceInfo, TransitionInfo
from compskill.petri.simulate import simulate
from compskill.petri.trace import EVENTS, FiringTrace, TraceEvent

__all__ = [
    "ACTIONS",
    "EVENTS",
    "FORMS",
    "ROLES",
    "Above",
    "AdaptationOutcome",
    "AdaptationRecord",
    "AdaptivePetriNet",
    "AllOf",
    "Always",
    "AnyOf",
    "Below",
    "Between",
    "CompiledCondition",
    "Condition",
    "Decision",
    "FiringTrace",
    "Not",
    "PetriNet",
    "PlaceElapsed",
    "PlaceInfo",
    "PrototypeCondition",
    "SkillDefinition",
    "SkillElapsed",
    "SkillFileError",
    "TraceEvent",
    "TransitionInfo",
    "adapt_transition",
    "add_place",
    "add_transition",
    "check_skill_file",
    "condition_from_dict",
    "decay_fire_prob",
    "draw_net",
    "drop_place",
    "drop_transition",
    "dump_skill",
    "from_pnml",
    "load_skill",
    "loads_skill",
    "loads_yaml",
    "prototype_variables",
    "read_pnml",
    "save_skill",
    "set_condition",
    "set_duration",
    "set_fire_prob",
    "simulate",
    "skill_from_dict",
    "skill_warnings",
    "to_dot",
    "to_pnml",
    "update_condition",
    "write_dot",
    "write_png",
    "write_pnml",
]
