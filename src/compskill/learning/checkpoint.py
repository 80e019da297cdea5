"""Checkpoints of a practising learner, so that an interrupted run resumes exactly.

After every batch the learner's whole state is written into a run folder::

    RUN/checkpoints/ckpt_NNNNN/   the skill after NNNNN trials (LearnedSkill.save) and
                                  state.json (the learner's PracticeState, whole: records,
                                  demonstration weights, baseline, bandits, ...); champion/,
                                  the best graded policies so far (a rollback's target)
    RUN/trial_data/trial_NNNNN.npz  each successful trial whose data joined the policies
                                  (written once, never changed)
    RUN/graded_trials/trial_NNNNN.npz  each trial the human graded, when the critic is refitted
                                  on them (``CriticConfig.refit``; written once)
    RUN/relabelled_trials/trial_NNNNN.npz  each trial the mentor relabelled, with its controls
                                  (written once)
    RUN/checkpoint.json           the name of the latest complete checkpoint folder, its trial
                                  count and the run's seconds so far

The pointer file is replaced atomically *after* its folder is complete, and older folders are
removed only after that, so a ``kill -9`` at any moment leaves the previous checkpoint intact
and nothing written before is lost. Resuming reloads the state and continues with the next
batch; since trial seeds come from the experiment seed by trial index and every adaptation is
applied in trial order, a resumed run reaches the same result as an uninterrupted one.

A damaged checkpoint (a truncated or missing file, a pointer naming anything but one of the
run's own checkpoint folders) is refused with a ``ValueError`` that names the file; it is never
mistaken for a run without a checkpoint, which would start practice again from trial 0.
"""

from __future__ import annotations

import copy
import json
import os
import re
import shutil
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from compskill._io import atomic_path, atomic_write_json, read_json
from compskill._npz import check_npz
from compskill.learning.skill import LearnedSkill
from compskill.learning.state import PracticeState
from compskill.petri.trace import FiringTrace
from compskill.runtime.executor import TrialResult

if TYPE_CHECKING:  # pragma: no cover
    from compskill.learning.learner import Learner

__all__ = [
    "CHECKPOINT_FORMAT_VERSION",
    "checkpoint_wall_s",
    "has_checkpoint",
    "load_checkpoint",
    "save_checkpoint",
]

CHECKPOINT_FORMAT_VERSION = 2

# where the trials of each part of the state that keeps trials are written
_TRIAL_DIRS = {
    "trial_data": "trial_data",
    "relabelled": "relabelled_trials",
    "graded": "graded_trials",
}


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
    try:
        return _read_trial(path)
    except FileNotFoundError:
        raise ValueError(f"{path}: missing: the checkpoint's trial data is gone") from None
    except (
        OSError,
        ValueError,
        KeyError,
        TypeError,
        EOFError,
        RecursionError,
        zipfile.BadZipFile,
    ) as exc:
        raise ValueError(f"{path}: damaged trial file ({type(exc).__name__}: {exc})") from None


def _read_trial(path: Path) -> tuple[TrialResult, float]:
    check_npz(path)  # array headers checked before numpy allocates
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


def save_checkpoint(
    learner: Learner, run: str | os.PathLike[str], *, wall_s: float | None = None
) -> Path:
    """Write the learner's state after ``len(learner.records)`` trials; return its folder.

    ``wall_s``, the seconds the run has taken so far, is kept with the checkpoint, so that a
    resumed run counts the time before its interruption (up to this checkpoint).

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
        ("relabelled", [(index, trial, w) for index, trial, w in state.relabelled]),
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
    if state.champion_policies is not None:  # the best graded policies, for a rollback
        champion = copy.copy(state.skill)
        champion.policies = state.champion_policies
        champion.save(folder / "champion")
    atomic_write_json(
        folder / "state.json",
        {
            "format": "compskill-checkpoint",
            "format_version": CHECKPOINT_FORMAT_VERSION,
            "n_trials": n,
            "state": state.to_json(),
        },
    )
    pointer: dict[str, object] = {"folder": folder.name, "n_trials": n}
    if wall_s is not None:
        pointer["wall_s"] = float(wall_s)
    atomic_write_json(run / "checkpoint.json", pointer)
    for old in (run / "checkpoints").iterdir():
        if old.name != folder.name:
            shutil.rmtree(old, ignore_errors=True)
    return folder


_FOLDER = re.compile(r"ckpt_[0-9]{5,}")


def _pointed_folder(run: Path) -> tuple[dict, Path]:
    """``checkpoint.json`` and the folder it names, checked to be one of ``run``'s."""
    pointer_path = run / "checkpoint.json"
    pointer = read_json(pointer_path, keys=("folder", "n_trials"))
    name = pointer["folder"]
    if not isinstance(name, str) or not _FOLDER.fullmatch(name):
        raise ValueError(
            f"{pointer_path}: folder: expected a checkpoint folder name like 'ckpt_00012', "
            f"got {name!r}"
        )
    return pointer, run / "checkpoints" / name


