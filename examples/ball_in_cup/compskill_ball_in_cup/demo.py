"""The main job on ball-in-a-cup: ``compskill demo --task ball_in_cup``.

Record labelled demonstrations with the simulated mentor, learn the skill (definition,
demonstrations, then practice graded by the learned critic), evaluate the learned skill, its
LfD-only skill and an open-loop replay of the demonstrations on seeds not used in learning,
write the plots and the GIFs, and print the results table. Everything goes into one run folder.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["DEFAULTS", "LEARNER_FILE", "add_arguments", "learner_config", "replay_trials", "run"]

# At most 100 practice trials; the stop rule (90 % graded over 20) is in learner.yaml.
DEFAULTS = {"demos": 40, "trials": 100, "max_trials": 100, "seed": 0}

#: The main job's learner settings (``compskill learn ... --config`` reads the same file).
LEARNER_FILE = Path(__file__).with_name("learner.yaml")


def learner_config(*, max_trials: int | None = None, seed: int = 0) -> Any:
    """The learner settings of :data:`LEARNER_FILE`, with the practice budget and the seed.

    Returns
    -------
    compskill.learning.config.LearnerConfig
    """
    import yaml

    from compskill.learning.config import LearnerConfig

    settings = yaml.safe_load(LEARNER_FILE.read_text(encoding="utf-8"))
    if max_trials is not None:
        settings.setdefault("practice", {})["max_trials"] = max_trials
    return LearnerConfig.from_dict({**settings, "seed": seed})


def add_arguments(group: Any) -> None:
    """The main job's own options (beside ``compskill demo``'s)."""
    group.add_argument(
        "--jerk-share",
        type=float,
        default=None,
        help="(ball_in_cup) the share of demonstrations in the mentor's jerk style, which the "
        "robot's motors cannot perform (default: the mentor's own, one in four)",
    )


#: A replay goes on this long with the motors off after the demonstration's commands end.
REPLAY_TAIL_SECONDS = 0.5


def replay_trials(
    demos: Any,
    seeds: list[int],
    env_kwargs: dict[str, Any] | None = None,
    *,
    workers: int | None = None,
    progress: Any = None,
) -> list[dict[str, Any]]:
    """The "replay" baseline: on each seed the robot repeats one successful demonstration's
    commands open loop (the successful demonstrations in turn), clipped to its motors'
    range, then :data:`REPLAY_TAIL_SECONDS` with the motors off; the task's judge grades it.

    Parameters
    ----------
    demos : sequence of Demonstration
    seeds : list of int
        The trials' seeds (the environment's reset).
    env_kwargs : dict, optional
        Arguments of the robot's environment.
    workers : int, optional
        Worker processes (None: every usable core).
    progress : callable, optional
        ``progress(index, row)`` as each trial ends.

    Returns
    -------
    list of dict
        ``seed``, ``success``, ``failure``, ``style`` and ``demo_seed`` per trial, in the
        order of ``seeds``.

    Raises
    ------
    ValueError
        If no demonstration is successful, or a seed is not an int >= 0.
    """
    from compskill.parallel import map_jobs

    seeds = list(seeds)
    for i, seed in enumerate(seeds):
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ValueError(f"seeds[{i}]: expected an int >= 0, got {seed!r}")
    ok = [d for d in demos if d.success]
    if not ok:
        raise ValueError("demos: no successful demonstration to replay")
    jobs = [
        (
            np.asarray(ok[i % len(ok)].controls),
            ok[i % len(ok)].style,
            ok[i % len(ok)].seed,
            int(seed),
            dict(env_kwargs or {}),
        )
        for i, seed in enumerate(seeds)
    ]
    return map_jobs(_replay_job, jobs, workers=workers, progress=progress)


def _replay_job(job: tuple[np.ndarray, str, int, int, dict[str, Any]]) -> dict[str, Any]:
    from compskill_ball_in_cup.env import BallInCupEnv
    from compskill_ball_in_cup.task import judge

    controls, style, demo_seed, seed, env_kwargs = job
    env = BallInCupEnv(**env_kwargs)
    j = judge()
    try:
        _obs, info = env.reset(seed=seed)
        j.update(info, 0.0)
        tail = [np.zeros(2)] * round(REPLAY_TAIL_SECONDS / env.dt)
        for u in [*controls, *tail]:
            _obs, _r, terminated, truncated, info = env.step(u)
            j.update(info, info["time"])
            if terminated or truncated:
                break
    finally:
        env.close()
    res = j.result()
    return {
        "seed": seed,
        "success": bool(res["success"]),
        "failure": res["failure"],
        "style": style,
        "demo_seed": demo_seed,
    }


def _rate(rows: list[dict]) -> float:
    return float(np.mean([r["success"] for r in rows])) if rows else float("nan")


def run(args: argparse.Namespace) -> int:
    """Record, learn, evaluate (learned, LfD only, replay), report; print the results table.
    Returns the exit status (2 for options out of range).

    Raises
    ------
    ValueError
        If a file of the run folder is damaged while the job runs (the message names it).
    """
    from tqdm import tqdm

    from compskill.learning.report import summary_table, write_report
    from compskill.learning.run import (
        evaluate_run,
        evaluation_seeds,
        learn_run,
        prepare_run_folder,
    )
    from compskill_ball_in_cup import mentor
    from compskill_ball_in_cup.task import TASK

    for name in ("demos", "trials"):
        if getattr(args, name) < 1:
            print(
                f"compskill demo: --{name} must be >= 1, got {getattr(args, name)}", file=sys.stderr
            )
            return 2
    if args.max_trials < 0 or args.seed < 0:
        print("compskill demo: --max-trials and --seed must be >= 0", file=sys.stderr)
        return 2
    share = getattr(args, "jerk_share", None)
    if share is not None and not 0.0 <= share <= 1.0:
        print(f"compskill demo: --jerk-share must be in [0, 1], got {share}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    out = prepare_run_folder(args.out, overwrite=args.force)
    print(f"[1/5] recording {args.demos} demonstrations of ball-in-a-cup")
    demos = mentor.record_demos(args.demos, args.seed, progress=True, jerk_share=share)
    demos.save(out / "demos.h5")
    by_style = {
        s: f"{sum(d.success for d in demos.demos if d.style == s)}/"
        f"{sum(d.style == s for d in demos.demos)}"
        for s in sorted({d.style for d in demos.demos})
    }
    print(
        f"      {len(demos.successes)}/{len(demos.demos)} successful (by style: "
        + ", ".join(f"{k} {v}" for k, v in by_style.items())
        + ")"
    )

    print("[2/5] learning: demonstrations, then practice graded by the learned critic")
    config = learner_config(max_trials=args.max_trials, seed=args.seed)
    bar = tqdm(total=args.max_trials, desc="practice", unit="trial", file=sys.stderr)

    def practice(rec: Any) -> None:
        bar.update(1)
        bar.set_postfix(graded_success=rec.graded_success)

    learner = learn_run(
        TASK.skill, out / "demos.h5", TASK.name, out, config=config, progress=practice
    )
    bar.close()
    print(f"      {len(learner.records)} practice trials, learned: {learner.learned()}")

    print(f"[3/5] evaluating on {args.trials} fresh seeds (learned skill and LfD-only)")
    bar = tqdm(total=2 * args.trials, desc="evaluation", unit="trial", file=sys.stderr)
    evaluate_run(out, args.trials, args.seed + 1, progress=lambda i, r: bar.update(1))
    bar.close()

    print(f"[4/5] replay: the demonstrations' commands open loop on the same {args.trials} seeds")
    seeds = evaluation_seeds(args.seed + 1, args.trials)
    bar = tqdm(total=args.trials, desc="replay", unit="trial", file=sys.stderr)
    rows = replay_trials(demos.demos, seeds, progress=lambda i, r: bar.update(1))
    bar.close()
    with open(out / "replay.jsonl", "w", encoding="utf-8") as fh:
        fh.writelines(json.dumps(r) + "\n" for r in rows)

    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    if not isinstance(summary, dict):
        raise ValueError(f"{summary_path}: expected a JSON object")
    summary["replay_success_rate"] = _rate(rows)
    summary["replay_success_by_style"] = {
        s: _rate([r for r in rows if r["style"] == s]) for s in sorted({r["style"] for r in rows})
    }
    summary["demo_success_by_style"] = by_style
    _write_json(summary_path, summary)

    print("[5/5] report")
    paths = write_report(out, video=not args.no_video)
    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    summary["demo_wall_s"] = time.perf_counter() - t0
    _write_json(summary_path, summary)
    print(summary_table(out))
    print("files: " + ", ".join(str(Path(p).relative_to(out)) for p in paths))
    print(f"done in {summary['demo_wall_s']:.0f} s -> {out}")
    return 0


def _write_json(path: Path, value: Any) -> None:
    """Write ``value`` as JSON through a temporary file, so that a crash leaves the old one."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(value, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    tmp.replace(path)
