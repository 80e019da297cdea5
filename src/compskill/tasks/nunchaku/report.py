"""The nunchaku main job's report: plots, videos and ``report.md`` of a run folder.

Beyond :func:`compskill.learning.report.write_plots` (success rate, lambda, demonstration
weight per style, per-transition scores, critic, net), it draws ``t2_condition.png`` (lambda_2
and each tolerance of t2's Eq. (4) prototype against trial, from the net's audit log), renders
a learned flip and a typical failure from the evaluation seeds, and writes ``report.md``.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_nunchaku_media", "write_report_markdown"]

#: Simulation steps per video frame: 25 frames per second of video show 0.5 s of the 1 kHz
#: simulation (half speed: the flip and the catch take about 0.3 s).
RENDER_EVERY = 20
#: The figures of ``summary.json`` that ``report.md`` needs (the main job's evaluation).
SUMMARY_KEYS = ("eval_trials", "eval_success_rate", "lfd_only_success_rate", "replay_success_rate")


def _t2_plot(out: Path, records: list[dict], audit: list[dict]) -> Path:
    import matplotlib.pyplot as plt

    from compskill.learning.report import _save

    trial = np.array([r["trial"] for r in records])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    a1.plot(trial, [r["fire_probs"].get("t2", np.nan) for r in records], color="C1")
    a1.set(ylabel="lambda_2", ylim=(-0.02, 1.05), title="t2 (release): Eq. (3) and Eq. (4)")
    changes = [
        a
        for a in audit
        if a["target"] == "t2"
        and a["action"] in ("update_condition", "set_condition")
        and isinstance(a.get("new"), dict)
        and a["new"].get("kind") == "prototype"
    ]
    if changes:
        names = changes[-1]["new"]["vars"]
        steps = [a["trial"] if a["trial"] is not None else 0 for a in changes]
        for k, v in enumerate(names):
            tol = [
                a["new"]["tolerance"][a["new"]["vars"].index(v)]
                if v in a["new"]["vars"]
                else np.nan
                for a in changes
            ]
            a2.step(steps, tol, where="post", label=v, color=f"C{k % 10}")
        a2.set_yscale("log")
        a2.legend(ncol=5, fontsize=7)
    a2.set(
        xlabel="practice trial",
        ylabel="prototype tolerance",
        title="t2's condition: 'always' until the first Eq. (4) rebuild",
    )
    return _save(fig, out / "plots" / "t2_condition.png")


def _videos(out: Path, decision_period: float) -> list[Path]:
    """A learned successful flip and the learned skill's most common failure."""
    from compskill.learning.run import load_records
    from compskill.learning.skill import LearnedSkill
    from compskill.learning.tasks import get_task
    from compskill.video import write_video

    rows = load_records(out, "evaluation.jsonl")
    learned = [r for r in rows if r["skill"] == "learned"]
    picks = []
    ok = [r for r in learned if r["success"]]
    if ok:
        picks.append(("skill", ok[0]["seed"], "learned_success.gif"))
    bad = [r for r in learned if not r["success"]]
    source = "skill"
    if not bad:
        bad = [r for r in rows if r["skill"] == "lfd_only" and not r["success"]]
        source = "lfd_skill"
    if bad:
        common = Counter(r["failure"] for r in bad).most_common(1)[0][0]
        first = next(r for r in bad if r["failure"] == common)
        name = f"{'learned' if source == 'skill' else 'lfd_only'}_failure_{common}.gif"
        picks.append((source, first["seed"], name))
    written = []
    for folder, seed, name in picks:
        skill = LearnedSkill.load(out / folder)
        env = get_task(skill.task).make_env(render_mode="rgb_array", width=320, height=240)
        try:
            res = skill.executor(env=env, decision_period=decision_period).run(
                seed, render_every=RENDER_EVERY
            )
        finally:
            env.close()
        written.append(write_video(res.frames, out / "videos" / name, fps=25))
    return written


def _counts(d: dict | None) -> str:
    """``{"dropped": 3, "missed_catch": 1}`` as ``dropped 3, missed_catch 1``."""
    return ", ".join(f"{k} {_fmt(v)}" for k, v in (d or {}).items()) or "-"


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    if isinstance(v, dict) and "kind" in v:
        return v["kind"] + (f" on {len(v['vars'])} variables" if "vars" in v else "")
    return str(v)


def _share(v: float | None) -> str:
    return "-" if v is None else f"{v:.0%}"


def _rhythm_lines(r: dict | None) -> list[str]:
    if not r:
        return []
    rows = [
        f"rhythm {g} ({x['style']}, {x['demos']} demonstrations, {x['seconds']:.3f} s): "
        f"graded a success in {x['graded_successes']} of {x['trials']} trials"
        for g, x in enumerate(r["rhythms"])
    ]
    return [f"* The swing-up's rhythms in practice: {'; '.join(rows)}. Kept: rhythm {r['kept']}."]


def _best(b: dict | None) -> str:
    if not b:
        return "-"
    return (
        f"demonstration {b['demo']} (seed {b['seed']}, {b['style']}), caught in "
        f"{b['successes']} of the {b['tries']} practice trials that tried it after the kept "
        "swing-up; "
        f"{b['demos_tried']} demonstrations' plans were tried"
    )


