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

from compskill._io import atomic_path, atomic_write_json, atomic_write_text
from compskill._validation import check_int
from compskill.data import DemoSet, load_demos
from compskill.learning.config import LearnerConfig
from compskill.learning.learner import Learner, TrialRecord, evaluate_skill
from compskill.learning.skill import LearnedSkill, task_settings
from compskill.learning.tasks import TaskSpec, get_task, task_names
from compskill.learning.trials import trial_seeds
from compskill.petri import SkillDefinition, load_skill, save_skill

__all__ = [
    "evaluate_run",
    "evaluation_seeds",
    "learn_run",
    "load_records",
    "resolve_task",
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
    cfg = json.loads((run / "config.json").read_text()) if config is None else config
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
) -> Learner:
    """Steps 1-12 into a run folder: learn from demonstrations, practise, save.

    The folder gets ``definition.yaml`` (the mentor's net as given) and ``config.json`` first,
    then a checkpoint after the demonstrations and after every practice batch (see
    :mod:`compskill.learning.checkpoint`), so ``resume=True`` continues an interrupted run.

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
    resume : bool, default False
        Continue the run in ``out`` from its latest checkpoint.

    Returns
    -------
    Learner
        The learner, with ``skill``, ``lfd_skill`` and ``records``.

    Raises
    ------
    FileNotFoundError
        When resuming a folder without ``config.json``, or whose demonstration file is missing.
    ValueError
        When resuming a run whose demonstration file changed (see :func:`run_demos`).
    """
    from compskill.learning.checkpoint import has_checkpoint, load_checkpoint, save_checkpoint

    t0 = time.perf_counter()
    out = Path(out)
    if resume:
        if not (out / "config.json").exists():
            raise FileNotFoundError(f"{out}: not a run folder to resume (no config.json)")
        cfg = json.loads((out / "config.json").read_text())
        spec = resolve_task(cfg["task"])
        definition = load_skill(out / "definition.yaml")
        demo_set = load_demos(run_demos(out, cfg))
        config = LearnerConfig.from_dict(cfg["learner"])
    else:
        spec = resolve_task(task) if isinstance(task, str) else task
        definition = skill if isinstance(skill, SkillDefinition) else load_skill(skill)
        demo_set = demos if isinstance(demos, DemoSet) else load_demos(demos)
        config = config or LearnerConfig()
        out.mkdir(parents=True, exist_ok=True)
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
    learner = Learner(definition, demo_set, spec, config)
    if resume and has_checkpoint(out):
        load_checkpoint(learner, out)
        # a checkpoint written before skills carried their settings
        settings = task_settings(spec, config.practice.decision_period)
        for skill in (learner.skill, learner.lfd_skill):
            skill.settings = skill.settings or settings
    else:
        learner.learn_from_demonstrations()
        learner.lfd_skill.save(out / "lfd_skill")
        save_checkpoint(learner, out)

    def after_batch(lr: Learner) -> None:
        atomic_write_text(out / "trials.jsonl", _jsonl([r.to_dict() for r in lr.records]))
        save_checkpoint(lr, out)

    learner.practise(progress=progress, human=human, after_batch=after_batch)
    learner.skill.meta.update({"trials": len(learner.records), "learned": learner.learned()})
    learner.skill.save(out / "skill")
    atomic_write_text(out / "trials.jsonl", _jsonl([r.to_dict() for r in learner.records]))
    summary = summarise(out)
    summary["learn_wall_s"] = (
        time.perf_counter() - t0 + (float(summary.get("learn_wall_s", 0.0)) if resume else 0.0)
    )
    summary["resumed"] = bool(resume)
    summary["wall_s"] = summary["learn_wall_s"] + float(summary.get("eval_wall_s", 0.0))
    atomic_write_json(out / "summary.json", summary)
    return learner


def load_records(run: str | os.PathLike[str], name: str = "trials.jsonl") -> list[dict[str, Any]]:
    """The lines of a run's JSONL file (empty if it does not exist)."""
    path = Path(run) / name
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def summarise(run: str | os.PathLike[str]) -> dict[str, Any]:
    """The run's figures from its files, merged over any existing ``summary.json``.

    Keys: ``trials``, ``learned``, ``success_rate_final`` (ground truth, last window),
    ``graded_success_rate_final`` (the critic's verdicts, last window), ``added_transitions``,
    ``adaptations`` (count of audit records), ``demo_weight_by_style``, and what
    :func:`evaluate_run` added (``eval_success_rate``, ``eval_trials``,
    ``lfd_only_success_rate``, ``critic_accuracy``).
    """
    run = Path(run)
    old = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    cfg = json.loads((run / "config.json").read_text())
    records = load_records(run)
    window = LearnerConfig.from_dict(cfg["learner"]).practice.window
    last = records[-window:]
    skill = LearnedSkill.load(run / "skill")
    lfd = load_skill(run / "lfd_skill" / "skill.yaml")
    added = [t for t in skill.net.transitions if t not in lfd.net.transitions]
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
            "demo_weight_by_style": records[-1]["demo_weight_by_style"]
            if records
            else skill.weight_by_style(),
        }
    )
    old["wall_s"] = float(old.get("learn_wall_s", 0.0)) + float(old.get("eval_wall_s", 0.0))
    return old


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
    skill = LearnedSkill.load(run / "skill")
    cfg = json.loads((run / "config.json").read_text())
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
