"""Executor overhead per control tick: net, policy and safety layer, physics excluded.

For each task (``--tasks``), learns its skill from demonstrations only (no practice, so the
run is short), runs trials with ``SkillExecutor.run(profile=True)``, which times each tick's
executor work and leaves out ``env.step``, and reports the median and 99th percentile per tick
beside the environment step's own cost measured in the same run, and one policy query.

``pendulum``
    the pendulum swing-up (``--demos`` mentor demonstrations); target (issue 5): median <= 50 us.
``nunchaku_vision``
    the nunchaku net on ``compskill/NunchakuFlip-v1`` (issue 16), learned from
    ``--vision-demos`` feedback demonstrations of the mentor (``record_feedback_demos``, or
    ``--vision-demos-file``: the successful ``back_and_forth`` ones, and for the critic the
    failed attempts of the first two with the release 60 ms early and late). The camera and
    the dual-rate filter run inside ``env.step``, so the step of ``-v1`` is timed against that
    of ``-v0`` on the same replayed controls, tick by tick in lockstep (each task's environment
    as the executor gets it), and the median of their differences is the camera's and the
    filter's part of a tick. ``tick_us`` is net + filter +
    policy + safety: the executor's median plus that difference (issue 16's target: <= 20 us);
    ``realtime_factor`` is simulated over wall-clock time of whole unprofiled trials, physics
    included (target >= 5), and ``realtime_factor_cpu`` the same over this process's CPU time
    (less sensitive to other work on a shared machine, though not to the cache it shares).
    The policy query is t4's reactive catch (``regrasp``) on a
    demonstration's catching state; LfD-only trials rarely reach t4, so its cost is timed apart.

    python benchmarks/bench_executor.py [--tasks pendulum nunchaku_vision] [--trials 10]
        [--demos 30] [--vision-demos 12] [--json OUT] [--quick]
"""

from __future__ import annotations

import time

import numpy as np

from _common import make_parser, median_us, print_table, write_json
from compskill.learning.config import LearnerConfig, PracticeConfig
from compskill.learning.learner import Learner
from compskill.learning.tasks import skill_file
from compskill.learning.trials import trial_seeds
from compskill.petri import load_skill


def _profiled(executor, seeds) -> dict:
    """Ticks and the executor's time per tick (us) over profiled trials of ``seeds``."""
    overhead = [executor.run(seed, profile=True).overhead_s for seed in seeds]
    us = np.concatenate(overhead) * 1e6
    return {
        "ticks": len(us),
        "overhead_median_us": float(np.median(us)),
        "overhead_p99_us": float(np.percentile(us, 99)),
    }


def _policy_us(policy, x) -> float:
    policy.start(x, 0.0)
    return median_us(lambda: policy(x, 0.0), number=500, repeats=21)


def pendulum_record(args, n_trials: int) -> dict:
    """The pendulum row (module docstring)."""
    from compskill.tasks.pendulum.mentor import record_demos

    n_demos = 16 if args.quick else args.demos
    demos = record_demos(n_demos, args.seed, workers=None, progress=False)
    learner = Learner(
        load_skill(skill_file("pendulum_swingup")),
        demos,
        "pendulum",
        LearnerConfig(practice=PracticeConfig(workers=1), seed=args.seed),
    )
    skill = learner.learn_from_demonstrations()
    executor = skill.executor()
    env = executor.env

    profiled = _profiled(executor, trial_seeds(args.seed + 1, n_trials))

    # the environment step alone, same env and a representative control
    env.reset(seed=0)
    u = np.zeros(env.action_space.shape)
    steps = []
    for _ in range(2000):
        t0 = time.perf_counter()
        env.step(u)
        steps.append(time.perf_counter() - t0)
    step_us = np.array(steps) * 1e6

    policy = skill.runtime_policies()["swing"]
    return {
        "task": "pendulum",
        **profiled,
        "env_step_median_us": float(np.median(step_us)),
        "policy_call_us": _policy_us(policy, demos[0].states[100]),
        "n_subset": len(skill.policies["swing"].gp.subset_indices_),
    }


def _paired_steps_us(specs, demo, n: int) -> np.ndarray:
    """``env.step`` times (us) of the tasks ``specs``' environments (their ``env_kwargs``, as
    the executor gets them), shape (len(specs), ticks): the first ``n`` controls of ``demo``
    replayed on all of them in lockstep, so that each tick's times are taken at the same
    moment of a shared machine."""
    envs = [spec.make_env() for spec in specs]
    for env in envs:
        env.reset(seed=demo.seed)
    times = np.zeros((len(envs), min(n, len(demo.controls))))
    for i, u in enumerate(demo.controls[: times.shape[1]]):
        for k, env in enumerate(envs):
            t0 = time.perf_counter()
            env.step(u)
            times[k, i] = time.perf_counter() - t0
    for env in envs:
        env.close()
    return times * 1e6


