"""Run folders: learning, evaluating and summarising a skill on disk.

A run folder holds everything a learner produced::

    RUN/config.json        the learner's settings, task, inputs and seeds
    RUN/demos.h5           the demonstrations (copied in unless the file is inside RUN already)
    RUN/skill/             the learned skill (LearnedSkill.save)
    RUN/lfd_skill/         the skill learned from demonstrations only (the LfD-only baseline)
    RUN/trials.jsonl       one line per practice trial (TrialRecord)
    RUN/evaluation.jsonl   one line per evaluation trial (written by evaluate_run)
    RUN/summary.json       the figures (see :func:`summarise`)
    RUN/plots/*.png        written by compskill.learning.report

Every file is written atomically. :func:`learn_run` and :func:`evaluate_run` are what
``compskill learn`` and ``compskill run`` call.

A run folder survives being moved: ``config.json`` names its demonstration file relative to the
folder, with the file's SHA-256 (``demos_sha256``), and resuming or evaluating the run refuses a
missing or changed file (:func:`run_demos`). A run folder written before that names the file by
its absolute path, without a hash, and keeps working where that path holds.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from compskill._io import (
    atomic_path,
    atomic_write_json,
    atomic_write_text,
    read_json,
    read_jsonl,
    remove_stale_temporaries,
)
from compskill._validation import check_int
from compskill.data import DemoSet, load_demos
from compskill.learning.config import LearnerConfig
from compskill.learning.learner import Learner, TrialRecord, evaluate_skill
from compskill.learning.skill import LearnedSkill, task_settings
from compskill.learning.tasks import TaskSpec, get_task, task_names
from compskill.learning.trials import trial_seeds
from compskill.petri import SkillDefinition, load_skill, save_skill

__all__ = [
    "check_run_folder",
    "evaluate_run",
    "evaluation_seeds",
    "is_run_folder",
    "learn_run",
    "load_learner",
    "load_records",
    "prepare_run_folder",
    "resolve_task",
    "run_config",
    "run_demos",
    "summarise",
]


def resolve_task(name: str) -> TaskSpec:
    """A task by name, by reference (``"module:attr"``, :func:`get_task`) or by its
    environment's Gymnasium id.

    Raises
    ------
    ValueError
        If no known task has that name or environment id, or the reference does not import.
    """
    if ":" in name or name in task_names():
        return get_task(name)
    for task in task_names():
        spec = get_task(task)
        if name in (spec.name, spec.env_id):
            return spec
    raise ValueError(
        f"env: unknown task or environment {name!r}; known: "
        f"{[(t, get_task(t).env_id) for t in task_names()]}"
    )


def _jsonl(rows: list[dict[str, Any]]) -> str:
    return "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _demos_into_run(demos: str | os.PathLike[str], run: Path) -> str:
    """The demonstration file as a path relative to ``run``: copied to ``run/demos.h5`` unless
    it is inside ``run`` already."""
    source, root = Path(demos).resolve(), run.resolve()
    if not source.is_relative_to(root):
        with atomic_path(root / "demos.h5") as tmp:
            shutil.copyfile(source, tmp)
        source = root / "demos.h5"
    return source.relative_to(root).as_posix()


def run_demos(run: str | os.PathLike[str], config: dict[str, Any] | None = None) -> Path:
    """The demonstration file of the run folder ``run``, checked against its recorded hash.

    Parameters
    ----------
    run : path
        The run folder.
    config : dict, optional
        Its ``config.json`` (read from ``run`` when not given).

    Returns
    -------
    Path
        ``config["demos"]`` (relative to ``run``, or absolute in a run folder written before
        demonstrations were kept with the run).

    Raises
    ------
    FileNotFoundError
        If the run records a hash (``demos_sha256``) and the file is missing.
    ValueError
        If the file's SHA-256 differs from the recorded one.
    """
    run = Path(run)
    cfg = run_config(run) if config is None else config
    path = Path(cfg["demos"])
    path = path if path.is_absolute() else run / path
    expected = cfg.get("demos_sha256")
    if expected is None:
        return path
    if not path.is_file():
        raise FileNotFoundError(
            f"{run / 'config.json'}: demos: the run's demonstration file {path} is missing "
            f"(expected sha256 {expected})"
        )
    got = _sha256(path)
    if got != expected:
        raise ValueError(
            f"{run / 'config.json'}: demos: the demonstration file {path} is not the one the "
            f"run learned from: sha256 {got}, expected {expected}"
        )
    return path


def run_config(run: str | os.PathLike[str]) -> dict[str, Any]:
    """The run folder's ``config.json`` (its task, demonstrations and the learner's settings).

    Raises
    ------
    FileNotFoundError
        If ``run`` has no ``config.json``.
    ValueError
        If it is not JSON or lacks ``task``, ``demos`` or ``learner`` (the message names it).
    """
    return read_json(Path(run) / "config.json", keys=("task", "demos", "learner"))


def is_run_folder(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a folder holding a run (its ``config.json`` names a task and the
    learner's settings)."""
    config = Path(path) / "config.json"
    if not config.is_file():
        return False
    try:
        cfg = json.loads(config.read_text())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return False
    return isinstance(cfg, dict) and "task" in cfg and "learner" in cfg


