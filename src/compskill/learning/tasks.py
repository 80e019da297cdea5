"""Tasks: what the learner needs to know about an environment to practise a skill on it.

A :class:`TaskSpec` names the environment and its arguments, the observation's component names,
which state variables the policies read, the safety limits, and the ground-truth judge used for
metrics. Ground truth never reaches the robot: policies and the critic see observations only.

Tasks are plug-ins: :func:`get_task` finds one by name (registered in this process with
:func:`register_task`, or offered by an installed package through the entry-point group
:data:`ENTRY_POINT_GROUP`) or by reference (``"module:attr"``), so that a new task needs no
edit of compskill. This module knows no task; the built-in ones live in :mod:`compskill.tasks`.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from compskill.runtime.safety import SafetyLimits

if TYPE_CHECKING:
    import gymnasium as gym

__all__ = [
    "ENTRY_POINT_GROUP",
    "HoldJudge",
    "TaskSpec",
    "as_task",
    "condition_input_names",
    "get_task",
    "input_index",
    "policy_input_names",
    "register_task",
    "skill_file",
    "skill_names",
    "task_names",
]


class HoldJudge:
    """Ground truth "held for a while": success when ``info[key]`` was true over the last ``hold``
    seconds of the trial and the environment reported no failure.

    Parameters
    ----------
    key : str
        Boolean entry of ``info`` (for the pendulum: ``"upright"``).
    hold : float
        Seconds it must have held at the end of the trial.
    """

    def __init__(self, key: str, hold: float) -> None:
        self.key = key
        self.hold = float(hold)
        self.reset()

    def reset(self) -> None:
        """Start a new trial."""
        self._since: float | None = None
        self._t = 0.0
        self._failure: str | None = None
        self._longest = 0.0

    def update(self, info: Mapping[str, Any], t: float) -> None:
        """Read one tick's ``info``."""
        self._t = t
        if info.get("failure"):
            self._failure = str(info["failure"])
        if info.get(self.key):
            if self._since is None:
                self._since = t
            self._longest = max(self._longest, t - self._since)
        else:
            self._since = None

    def result(self) -> dict[str, Any]:
        """``success``, ``failure`` (named) and the hold times."""
        held = 0.0 if self._since is None else self._t - self._since
        success = self._failure is None and self._since is not None and held >= self.hold - 1e-9
        failure = (
            None if success else (self._failure or ("fell" if self._longest > 0 else "never_up"))
        )
        return {
            "success": success,
            "failure": failure,
            "held_s": held,
            "longest_hold_s": self._longest,
        }