def _markdown(summary: dict, records: list[dict], audit: list[dict]) -> str:
    from compskill.tasks.nunchaku.demo import _results_table

    n = len(records)
    lines = [
        "# compskill main job: the nunchaku flip",
        "",
        "Written by `compskill demo` (`make demo`); every figure below is measured in this run"
        + (f" (whole job: {summary['demo_wall_s']:.0f} s)." if "demo_wall_s" in summary else "."),
        "",
        "## Results",
        "",
        _results_table(summary),
        "",
        f"Failures of the learned skill: {_counts(summary.get('eval_failures'))}; of the "
        f"LfD-only skill: {_counts(summary.get('lfd_only_failures'))}; of the replays: "
        f"{_counts(summary.get('replay_failures'))} (replay success by style: "
        f"{_counts(summary.get('replay_success_by_style'))}).",
        "",
        "## LfD-only success of each form tried",
        "",
        "| forms | LfD-only success | trials | failures |",
        "|---|---|---|---|",
    ]
    for form, r in (summary.get("lfd_only_by_form") or {}).items():
        lines.append(
            f"| {form} | {r['success_rate']:.2f} | {r['trials']} | {_counts(r['failures'])} |"
        )
    blocks = []
    for start in range(0, n, 30):
        part = records[start : start + 30]
        blocks.append(
            f"| {start + 1}-{start + len(part)} | {sum(r['truth_success'] for r in part)}/"
            f"{len(part)} | {part[-1]['fire_probs'].get('t2', float('nan')):.3f} | "
            f"{_counts(part[-1]['demo_weight_by_style'])} |"
        )
    lines += [
        "",
        "## Practice",
        "",
        f"{n} practice trials: the mentor graded the first "
        f"{summary.get('mentor_graded_trials', n)} (step 6), the critic the other "
        f"{summary.get('critic_graded_trials', 0)}, refitted after each batch on the mentor's "
        "grades; the learner's options are in `config.json`.",
        "",
        "| trials | caught | lambda_2 at the block's end | demonstration weight by style |",
        "|---|---|---|---|",
        *blocks,
        "",
        f"* t2's condition before practice: `{summary.get('t2_condition_before')}`; after: "
        f"`{summary.get('t2_condition_after')}`.",
        f"* The release's best tried plan: {_best(summary.get('release_best_demo'))}.",
        *_rhythm_lines(summary.get("swing_rhythms")),
        "* Critic against the ground truth: "
        f"{_share(summary.get('critic_agreement_mentor_trials'))} of the trials the mentor "
        "graded (the critic of the demonstrations, then refitted), "
        f"{_share(summary.get('critic_agreement_own_trials'))} of the practice trials it "
        f"graded itself, {_share(summary.get('critic_accuracy'))} of the learned skill's "
        "evaluation trials (`plots/critic.png`).",
        "",
        "## Adaptation log (the learned net's audit after learning from demonstrations)",
        "",
        "| trial | action | target | old | new | reason |",
        "|---|---|---|---|---|---|",
    ]
    for a in audit:
        reason = str(a["reason"]).replace("|", "/")
        lines.append(
            f"| {a['trial']} | {a['action']} | {a['target']} | {_fmt(a['old'])} | "
            f"{_fmt(a['new'])} | {reason} |"
        )
    lines += [
        "",
        "## Files",
        "",
        "`summary.json`, `trials.jsonl`, `evaluation.jsonl`, `baselines.jsonl`, `plots/`, "
        "`videos/`, `skill/` (the learned skill), `lfd_skill/`, `demos.h5` (what the learner "
        "used), `recorded_demos.h5` (every recorded demonstration).",
        "",
    ]
    return "\n".join(lines)


def _practice_audit(out: Path) -> list[dict]:
    """The learned net's audit records after learning from demonstrations (practice's)."""
    from compskill.learning.skill import LearnedSkill
    from compskill.petri.definition import load_skill

    n_lfd = len(load_skill(out / "lfd_skill" / "skill.yaml").net.audit)
    return [a.to_dict() for a in LearnedSkill.load(out / "skill").net.audit[n_lfd:]]


def write_nunchaku_media(out: str | Path, *, video: bool = True) -> list[Path]:
    """The nunchaku's report hook (:attr:`~compskill.learning.tasks.TaskSpec.report`): t2's
    condition against trial and videos of a run folder's skills; returns the paths. The
    generic plots are :func:`compskill.learning.report.write_plots`'.

    Raises
    ------
    FileNotFoundError
        If ``out`` has no ``config.json``.
    ValueError
        If ``config.json`` or ``trials.jsonl`` is damaged (not UTF-8, not JSON, nested past
        the JSON reader, or without the fields read); the message names the file (and the
        line).
    """
    import sys

    from compskill.learning.config import LearnerConfig
    from compskill.learning.run import load_records, run_config

    out = Path(out)
    cfg = run_config(out)
    records = load_records(out)
    paths: list[Path] = []
    if records:
        paths.append(_t2_plot(out, records, _practice_audit(out)))
    if video and (out / "evaluation.jsonl").is_file():
        try:
            paths += _videos(out, LearnerConfig.from_dict(cfg["learner"]).practice.decision_period)
        except Exception as exc:  # rendering needs an OpenGL platform; the run stands without
            print(
                f"      videos skipped: offscreen rendering failed ({exc}); set MUJOCO_GL="
                "egl or osmesa",
                file=sys.stderr,
            )
    return paths


def write_report_markdown(out: str | Path) -> Path:
    """(Re)write ``report.md`` from the run folder's files (summary, trials, the net's audit).

    Raises
    ------
    FileNotFoundError
        If ``out`` has no ``summary.json``.
    ValueError
        If ``summary.json`` or ``trials.jsonl`` is damaged (not UTF-8, not JSON, nested past
        the JSON reader) or the summary lacks the main job's figures (:data:`SUMMARY_KEYS`);
        the message names the file (and the line). Nothing is written then.
    """
    from compskill._io import atomic_write_text, read_json
    from compskill.learning.run import load_records

    out = Path(out)
    summary = read_json(out / "summary.json", keys=SUMMARY_KEYS)
    report = out / "report.md"
    atomic_write_text(report, _markdown(summary, load_records(out), _practice_audit(out)))
    return report
