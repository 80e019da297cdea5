"""Tasks: what the learner needs to know about an environment to practise a skill on it.

A :class:`TaskSpec` names the environment and its arguments, the observation's component names,
which state variables the policies read, the safety limits, and the ground-truth judge used for
metrics. Ground truth never reaches the robot: policies and the critic see observations only.

Built-in tasks: ``"pendulum"`` (:data:`PENDULUM`). Others register with :func:`register_task`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from compskill.runtime.safety import SafetyLimits

__all__ = [
    "PENDULUM",
    "HoldJudge",
    "TaskSpec",
    "condition_input_names",
    "get_task",
    "input_index",
    "policy_input_names",
    "register_task",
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
        Name of the built-in skill file.
    safety : callable
        ``safety(env) -> SafetyLimits``.
    judge : callable
        ``judge() -> OutcomeJudge`` (ground truth, for metrics only).
    max_seconds : float
        Trial length limit.
    record : str
        ``"module:function"`` recording demonstrations for the task.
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
        The motion primitive (a name registered with
        :func:`compskill.runtime.primitives.register_primitive`) whose parameters a contextual
        policy predicts, by policy name, where the skill makes that policy contextual; the
        other contextual policies predict their controls at knots.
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

    def make_env(self, **overrides: Any) -> gym.Env:
        """The robot's environment (``env_kwargs`` updated with ``overrides``)."""
        import compskill.envs  # noqa: F401 - registers the environments

        return gym.make(self.env_id, **{**self.env_kwargs, **overrides}).unwrapped


def _pendulum_safety(env: Any) -> SafetyLimits:
    lim = float(env.force_limit)
    rail = float(env.rail_limit)
    return SafetyLimits([-lim], [lim], state_bounds={"cart_pos": (-0.95 * rail, 0.95 * rail)})


def _pendulum_judge() -> HoldJudge:
    from compskill.mentors.pendulum import HOLD_SECONDS

    return HoldJudge("upright", HOLD_SECONDS)


PENDULUM = TaskSpec(
    name="pendulum",
    env_id="compskill/PendulumSwingUp-v0",
    env_kwargs={"max_episode_seconds": 20.0},
    observation_names=("cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel", "effort"),
    # Swinging needs the pole's height (cos) and speed; balancing near upright reads the small
    # angle (sin) instead, cos being about 1 there and carrying only noise.
    policy_inputs={
        "default": ("cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel"),
        "swing": ("cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel"),
        "balance": ("cart_pos", "cart_vel", "pole_sin", "pole_vel"),
    },
    skill="pendulum_swingup",
    safety=_pendulum_safety,
    judge=_pendulum_judge,
    max_seconds=20.0,
    record="compskill.mentors.pendulum:record_demos",
)

_TASKS: dict[str, TaskSpec] = {"pendulum": PENDULUM}


def register_task(spec: TaskSpec) -> None:
    """Make ``spec`` available to :func:`get_task` (replacing one of the same name)."""
    if not isinstance(spec, TaskSpec):
        raise TypeError(f"spec: expected a TaskSpec, got {type(spec).__name__}")
    _TASKS[spec.name] = spec


def task_names() -> list[str]:
    """Names of the registered tasks."""
    return sorted(_TASKS)


def get_task(name: str) -> TaskSpec:
    """The registered task ``name``.

    Raises
    ------
    ValueError
        If no task of that name is registered.
    """
    if name not in _TASKS:
        raise ValueError(f"task: unknown task {name!r}; known: {task_names()}")
    return _TASKS[name]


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
