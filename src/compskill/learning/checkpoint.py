"""Checkpoints of a practising learner, so that an interrupted run resumes exactly.

After every batch the learner's whole state is written into a run folder::

    RUN/checkpoints/ckpt_NNNNN/   the skill after NNNNN trials (LearnedSkill.save) and
                                  state.json (records, demonstration weights, baseline,
                                  dead-end counts, recovery policies' data sources, the
                                  policies' hyperparameters)
    RUN/trial_data/trial_NNNNN.npz  each successful trial whose data joined the policies
                                  (written once, never changed)
    RUN/graded_trials/trial_NNNNN.npz  each trial the human graded, when the critic is refitted
                                  on them (``LearnerConfig.refit_critic``; written once)
    RUN/checkpoint.json           the name of the latest complete checkpoint folder

The pointer file is replaced atomically *after* its folder is complete, and older folders are
removed only after that, so a ``kill -9`` at any moment leaves the previous checkpoint intact
and nothing written before is lost. Resuming reloads the state and continues with the next
batch; since trial seeds come from the experiment seed by trial index and every adaptation is
applied in trial order, a resumed run reaches the same result as an uninterrupted one.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from compskill._io import atomic_path, atomic_write_json
from compskill.evaluation import Evaluation
from compskill.learning.skill import LearnedSkill
from compskill.petri.trace import FiringTrace
from compskill.runtime.executor import TrialResult

if TYPE_CHECKING:  # pragma: no cover
    from compskill.learning.learner import Learner

__all__ = ["CHECKPOINT_FORMAT_VERSION", "has_checkpoint", "load_checkpoint", "save_checkpoint"]

CHECKPOINT_FORMAT_VERSION = 1


def _save_trial(path: Path, trial: TrialResult, weight: float) -> None:
    with atomic_path(path) as tmp:
        np.savez(
            tmp,
            times=trial.times,
            states=trial.states,
            controls=trial.controls,
            transition=trial.transition,
            weight=np.array(weight),
            trace=np.array(trial.trace.to_jsonl()),
            extras_keys=np.array(sorted(trial.extras), dtype=str),
            **{f"extras_{i}": trial.extras[k] for i, k in enumerate(sorted(trial.extras))},
            meta=np.array(
                json.dumps(
                    {
                        "outcome": trial.outcome,
                        "stop_reason": trial.stop_reason,
                        "truth": trial.truth,
                        "seed": trial.seed,
                    }
                )
            ),
        )


def _load_trial(path: Path) -> tuple[TrialResult, float]:
    with np.load(path) as z:
        meta = json.loads(str(z["meta"]))
        trial = TrialResult(
            times=z["times"],
            states=z["states"],
            controls=z["controls"],
            transition=z["transition"],
            trace=FiringTrace.from_jsonl(str(z["trace"])),
            outcome=meta["outcome"],
            stop_reason=meta["stop_reason"],
            truth=meta["truth"],
            seed=int(meta["seed"]),
            extras={
                str(k): z[f"extras_{i}"]
                for i, k in enumerate(z["extras_keys"] if "extras_keys" in z else [])
            },
        )
        return trial, float(z["weight"])


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def save_checkpoint(learner: Learner, run: str | os.PathLike[str]) -> Path:
    """Write the learner's state after ``len(learner.records)`` trials; return its folder."""
    run = Path(run)
    n = len(learner.records)
    data_dir = run / "trial_data"
    data_dir.mkdir(parents=True, exist_ok=True)
    for index, trial, weight in learner.trial_data_items():
        path = data_dir / f"trial_{index:05d}.npz"
        if not path.exists():
            _save_trial(path, trial, weight)
    if learner._graded:
        graded_dir = run / "graded_trials"
        graded_dir.mkdir(parents=True, exist_ok=True)
        for index, trial, ev in learner._graded:
            path = graded_dir / f"trial_{index:05d}.npz"
            if not path.exists():
                _save_trial(path, trial, ev.score)
    folder = run / "checkpoints" / f"ckpt_{n:05d}"
    if folder.exists():  # a partial folder left by an interruption
        shutil.rmtree(folder)
    learner.skill.save(folder)
    atomic_write_json(
        folder / "state.json",
        {
            "format": "compskill-checkpoint",
            "format_version": CHECKPOINT_FORMAT_VERSION,
            "n_trials": n,
            "records": [r.to_dict() for r in learner.records],
            "demo_weights": learner.demo_weights.tolist(),
            "baseline": learner._baseline,
            "dead_ends": learner._dead_ends,
            "data_policies": learner._data_policies,
            "hyper": {
                k: {kk: _plain(vv) for kk, vv in v.items()} for k, v in learner._hyper.items()
            },
            "trial_data": [index for index, _, _ in learner.trial_data_items()],
            "rhythm_demos": {k: sorted(v) for k, v in learner._rhythm_demos.items()},
            "exploration": {
                k: {kk: vv.tolist() for kk, vv in v.items()}
                for k, v in learner._exploration.items()
            },
            "tries": {k: v.tolist() for k, v in learner._tries.items()},
            "tried_by": {str(k): v for k, v in learner._tried_by.items()},
            "settled": learner._settled,
            "fired_states": learner._fired_states,
            "graded": [
                {
                    "index": index,
                    "success_prob": ev.success_prob,
                    "success": ev.success,
                    "score": ev.score,
                    "transition_scores": ev.transition_scores,
                }
                for index, _, ev in learner._graded
            ],
            "critic_fitted_on": learner._critic_fitted_on,
            "rhythms": learner._rhythms,
            "rhythm_tries": {k: v.tolist() for k, v in learner._rhythm_tries.items()},
            "rhythm_of_trial": {str(k): v for k, v in learner._rhythm_of_trial.items()},
            "tries_by_rhythm": {
                p: {k: v.tolist() for k, v in d.items()}
                for p, d in learner._tries_by_rhythm.items()
            },
        },
    )
    atomic_write_json(run / "checkpoint.json", {"folder": folder.name, "n_trials": n})
    for old in (run / "checkpoints").iterdir():
        if old.name != folder.name:
            shutil.rmtree(old, ignore_errors=True)
    return folder


