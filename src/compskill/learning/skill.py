"""A learned skill: the adapted net, its transition policies and the learned critic.

:class:`LearnedSkill` is what the composite learner produces and what ``compskill run``
executes. It saves to and loads from a run folder::

    RUN/skill/skill.yaml          the adaptive Petri net (with its audit log)
    RUN/skill/policies/NAME.npz   one fitted GP per policy (compskill.gp format)
    RUN/skill/critic.npz/.json    the learned evaluation criteria
    RUN/skill/learned.json        task, runtime settings, policy forms and inputs, knot times,
                                  demo weights

The runtime settings (:class:`~compskill.runtime.settings.RuntimeSettings`: the decision period,
trial length, idle control, continuing motions, reset options and safety limits the learner ran
its trials with)
make the folder self-contained: ``LearnedSkill.load(folder).executor()`` runs, in any process, the
trials that practice and evaluation ran. A ``learned.json`` written before they were saved loads
with ``settings = None``: its executor takes the task's settings and the executor's 10 ms decision
period, as it did then.

Writes are atomic file by file; a reloaded skill runs identically with the same seed.
"""

from __future__ import annotations

import os
import warnings
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from compskill._io import atomic_write_json, read_json
from compskill.evaluation import Critic
from compskill.gp import GPPolicy, se_kernel
from compskill.learning.policy_search import check_residual
from compskill.petri import SkillDefinition, load_skill, save_skill, skill_from_dict
from compskill.runtime.executor import SkillExecutor
from compskill.runtime.policy import (
    ContextualPolicy,
    ReactivePolicy,
    ResidualReactivePolicy,
    TransitionPolicy,
)
from compskill.runtime.primitives import PrimitivePolicy, get_primitive
from compskill.runtime.safety import SafetyLayer, SafetyLimits
from compskill.runtime.settings import RuntimeSettings

if TYPE_CHECKING:
    from compskill.learning.tasks import TaskSpec

__all__ = [
    "SKILL_FORMAT_VERSION",
    "LearnedSkill",
    "PolicyModel",
    "build_executor",
    "task_settings",
]

SKILL_FORMAT_VERSION = 1


@dataclass
class PolicyModel:
    """One fitted transition policy.

    Attributes
    ----------
    name : str
        Policy name (as in the skill file).
    form : {"reactive", "contextual"}
    inputs : tuple of str
        State variables the regression reads.
    gp : GPPolicy
        The fitted regression.
    n_controls : int
    knot_times : ndarray of shape (K,) or None
        For the contextual form: knot times since the start.
    subset_sources : ndarray of int, shape (m,)
        Which record each conditioned point came from (demonstration ids first, then trials);
        used to attribute trials to demonstrations.
    primitive : str or None
        For the contextual form: the registered motion primitive whose parameters the GP
        predicts (:mod:`compskill.runtime.primitives`); None for controls at knots.
    exploration : dict or None
        Practice-time exploration: of a primitive policy (``exemplars``, ``alpha``, ``beta``,
        ``noise`` of :class:`~compskill.runtime.primitives.PrimitivePolicy`, and the
        exemplars' ``sources``), or of a reactive one with a ``residual`` (``tries``: the
        weights each exploring trial's seed runs); not saved with the skill.
    residual : dict or None
        A reactive policy's correction learned in practice (``x_mean``, ``denom``, ``W``,
        ``b``, ``C``, ``g`` of :class:`~compskill.runtime.policy.ResidualReactivePolicy`),
        saved with the skill.
    """

    name: str
    form: str
    inputs: tuple[str, ...]
    gp: GPPolicy
    n_controls: int
    knot_times: np.ndarray | None = None
    subset_sources: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    primitive: str | None = None
    exploration: dict[str, Any] | None = None
    residual: dict[str, np.ndarray] | None = None

    def runtime(self, state_names: Sequence[str]) -> TransitionPolicy:
        """The executor-facing policy reading the named state vector."""
        names = list(state_names)
        idx = [names.index(s) for s in self.inputs]
        compiled = self.gp.compile()
        if self.primitive is not None:
            ex = self.exploration or {}
            return PrimitivePolicy(
                compiled,
                get_primitive(self.primitive),
                names,
                idx,
                exemplars=ex.get("exemplars"),
                alpha=ex.get("alpha"),
                beta=ex.get("beta"),
                noise=ex.get("noise"),
            )
        if self.form == "contextual":
            return ContextualPolicy(compiled, self.knot_times, self.n_controls, idx)
        if self.residual is not None:
            return ResidualReactivePolicy(
                compiled,
                self.n_controls,
                idx,
                **self.residual,
                tries=(self.exploration or {}).get("tries"),
            )
        return ReactivePolicy(compiled, self.n_controls, idx)

    def shares(self, X: np.ndarray, n_sources: int) -> np.ndarray:
        """Share of each source in the kernel weights at the inputs ``X`` (rows of inputs).

        Returns
        -------
        ndarray of shape (n_sources,)
            Non-negative, summing to 1 (zeros when ``X`` is empty or far from every point).
        """
        out = np.zeros(n_sources)
        if len(X) == 0 or len(self.subset_sources) == 0:
            return out
        gp = self.gp
        Z = (np.asarray(X, float) - gp.X_mean_) / gp.X_scale_
        K = se_kernel(Z, gp.X_train_, sigma=1.0, length_scale=gp.length_scale_)
        w = K.sum(axis=0)
        keep = self.subset_sources < n_sources
        np.add.at(out, self.subset_sources[keep], w[keep])
        total = out.sum()
        return out / total if total > 0 else out


