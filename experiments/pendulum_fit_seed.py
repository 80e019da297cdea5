"""How much does the pendulum's LfD-only skill depend on the experiment seed, and why?

Records demonstration sets (``compskill record pendulum``'s mentor), learns the skill from each
alone (step 3, no practice) once per ``--fit-seeds`` value (``LearnerConfig.seed``: it seeds
the GPs' hyperparameter fits, their random restarts and the points they are fitted on) and
runs it on ``--starts`` fresh seeds. Each fit may be repeated with hyperparameters held (set,
not optimised; everything else as the seed builds it): ``--length-scales`` holds one policy's
(``--policy``) length scale at each value, its other hyperparameters as the seed fitted them;
``--hold-from S`` holds every policy's hyperparameters at fit seed ``S``'s. Does one number,
or the hyperparameters at all, explain a bad fit?

    python experiments/pendulum_fit_seed.py [--demo-seeds 12 13] [--fit-seeds 0 1 2] \\
        [--starts 60] [--policy balance] [--length-scales 3 5] [--hold-from 0] \\
        [--n-subset 200] [--json OUT]

Answer: docs/practice.md ("What is left"). ``--quick``: 6 demonstrations, 4 starts, one set,
one fit seed, one length scale.
"""

from __future__ import annotations

import time

import numpy as np

from _common import make_parser, print_table, write_json


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--demo-seeds", type=int, nargs="+", default=[12, 13])
    parser.add_argument("--demos", type=int, default=20)
    parser.add_argument("--fit-seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--starts", type=int, default=60)
    parser.add_argument("--policy", default="balance", help="the policy whose scale is held")
    parser.add_argument("--length-scales", type=float, nargs="*", default=[])
    parser.add_argument("--hold-from", type=int, default=None, help="a fit seed")
    parser.add_argument("--n-subset", type=int, default=200, help="policies.n_subset")
    args = parser.parse_args()
    if args.quick:
        args.demos, args.starts = 6, 4
        args.demo_seeds, args.fit_seeds = args.demo_seeds[:1], args.fit_seeds[:1]
        args.length_scales = args.length_scales[:1] or [3.0]
    if args.demos < 2 or args.starts < 1 or args.n_subset < 1:
        parser.error("--demos >= 2, --starts >= 1 and --n-subset >= 1 expected")
    if min(args.fit_seeds) < 0 or any(ls <= 0 for ls in args.length_scales):
        parser.error("--fit-seeds >= 0 and positive --length-scales expected")
    if args.hold_from is not None and args.hold_from < 0:
        parser.error(f"--hold-from: expected a fit seed >= 0, got {args.hold_from}")

    from compskill.learning import Learner, LearnerConfig
    from compskill.learning.evaluate import evaluate_skill
    from compskill.learning.run import evaluation_seeds
    from compskill.petri import load_skill
    from compskill.tasks.pendulum.mentor import record_demos
    from compskill.tasks.pendulum.spec import PENDULUM

    definition = load_skill(PENDULUM.skill)
    seeds = evaluation_seeds(987, args.starts)

    def learn(demos, fit_seed: int, hold: dict[str, dict]):
        """The learner of fit seed ``fit_seed`` after step 3, the policies named in ``hold``
        with those hyperparameters."""
        config = LearnerConfig.from_dict(
            {"policies": {"n_subset": args.n_subset}, "seed": fit_seed}
        )
        learner = Learner(definition, demos, "pendulum", config)
        if hold:
            # Held here, not in the library: each GP is built as the seed builds it (same
            # random state, same draws), then its hyperparameters are set, not optimised.
            make_gp = learner.fitter._make_gp

            def holding(state, name, data, form):
                gp = make_gp(state, name, data, form)
                if name in hold:
                    gp.set_params(optimize=False, **hold[name])
                return gp

            learner.fitter._make_gp = holding
        learner.learn_from_demonstrations()
        return learner

    records = []
    for demo_seed in args.demo_seeds:
        demos = record_demos(args.demos, demo_seed)
        reference = None if args.hold_from is None else learn(demos, args.hold_from, {})
        for fit_seed in args.fit_seeds:
            fitted = learn(demos, fit_seed, {})
            hyper = fitted.state.hyper
            if args.policy not in hyper:
                parser.error(f"--policy: expected one of {sorted(hyper)}, got {args.policy!r}")
            variants = [("fitted", fitted)]
            for ls in args.length_scales:
                own = dict(hyper[args.policy])
                shape = np.shape(own["length_scale"])
                own["length_scale"] = float(ls) if not shape else np.full(shape, float(ls))
                variants.append(
                    (f"{args.policy} {ls:g}", learn(demos, fit_seed, {args.policy: own}))
                )
            if reference is not None and args.hold_from != fit_seed:
                held = {k: dict(v) for k, v in reference.state.hyper.items()}
                variants.append((f"all of seed {args.hold_from}", learn(demos, fit_seed, held)))
            for label, learner in variants:
                t0 = time.perf_counter()
                out = evaluate_skill(learner.lfd_skill, seeds)
                records.append(
                    {
                        "demo_seed": demo_seed,
                        "fit_seed": fit_seed,
                        "held": label,
                        "hyperparameters": ", ".join(
                            f"{k} l={np.round(v['length_scale'], 2).tolist()} "
                            f"noise={v['noise']:.3g}"
                            for k, v in sorted(learner.state.hyper.items())
                        ),
                        "success": f"{round(out['success_rate'] * len(seeds))}/{len(seeds)}",
                        "success_rate": out["success_rate"],
                        "eval_s": time.perf_counter() - t0,
                    }
                )
    print_table(
        records,
        ["demo_seed", "fit_seed", "held", "hyperparameters", "success"],
        title=f"pendulum LfD skill ({args.demos} demonstrations a set, n_subset "
        f"{args.n_subset}), hyperparameters fitted or held",
    )
    if args.json:
        write_json(
            args.json,
            records,
            demos=args.demos,
            policy=args.policy,
            starts=args.starts,
            n_subset=args.n_subset,
        )


if __name__ == "__main__":
    main()
