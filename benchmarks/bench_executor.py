"""Executor overhead per control tick: net, policy and safety layer, physics excluded.

Learns the pendulum skill from demonstrations only (no practice, so the run is short), runs
trials with ``SkillExecutor.run(profile=True)``, which times each tick's executor work and
leaves out ``env.step``, and reports the median and 99th percentile per tick beside the
environment step's own cost measured in the same run. Target (issue 5): median <= 50 us.

    python benchmarks/bench_executor.py [--trials 10] [--demos 30] [--json OUT] [--quick]
"""

from __future__ import annotations

import time

import numpy as np

from _common import make_parser, print_table, write_json
from compskill.learning.config import LearnerConfig, PracticeConfig
from compskill.learning.learner import Learner
from compskill.learning.tasks import get_task, skill_file
from compskill.learning.trials import trial_seeds
from compskill.petri import load_skill
from compskill.tasks.pendulum.mentor import record_demos


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--demos", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    n_trials, n_demos = (3, 16) if args.quick else (args.trials, args.demos)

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

    overhead, steps, ticks = [], [], 0
    for seed in trial_seeds(args.seed + 1, n_trials):
        res = executor.run(seed, profile=True)
        overhead.append(res.overhead_s)
        ticks += len(res.times)
    overhead_us = np.concatenate(overhead) * 1e6

    # the environment step alone, same env and a representative control
    env.reset(seed=0)
    u = np.zeros(env.action_space.shape)
    for _ in range(2000):
        t0 = time.perf_counter()
        env.step(u)
        steps.append(time.perf_counter() - t0)
    step_us = np.array(steps) * 1e6

    policy = skill.runtime_policies()["swing"]
    x = demos[0].states[100]
    policy(x, 0.0)
    t0 = time.perf_counter()
    for _ in range(20000):
        policy(x, 0.0)
    policy_us = (time.perf_counter() - t0) / 20000 * 1e6

    spec = get_task("pendulum")
    records = [
        {
            "task": spec.name,
            "ticks": ticks,
            "overhead_median_us": float(np.median(overhead_us)),
            "overhead_p99_us": float(np.percentile(overhead_us, 99)),
            "env_step_median_us": float(np.median(step_us)),
            "policy_call_us": policy_us,
            "n_subset": len(skill.policies["swing"].gp.subset_indices_),
        }
    ]
    print_table(
        records,
        list(records[0]),
        title="Executor overhead per 1 kHz tick (physics excluded) against the environment step",
    )
    ratio = records[0]["overhead_median_us"] / records[0]["env_step_median_us"]
    print(f"executor / env step: {ratio:.2f}x; target median <= 50 us")
    if args.json:
        write_json(args.json, records)


if __name__ == "__main__":
    main()