def check_run_folder(out: str | os.PathLike[str], *, overwrite: bool = False) -> None:
    """Refuse to start a run in ``out`` where that would mix two runs or clobber a file.

    Raises
    ------
    FileExistsError
        If ``out`` (or the nearest of its parents that exists) is a file, holds a run
        (:func:`is_run_folder`) and ``overwrite`` is False, or holds files of a run without its
        ``config.json`` (a folder compskill cannot tell from the user's own: it is never
        removed).
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"output: {out} is a file, expected a run folder")
    if not out.is_dir():
        parent = next((p for p in out.parents if p.exists()), None)
        if parent is not None and not parent.is_dir():
            raise FileExistsError(f"output: cannot make {out}: {parent} is a file, not a folder")
        return
    if is_run_folder(out):
        if not overwrite:
            raise FileExistsError(
                f"output: {out} holds a run already (config.json); give --force to replace it "
                f"(the folder is removed whole) or --resume {out} to continue it"
            )
        return
    left = sorted(p.name for p in out.iterdir() if p.name in _RUN_ENTRIES)
    if left:
        raise FileExistsError(
            f"output: {out} holds files of a run ({', '.join(left)}) but no config.json; "
            "remove them or choose another folder"
        )


def prepare_run_folder(out: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Make ``out`` ready for a new run and return it: :func:`check_run_folder`, then, with
    ``overwrite``, the run already there removed whole, then the folder created.

    A task's main job calls this where it first writes into its folder (after checking its
    arguments, so that bad arguments remove nothing).
    """
    out = Path(out)
    check_run_folder(out, overwrite=overwrite)
    if overwrite and is_run_folder(out):
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    return out


# What a run writes into its folder; a folder holding any of them without a config.json is
# neither a run nor free.
_RUN_ENTRIES = frozenset(
    {
        "checkpoint.json",
        "checkpoints",
        "trial_data",
        "graded_trials",
        "skill",
        "lfd_skill",
        "trials.jsonl",
        "evaluation.jsonl",
        "summary.json",
        "definition.yaml",
    }
)


def _check_demos_task(demo_set: DemoSet, spec: TaskSpec, source: Any) -> None:
    """Refuse demonstrations of another task; those of a variant of the task (a known task on
    the same environment, e.g. with other arguments) are the task's."""
    if not demo_set.task or demo_set.task in (spec.name, spec.key):
        return
    try:
        same_env = get_task(demo_set.task).env_id == spec.env_id
    except (ValueError, TypeError):
        same_env = False
    if not same_env:
        where = "" if isinstance(source, DemoSet) else f"{source}: "
        raise ValueError(
            f"{where}task: the demonstrations are of task {demo_set.task!r}, expected "
            f"{spec.name!r} (the task learned) or a task on its environment {spec.env_id!r}"
        )


