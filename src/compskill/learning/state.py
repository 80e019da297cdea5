"""What practice changes: one :class:`PracticeState`, saved and restored as a whole.

The learner's fixed inputs (definition, demonstrations, task, config) stay on the
:class:`~compskill.learning.learner.Learner`; everything steps 5-12 change lives here, so a
checkpoint (:mod:`compskill.learning.checkpoint`) writes :meth:`PracticeState.to_json` and
resumes from :meth:`PracticeState.from_json` without knowing the parts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from compskill.evaluation import Evaluation
from compskill.learning.exploration import Exploration
from compskill.learning.skill import LearnedSkill
from compskill.runtime.executor import TrialResult

__all__ = ["PracticeState", "TrialRecord"]


@dataclass
class TrialRecord:
    """One practice trial as the learner saw it (one line of ``trials.jsonl``).

    ``explored`` holds, by reactive policy that searches in practice
    (:mod:`compskill.learning.policy_search`), whether this trial explored and the reward it
    gave the policy; the weights it ran are in the practice state's exploration.
    """

    trial: int
    seed: int
    truth_success: bool
    truth_failure: str | None
    graded_success: bool
    success_prob: float
    score: float
    transition_scores: dict[str, float]
    outcome: str | None
    stop_reason: str | None
    duration_s: float
    fired: list[str]
    adaptations: list[str]
    fire_probs: dict[str, float]
    conditions: dict[str, str]
    demo_weight_by_style: dict[str, float]
    graded_by: str = "critic"
    explored: dict[str, dict[str, Any]] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict."""
        return asdict(self)


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


