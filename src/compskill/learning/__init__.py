"""The composite learning loop: the paper's twelve steps (Section II).

* :class:`Learner` and :class:`LearnerConfig` (one small config per part): learning from
  demonstrations (policies, switching conditions, critic) and practice graded by the critic,
  adapting the net; what practice changes is one :class:`PracticeState`;
* :class:`LearnedSkill`: the adapted net, its GP policies and the critic, saved as a folder;
* :func:`learn_run`, :func:`evaluate_run`: the same into a checkpointed run folder;
* tasks (:class:`TaskSpec`, :func:`get_task`): what the learner needs to know of an
  environment, found by name, entry point or ``"module:attr"`` (the built-in ones are in
  :mod:`compskill.tasks`).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# Each public name and the module that defines it. They are imported on first use (PEP 562),
# so that the task registry (``compskill.learning.tasks``), which the command line reads for
# every command, does not load the learner, scikit-learn and the GP stack.
_EXPORTS = {
    "AdaptationConfig": "config",
    "CreditConfig": "config",
    "CriticConfig": "config",
    "ExplorationConfig": "config",
    "LearnerConfig": "config",
    "PolicyConfig": "config",
    "PracticeConfig": "config",
    "Learner": "learner",
    "TrialRecord": "learner",
    "demo_weight_by_style": "learner",
    "evaluate_skill": "learner",
    "evaluate_run": "run",
    "learn_run": "run",
    "resolve_task": "run",
    "summarise": "run",
    "LearnedSkill": "skill",
    "PolicyModel": "skill",
    "PracticeState": "state",
    "HoldJudge": "tasks",
    "TaskSpec": "tasks",
    "get_task": "tasks",
    "register_task": "tasks",
    "skill_file": "tasks",
    "skill_names": "tasks",
    "task_names": "tasks",
}

if TYPE_CHECKING:
    from compskill.learning.config import (
        AdaptationConfig,
        CreditConfig,
        CriticConfig,
        ExplorationConfig,
        LearnerConfig,
        PolicyConfig,
        PracticeConfig,
    )
    from compskill.learning.learner import (
        Learner,
        TrialRecord,
        demo_weight_by_style,
        evaluate_skill,
    )
    from compskill.learning.run import evaluate_run, learn_run, resolve_task, summarise
    from compskill.learning.skill import LearnedSkill, PolicyModel
    from compskill.learning.state import PracticeState
    from compskill.learning.tasks import (
        HoldJudge,
        TaskSpec,
        get_task,
        register_task,
        skill_file,
        skill_names,
        task_names,
    )


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'compskill.learning' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"compskill.learning.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = [
    "AdaptationConfig",
    "CreditConfig",
    "CriticConfig",
    "ExplorationConfig",
    "HoldJudge",
    "LearnedSkill",
    "Learner",
    "LearnerConfig",
    "PolicyConfig",
    "PolicyModel",
    "PracticeConfig",
    "PracticeState",
    "TaskSpec",
    "TrialRecord",
    "demo_weight_by_style",
    "evaluate_run",
    "evaluate_skill",
    "get_task",
    "learn_run",
    "register_task",
    "resolve_task",
    "skill_file",
    "skill_names",
    "summarise",
    "task_names",
]