def _start_run_folder(
    out: Path,
    definition: SkillDefinition,
    demos: DemoSet | str | os.PathLike[str],
    demo_set: DemoSet,
    spec: TaskSpec,
    config: LearnerConfig,
    overwrite: bool,
) -> None:
    """Write the run's inputs into ``out`` (replacing a run there when ``overwrite``)."""
    if (
        overwrite
        and is_run_folder(out)
        and not isinstance(demos, DemoSet)
        and Path(demos).resolve().is_relative_to(out.resolve())
    ):
        raise ValueError(
            f"demos: {demos} lies inside the run folder {out} that replacing it would remove; "
            "move the file out of it first"
        )
    prepare_run_folder(out, overwrite=overwrite)
    if isinstance(demos, DemoSet):
        demos = demos.save(out / "demos.h5")
    demos_path = _demos_into_run(demos, out)
    save_skill(definition, out / "definition.yaml")
    atomic_write_json(
        out / "config.json",
        {
            "task": spec.key,
            "skill": definition.name,
            "demos": demos_path,
            "demos_sha256": _sha256(out / demos_path),
            "n_demos": len(demo_set),
            "learner": config.to_dict(),
        },
    )


def learn_run(
    skill: SkillDefinition | str | os.PathLike[str] | None,
    demos: DemoSet | str | os.PathLike[str] | None,
    task: TaskSpec | str | None,
    out: str | os.PathLike[str],
    *,
    config: LearnerConfig | None = None,
    progress: Callable[[TrialRecord], Any] | None = None,
    human: Any = None,
    resume: bool = False,
    overwrite: bool = False,
    relabel: Any = None,
) -> Learner:
    """Steps 1-12 into a run folder: learn from demonstrations, practise, save.

    Once the skill is learned from the demonstrations (nothing is written before, so
    demonstrations the learner refuses leave no trace), the folder gets ``definition.yaml``
    (the mentor's net as given), ``config.json``, the demonstrations and a checkpoint; then a
    checkpoint after every practice batch (see :mod:`compskill.learning.checkpoint`), so
    ``resume=True`` continues an interrupted run.

    Parameters
    ----------
    skill : SkillDefinition or path
        The mentor's definition (a skill file). Ignored when resuming.
    demos : DemoSet or path
        The labelled demonstrations (an HDF5 file; a ``DemoSet`` is saved into the run as
        ``demos.h5``). Ignored when resuming.
    task : TaskSpec or str
        Task name or environment id. Ignored when resuming.
    out : path
        The run folder.
    config : LearnerConfig, optional
        Ignored when resuming (the run's own ``config.json`` is used).
    progress : callable, optional
        Called with each practice :class:`TrialRecord` (when resuming: the new ones).
    human : callable, optional
        Step 6's human evaluation, see :meth:`Learner.practise`.
    relabel : callable, optional
        The mentor's relabelling of the trials it watches, see :meth:`Learner.practise`.
    resume : bool, default False
        Continue the run in ``out`` from its latest checkpoint.
    overwrite : bool, default False
        Replace a run already in ``out`` (the folder is removed whole first); without it, a
        folder holding a run is refused. Ignored when resuming.

    Returns
    -------
    Learner
        The learner, with ``skill``, ``lfd_skill`` and ``records``.

    Raises
    ------
    FileExistsError
        If ``out`` holds a run and ``overwrite`` is False, or is a file (see
        :func:`check_run_folder`).
    FileNotFoundError
        When resuming a folder without ``config.json``, or whose demonstration file is missing.
    ValueError
        When resuming a run whose demonstration file changed (see :func:`run_demos`), or the
        demonstrations are of another task.
    """
    from compskill.learning.checkpoint import (
        checkpoint_wall_s,
        has_checkpoint,
        load_checkpoint,
        save_checkpoint,
    )

    t0 = time.perf_counter()
    out = Path(out)
    before_s = 0.0
    if resume:
        if not (out / "config.json").exists():
            raise FileNotFoundError(f"{out}: not a run folder to resume (no config.json)")
        remove_stale_temporaries(out)  # what a killed session was writing (the files are intact)
        spec, definition, demos_file, demo_set, config = _saved_run(out)
    else:
        check_run_folder(out, overwrite=overwrite)
        spec = resolve_task(task) if isinstance(task, str) else task
        definition = skill if isinstance(skill, SkillDefinition) else load_skill(skill)
        demos_file = None if isinstance(demos, DemoSet) else demos
        demo_set = demos if isinstance(demos, DemoSet) else load_demos(demos)
        _check_demos_task(demo_set, spec, demos)
        config = config or LearnerConfig()
    where = "" if demos_file is None else f"{demos_file}: "
    try:
        learner = Learner(definition, demo_set, spec, config)
    except ValueError as exc:  # the demonstrations do not fit the skill or the task
        raise ValueError(f"{where}{exc}") from exc
    if resume and has_checkpoint(out):
        load_checkpoint(learner, out)
        before_s = checkpoint_wall_s(out)
        # a checkpoint written before skills carried their settings
        settings = task_settings(spec, config.practice.decision_period)
        for skill in (learner.skill, learner.lfd_skill):
            skill.settings = skill.settings or settings
    else:
        # learned before anything is written: demonstrations the learner refuses leave no
        # trace in the run folder
        try:
            learner.learn_from_demonstrations()
        except ValueError as exc:  # e.g. no failed demonstration for the critic
            raise ValueError(f"{where}{exc}") from exc
        if not resume:
            _start_run_folder(out, definition, demos, demo_set, spec, config, overwrite)
        learner.lfd_skill.save(out / "lfd_skill")
        save_checkpoint(learner, out, wall_s=time.perf_counter() - t0)

    def after_batch(lr: Learner) -> None:
        atomic_write_text(out / "trials.jsonl", _jsonl([r.to_dict() for r in lr.records]))
        save_checkpoint(lr, out, wall_s=before_s + time.perf_counter() - t0)

    learner.practise(progress=progress, human=human, after_batch=after_batch, relabel=relabel)
    learner.skill.meta.update(
        {
            "trials": len(learner.records),
            "learned": learner.learned(),
            "policy_versions": learner.state.versions,
        }
    )
    learner.skill.save(out / "skill")
    atomic_write_text(out / "trials.jsonl", _jsonl([r.to_dict() for r in learner.records]))
    summary = summarise(out)
    # the time of the sessions before an interruption, up to their last checkpoint, counts too
    summary["learn_wall_s"] = before_s + time.perf_counter() - t0
    summary["resumed"] = bool(resume)
    summary["wall_s"] = summary["learn_wall_s"] + float(summary.get("eval_wall_s", 0.0))
    atomic_write_json(out / "summary.json", summary)
    return learner


