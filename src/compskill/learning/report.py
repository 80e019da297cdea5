"""Plots and tables of a run folder (``compskill report RUN``).

Writes into ``RUN/plots/``:

* ``success_rate.png``: ground-truth and graded success over a moving window against trial;
* ``fire_probs.png``: lambda of each transition against trial (Eq. (3) decays, resets);
* ``demo_weights.png``: the mean demonstration weight of each style against trial;
* ``critic.png``: the critic's success probability against the ground truth (on the
  practice trials it graded, or on the learned skill's evaluation trials when the mentor
  graded every practice trial);
* ``transition_scores.png``: the graded score of each transition against trial;
* ``net.png``: the final net drawn with its learned probabilities and conditions.

:func:`write_report` adds what the run's task draws itself (its
:attr:`~compskill.learning.tasks.TaskSpec.report` hook: for the nunchaku, t2's condition and
videos of the learned skill).

matplotlib is imported here only, so the rest of compskill does not need it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from compskill._io import atomic_path, read_json

__all__ = ["format_table", "summary_rows", "summary_table", "write_plots", "write_report"]


def _moving(values: np.ndarray, window: int) -> np.ndarray:
    out = np.empty(len(values))
    for i in range(len(values)):
        out[i] = values[max(0, i - window + 1) : i + 1].mean()
    return out


def _save(fig: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
    plt.close(fig)
    return path


def write_plots(run: str | os.PathLike[str]) -> list[Path]:
    """Write the run's plots (see the module docstring) and return their paths.

    Raises
    ------
    FileNotFoundError
        If ``run`` has no ``config.json``.
    ValueError
        If ``config.json``, ``trials.jsonl`` or ``evaluation.jsonl`` is damaged (the message
        names the file and the line); they are read before anything is written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from compskill.learning.config import LearnerConfig
    from compskill.learning.run import load_records, run_config
    from compskill.learning.skill import LearnedSkill
    from compskill.petri import write_png

    run = Path(run)
    records = load_records(run)
    evaluation = load_records(run, "evaluation.jsonl")
    cfg = run_config(run)
    practice = LearnerConfig.from_dict(cfg["learner"]).practice
    plots = run / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    window = practice.window
    written: list[Path] = []
    if records:
        trial = np.array([r["trial"] for r in records])
        truth = np.array([r["truth_success"] for r in records], float)
        graded = np.array([r["graded_success"] for r in records], float)
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(trial, _moving(truth, window), label="ground truth")
        n_human = sum(r.get("graded_by") == "human" for r in records)
        label = "graded by the critic" if not n_human else f"graded ({n_human} by the mentor)"
        ax.plot(trial, _moving(graded, window), "--", label=label)
        ax.axhline(practice.target, color="grey", lw=0.8, ls=":", label="target")
        ax.set(
            xlabel="practice trial",
            ylabel=f"success rate (last {window})",
            ylim=(-0.02, 1.02),
            title="Learning from evaluation",
        )
        ax.legend(loc="lower right")
        written.append(_save(fig, plots / "success_rate.png"))

        fig, ax = plt.subplots(figsize=(7, 3.5))
        names = sorted({t for r in records for t in r["fire_probs"]})
        for t in names:
            ax.plot(trial, [r["fire_probs"].get(t, np.nan) for r in records], label=t)
        ax.set(
            xlabel="practice trial",
            ylabel="firing probability lambda",
            ylim=(-0.02, 1.05),
            title="Eq. (3) decay and Eq. (4) resets",
        )
        ax.legend(ncol=4, fontsize=8)
        written.append(_save(fig, plots / "fire_probs.png"))

        fig, ax = plt.subplots(figsize=(7, 3.5))
        styles = sorted({s for r in records for s in r["demo_weight_by_style"]})
        for s in styles:
            ax.plot(trial, [r["demo_weight_by_style"].get(s, np.nan) for r in records], label=s)
        ax.set(
            xlabel="practice trial",
            ylabel="mean demonstration weight",
            title="Demonstration weight per style",
        )
        ax.legend()
        written.append(_save(fig, plots / "demo_weights.png"))

        fig, ax = plt.subplots(figsize=(7, 3.5))
        tnames = sorted({t for r in records for t in r["transition_scores"]})
        for t in tnames:
            ax.plot(trial, [r["transition_scores"].get(t, np.nan) for r in records], ".", label=t)
        ax.set(
            xlabel="practice trial",
            ylabel="graded score",
            ylim=(-0.02, 1.02),
            title="Per-transition scores",
        )
        ax.legend()
        written.append(_save(fig, plots / "transition_scores.png"))

        # trials the mentor graded (step 6) carry the mentor's grades, not the critic's: the
        # critic is shown on the practice trials it graded, else on the learned skill's
        # evaluation trials
        by_critic = [r for r in records if r.get("graded_by", "critic") != "human"]
        rows = [r for r in evaluation if r.get("skill") == "learned" and "critic_prob" in r]
        if by_critic or not rows:
            said_truth = np.array([r["truth_success"] for r in by_critic], float)
            prob = np.array([r["success_prob"] for r in by_critic])
            where = f"{len(by_critic)} practice trials it graded"
        else:
            said_truth = np.array([r["success"] for r in rows], float)
            prob = np.array([r["critic_prob"] for r in rows])
            where = f"the learned skill's {len(rows)} evaluation trials"
        fig, ax = plt.subplots(figsize=(5, 3.5))
        jitter = np.random.default_rng(0).uniform(-0.08, 0.08, len(prob))
        ax.scatter(said_truth + jitter, prob, s=10, alpha=0.7)
        ax.axhline(0.5, color="grey", lw=0.8, ls=":")
        ax.set(
            xticks=[0, 1],
            xticklabels=["failure", "success"],
            xlabel=f"ground truth ({where})",
            ylabel="critic's success probability",
            title="Critic against ground truth",
        )
        written.append(_save(fig, plots / "critic.png"))
    skill = LearnedSkill.load(run / "skill")
    written.append(write_png(skill.definition, plots / "net.png"))
    return written