def build_executor(
    task: str,
    net: Any,
    policies: dict[str, PolicyModel],
    env: Any | None = None,
    *,
    safety: SafetyLimits | None = None,
    **kwargs: Any,
) -> SkillExecutor:
    """A :class:`SkillExecutor` of ``net`` and ``policies`` on ``task``'s robot.

    The task supplies the observation names, the safety limits (``safety``, default: the task's
    limits of ``env``), the ground-truth judge, the trial length, the idle control, the
    continuing motions and the reset options; ``kwargs`` override the last five and pass the
    rest (``decision_period``, ...) to the executor. ``env`` defaults to the task's environment.
    """
    from compskill.learning.tasks import get_task

    spec = get_task(task)
    env = spec.make_env() if env is None else env
    for ref in spec.primitives.values():
        # imported by reference, each also registers under its name, which skills saved
        # before primitives travelled by reference store
        get_primitive(ref)
    runtime = {name: pm.runtime(net.state_names) for name, pm in policies.items()}
    kwargs.setdefault("max_seconds", spec.max_seconds)
    kwargs.setdefault("idle_control", spec.idle_control)
    kwargs.setdefault("continue_motion", spec.continue_motion)
    kwargs.setdefault("reset_options", spec.reset_options)
    kwargs.setdefault("judge", spec.judge())
    limits = spec.safety(env) if safety is None else safety
    layer = SafetyLayer(limits, net.state_names, float(env.unwrapped.dt))
    return SkillExecutor(net, runtime, env, spec.observation_names, safety=layer, **kwargs)


def task_settings(task: TaskSpec | str, decision_period: float) -> RuntimeSettings:
    """The settings :func:`build_executor` runs ``task``'s trials with at ``decision_period``:
    the task's trial length, idle control, continuing motions, reset options and the safety
    limits of its robot (the environment of the task's own arguments)."""
    from compskill.learning.tasks import TaskSpec, get_task

    spec = task if isinstance(task, TaskSpec) else get_task(task)
    env = spec.make_env()
    try:
        limits = spec.safety(env)
    finally:
        env.close()
    return RuntimeSettings(
        decision_period=decision_period,
        max_seconds=spec.max_seconds,
        idle_control=spec.idle_control,
        continue_motion=spec.continue_motion,
        reset_options=spec.reset_options,
        safety=limits,
    )