def _saved_run(run: Path) -> tuple[TaskSpec, SkillDefinition, Path, DemoSet, LearnerConfig]:
    """What a run folder saved to rebuild its learner: task, definition, demonstration file,
    demonstrations and settings (:meth:`LearnerConfig.from_saved`)."""
    cfg = run_config(run)
    demos_file = run_demos(run, cfg)
    return (
        resolve_task(cfg["task"]),
        load_skill(run / "definition.yaml"),
        demos_file,
        load_demos(demos_file),
        LearnerConfig.from_saved(cfg["learner"]),
    )


def load_learner(run: str | os.PathLike[str]) -> Learner:
    """The learner of the run folder ``run`` as its latest checkpoint left it (after the last
    practice batch it saved; a finished run's, before practice settled on its best arms), to
    study or resume by hand. Nothing in ``run`` is written.

    Raises
    ------
    FileNotFoundError
        If ``run`` has no ``config.json`` or no checkpoint.
    ValueError
        As :func:`learn_run` when resuming (a changed or damaged run).
    """
    from compskill.learning.checkpoint import load_checkpoint

    run = Path(run)
    if not (run / "config.json").exists():
        raise FileNotFoundError(f"{run}: not a run folder (no config.json)")
    spec, definition, _, demo_set, config = _saved_run(run)
    learner = Learner(definition, demo_set, spec, config)
    load_checkpoint(learner, run)
    return learner