def has_checkpoint(run: str | os.PathLike[str]) -> bool:
    """Whether ``run`` holds a checkpoint (False when it has no ``checkpoint.json``: a run
    interrupted before its first one).

    Raises
    ------
    ValueError
        If ``checkpoint.json`` is damaged or names a folder that is not a complete checkpoint
        of ``run`` (a damaged run is not silently started again).
    """
    run = Path(run)
    if not (run / "checkpoint.json").exists():
        return False
    pointer, folder = _pointed_folder(run)
    if not (folder / "state.json").is_file():
        raise ValueError(
            f"{run / 'checkpoint.json'}: names {pointer['folder']}, but "
            f"{folder / 'state.json'} is missing: the checkpoint is damaged (start the run "
            "again with --force)"
        )
    return True


def checkpoint_wall_s(run: str | os.PathLike[str]) -> float:
    """Seconds the run had taken at its latest checkpoint (0 when none was recorded)."""
    run = Path(run)
    if not has_checkpoint(run):
        return 0.0
    wall = _pointed_folder(run)[0].get("wall_s", 0.0)
    if isinstance(wall, bool) or not isinstance(wall, (int, float)) or not wall >= 0.0:
        raise ValueError(f"{run / 'checkpoint.json'}: wall_s: expected seconds >= 0, got {wall!r}")
    return float(wall)


def load_checkpoint(learner: Learner, run: str | os.PathLike[str]) -> int:
    """Restore ``learner`` (built with the run's skill, demonstrations and config) from ``run``.

    Returns
    -------
    int
        The number of practice trials already done.

    Raises
    ------
    FileNotFoundError
        If ``run`` holds no checkpoint.
    ValueError
        If the checkpoint is of another format version, or any of its files is damaged or
        missing (the message names the file).
    """
    run = Path(run)
    if not has_checkpoint(run):
        raise FileNotFoundError(f"{run}: no checkpoint to resume from (checkpoint.json)")
    folder = _pointed_folder(run)[1]
    state_path = folder / "state.json"
    state = read_json(state_path, keys=("format_version", "n_trials", "state"))
    if state.get("format_version") != CHECKPOINT_FORMAT_VERSION:
        raise ValueError(
            f"{folder}: checkpoint format_version {state.get('format_version')!r} "
            f"is not supported (this compskill reads {CHECKPOINT_FORMAT_VERSION})"
        )
    skill = LearnedSkill.load(folder)
    lfd_skill = LearnedSkill.load(run / "lfd_skill")
    try:
        learner.state = PracticeState.from_json(
            state["state"],
            skill=skill,
            lfd_skill=lfd_skill,
            load_trial=lambda kind, index: _load_trial(
                run / _TRIAL_DIRS[kind] / f"trial_{index:05d}.npz"
            ),
        )
        n_trials = int(state["n_trials"])
        if (folder / "champion").is_dir():
            learner.state.champion_policies = LearnedSkill.load(folder / "champion").policies
    except (KeyError, TypeError, IndexError, AttributeError) as exc:
        raise ValueError(f"{state_path}: damaged state ({type(exc).__name__}: {exc})") from None
    return n_trials