@dataclass
class TaskSpec:
    """An environment as the learner sees it.

    Parameters
    ----------
    name : str
        Task name (the demonstration files' ``task``).
    env_id : str
        Gymnasium id.
    env_kwargs : dict
        Constructor arguments of the robot's environment.
    observation_names : tuple of str
        Names of the observation's components.
    policy_inputs : dict of str to tuple of str
        State variables each policy reads, by policy name; the key ``"default"`` serves every
        other policy. Leave out the actuators' own effort readings: a regression that may read
        the last control learns to repeat it.
    skill : str
        Path of the task's skill file (YAML, :mod:`compskill.petri.definition`); its name
        without ``.yaml`` is the skill's built-in name (:func:`skill_file`).
    safety : callable
        ``safety(env) -> SafetyLimits``.
    judge : callable
        ``judge() -> OutcomeJudge`` (ground truth, for metrics only).
    max_seconds : float
        Trial length limit.
    record : str
        ``"module:function"`` of the mentor's ``record_demos(n_demos, seed, *, workers,
        progress, env_kwargs) -> DemoSet`` (``compskill record``).
    demo : str
        ``"module"`` of the task's main job (``compskill demo --task``): it offers
        ``add_arguments(group)``, ``DEFAULTS`` and ``run(args) -> int``; empty for none.
    report : str
        ``"module:function"`` of the task's report hook, ``report(run, *, video) -> list of
        Path``: the plots and media a run folder of this task gets beyond the generic ones
        (``compskill report``, :func:`compskill.learning.report.write_report`); empty for none.
    idle_control : tuple of float, optional
        The control while the net waits in a place with no action running (default zeros;
        a hand that must keep holding needs its closure here).
    condition_inputs : dict of str to tuple of str, optional
        State variables of the condition that Eq. (4) learns for a transition, by transition
        name (default: the variables its current condition reads). Name them where the
        mentor's signal does not mark the moment to switch (for the nunchaku's release, the
        wrist force alone is above its threshold at rest; the arm's angles and speeds and the
        in-plane wrist load together mark the swing's phase).
    continue_motion : bool or tuple of str, default False
        While the net waits after an action, keep running that action's policy instead of
        ``idle_control``: for every policy, or for the named ones
        (:class:`~compskill.runtime.executor.SkillExecutor`).
    primitives : dict of str to str, optional
        The motion primitive (``"module:attr"`` of a
        :class:`~compskill.runtime.primitives.MotionPrimitive`, or a name registered with
        :func:`~compskill.runtime.primitives.register_primitive`) whose parameters a contextual
        policy predicts, by policy name, where the skill makes that policy contextual; the
        other contextual policies predict their controls at knots.
    reset_options : dict, optional
        The ``env.reset(options=...)`` of every trial (practice, evaluation, videos).
    unwrap : bool, default True
        :meth:`make_env` returns the bare environment (``gym.make(...).unwrapped``, no
        checker or time-limit wrappers on the 1 kHz path). False keeps the wrappers that
        ``gym.make`` adds, so that their truncation and ``info`` reach the executor and the
        judge; ``safety(env)`` then gets the wrapped env (read attributes through
        ``env.unwrapped``).
    ref : str
        How worker processes find the task again (``"module:attr"``); set by :func:`get_task`
        for a task found by reference, empty for one found by name.
    """

    name: str
    env_id: str
    env_kwargs: dict[str, Any]
    observation_names: tuple[str, ...]
    policy_inputs: dict[str, tuple[str, ...]]
    skill: str
    safety: Callable[[Any], SafetyLimits]
    judge: Callable[[], Any]
    max_seconds: float = 30.0
    record: str = ""
    idle_control: tuple[float, ...] | None = None
    condition_inputs: dict[str, tuple[str, ...]] = field(default_factory=dict)
    primitives: dict[str, str] = field(default_factory=dict)
    continue_motion: bool | tuple[str, ...] = False
    extra: dict[str, Any] = field(default_factory=dict)
    demo: str = ""
    report: str = ""
    reset_options: dict[str, Any] = field(default_factory=dict)
    unwrap: bool = True
    ref: str = ""

    @property
    def key(self) -> str:
        """What :func:`get_task` finds this task by in any process (``ref``, else ``name``)."""
        return self.ref or self.name

    def hook(self, field_name: str) -> Callable[..., Any] | None:
        """The function a ``"module:function"`` field names (:attr:`record`, :attr:`report`),
        imported; None when the field is empty.

        Raises
        ------
        ValueError
            If ``field_name`` is not such a field, or its value is not ``"module:function"``.
        ImportError
            If the module does not import or has no such function (the message names the task,
            the field and the module).
        """
        if field_name not in ("record", "report"):
            raise ValueError(f"field_name: expected 'record' or 'report', got {field_name!r}")
        ref = getattr(self, field_name)
        if not ref:
            return None
        module_name, _, func_name = ref.partition(":")
        if not module_name or not func_name:
            raise ValueError(
                f"task {self.key!r}: {field_name}: expected 'module:function', got {ref!r}"
            )
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and module_name.startswith(exc.name):
                raise ImportError(
                    f"task {self.key!r}: {field_name}: module {module_name} is missing"
                ) from exc
            raise
        func = getattr(module, func_name, None)
        if not callable(func):
            raise ImportError(
                f"task {self.key!r}: {field_name}: {module_name} has no function {func_name!r}"
            )
        return func

    def make_env(self, **overrides: Any) -> gym.Env:
        """The robot's environment (``env_kwargs`` updated with ``overrides``; bare unless
        :attr:`unwrap` is False)."""
        import gymnasium as gym

        from compskill._gym_ids import register_envs

        register_envs()
        env = gym.make(self.env_id, **{**self.env_kwargs, **overrides})
        return env.unwrapped if self.unwrap else env


#: Entry-point group through which installed packages offer tasks (``name = "module:attr"``).
ENTRY_POINT_GROUP = "compskill.tasks"

# Tasks registered in this process (register_task) and those loaded by reference, by key.
_TASKS: dict[str, TaskSpec] = {}


def register_task(spec: TaskSpec) -> None:
    """Make ``spec`` available to :func:`get_task` by its name (replacing one of that name).

    A task registered this way is known to this process and to the worker processes that fork
    from it; for spawned or Ray workers, offer it by ``module:attr`` or an entry point instead.
    """
    if not isinstance(spec, TaskSpec):
        raise TypeError(f"spec: expected a TaskSpec, got {type(spec).__name__}")
    _TASKS[spec.name] = spec


@functools.cache
def _entry_points() -> dict[str, Any]:
    # read once per process: scanning the installed distributions costs milliseconds, and
    # building the CLI's parser asks several times
    from importlib.metadata import entry_points

    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def task_names() -> list[str]:
    """Names of the known tasks: those registered in this process and the entry points'."""
    return sorted(set(_TASKS) | set(_entry_points()))


def _load_ref(ref: str) -> TaskSpec:
    module_name, _, attr = ref.partition(":")
    if not module_name or not attr:
        raise ValueError(f"task: expected 'module:attr', got {ref!r}")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:
        raise ValueError(
            f"task {ref!r}: cannot import module {module_name!r} ({type(exc).__name__}: {exc})"
        ) from exc
    spec = module
    for part in attr.split("."):
        spec = getattr(spec, part, None)
        if spec is None:
            raise ValueError(f"task {ref!r}: module {module_name!r} has no attribute {attr!r}")
    if callable(spec) and not isinstance(spec, TaskSpec):
        spec = spec()
    if not isinstance(spec, TaskSpec):
        raise TypeError(f"task {ref!r}: expected a TaskSpec, got {type(spec).__name__}")
    return spec