#: The fields every record of a run's JSON Lines files has (as the learner and the evaluation
#: write them), with their JSON types; what reads them (summaries, reports, plots) may rely on
#: these. A file not listed is only required to hold objects.
RECORD_FIELDS: dict[str, dict[str, tuple[type, ...]]] = {
    "trials.jsonl": {
        "trial": (int,),
        "truth_success": (bool,),
        "graded_success": (bool,),
        "fire_probs": (dict,),
        "demo_weight_by_style": (dict,),
        "transition_scores": (dict,),
    },
    "evaluation.jsonl": {"skill": (str,), "seed": (int,), "success": (bool,)},
}


def load_records(run: str | os.PathLike[str], name: str = "trials.jsonl") -> list[dict[str, Any]]:
    """The records of a run's JSONL file ``name``, one JSON object a line (empty if the file
    does not exist), each with the fields of :data:`RECORD_FIELDS` for that file.

    Raises
    ------
    ValueError
        If the file is not UTF-8, or a line is not JSON, is nested past the JSON reader, is not
        an object, or lacks a field or holds it with the wrong type (the message names the
        file, the line and the field).
    """
    path = Path(run) / name
    if not path.exists():
        return []
    return read_jsonl(path, types=RECORD_FIELDS.get(name, {}))


def summarise(run: str | os.PathLike[str]) -> dict[str, Any]:
    """The run's figures from its files, merged over any existing ``summary.json``.

    Keys: ``trials``, ``learned``, ``success_rate_final`` (ground truth, last window),
    ``graded_success_rate_final`` (the critic's verdicts, last window), ``added_transitions``,
    ``adaptations`` (count of audit records), ``demo_weight_by_style`` (the mean weight per
    style: the skill's own where practice searched the styles' mixes, else that of the last
    practice trial), ``policy_versions`` (the versions of the policies practice graded),
    ``rollbacks`` (refits it rolled back, each described in the skill's ``meta``),
    ``style_mix`` (the styles' weights kept, where practice searched them), and what
    :func:`evaluate_run` added (``eval_success_rate``, ``eval_trials``,
    ``lfd_only_success_rate``, ``critic_accuracy``).
    """
    run = Path(run)
    old = read_json(run / "summary.json") if (run / "summary.json").exists() else {}
    if not isinstance(old, dict):
        raise ValueError(f"{run / 'summary.json'}: expected a JSON object")
    cfg = run_config(run)
    records = load_records(run)
    window = LearnerConfig.from_dict(cfg["learner"]).practice.window
    last = records[-window:]
    skill = LearnedSkill.load(run / "skill")
    lfd = load_skill(run / "lfd_skill" / "skill.yaml")
    added = [t for t in skill.net.transitions if t not in lfd.net.transitions]
    kept = [m["mix"] for m in skill.meta.get("style_mixes", []) if m.get("kept")]
    old.update(
        {
            "task": cfg["task"],
            "trials": len(records),
            "learned": bool(skill.meta.get("learned", False)),
            "success_rate_final": float(np.mean([r["truth_success"] for r in last]))
            if last
            else 0.0,
            "graded_success_rate_final": float(np.mean([r["graded_success"] for r in last]))
            if last
            else 0.0,
            "added_transitions": added,
            "adaptations": len(skill.net.audit) - len(lfd.net.audit),
            "demo_weight_by_style": _weight_by_style(records, skill, bool(kept)),
            "policy_versions": len(skill.meta.get("policy_versions", [])),
            "rollbacks": len(skill.meta.get("rollbacks", [])),
        }
    )
    if kept:  # the styles' weights practice searched (credit.search) and kept
        old["style_mix"] = kept[0]
    old["wall_s"] = float(old.get("learn_wall_s", 0.0)) + float(old.get("eval_wall_s", 0.0))
    return old


