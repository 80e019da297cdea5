"""A learned skill: the adapted net, its transition policies and the learned critic.

:class:`LearnedSkill` is what the composite learner produces and what ``compskill run``
executes. It saves to and loads from a run folder::

    RUN/skill/skill.yaml          the adaptive Petri net (with its audit log)
    RUN/skill/policies/NAME.npz   one fitted GP per policy (compskill.gp format)
    RUN/skill/critic.npz/.json    the learned evaluation criteria
    RUN/skill/learned.json        task, policy forms and inputs, knot times, demo weights

Writes are atomic file by file; a reloaded skill runs identically with the same seed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from compskill._io import atomic_write_json
from compskill.evaluation import Critic
from compskill.gp import GPPolicy, se_kernel
from compskill.petri import SkillDefinition, load_skill, save_skill, skill_from_dict
from compskill.runtime.executor import SkillExecutor
from compskill.runtime.policy import ContextualPolicy, ReactivePolicy, TransitionPolicy
from compskill.runtime.primitives import PrimitivePolicy, get_primitive
from compskill.runtime.safety import SafetyLayer

__all__ = ["SKILL_FORMAT_VERSION", "LearnedSkill", "PolicyModel", "build_executor"]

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
        Practice-time exploration of a primitive policy (``exemplars``, ``alpha``, ``beta``,
        ``noise`` of :class:`~compskill.runtime.primitives.PrimitivePolicy`, and the
        exemplars' ``sources``); not saved with the skill.
    """

    name: str
    form: str
    inputs: tuple[str, ...]
    gp: GPPolicy
    n_controls: int
    knot_times: np.ndarray | None = None
    subset_sources: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    primitive: str | None = None
    exploration: dict[str, np.ndarray] | None = None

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
    task: str, net: Any, policies: dict[str, PolicyModel], env: Any | None = None, **kwargs: Any
) -> SkillExecutor:
    """A :class:`SkillExecutor` of ``net`` and ``policies`` on ``task``'s robot.

    The task supplies the observation names, the safety limits, the ground-truth judge, the
    trial length and the idle control; ``kwargs`` override the last three and pass the rest
    (``decision_period``, ...) to the executor. ``env`` defaults to the task's environment.
    """
    from compskill.learning.tasks import get_task

    spec = get_task(task)
    env = spec.make_env() if env is None else env
    runtime = {name: pm.runtime(net.state_names) for name, pm in policies.items()}
    kwargs.setdefault("max_seconds", spec.max_seconds)
    kwargs.setdefault("idle_control", spec.idle_control)
    kwargs.setdefault("continue_motion", spec.continue_motion)
    kwargs.setdefault("judge", spec.judge())
    safety = SafetyLayer(spec.safety(env), net.state_names, float(env.dt))
    return SkillExecutor(net, runtime, env, spec.observation_names, safety=safety, **kwargs)


class LearnedSkill:
    """The adapted net, its fitted policies and the critic.

    Parameters
    ----------
    skill : SkillDefinition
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
    """

    def __init__(
        self,
        skill: SkillDefinition,
        task: str,
        policies: dict[str, PolicyModel],
        critic: Critic,
        demo_weights: np.ndarray,
        demo_styles: Sequence[str],
        meta: dict[str, Any] | None = None,
    ) -> None:
        self.skill = skill
        self.task = task
        self.policies = policies
        self.critic = critic
        self.demo_weights = np.asarray(demo_weights, dtype=float)
        self.demo_styles = list(demo_styles)
        self.meta = dict(meta or {})

    @property
    def net(self):
        """The skill's adaptive Petri net."""
        return self.skill.net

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
            Passed to :class:`SkillExecutor` (``decision_period``, ``max_seconds``, ...).
        """
        return build_executor(self.task, self.net, self.policies, env, **kwargs)

    def weight_by_style(self) -> dict[str, float]:
        """Mean demonstration weight per style."""
        out: dict[str, list[float]] = {}
        for s, w in zip(self.demo_styles, self.demo_weights, strict=True):
            out.setdefault(s, []).append(float(w))
        return {s: float(np.mean(v)) for s, v in sorted(out.items())}

    # ---------------------------------------------------------------- transport
    def payload(self) -> dict[str, Any]:
        """A picklable snapshot for worker processes (the net as its skill-file dict)."""
        return {"skill": self.skill.to_dict(), "task": self.task, "policies": self.policies}

    @staticmethod
    def from_payload(payload: dict[str, Any]) -> tuple[SkillDefinition, dict[str, PolicyModel]]:
        """Inverse of :meth:`payload` (net and policies; no critic)."""
        return skill_from_dict(payload["skill"]), payload["policies"]

    # ---------------------------------------------------------------- persistence
    def save(self, folder: str | os.PathLike[str]) -> Path:
        """Save into ``folder`` (created if needed) and return it."""
        folder = Path(folder)
        (folder / "policies").mkdir(parents=True, exist_ok=True)
        save_skill(self.skill, folder / "skill.yaml")
        for name, pm in self.policies.items():
            pm.gp.save(folder / "policies" / f"{name}.npz")
        self.critic.save(folder / "critic")
        atomic_write_json(
            folder / "learned.json",
            {
                "format": "compskill-learned-skill",
                "format_version": SKILL_FORMAT_VERSION,
                "task": self.task,
                "policies": {
                    name: {
                        "form": pm.form,
                        "inputs": list(pm.inputs),
                        "n_controls": pm.n_controls,
                        "knot_times": None if pm.knot_times is None else pm.knot_times.tolist(),
                        "subset_sources": pm.subset_sources.tolist(),
                        "primitive": pm.primitive,
                    }
                    for name, pm in self.policies.items()
                },
                "demo_weights": self.demo_weights.tolist(),
                "demo_styles": self.demo_styles,
                "meta": self.meta,
            },
        )
        return folder

    @classmethod
    def load(cls, folder: str | os.PathLike[str]) -> LearnedSkill:
        """Load a skill written by :meth:`save`.

        Raises
        ------
        FileNotFoundError
            If the folder or one of its files is missing.
        ValueError
            If ``learned.json`` is not a compskill learned skill of this format version.
        """
        folder = Path(folder)
        meta_path = folder / "learned.json"
        if not meta_path.exists():
            raise FileNotFoundError(f"{folder}: no learned skill here (missing learned.json)")
        meta = json.loads(meta_path.read_text())
        if meta.get("format") != "compskill-learned-skill":
            raise ValueError(f"{meta_path}: not a compskill learned skill")
        if meta.get("format_version") != SKILL_FORMAT_VERSION:
            raise ValueError(
                f"{meta_path}: format_version {meta.get('format_version')!r} is "
                f"not supported (this compskill reads {SKILL_FORMAT_VERSION})"
            )
        skill = load_skill(folder / "skill.yaml")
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
            )
        return cls(
            skill,
            meta["task"],
            policies,
            Critic.load(folder / "critic"),
            np.array(meta["demo_weights"]),
            meta["demo_styles"],
            meta.get("meta"),
        )