class LearnedSkill:
    """The adapted net, its fitted policies, the critic and the settings its trials run with.

    Parameters
    ----------
    definition : SkillDefinition
        The skill's definition (its adapted net and names); was ``skill`` (deprecated alias).
    task : str
        Name of the task (:func:`compskill.learning.tasks.get_task`).
    policies : dict of str to PolicyModel
    critic : Critic
    demo_weights : ndarray of shape (n_demos,)
        The demonstrations' current weights (learning from evaluation adapts them).
    demo_styles : sequence of str
        Style tag of each demonstration.
    meta : dict
        Free, JSON-serialisable information (config, seeds).
    settings : RuntimeSettings, optional
        The settings its trials run with (:func:`task_settings`); ``None`` (a skill saved
        without them): the task's settings and the executor's default decision period.
    """

    def __init__(
        self,
        definition: SkillDefinition,
        task: str,
        policies: dict[str, PolicyModel],
        critic: Critic,
        demo_weights: np.ndarray,
        demo_styles: Sequence[str],
        meta: dict[str, Any] | None = None,
        settings: RuntimeSettings | None = None,
    ) -> None:
        if settings is not None and not isinstance(settings, RuntimeSettings):
            raise TypeError(
                f"settings: expected RuntimeSettings or None, got {type(settings).__name__}"
            )
        self.definition = definition
        self.settings = settings
        self.task = task
        self.policies = policies
        self.critic = critic
        self.demo_weights = np.asarray(demo_weights, dtype=float)
        self.demo_styles = list(demo_styles)
        self.meta = dict(meta or {})

    @property
    def skill(self) -> SkillDefinition:
        """Deprecated alias of :attr:`definition`."""
        warnings.warn(
            "LearnedSkill.skill is deprecated; use LearnedSkill.definition",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.definition

    @skill.setter
    def skill(self, definition: SkillDefinition) -> None:
        warnings.warn(
            "LearnedSkill.skill is deprecated; use LearnedSkill.definition",
            DeprecationWarning,
            stacklevel=2,
        )
        self.definition = definition

    @property
    def net(self):
        """The skill's adaptive Petri net."""
        return self.definition.net

    def executor_kwargs(self) -> dict[str, Any]:
        """The executor options of :attr:`settings` (empty without them)."""
        return {} if self.settings is None else self.settings.executor_kwargs()

    def runtime_policies(self) -> dict[str, TransitionPolicy]:
        """Executor-facing policies by name."""
        names = self.net.state_names
        return {name: pm.runtime(names) for name, pm in self.policies.items()}

    def executor(self, env: Any | None = None, **kwargs: Any) -> SkillExecutor:
        """A :class:`SkillExecutor` for this skill on its task's environment.

        Parameters
        ----------
        env : gymnasium.Env, optional
            Defaults to the task's robot environment.
        **kwargs
            Override the skill's :attr:`settings` (``decision_period``,
            ``max_seconds``, ``safety``, ...); passed to :func:`build_executor`.
        """
        kwargs = {**self.executor_kwargs(), **kwargs}
        return build_executor(self.task, self.net, self.policies, env, **kwargs)

    def weight_by_style(self) -> dict[str, float]:
        """Mean demonstration weight per style."""
        out: dict[str, list[float]] = {}
        for s, w in zip(self.demo_styles, self.demo_weights, strict=True):
            out.setdefault(s, []).append(float(w))
        return {s: float(np.mean(v)) for s, v in sorted(out.items())}

    # ---------------------------------------------------------------- transport
    def payload(self) -> dict[str, Any]:
        """A picklable snapshot for worker processes (the definition as its skill-file dict)."""
        return {
            "definition": self.definition.to_dict(),
            "task": self.task,
            "policies": self.policies,
        }

    @staticmethod
    def from_payload(payload: dict[str, Any]) -> tuple[SkillDefinition, dict[str, PolicyModel]]:
        """Inverse of :meth:`payload` (definition and policies; no critic)."""
        return skill_from_dict(payload["definition"]), payload["policies"]

    # ---------------------------------------------------------------- persistence
    def save(self, folder: str | os.PathLike[str]) -> Path:
        """Save into ``folder`` (created if needed) and return it."""
        folder = Path(folder)
        (folder / "policies").mkdir(parents=True, exist_ok=True)
        save_skill(self.definition, folder / "skill.yaml")
        for name, pm in self.policies.items():
            pm.gp.save(folder / "policies" / f"{name}.npz")
        self.critic.save(folder / "critic")
        atomic_write_json(
            folder / "learned.json",
            {
                "format": "compskill-learned-skill",
                "format_version": SKILL_FORMAT_VERSION,
                "task": self.task,
                "settings": None if self.settings is None else self.settings.to_dict(),
                "policies": {
                    name: {
                        "form": pm.form,
                        "inputs": list(pm.inputs),
                        "n_controls": pm.n_controls,
                        "knot_times": None if pm.knot_times is None else pm.knot_times.tolist(),
                        "subset_sources": pm.subset_sources.tolist(),
                        "primitive": pm.primitive,
                        "residual": None
                        if pm.residual is None
                        else {k: np.asarray(v).tolist() for k, v in pm.residual.items()},
                    }
                    for name, pm in self.policies.items()
                },
                "demo_weights": self.demo_weights.tolist(),
                "demo_styles": self.demo_styles,
                "meta": self.meta,
            },
        )
        return folder

    @staticmethod
    def _load_parts(folder: Path, meta: dict[str, Any]) -> tuple[dict[str, PolicyModel], Critic]:
        """The policies and the critic of a skill folder."""
        policies = {}
        for name, p in meta["policies"].items():
            policies[name] = PolicyModel(
                name=name,
                form=p["form"],
                inputs=tuple(p["inputs"]),
                gp=GPPolicy.load(folder / "policies" / f"{name}.npz"),
                n_controls=int(p["n_controls"]),
                knot_times=None if p["knot_times"] is None else np.array(p["knot_times"]),
                subset_sources=np.array(p["subset_sources"], dtype=np.int64),
                primitive=p.get("primitive"),
                residual=None
                if p.get("residual") is None
                else check_residual(
                    p["residual"],
                    len(p["inputs"]),
                    int(p["n_controls"]),
                    f"policies.{name}.residual",
                ),
            )
        return policies, Critic.load(folder / "critic")

    @classmethod
    def load(cls, folder: str | os.PathLike[str]) -> LearnedSkill:
        """Load a skill written by :meth:`save`.

        Raises
        ------
        FileNotFoundError
            If the folder or one of its files is missing.
        ValueError
            If ``learned.json`` is not a compskill learned skill of this format version, its
            ``settings`` are malformed, or a file is damaged (truncated, not what it should
            hold); the message names the file or folder.
        """
        folder = Path(folder)
        meta_path = folder / "learned.json"
        if not meta_path.exists():
            raise FileNotFoundError(f"{folder}: no learned skill here (missing learned.json)")
        meta = read_json(meta_path)
        if not isinstance(meta, dict) or meta.get("format") != "compskill-learned-skill":
            raise ValueError(f"{meta_path}: not a compskill learned skill")
        if meta.get("format_version") != SKILL_FORMAT_VERSION:
            raise ValueError(
                f"{meta_path}: format_version {meta.get('format_version')!r} is "
                f"not supported (this compskill reads {SKILL_FORMAT_VERSION})"
            )
        missing = [k for k in ("task", "policies", "demo_weights", "demo_styles") if k not in meta]
        if missing:
            raise ValueError(f"{meta_path}: missing {', '.join(missing)}")
        definition = load_skill(folder / "skill.yaml")
        settings = meta.get("settings")
        if settings is not None:
            try:
                settings = RuntimeSettings.from_dict(settings)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{meta_path}: settings: {exc}") from exc
        try:
            policies, critic = cls._load_parts(folder, meta)
        except FileNotFoundError as exc:
            raise FileNotFoundError(f"{folder}: damaged skill: {exc}") from None
        except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
            raise ValueError(f"{folder}: damaged skill ({type(exc).__name__}: {exc})") from None
        return cls(
            definition,
            meta["task"],
            policies,
            critic,
            np.array(meta["demo_weights"]),
            meta["demo_styles"],
            meta.get("meta"),
            settings,
        )