@dataclass
class PracticeState:
    """Everything the learner changes while it learns (steps 3-12).

    Attributes
    ----------
    demo_weights : ndarray of shape (n_demos,)
        The demonstrations' weights (credit, step 11).
    skill, lfd_skill : LearnedSkill or None
        The skill being practised and the LfD-only one (None before step 3).
    records : list of TrialRecord
        The practice trials so far, in order.
    baseline : float or None
        Running mean of the trials' grades, the credit's baseline.
    trial_data : list of (int, TrialResult, float)
        The successful trials: index, trial and graded score (Eq. (4)'s firing states, and
        the policies' data when trial data is added).
    relabelled : list of (int, TrialResult, float)
        Practice trials the mentor relabelled (``Learner.practise``'s ``relabel``): index, the
        trial with the mentor's controls on the steps it relabelled (``transition`` -1 on the
        others) and the weight of its steps in the policies' data.
    data_policies : dict of str to list of str
        Policies trained on other policies' data (a recovery: its source's, then its own).
    dead_ends : dict of str to list of int
        Failed trials by the stop motion they ended through (recovery transitions).
    hyper : dict of str to dict
        Each policy's first-fit GP hyperparameters (kept on refits).
    rhythm_demos : dict of str to set of int
        The demonstrations of the kept rhythm, by one-rhythm policy.
    exploration : Exploration
        The bandits of the exploring policies.
    fired_states : dict of str to list of list of float
        Every practice trial's firing states by switching transition.
    graded : list of (int, TrialResult, Evaluation)
        Practice trials the human graded, kept to refit the critic on.
    critic_fitted_on : int
        How many of ``graded`` the current critic was fitted on.
    versions : list of dict
        The policies' versions practice ran, in order (``PracticeConfig.refit == "window"``):
        ``version``, ``first_trial``, ``trials``, ``successes`` (graded), and ``outcome``
        (``"champion"``, ``"rolled back"`` or None while it runs).
    champion : dict or None
        The version whose policies graded best so far (``version``, ``trials``,
        ``successes`` pooled over every window it ran).
    champion_policies : dict of str to PolicyModel or None
        That version's policies (saved by a checkpoint as a skill folder of their own).
    """

    demo_weights: np.ndarray
    skill: LearnedSkill | None = None
    lfd_skill: LearnedSkill | None = None
    records: list[TrialRecord] = field(default_factory=list)
    baseline: float | None = None
    trial_data: list[tuple[int, TrialResult, float]] = field(default_factory=list)
    relabelled: list[tuple[int, TrialResult, float]] = field(default_factory=list)
    data_policies: dict[str, list[str]] = field(default_factory=dict)
    dead_ends: dict[str, list[int]] = field(default_factory=dict)
    hyper: dict[str, dict[str, Any]] = field(default_factory=dict)
    rhythm_demos: dict[str, set[int]] = field(default_factory=dict)
    exploration: Exploration = field(default_factory=Exploration)
    fired_states: dict[str, list[list[float]]] = field(default_factory=dict)
    graded: list[tuple[int, TrialResult, Evaluation]] = field(default_factory=list)
    critic_fitted_on: int = 0
    versions: list[dict[str, Any]] = field(default_factory=list)
    champion: dict[str, Any] | None = None
    champion_policies: dict[str, Any] | None = None

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict of the state, without the skills and the trials' data.

        The trials of ``trial_data``, ``relabelled`` and ``graded`` appear by index only (a
        checkpoint writes their data once, in files of their own); the skills and the
        champion's policies are saved as folders.
        """
        return {
            "records": [r.to_dict() for r in self.records],
            "demo_weights": self.demo_weights.tolist(),
            "baseline": self.baseline,
            "trial_data": [index for index, _, _ in self.trial_data],
            "relabelled": [index for index, _, _ in self.relabelled],
            "data_policies": self.data_policies,
            "dead_ends": self.dead_ends,
            "hyper": {k: {kk: _plain(vv) for kk, vv in v.items()} for k, v in self.hyper.items()},
            "rhythm_demos": {k: sorted(v) for k, v in self.rhythm_demos.items()},
            "exploration": self.exploration.to_dict(),
            "fired_states": self.fired_states,
            "graded": [
                {
                    "index": index,
                    "success_prob": ev.success_prob,
                    "success": ev.success,
                    "score": ev.score,
                    "transition_scores": ev.transition_scores,
                }
                for index, _, ev in self.graded
            ],
            "critic_fitted_on": self.critic_fitted_on,
            "versions": self.versions,
            "champion": self.champion,
        }

    @classmethod
    def from_json(
        cls,
        d: dict[str, Any],
        *,
        skill: LearnedSkill,
        lfd_skill: LearnedSkill,
        load_trial: Callable[[str, int], tuple[TrialResult, float]],
    ) -> PracticeState:
        """The state :meth:`to_json` wrote.

        Parameters
        ----------
        d : dict
            What :meth:`to_json` returned.
        skill, lfd_skill : LearnedSkill
            The practised and the LfD-only skill, loaded from their folders.
        load_trial : callable
            ``load_trial(kind, index)`` returns trial ``index``'s data and weight, ``kind``
            being ``"trial_data"``, ``"relabelled"`` or ``"graded"``.

        Raises
        ------
        KeyError
            If ``d`` lacks a part of the state.
        """
        # ("relabelled": not in a checkpoint written before the mentor relabelled trials)
        optional = {"skill", "lfd_skill", "champion_policies", "versions", "champion", "relabelled"}
        missing = sorted(set(cls.__dataclass_fields__) - optional - set(d))
        if missing:
            raise KeyError(f"practice state: missing {missing}")
        return cls(
            demo_weights=np.array(d["demo_weights"], dtype=float),
            skill=skill,
            lfd_skill=lfd_skill,
            records=[TrialRecord(**r) for r in d["records"]],
            baseline=d["baseline"],
            trial_data=[(index, *load_trial("trial_data", index)) for index in d["trial_data"]],
            relabelled=[
                (index, *load_trial("relabelled", index)) for index in d.get("relabelled", [])
            ],
            data_policies={k: list(v) for k, v in d["data_policies"].items()},
            dead_ends={k: list(v) for k, v in d["dead_ends"].items()},
            hyper={
                k: {kk: (np.array(vv) if isinstance(vv, list) else vv) for kk, vv in v.items()}
                for k, v in d["hyper"].items()
            },
            rhythm_demos={k: set(v) for k, v in d["rhythm_demos"].items()},
            exploration=Exploration.from_dict(d["exploration"]),
            fired_states={k: list(v) for k, v in d["fired_states"].items()},
            graded=[
                (
                    g["index"],
                    load_trial("graded", g["index"])[0],
                    Evaluation(
                        float(g["success_prob"]),
                        bool(g["success"]),
                        float(g["score"]),
                        {k: float(v) for k, v in g["transition_scores"].items()},
                    ),
                )
                for g in d["graded"]
            ],
            critic_fitted_on=int(d["critic_fitted_on"]),
            versions=[dict(v) for v in d.get("versions", [])],
            champion=None if d.get("champion") is None else dict(d["champion"]),
        )
