"""The main job on the nunchaku flipping challenge (``compskill demo``, the default task).

Record the mentor's labelled demonstrations, learn the composite skill (the recipe of
:mod:`compskill.tasks.nunchaku.recipe`: definition + demonstrations + practice, whose first
``--mentor-trials`` trials the simulated mentor grades and the critic the rest, refitted on the
mentor's grades), evaluate it with its baselines on the same fresh seeds, and report:

* the learned skill, its LfD-only skill (the same policies and conditions before practice) and
  the mentor's demonstrations replayed open loop on the robot, on ``--trials`` seeds;
* the LfD-only skill of the skill file's own forms (per-step swing-up), the form the recipe
  replaced, on the first ``--forms-trials`` of those seeds;
* the learned skill with the stick mass and the chain length 10 % lower and higher, on the
  first ``--robust`` seeds;
* plots (success rate, lambda, demonstration weight per style, t2's condition, per-transition
  scores, critic against ground truth, the final net), videos of a learned flip and of a
  typical failure, ``report.md`` (tables, the adaptation log) and ``summary.json``.

With ``--readme`` the README's results table and its GIF are regenerated from this run.

With ``--vision`` (``make demo-vision``) the same job runs on the robot's camera: the task
``nunchaku_vision`` (``compskill/NunchakuFlip-v1``: the camera and the predictive filter in
the observation), its net ``nunchaku_flip_vision`` (t4 a reactive catch on the estimate, its
condition learned by Eq. (4)) and the mentor's feedback demonstrations
(``record_demos(..., catch="feedback")``; ``docs/nunchaku_feedback.md``); the mentor also
relabels the robot's catches in the trials it grades
(:class:`~compskill.tasks.nunchaku.recipe.MentorRelabel`; ``--no-relabel``: not).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["DEFAULTS", "add_arguments", "run"]

#: The embedded defaults of the nunchaku main job (the measured run of docs/nunchaku_demo.md).
DEFAULTS: dict[str, Any] = {
    "demos": 32,
    "seed": 2027,
    "trials": 100,
    "max_trials": 150,
    "robust": 100,
    "forms_trials": 20,
    "mentor_trials": 80,
    "styles": ("back_and_forth", "fast"),
    "explore_swing": True,
    "mistimed_ms": (-15, 15),
    "vision": False,
    # with --vision, the mentor relabels the robot's catches in the trials it grades (over 5
    # demonstration seeds: mean +0.13, docs/nunchaku_feedback.md)
    "relabel": True,
}


def add_arguments(group: Any) -> None:
    """Add the nunchaku job's own options to ``group`` (``compskill demo``'s "nunchaku" group).

    Each option defaults to None, which :data:`DEFAULTS` fills in.
    """
    g = group
    g.add_argument(
        "--robust",
        type=int,
        default=None,
        help="evaluation seeds on each changed nunchaku (stick mass and chain length 10 %% "
        f"lower and higher; default {DEFAULTS['robust']}, 0: skip)",
    )
    g.add_argument(
        "--forms-trials",
        type=int,
        default=None,
        help="evaluation seeds of the LfD-only skill with the skill file's own forms "
        f"(default {DEFAULTS['forms_trials']}, 0: skip)",
    )
    g.add_argument(
        "--mentor-trials",
        type=int,
        default=None,
        help="practice trials the simulated mentor grades before the critic, refitted on its "
        f"grades, grades the rest (default {DEFAULTS['mentor_trials']})",
    )
    g.add_argument(
        "--styles",
        nargs="+",
        default=None,
        help="the mentor's styles whose demonstrations the policies learn from (default: "
        f"{' '.join(DEFAULTS['styles'])})",
    )
    g.add_argument(
        "--explore-swing",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="the swing-up tries the demonstrations' rhythms (within each style) in practice "
        f"(default: {'on' if DEFAULTS['explore_swing'] else 'off'})",
    )
    g.add_argument(
        "--vision",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="the robot sees the nunchaku: the task nunchaku_vision (compskill/NunchakuFlip-v1, "
        "the camera and the predictive filter; the net nunchaku_flip_vision, whose t4 catches "
        "by feedback on the estimate), learned from the mentor's feedback demonstrations "
        f"(default: {'on' if DEFAULTS['vision'] else 'off'}: the paper's senses)",
    )
    g.add_argument(
        "--relabel",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="with --vision: the mentor relabels the robot's catches in the trials it grades "
        "with its tracking law's commands on what the robot saw, and t4's policy learns "
        f"from them (DAgger; default: {'on' if DEFAULTS['relabel'] else 'off'})",
    )
    g.add_argument(
        "--demos-file",
        type=Path,
        default=None,
        help="load the demonstrations from this HDF5 file instead of recording them",
    )
    g.add_argument(
        "--readme",
        type=Path,
        default=None,
        help="regenerate this README's results block and GIF from the run (make demo: README.md)",
    )


#: The changed nunchakus of the robustness check: (field, factor).
CHANGES = tuple((f, k) for f in ("stick_mass", "chain_length") for k in (0.9, 1.1))

#: The README's generated block.
README_START = "<!-- results:start (written by `make demo`) -->"
README_END = "<!-- results:end -->"


def _rows(seeds: list[int], results: list[Any], skill: str) -> list[dict]:
    return [
        {
            "seed": s,
            "skill": skill,
            "success": bool(r.success),
            "failure": r.truth.get("failure"),
            "duration_s": r.duration,
            "max_flip_deg": r.truth.get("max_flip_deg"),
        }
        for s, r in zip(seeds, results, strict=True)
    ]


def _rate(rows: list[dict]) -> dict[str, Any]:
    ok = [r["success"] for r in rows]
    return {
        "success_rate": float(np.mean(ok)) if ok else 0.0,
        "trials": len(ok),
        "failures": dict(Counter(str(r["failure"]) for r in rows if not r["success"])),
    }


def _bar(total: int, desc: str) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="trial", file=sys.stderr)


def _spec(args: argparse.Namespace) -> Any:
    """The task the job learns: ``nunchaku`` (the paper's senses) or ``nunchaku_vision``."""
    from compskill.tasks.nunchaku.spec import NUNCHAKU, NUNCHAKU_VISION

    return NUNCHAKU_VISION if args.vision else NUNCHAKU


def _check(args: argparse.Namespace) -> str | None:
    for name in ("demos", "trials"):
        if getattr(args, name) < 1:
            return f"--{name} must be >= 1, got {getattr(args, name)}"
    for name in ("max_trials", "seed", "robust", "forms_trials", "mentor_trials"):
        if getattr(args, name) < 0:
            return f"--{name.replace('_', '-')} must be >= 0, got {getattr(args, name)}"
    if args.robust > args.trials or args.forms_trials > args.trials:
        return "--robust and --forms-trials must be at most --trials (they reuse its seeds)"
    from compskill.tasks.nunchaku.mentor import STYLES

    if not args.styles or len(set(args.styles)) != len(args.styles):
        return f"--styles: expected distinct style names, got {args.styles}"
    if any(s not in STYLES for s in args.styles):
        return f"--styles: expected some of {list(STYLES)}, got {args.styles}"
    if args.demos_file is not None and not Path(args.demos_file).is_file():
        return f"--demos-file: no such file {args.demos_file}"
    return None


def run(args: argparse.Namespace) -> int:
    """The nunchaku main job (see the module docstring)."""
    from compskill._io import atomic_write_json
    from compskill.data import load_demos
    from compskill.learning.report import summary_table
    from compskill.learning.run import evaluate_run, learn_run, prepare_run_folder
    from compskill.tasks.nunchaku.mentor import record_demos
    from compskill.tasks.nunchaku.recipe import (
        MentorGrade,
        MentorRelabel,
        composite_skill,
        learner_config,
        practice_demos,
    )

    problem = _check(args)
    if problem:
        print(f"compskill demo: {problem}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    out = Path(args.out)
    spec = _spec(args)
    catch = "feedback" if args.vision else "plan"
    if args.demos_file is not None:
        print(f"[1/5] loading the demonstrations of {args.demos_file}")
        recorded = load_demos(args.demos_file)
        if recorded.task != spec.name:
            print(
                f"compskill demo: --demos-file: expected {spec.name} demonstrations "
                f"(record_demos(..., catch={catch!r})), got task {recorded.task!r}",
                file=sys.stderr,
            )
            return 2
    else:
        print(
            f"[1/5] recording {args.demos} demonstrations of the nunchaku flip (the mentor, "
            f"catch: {catch})"
        )
        recorded = record_demos(
            args.demos, args.seed, workers=args.workers, progress=True, catch=catch
        )
    prepare_run_folder(out, overwrite=args.force)  # after the checks: bad input writes nothing
    recorded.save(out / "recorded_demos.h5")
    by_style = Counter(d.style for d in recorded)
    ok_style = Counter(d.style for d in recorded.successes)
    print(
        f"      {len(recorded.successes)}/{len(recorded)} successful on the mentor's body; "
        + ", ".join(f"{s} {ok_style[s]}/{n}" for s, n in sorted(by_style.items()))
    )
    skill_def = composite_skill(vision=args.vision)
    styles = tuple(args.styles)
    demos = practice_demos(
        recorded,
        styles,
        mistimed_ms=DEFAULTS["mistimed_ms"],
        workers=args.workers,
        transition_names=list(skill_def.net.transitions),
    )
    n_attempts = sum("attempt_of" in d.metadata for d in demos)
    print(
        f"      learning from {len(demos.successes)} successful demonstrations "
        f"({', '.join(styles)}), "
        f"{len(demos) - len(demos.successes) - n_attempts} failed demonstration(s) and "
        f"{n_attempts} failed mistimed attempts ("
        + ", ".join(f"{v:+d}" for v in DEFAULTS["mistimed_ms"])
        + " ms, for the critic)"
    )

    n_mentor = min(args.mentor_trials, args.max_trials)
    print(
        f"[2/5] learning: demonstrations, then up to {args.max_trials} practice trials; the "
        f"mentor grades the first {n_mentor}, the critic (refitted on those grades) the rest"
    )
    grade = MentorGrade()
    config = learner_config(
        vision=args.vision,
        max_trials=args.max_trials,
        seed=args.seed,
        workers=args.workers,
        human_trials=args.mentor_trials,
        refit_critic=True,
        explore=("release", "swing") if args.explore_swing else ("release",),
    )
    bar = _bar(args.max_trials, "practice")
    caught = Counter()

    def practice(rec: Any) -> None:
        caught[bool(rec.truth_success)] += 1
        bar.update(1)
        bar.set_postfix(caught=f"{caught[True]}/{caught.total()}")

    relabel = None
    if args.vision and args.relabel:
        relabel = MentorRelabel(skill_def.net.transitions, skill_def.state_names)
    learner = learn_run(
        skill_def,
        demos,
        spec.name,
        out,
        config=config,
        human=grade,
        progress=practice,
        relabel=relabel,
    )
    bar.close()
    recs = learner.records
    # the critic's verdicts: of the trials the mentor graded (before the refits they taught
    # it), and of the trials it graded alone
    said = grade.critic_verdicts  # in trial order: this job never resumes a run
    before = [bool(r.truth_success) == c for r, c in zip(recs[: len(said)], said, strict=True)]
    alone = [r.graded_success == r.truth_success for r in recs if r.graded_by == "critic"]
    n_relabelled = len(learner.state.relabelled)
    print(
        f"      {len(recs)} practice trials: {sum(r.truth_success for r in recs)} caught, "
        f"learned: {learner.learned()}"
        + (f"; the mentor relabelled the catch of {n_relabelled}" if relabel else "")
    )

    print(f"[3/5] evaluating on {args.trials} fresh seeds: learned, LfD-only, replay")
    bar = _bar(2 * args.trials, "evaluation")
    summary = evaluate_run(out, args.trials, args.seed + 1, progress=lambda i, r: bar.update(1))
    bar.close()
    extra = _baselines_and_robustness(args, out, recorded, learner, summary)
    summary.update(extra)
    summary["mentor_graded_trials"] = len(grade.critic_verdicts)
    summary["mentor_relabelled_trials"] = n_relabelled if relabel else None
    summary["critic_agreement_mentor_trials"] = float(np.mean(before)) if before else None
    summary["critic_agreement_own_trials"] = float(np.mean(alone)) if alone else None
    summary["critic_graded_trials"] = len(alone)
    summary.update(_t2_story(learner))
    summary["release_best_demo"] = _best_release(learner)
    summary["swing_rhythms"] = _rhythms(learner)
    summary["demos_recorded"] = len(recorded)
    summary["demos_successful_by_style"] = dict(sorted(ok_style.items()))
    atomic_write_json(out / "summary.json", summary)

    print("[4/5] report")
    from compskill.learning.report import write_report
    from compskill.tasks.nunchaku.report import write_report_markdown

    paths = write_report(out, video=not args.no_video)
    summary["demo_wall_s"] = time.perf_counter() - t0
    atomic_write_json(out / "summary.json", summary)
    paths.append(write_report_markdown(out))  # with the whole job's time
    if args.readme is not None:
        print(f"[5/5] README: {args.readme}")
        _update_readme(Path(args.readme), out, summary)
    else:
        print("[5/5] README not updated (--readme not given)")
    print(summary_table(out))
    print(_results_table(summary))
    print("files: " + ", ".join(str(p.relative_to(out)) for p in paths))
    print(f"done in {summary['demo_wall_s']:.0f} s -> {out}")
    return 0


def _baselines_and_robustness(
    args: argparse.Namespace, out: Path, recorded: Any, learner: Any, summary: dict
) -> dict[str, Any]:
    """Replay, the skill file's forms LfD-only and the changed nunchakus, on the evaluation
    seeds; their rows go to ``baselines.jsonl``."""
    from compskill._io import atomic_write_text
    from compskill.learning import Learner, evaluate_skill
    from compskill.learning.run import _jsonl, evaluation_seeds
    from compskill.learning.skill import LearnedSkill
    from compskill.petri.definition import load_skill
    from compskill.tasks.nunchaku.env import NunchakuFlipEnv
    from compskill.tasks.nunchaku.mentor import replay_trials

    spec = _spec(args)
    seeds = evaluation_seeds(args.seed + 1, args.trials)  # evaluate_run's trials
    dp = learner.config.practice.decision_period
    rows: list[dict] = []
    result: dict[str, Any] = {}

    bar = _bar(len(seeds), "replay")
    replays = replay_trials(
        recorded.demos, seeds, workers=args.workers, progress=lambda i, r: bar.update(1)
    )
    bar.close()
    replay_rows = [
        {
            "seed": r["seed"],
            "skill": "replay",
            "success": r["success"],
            "failure": r["failure"],
            "max_flip_deg": r["max_flip_deg"],
            "style": r["style"],
            "demo_seed": r["demo_seed"],
            "clipped_fraction": r["clipped_fraction"],
        }
        for r in replays
    ]
    rows += replay_rows
    rate = _rate(replay_rows)
    result["replay_success_rate"] = rate["success_rate"]
    result["replay_failures"] = rate["failures"]
    result["replay_success_by_style"] = {
        s: _rate([r for r in replay_rows if r["style"] == s])["success_rate"]
        for s in sorted({r["style"] for r in replay_rows})
    }

    forms: dict[str, Any] = {
        "composite (t1 one contextual motion, t2 the plan primitive)": {
            "success_rate": summary["lfd_only_success_rate"],
            "trials": args.trials,
            "failures": summary["lfd_only_failures"],
        }
    }
    if args.forms_trials:
        print(
            f"      LfD-only with the skill file's own forms (per-step swing-up), "
            f"{args.forms_trials} seeds"
        )
        file_skill = load_skill(spec.skill)
        lfd = Learner(file_skill, learner.demos, spec, _file_forms_config(learner, args.vision))
        skill = lfd.learn_from_demonstrations()
        bar = _bar(args.forms_trials, "skill-file forms")
        ev = evaluate_skill(
            skill,
            seeds[: args.forms_trials],
            workers=args.workers,
            decision_period=dp,
            progress=lambda i, r: bar.update(1),
        )
        bar.close()
        form_rows = _rows(seeds[: args.forms_trials], ev["results"], "lfd_only_skill_file_forms")
        rows += form_rows
        forms["skill file (t1 reactive per step, t2 contextual knots)"] = _rate(form_rows)
    result["lfd_only_by_form"] = forms

    if args.robust:
        skill = LearnedSkill.load(out / "skill")
        base = NunchakuFlipEnv().physics.params
        robust: dict[str, Any] = {}
        for field, factor in CHANGES:
            change = {"nunchaku": {field: factor * getattr(base, field)}}
            bar = _bar(args.robust, f"{field} x{factor:g}")
            ev = evaluate_skill(
                skill,
                seeds[: args.robust],
                workers=args.workers,
                decision_period=dp,
                env_overrides=change,
                progress=lambda i, r, b=bar: b.update(1),
            )
            bar.close()
            key = f"{field} x{factor:g}"
            part = [
                {**row, "change": key}
                for row in _rows(seeds[: args.robust], ev["results"], "learned")
            ]
            rows += part
            robust[key] = {**_rate(part), "value": change["nunchaku"][field]}
        result["robustness"] = robust
    atomic_write_text(out / "baselines.jsonl", _jsonl(rows))
    return result


def _file_forms_config(learner: Any, vision: bool = False) -> Any:
    """The learner's settings for the skill file's own forms: the same, without one_rhythm
    and explore (which name policies those forms do not have), conditions learned by Eq. (4)
    from the demonstrations (the skill file's t2 is a threshold to learn; with ``vision``, t2's
    and t4's: the vision net's t3 never fires in a demonstration, so it has none to learn)."""
    learned = ("t2", "t4") if vision else True
    return learner.config.replace(
        {
            "policies": {"one_rhythm": (), "learn_conditions": learned},
            "exploration": {"policies": ()},
            "practice": {"max_trials": 0},
        }
    )


def _t2_story(learner: Any) -> dict[str, Any]:
    """t2's condition before and after practice, and lambda_2 per trial."""
    recs = learner.records
    return {
        "t2_condition_before": learner.lfd_skill.net.condition("t2").describe(),
        "t2_condition_after": learner.skill.net.condition("t2").describe(),
        "t2_condition_after_full": learner.skill.net.condition("t2").to_dict(),
        "fire_prob_t2": [r.fire_probs.get("t2") for r in recs],
    }


def _rhythms(learner: Any) -> dict[str, Any] | None:
    """The swing-up's rhythms, how practice fared with each, and the one kept."""
    rhythm = learner.exploration.rhythms.get("swing")
    if rhythm is None:
        return None
    tries = rhythm.bandit.tries
    return {
        "kept": learner.best_rhythm("swing"),
        "rhythms": [
            {
                "style": learner.demos[members[0]].style,
                "demos": len(members),
                "seconds": seconds,
                "graded_successes": int(tries[g, 0]),
                "trials": int(tries[g].sum()),
            }
            for g, (members, seconds) in enumerate(zip(rhythm.demos, rhythm.seconds, strict=True))
        ],
    }


def _best_release(learner: Any) -> dict[str, Any] | None:
    best = learner.best_tried("release")
    if best is None:
        return None
    tries = learner.exploration.plans["release"].bandit.tries  # over every trial
    # under the kept rhythm (the same without rhythms)
    kept = learner.exploration.plan_tries("release").tries
    d = learner.demos[best]
    return {
        "demo": int(best),
        "seed": int(d.seed),
        "style": d.style,
        "successes": int(kept[best, 0]),
        "tries": int(kept[best].sum()),
        "successes_all_rhythms": int(tries[best, 0]),
        "tries_all_rhythms": int(tries[best].sum()),
        "demos_tried": int((tries.sum(axis=1) > 0).sum()),
    }


def _results_rows(summary: dict[str, Any]) -> list[tuple[str, str]]:
    rows = [
        (
            "**compskill** (definition + demonstration + evaluation)",
            f"**{summary['eval_success_rate']:.2f}**",
        ),
        (
            "LfD only (the same policies and conditions before practice)",
            f"{summary['lfd_only_success_rate']:.2f}",
        ),
        (
            "the mentor's demonstrations replayed open loop on the robot",
            f"{summary['replay_success_rate']:.2f}",
        ),
    ]
    robustness = summary.get("robustness") or {}
    for field, factor in CHANGES:  # a fixed order (summary.json sorts its keys)
        r = robustness.get(f"{field} x{factor:g}")
        if r is None:
            continue
        rows.append(
            (
                f"compskill, {field.replace('_', ' ')} x{factor:g} ({r['trials']} trials)",
                f"{r['success_rate']:.2f}",
            )
        )
    return rows


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{v:.0%}"


def _results_table(summary: dict[str, Any]) -> str:
    n = summary["eval_trials"]
    lines = [f"| {n} evaluation trials, seeds unused in learning | success |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in _results_rows(summary)]
    return "\n".join(lines)


def _update_readme(readme: Path, out: Path, summary: dict[str, Any]) -> None:
    """Replace the README's generated block (between the markers) with this run's results
    table and GIF (copied next to the README under ``docs/demo/``)."""
    from compskill._io import atomic_write_text

    text = readme.read_text()
    if README_START not in text or README_END not in text:
        print(
            f"      {readme}: no generated block ({README_START} ... {README_END}); left alone",
            file=sys.stderr,
        )
        return
    assets = readme.parent / "docs" / "demo"
    assets.mkdir(parents=True, exist_ok=True)
    gif = out / "videos" / "learned_success.gif"
    lines = [README_START, ""]
    if gif.exists():
        shutil.copyfile(gif, assets / "learned_flip.gif")
        lines += ["![a learned nunchaku flip](docs/demo/learned_flip.gif)", ""]
    lines += [
        _results_table(summary),
        "",
        f"Practice: {summary['trials']} trials; t2's condition went from "
        f"`{summary['t2_condition_before']}` to a prototype of "
        f"{len(summary['t2_condition_after_full'].get('vars', []))} variables, lambda_2 "
        f"{summary['fire_prob_t2'][-1]:.2f}. The mentor graded the first "
        f"{summary['mentor_graded_trials']} practice trials; the critic, refitted on those "
        f"grades, graded the other {summary['critic_graded_trials']} as the ground truth did in "
        f"{_pct(summary['critic_agreement_own_trials'])} of them, and "
        f"{summary['critic_accuracy']:.0%} of the evaluation trials. Demonstration weight per "
        "style after practice (learned from how the trials they shaped fared): "
        + ", ".join(f"{k} {v:.2f}" for k, v in summary["demo_weight_by_style"].items())
        + ". "
        f"Whole job: {summary['demo_wall_s']:.0f} s on a {os.cpu_count()}-core machine; "
        f"the run's report: `{out.as_posix()}/report.md`.",
        "",
        README_END,
    ]
    head, rest = text.split(README_START, 1)
    _, tail = rest.split(README_END, 1)
    atomic_write_text(readme, head + "\n".join(lines) + tail)