def nunchaku_vision_record(args, n_trials: int) -> dict:
    """The nunchaku-with-a-camera row (module docstring)."""
    from compskill.data import DemoSet, load_demos
    from compskill.tasks.nunchaku.mentor import mistimed_attempts, record_feedback_demos
    from compskill.tasks.nunchaku.recipe import composite_skill, learner_config, practice_demos
    from compskill.tasks.nunchaku.spec import NUNCHAKU, NUNCHAKU_VISION

    if args.vision_demos_file:
        recorded = load_demos(args.vision_demos_file)
    else:
        n = 8 if args.quick else args.vision_demos
        recorded = record_feedback_demos(n, args.seed, progress=False, budget=8)
    if recorded.task != "nunchaku_vision":
        raise SystemExit(f"--vision-demos-file: expected task nunchaku_vision, got {recorded.task}")
    # the critic needs failures: the mentor's attempts of its first 2 back_and_forth catches
    # with the release 60 ms early and late, the failed ones kept (practice_demos keeps them)
    kept = [d for d in recorded if d.success and d.style == "back_and_forth"]
    if len(kept) < 3:
        raise SystemExit("feedback demonstrations: fewer than 3 successful back_and_forth ones")
    failed = [a for a in mistimed_attempts(kept[:2], (-60, 60)) if not a.success]
    if not failed:
        raise SystemExit("mistimed attempts: every one caught; the critic needs a failure")
    names = (recorded.state_names, recorded.control_names, recorded.transition_names)
    demos = practice_demos(DemoSet(recorded.task, *names, kept + failed))
    config = learner_config(vision=True, seed=args.seed, practice={"workers": 1})
    skill = Learner(
        composite_skill(vision=True), demos, "nunchaku_vision", config
    ).learn_from_demonstrations()
    executor = skill.executor()

    seeds = trial_seeds(args.seed + 1, n_trials)
    profiled = _profiled(executor, seeds)
    wall, cpu, sim = 0.0, 0.0, 0.0
    for seed in seeds:  # unprofiled: the whole loop, physics and camera included
        t0, c0 = time.perf_counter(), time.process_time()
        res = executor.run(seed)
        wall += time.perf_counter() - t0
        cpu += time.process_time() - c0
        sim += len(res.times) * float(executor.env.dt)
    demo = next(d for d in demos if d.success)
    n_steps = 500 if args.quick else 3000
    v0_us, v1_us = _paired_steps_us((NUNCHAKU, NUNCHAKU_VISION), demo, n_steps)
    v0, v1 = float(np.median(v0_us)), float(np.median(v1_us))
    camera = float(np.median(v1_us - v0_us))
    t4 = demos.transition_names.index("t4")
    catching = np.flatnonzero(demo.transition == t4)
    policy = skill.runtime_policies()["regrasp"]
    return {
        "task": "nunchaku_vision",
        **profiled,
        "env_step_median_us": v1,
        "env_step_v0_median_us": v0,
        "camera_filter_us": camera,
        "tick_us": profiled["overhead_median_us"] + camera,
        "realtime_factor": sim / wall,
        "realtime_factor_cpu": sim / cpu,
        "policy_call_us": _policy_us(policy, demo.states[catching[len(catching) // 2]]),
        "n_subset": len(skill.policies["regrasp"].gp.subset_indices_),
    }


ROWS = {"pendulum": pendulum_record, "nunchaku_vision": nunchaku_vision_record}


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", choices=list(ROWS), default=list(ROWS))
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--demos", type=int, default=30, help="pendulum demonstrations")
    parser.add_argument("--vision-demos", type=int, default=12, help="nunchaku feedback demos")
    parser.add_argument("--vision-demos-file", help="saved feedback demonstrations (HDF5)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for flag in ("trials", "demos", "vision_demos"):
        if getattr(args, flag) < 1:
            parser.error(f"--{flag.replace('_', '-')}: expected >= 1")
    n_trials = 3 if args.quick else args.trials

    records = [ROWS[task](args, n_trials) for task in args.tasks]
    print_table(
        records,
        sorted({k for r in records for k in r}, key=list(records[-1]).index),
        title="Executor overhead per 1 kHz tick (physics excluded) against the environment step",
    )
    for r in records:
        ratio = r["overhead_median_us"] / r["env_step_median_us"]
        line = f"{r['task']}: executor / env step {ratio:.2f}x"
        if "tick_us" in r:
            line += (
                f"; net + filter + policy + safety {r['tick_us']:.1f} us (target <= 20), "
                f"{r['realtime_factor']:.1f}x real time (target >= 5; "
                f"{r['realtime_factor_cpu']:.1f}x on CPU time)"
            )
        else:
            line += "; target median <= 50 us"
        print(line)
    if args.json:
        write_json(args.json, records)


if __name__ == "__main__":
    main()
