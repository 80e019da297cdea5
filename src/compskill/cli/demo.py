"""``compskill demo``: the main job, end to end on embedded defaults.

``--task nunchaku`` (the default) runs the nunchaku flipping challenge
(:mod:`compskill.cli.demo_nunchaku`); ``--task pendulum`` the inverted-pendulum swing-up, the
task of the paper's earlier work. Either way: record labelled demonstrations with the simulated
mentor, learn the skill (definition + demonstrations + evaluation, the twelve steps), evaluate
the learned skill and its baselines on seeds not used in learning, write the report (plots, the
final net, a video of a learned trial and one of a failure) and print the results table.
Everything goes into one run folder (default ``runs/demo``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from compskill.cli._executor import add_executor_args, executor_from_args
from compskill.parallel import use_executor

__all__ = ["register", "run"]

# The evaluation target of the pendulum's main job is 95%, so its practice asks for 95% over
# the last 30 trials before it calls the skill learned (the library default is 90% over 20).
DEFAULTS = {"demos": 40, "trials": 100, "max_trials": 100, "seed": 0, "target": 0.95, "window": 30}
#: Options of the nunchaku job only.
_NUNCHAKU_ONLY = (
    "robust",
    "forms_trials",
    "mentor_trials",
    "styles",
    "explore_swing",
    "demos_file",
    "readme",
)


def register(subparsers: Any) -> None:
    """Add the ``demo`` command."""
    from compskill.cli.demo_nunchaku import DEFAULTS as NUNCHAKU

    p = subparsers.add_parser(
        "demo",
        help="the main job: record, learn, evaluate and report the nunchaku flip (or the "
        "pendulum swing-up) into one run folder",
    )
    p.add_argument(
        "--task",
        choices=("nunchaku", "pendulum"),
        default="nunchaku",
        help="the challenge (default: nunchaku)",
    )
    p.add_argument("--out", type=Path, default=Path("runs/demo"), help="run folder")
    p.add_argument(
        "--demos",
        type=int,
        default=None,
        help=f"demonstrations to record (nunchaku {NUNCHAKU['demos']}, pendulum "
        f"{DEFAULTS['demos']})",
    )
    p.add_argument(
        "--max-trials",
        type=int,
        default=None,
        help=f"practice trial budget (nunchaku {NUNCHAKU['max_trials']}, pendulum "
        f"{DEFAULTS['max_trials']})",
    )
    p.add_argument("--trials", type=int, default=None, help="evaluation trials (default 100)")
    p.add_argument(
        "--seed",
        type=int,
        default=None,
        help=f"experiment seed (nunchaku {NUNCHAKU['seed']}, pendulum {DEFAULTS['seed']})",
    )
    add_executor_args(p, workers_help="jobs run at once (default: every core)")
    p.add_argument("--no-video", action="store_true", help="skip the videos")
    g = p.add_argument_group("nunchaku only")
    g.add_argument(
        "--robust",
        type=int,
        default=None,
        help="evaluation seeds on each changed nunchaku (stick mass and chain length 10 %% "
        f"lower and higher; default {NUNCHAKU['robust']}, 0: skip)",
    )
    g.add_argument(
        "--forms-trials",
        type=int,
        default=None,
        help="evaluation seeds of the LfD-only skill with the skill file's own forms "
        f"(default {NUNCHAKU['forms_trials']}, 0: skip)",
    )
    g.add_argument(
        "--mentor-trials",
        type=int,
        default=None,
        help="practice trials the simulated mentor grades before the critic, refitted on its "
        f"grades, grades the rest (default {NUNCHAKU['mentor_trials']})",
    )
    g.add_argument(
        "--styles",
        nargs="+",
        default=None,
        help="the mentor's styles whose demonstrations the policies learn from (default: "
        f"{' '.join(NUNCHAKU['styles'])})",
    )
    g.add_argument(
        "--explore-swing",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="the swing-up tries the demonstrations' rhythms (within each style) in practice "
        f"(default: {'on' if NUNCHAKU['explore_swing'] else 'off'})",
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
    p.set_defaults(func=run)


def _videos(out: Path) -> list[Path]:
    """A learned successful trial and an LfD-only failure, from the evaluation seeds."""
    from compskill.learning.skill import LearnedSkill
    from compskill.learning.tasks import get_task
    from compskill.video import write_video

    rows = [json.loads(line) for line in (out / "evaluation.jsonl").read_text().splitlines()]
    picks = []
    ok = [r for r in rows if r["skill"] == "learned" and r["success"]]
    bad = [r for r in rows if r["skill"] == "lfd_only" and not r["success"]] or [
        r for r in rows if not r["success"]
    ]
    if ok:
        picks.append(("skill", ok[0]["seed"], "learned_success.gif"))
    if bad:
        picks.append(
            (
                "lfd_skill" if bad[0]["skill"] == "lfd_only" else "skill",
                bad[0]["seed"],
                f"{bad[0]['skill']}_failure.gif",
            )
        )
    written = []
    for folder, seed, name in picks:
        skill = LearnedSkill.load(out / folder)
        env = get_task(skill.task).make_env(render_mode="rgb_array", width=320, height=240)
        try:
            res = skill.executor(env=env).run(seed, render_every=40)  # 25 fps
        finally:
            env.close()
        written.append(write_video(res.frames, out / "videos" / name, fps=25))
    return written


def run(args: argparse.Namespace) -> int:
    """Record, learn, evaluate, report; print the results table."""
    try:
        executor = executor_from_args(args)
    except (ValueError, TypeError, ImportError) as exc:
        print(f"compskill demo: {exc}", file=sys.stderr)
        return 2
    if args.task == "pendulum":
        given = [f"--{n.replace('_', '-')}" for n in _NUNCHAKU_ONLY if getattr(args, n) is not None]
        if given:
            print(f"compskill demo: {', '.join(given)}: nunchaku only", file=sys.stderr)
            return 2
        defaults = DEFAULTS
    else:
        from compskill.cli import demo_nunchaku

        defaults = demo_nunchaku.DEFAULTS
        for name in _NUNCHAKU_ONLY:
            if getattr(args, name) is None and name in defaults:
                setattr(args, name, defaults[name])
    for name in ("demos", "trials", "max_trials", "seed"):
        if getattr(args, name) is None:
            setattr(args, name, defaults[name])
    with executor, use_executor(executor):
        if args.task == "nunchaku":
            return demo_nunchaku.run(args)
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from compskill.cli.learning import _table
    from compskill.learning.learner import LearnerConfig
    from compskill.learning.report import write_plots
    from compskill.learning.run import evaluate_run, learn_run
    from compskill.mentors.pendulum import record_demos
    from compskill.petri import builtin_skill

    for name in ("demos", "trials"):
        if getattr(args, name) < 1:
            print(
                f"compskill demo: --{name} must be >= 1, got {getattr(args, name)}", file=sys.stderr
            )
            return 2
    if args.max_trials < 0 or args.seed < 0:
        print("compskill demo: --max-trials and --seed must be >= 0", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    print(f"[1/4] recording {args.demos} demonstrations of the pendulum swing-up")
    demos = record_demos(args.demos, args.seed, progress=True)
    demos.save(out / "demos.h5")
    print(
        f"      {len(demos.successes)}/{len(demos)} successful; styles: "
        + ", ".join(sorted({d.style for d in demos}))
    )

    print("[2/4] learning: demonstrations, then practice graded by the learned critic")
    config = LearnerConfig(
        max_trials=args.max_trials,
        seed=args.seed,
        target=DEFAULTS["target"],
        window=DEFAULTS["window"],
    )
    bar = tqdm(total=args.max_trials, desc="practice", unit="trial", file=sys.stderr)

    def practice(rec: Any) -> None:
        bar.update(1)
        bar.set_postfix(graded_success=rec.graded_success)

    learner = learn_run(
        builtin_skill("pendulum_swingup"),
        out / "demos.h5",
        "pendulum",
        out,
        config=config,
        progress=practice,
    )
    bar.close()
    print(f"      {len(learner.records)} practice trials, learned: {learner.learned()}")

    print(f"[3/4] evaluating on {args.trials} fresh seeds (learned skill and LfD-only)")
    bar = tqdm(total=2 * args.trials, desc="evaluation", unit="trial", file=sys.stderr)
    evaluate_run(out, args.trials, args.seed + 1, progress=lambda i, r: bar.update(1))
    bar.close()

    print("[4/4] report")
    paths = write_plots(out)
    if not args.no_video:
        try:
            paths += _videos(out)
        except Exception as exc:  # rendering needs an OpenGL platform; the run stands without
            print(
                f"      videos skipped: offscreen rendering failed ({exc}); set MUJOCO_GL="
                "egl or osmesa",
                file=sys.stderr,
            )
    summary = json.loads((out / "summary.json").read_text())
    summary["demo_wall_s"] = time.perf_counter() - t0
    from compskill._io import atomic_write_json

    atomic_write_json(out / "summary.json", summary)
    print(_table(out))
    print("files: " + ", ".join(str(p.relative_to(out)) for p in paths))
    print(f"done in {summary['demo_wall_s']:.0f} s -> {out}")
    return 0
