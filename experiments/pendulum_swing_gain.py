"""Does the pendulum's LfD skill lack only the right swing force? Its swing policy scaled.

Records a demonstration set (``compskill record pendulum``'s mentor), learns the skill from it
alone (step 3, no practice) and runs it on ``--starts`` fresh seeds with the swing policy's
output multiplied by each ``--gains`` value (the other policies as learned). The scaling is
done here, on the runtime policy the learned skill builds, not in the library: it asks whether
a one-number change of a reactive policy (the gain the reactive search of
``compskill.learning.policy_search`` explores) would lift the skill.

    python experiments/pendulum_swing_gain.py [--demo-seed 11] [--demos 20] [--starts 60] \\
        [--gains 1.0 0.9 0.8 0.7 0.6] [--json OUT]

Answer: docs/practice.md ("What is left"). ``--quick``: 6 demonstrations, 4 starts, 2 gains.
"""

from __future__ import annotations

import time

from _common import make_parser, print_table, write_json


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--demo-seed", type=int, default=11)
    parser.add_argument("--demos", type=int, default=20)
    parser.add_argument("--starts", type=int, default=60)
    parser.add_argument("--gains", type=float, nargs="+", default=[1.0, 0.9, 0.8, 0.7, 0.6])
    parser.add_argument("--policy", default="swing", help="the policy to scale")
    args = parser.parse_args()
    if args.quick:
        args.demos, args.starts, args.gains = 6, 4, args.gains[:2]
    if args.demos < 2 or args.starts < 1 or any(g <= 0 for g in args.gains):
        parser.error("--demos >= 2, --starts >= 1 and positive --gains expected")

    from compskill.learning import Learner
    from compskill.learning.evaluate import evaluate_skill
    from compskill.learning.run import evaluation_seeds
    from compskill.learning.skill import PolicyModel
    from compskill.petri import load_skill
    from compskill.tasks.pendulum.mentor import record_demos
    from compskill.tasks.pendulum.spec import PENDULUM

    demos = record_demos(args.demos, args.demo_seed)
    learner = Learner(load_skill(PENDULUM.skill), demos, "pendulum")
    skill = learner.learn_from_demonstrations()
    if args.policy not in skill.policies:
        parser.error(f"--policy: expected one of {sorted(skill.policies)}, got {args.policy!r}")
    seeds = evaluation_seeds(2, args.starts)
    runtime = PolicyModel.runtime
    records = []
    for gain in args.gains:

        def scaled(self, names, gain=gain):
            policy = runtime(self, names)
            if self.name == args.policy:
                f = policy.f
                policy.f = lambda z, f=f: f(z) * gain
            return policy

        t0 = time.perf_counter()
        PolicyModel.runtime = scaled  # the worker processes fork with it
        try:
            out = evaluate_skill(skill, seeds)
        finally:
            PolicyModel.runtime = runtime
        records.append(
            {
                "gain": gain,
                "success": f"{round(out['success_rate'] * len(seeds))}/{len(seeds)}",
                "success_rate": out["success_rate"],
                "failures": ", ".join(f"{k} {v}" for k, v in sorted(out["failures"].items())),
                "wall_s": time.perf_counter() - t0,
            }
        )
    print_table(
        records,
        ["gain", "success", "failures", "wall_s"],
        title=f"pendulum LfD skill (demonstration seed {args.demo_seed}, {args.demos} "
        f"demonstrations), {args.policy} policy scaled",
    )
    if args.json:
        write_json(args.json, records, demo_seed=args.demo_seed, demos=args.demos)


if __name__ == "__main__":
    main()