def get_task(name: str) -> TaskSpec:
    """The task ``name``: a registered name, an entry point of :data:`ENTRY_POINT_GROUP`, or a
    reference ``"module:attr"`` to a :class:`TaskSpec` (or to a function returning one).

    A task found by reference keeps it in :attr:`TaskSpec.ref`, so that worker processes,
    however started, find it again by :attr:`TaskSpec.key`.

    Raises
    ------
    ValueError
        If there is no such task (the message lists the known names) or the reference does
        not import.
    TypeError
        If ``name`` is not a string or the reference is not a TaskSpec.
    """
    if not isinstance(name, str) or not name:
        raise TypeError(f"task: expected a task name or 'module:attr', got {name!r}")
    if name in _TASKS:
        return _TASKS[name]
    if ":" in name:
        spec = dataclasses.replace(_load_ref(name), ref=name)
    else:
        ep = _entry_points().get(name)
        if ep is None:
            raise ValueError(
                f"task: unknown task {name!r}; known: {task_names()} (or give 'module:attr')"
            )
        spec = _load_ref(ep.value)
        if spec.name != name:
            raise ValueError(
                f"task {name!r}: the entry point {ep.value!r} gives a task named {spec.name!r}"
            )
    _TASKS[name] = spec
    return spec


def as_task(task: TaskSpec | str) -> TaskSpec:
    """``task`` as a :class:`TaskSpec`: one given by name or reference is found with
    :func:`get_task`; one given as an object that its :attr:`~TaskSpec.key` does not find is
    registered in this process, so that forked workers find it too.

    Raises
    ------
    TypeError, ValueError
        As :func:`get_task`.
    """
    if isinstance(task, str):
        return get_task(task)
    if not isinstance(task, TaskSpec):
        raise TypeError(f"task: expected a TaskSpec or a task name, got {type(task).__name__}")
    try:
        known = get_task(task.key)
    except ValueError:
        known = None
    if known is not task and known != task:
        if task.ref:
            raise ValueError(
                f"task: this TaskSpec differs from the one its reference {task.ref!r} gives, "
                "which worker processes would import; give it a name of its own "
                "(dataclasses.replace(spec, name=..., ref=''))"
            )
        register_task(task)
    return task


def _shipped_skills() -> dict[str, Path]:
    files: dict[str, Path] = {}
    for t in task_names():
        path = Path(get_task(t).skill)
        if path.suffix in (".yaml", ".yml") and path.is_file():
            files.setdefault(path.stem, path)
    return files


def skill_names() -> list[str]:
    """Names of the skill files that the known tasks ship (each file's name without .yaml)."""
    return sorted(_shipped_skills())


def skill_file(name: str) -> Path:
    """Path of the skill file ``name`` that a known task ships (for example ``"nunchaku_flip"``).

    Raises
    ------
    ValueError
        If no known task ships a skill file of that name; the message lists those there are.
    """
    path = _shipped_skills().get(name)
    if path is not None:
        return path
    raise ValueError(f"name: unknown built-in skill {name!r}, expected one of {skill_names()}")


def policy_input_names(spec: TaskSpec, policy: str) -> tuple[str, ...]:
    """The state variables ``policy`` reads (its own entry, else the ``"default"`` one).

    Raises
    ------
    ValueError
        If the task names neither.
    """
    names = spec.policy_inputs.get(policy, spec.policy_inputs.get("default"))
    if names is None:
        raise ValueError(f"policy_inputs: no entry for policy {policy!r} and no 'default'")
    return tuple(names)


def condition_input_names(
    spec: TaskSpec, transition: str, state_names: Sequence[str]
) -> tuple[str, ...] | None:
    """The variables Eq. (4) learns ``transition``'s condition on (None: the condition's own).

    Raises
    ------
    ValueError
        If the task names variables that are not state variables of the skill.
    """
    names = spec.condition_inputs.get(transition)
    if names is None:
        return None
    missing = [v for v in names if v not in state_names]
    if missing or not names:
        raise ValueError(
            f"condition_inputs.{transition}: expected state variables of the skill "
            f"({list(state_names)}), got {list(names)}"
        )
    return tuple(names)


def input_index(spec: TaskSpec, policy: str, state_names: Sequence[str]) -> np.ndarray:
    """Columns of the net's state vector that ``policy`` reads.

    Raises
    ------
    ValueError
        If one of them is not a state variable of the skill.
    """
    names = list(state_names)
    wanted = policy_input_names(spec, policy)
    missing = [s for s in wanted if s not in names]
    if missing:
        raise ValueError(
            f"policy_inputs.{policy}: {missing} are not state variables of the skill ({names})"
        )
    return np.array([names.index(s) for s in wanted], dtype=np.intp)