def format_table(rows: list[tuple[str, Any]], title: str = "") -> str:
    """A two-column text table."""

    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.3f}"
        if isinstance(v, dict):
            return ", ".join(f"{k}={fmt(x)}" for k, x in v.items()) or "-"
        if isinstance(v, (list, tuple)):
            return ", ".join(str(x) for x in v) or "-"
        return str(v)

    cells = [(k, fmt(v)) for k, v in rows]
    w = max((len(k) for k, _ in cells), default=0)
    v = max((len(x) for _, x in cells), default=0)
    line = "+" + "-" * (w + 2) + "+" + "-" * (v + 2) + "+"
    out = [title] if title else []
    out.append(line)
    out += [f"| {k.ljust(w)} | {x.ljust(v)} |" for k, x in cells]
    out.append(line)
    return "\n".join(out)


def summary_rows(summary: dict[str, Any]) -> list[tuple[str, Any]]:
    """The rows of the summary table, in a fixed order (keys that are present)."""
    keys = [
        "task",
        "trials",
        "learned",
        "success_rate_final",
        "graded_success_rate_final",
        "eval_success_rate",
        "eval_trials",
        "lfd_only_success_rate",
        "replay_success_rate",
        "critic_accuracy",
        "added_transitions",
        "adaptations",
        "demo_weight_by_style",
        "eval_failures",
        "lfd_only_failures",
        "wall_s",
    ]
    return [(k, summary[k]) for k in keys if k in summary]


def write_report(run: str | os.PathLike[str], *, video: bool = True) -> list[Path]:
    """The generic plots (:func:`write_plots`) and then the run's task's own (its
    :attr:`~compskill.learning.tasks.TaskSpec.report` hook, called as ``hook(run,
    video=video)``); returns the paths written.

    Raises
    ------
    FileNotFoundError
        If ``run`` is not a run folder (no ``skill/learned.json``).
    ValueError, ImportError
        If the run's task is unknown or its hook does not import, or a file of the run folder
        is damaged (:func:`write_plots`; the message names the file).
    """
    from compskill.learning.run import resolve_task, run_config

    run = Path(run)
    meta = run / "skill" / "learned.json"
    if not meta.is_file():
        raise FileNotFoundError(f"{run}: not a run folder (no skill/learned.json)")
    paths = write_plots(run)
    task = run_config(run)["task"]
    hook = resolve_task(task).hook("report")
    if hook is not None:
        paths += list(hook(run, video=video))
    return paths


def summary_table(run: str | os.PathLike[str]) -> str:
    """The summary table of the run folder ``run`` (its ``summary.json``), as printed by the
    commands.

    Raises
    ------
    FileNotFoundError
        If there is no ``summary.json``.
    ValueError
        If it is not a JSON object (not UTF-8, not JSON, nested past the JSON reader); the
        message names the file.
    """
    run = Path(run)
    summary = read_json(run / "summary.json")
    if not isinstance(summary, dict):
        raise ValueError(f"{run / 'summary.json'}: expected a JSON object")
    return format_table(summary_rows(summary), title=f"summary of {run}")