def _weight_by_style(records: list[dict[str, Any]], skill: LearnedSkill, searched: bool):
    """The mean weight of each style's successful demonstrations when practice ended: the
    last trial's, or where practice searched the styles' mixes the kept mix's (the last trial
    may have run another; a mix weighs every demonstration of a style alike)."""
    if not records:
        return skill.weight_by_style()
    last = records[-1]["demo_weight_by_style"]
    if not searched:
        return last
    kept = skill.weight_by_style()
    return {s: kept[s] for s in last}


def evaluation_seeds(seed: int, trials: int) -> list[int]:
    """The seeds of :func:`evaluate_run`'s ``trials`` evaluation trials: children of
    ``SeedSequence([seed, 7919])``, a stream the learner's practice (``SeedSequence(
    config.seed)``) never uses. Baselines compared on the same trials take them from here."""
    seed = check_int(seed, "seed", low=0)
    return trial_seeds(np.random.SeedSequence([seed, 7919]), check_int(trials, "trials", low=1))


def evaluate_run(
    run: str | os.PathLike[str],
    trials: int = 100,
    seed: int = 1,
    *,
    workers: int | None = None,
    baseline: bool = True,
    progress: Callable[[int, Any], Any] | None = None,
) -> dict[str, Any]:
    """Evaluate a run's learned skill (and its LfD-only baseline) on fresh seeds.

    The evaluation seeds are :func:`evaluation_seeds` of ``seed``; the trials run with each
    skill's saved settings (:attr:`LearnedSkill.settings`; for a skill saved without them, the
    run's decision period). Results go to ``evaluation.jsonl`` and ``summary.json``.

    Returns
    -------
    dict
        The updated summary.

    Raises
    ------
    FileNotFoundError, ValueError
        If the run's demonstration file is missing or changed (:func:`run_demos`).
    """
    t0 = time.perf_counter()
    run = Path(run)
    seeds = evaluation_seeds(seed, trials)
    summarise(run)  # a damaged run folder is refused before the trials, not after them
    skill = LearnedSkill.load(run / "skill")
    cfg = run_config(run)
    run_demos(run, cfg)

    def decision_period(sk: LearnedSkill) -> float | None:
        if sk.settings is not None:
            return None
        return LearnerConfig.from_dict(cfg["learner"]).practice.decision_period

    learned = evaluate_skill(
        skill, seeds, workers=workers, decision_period=decision_period(skill), progress=progress
    )
    graded = [skill.critic.evaluate(r) for r in learned["results"]]
    rows = [
        {
            "seed": s,
            "skill": "learned",
            "success": r.success,
            "failure": r.truth.get("failure"),
            "graded_success": bool(ev.success),
            "critic_prob": float(ev.success_prob),
            "outcome": r.outcome,
            "stop_reason": r.stop_reason,
            "duration_s": r.duration,
        }
        for s, r, ev in zip(seeds, learned["results"], graded, strict=True)
    ]
    summary = summarise(run)
    summary.update(
        {
            "eval_success_rate": learned["success_rate"],
            "eval_trials": len(seeds),
            "eval_seed": seed,
            "critic_accuracy": learned["critic_accuracy"],
            "eval_failures": learned["failures"],
        }
    )
    if baseline:
        lfd = LearnedSkill.load(run / "lfd_skill")
        base = evaluate_skill(
            lfd, seeds, workers=workers, decision_period=decision_period(lfd), progress=progress
        )
        rows += [
            {
                "seed": s,
                "skill": "lfd_only",
                "success": r.success,
                "failure": r.truth.get("failure"),
                "graded_success": bool(lfd.critic.evaluate(r).success),
                "outcome": r.outcome,
                "stop_reason": r.stop_reason,
                "duration_s": r.duration,
            }
            for s, r in zip(seeds, base["results"], strict=True)
        ]
        summary.update(
            {"lfd_only_success_rate": base["success_rate"], "lfd_only_failures": base["failures"]}
        )
    atomic_write_text(run / "evaluation.jsonl", _jsonl(rows))
    summary["eval_wall_s"] = time.perf_counter() - t0
    summary["wall_s"] = float(summary.get("learn_wall_s", 0.0)) + summary["eval_wall_s"]
    atomic_write_json(run / "summary.json", summary)
    return summary