def has_checkpoint(run: str | os.PathLike[str]) -> bool:
    """Whether ``run`` holds a complete checkpoint."""
    pointer = Path(run) / "checkpoint.json"
    if not pointer.exists():
        return False
    folder = Path(run) / "checkpoints" / json.loads(pointer.read_text())["folder"]
    return (folder / "state.json").exists()


def load_checkpoint(learner: Learner, run: str | os.PathLike[str]) -> int:
    """Restore ``learner`` (built with the run's skill, demonstrations and config) from ``run``.

    Returns
    -------
    int
        The number of practice trials already done.

    Raises
    ------
    FileNotFoundError
        If ``run`` holds no complete checkpoint.
    ValueError
        If the checkpoint is of another format version.
    """
    from compskill.learning.learner import TrialRecord

    run = Path(run)
    if not has_checkpoint(run):
        raise FileNotFoundError(f"{run}: no checkpoint to resume from (checkpoint.json)")
    folder = run / "checkpoints" / json.loads((run / "checkpoint.json").read_text())["folder"]
    state = json.loads((folder / "state.json").read_text())
    if state.get("format_version") != CHECKPOINT_FORMAT_VERSION:
        raise ValueError(
            f"{folder}: checkpoint format_version {state.get('format_version')!r} "
            f"is not supported (this compskill reads {CHECKPOINT_FORMAT_VERSION})"
        )
    learner.skill = LearnedSkill.load(folder)
    learner.lfd_skill = LearnedSkill.load(run / "lfd_skill")
    learner.records = [TrialRecord(**r) for r in state["records"]]
    learner.demo_weights = np.array(state["demo_weights"], dtype=float)
    learner._baseline = state["baseline"]
    learner._dead_ends = {k: list(v) for k, v in state["dead_ends"].items()}
    learner._data_policies = {k: list(v) for k, v in state["data_policies"].items()}
    learner._hyper = {
        k: {kk: (np.array(vv) if isinstance(vv, list) else vv) for kk, vv in v.items()}
        for k, v in state["hyper"].items()
    }
    learner._trial_data = [
        (index, *_load_trial(run / "trial_data" / f"trial_{index:05d}.npz"))
        for index in state["trial_data"]
    ]
    learner._rhythm_demos = {k: set(v) for k, v in state.get("rhythm_demos", {}).items()}
    learner._exploration = {
        k: {kk: np.array(vv) for kk, vv in v.items()}
        for k, v in state.get("exploration", {}).items()
    }
    for k, v in state.get("tries", {}).items():
        learner._tries[k] = np.array(v, dtype=float)
    learner._tried_by = {
        int(k): {p: list(v) for p, v in d.items()} for k, d in state.get("tried_by", {}).items()
    }
    learner._settled = bool(state.get("settled", False))
    learner._fired_states = {k: list(v) for k, v in state.get("fired_states", {}).items()}
    learner._graded = [
        (
            g["index"],
            _load_trial(run / "graded_trials" / f"trial_{g['index']:05d}.npz")[0],
            Evaluation(
                float(g["success_prob"]),
                bool(g["success"]),
                float(g["score"]),
                {k: float(v) for k, v in g["transition_scores"].items()},
            ),
        )
        for g in state.get("graded", [])
    ]
    learner._critic_fitted_on = int(state.get("critic_fitted_on", 0))
    learner._rhythms = {k: dict(v) for k, v in state.get("rhythms", {}).items()}
    learner._rhythm_tries = {
        k: np.array(v, dtype=float) for k, v in state.get("rhythm_tries", {}).items()
    }
    learner._tries_by_rhythm = {
        p: {k: np.array(v, dtype=float) for k, v in d.items()}
        for p, d in state.get("tries_by_rhythm", {}).items()
    }
    learner._rhythm_of_trial = {
        int(k): dict(v) for k, v in state.get("rhythm_of_trial", {}).items()
    }
    return int(state["n_trials"])
