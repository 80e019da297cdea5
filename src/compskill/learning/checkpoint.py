"""Checkpoints of a practising learner, so that an interrupted run resumes exactly.

After every batch the learner's whole state is written into a run folder::

    RUN/checkpoints/ckpt_NNNNN/   the skill after NNNNN trials (LearnedSkill.save) and
                                  state.json (the learner's PracticeState, whole: records,
                                  demonstration weights, baseline, bandits, ...)
    RUN/trial_data/trial_NNNNN.npz  each successful trial whose data joined the policies
                                  (written once, never changed)
    RUN/graded_trials/trial_NNNNN.npz  each trial the human graded, when the critic is refitted
                                  on them (``CriticConfig.refit``; written once)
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
from typing import TYPE_CHECKING

import numpy as np

from compskill._io import atomic_path, atomic_write_json
from compskill.learning.skill import LearnedSkill
from compskill.learning.state import PracticeState
from compskill.petri.trace import FiringTrace
from compskill.runtime.executor import TrialResult

if TYPE_CHECKING:  # pragma: no cover
    from compskill.learning.learner import Learner

__all__ = ["CHECKPOINT_FORMAT_VERSION", "has_checkpoint", "load_checkpoint", "save_checkpoint"]

CHECKPOINT_FORMAT_VERSION = 2

# where the trials of each part of the state that keeps trials are written
_TRIAL_DIRS = {"trial_data": "trial_data", "graded": "graded_trials"}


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


def save_checkpoint(learner: Learner, run: str | os.PathLike[str]) -> Path:
    """Write the learner's state after ``len(learner.records)`` trials; return its folder.

    Raises
    ------
    ValueError
        If the learner has not learned from its demonstrations yet.
    """
    state = learner.state
    if state.skill is None:
        raise ValueError("learner: nothing to checkpoint before learn_from_demonstrations()")
    run = Path(run)
    n = len(state.records)
    for kind, items in (
        ("trial_data", [(index, trial, w) for index, trial, w in state.trial_data]),
        ("graded", [(index, trial, ev.score) for index, trial, ev in state.graded]),
    ):
        if not items:
            continue
        data_dir = run / _TRIAL_DIRS[kind]
        data_dir.mkdir(parents=True, exist_ok=True)
        for index, trial, weight in items:
            path = data_dir / f"trial_{index:05d}.npz"
            if not path.exists():
                _save_trial(path, trial, weight)
    folder = run / "checkpoints" / f"ckpt_{n:05d}"
    if folder.exists():  # a partial folder left by an interruption
        shutil.rmtree(folder)
    state.skill.save(folder)
    atomic_write_json(
        folder / "state.json",
        {
            "format": "compskill-checkpoint",
            "format_version": CHECKPOINT_FORMAT_VERSION,
            "n_trials": n,
            "state": state.to_json(),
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
    learner.state = PracticeState.from_json(
        state["state"],
        skill=LearnedSkill.load(folder),
        lfd_skill=LearnedSkill.load(run / "lfd_skill"),
        load_trial=lambda kind, index: _load_trial(
            run / _TRIAL_DIRS[kind] / f"trial_{index:05d}.npz"
        ),
    )
    return int(state["n_trials"])
