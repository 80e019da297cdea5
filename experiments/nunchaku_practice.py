"""Learning the nunchaku flip from evaluation: the composite learner's practice, measured.

The skill is the mentor's net (``nunchaku_flip``) with the forms that the LfD studies found to
work (``docs/nunchaku_lfd.md``):

* t1 (swing) contextual: one motion of ``--swing-knots`` knots from the state at its start,
  started once (while the place time is below 0.3 s) and learned from the demonstrations of
  one rhythm (``LearnerConfig.one_rhythm``: the median pumping rhythm; its median duration);
* t2 (release) contextual with the task's motion primitive (the mentor's 14 plan parameters,
  tracked on the sensed joints) for 1.5 s: through the flight and the catch;
* t2 fires by its Eq. (4) condition learned from the mentor's trigger states (``--release
  eq4``), or as soon as the swing-up ends (``--release end``: condition ``always`` until
  practice rebuilds it by Eq. (4) from the successful trials' firing states).

The learner first learns LfD-only (step 3-4), then practises (steps 5-12) with the release
exploring (``LearnerConfig.explore``: each trial executes one training row's plan, drawn by
weight, plus ``--explore-noise`` of the rows' spread; a success adds a copy). Trials are graded
by the learned critic (``--grade critic``) or by the mentor watching (``--grade truth``: step 6's
human grade, from the ground truth: success, and the release's score from the flip reached),
and the critic's grades are reported against the ground truth either way. Then the LfD-only
and the learned skill are evaluated on the same fresh seeds (``--eval``), and so are the learned
policies with t2 fired as the swing-up ends, also on a nunchaku whose stick mass or chain
length is 10 % lower or higher (``--robust`` seeds each).

With ``--vision`` the same recipe runs on the robot's camera: the task ``nunchaku_vision``
(``compskill/NunchakuFlip-v1``), its net ``nunchaku_flip_vision`` (t2 throws until the camera
sees a 240 deg flip, t4 a reactive catch on the estimate with its condition learned by
Eq. (4)) and the mentor's feedback demonstrations (``record_demos(..., catch="feedback")``;
a ``--demos-file`` must hold such a set).

Usage::

    python experiments/nunchaku_practice.py --demos 32 --seed 2027 --release end \\
        --demos-file runs/demos32.h5 --json runs/nunchaku_practice.json   # about 1 min
    python experiments/nunchaku_practice.py --quick
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import QUICK_MISTIMED, demo_parser, load_or_record, print_table, write_json
from compskill.learning import Learner, evaluate_skill
from compskill.learning.skill import LearnedSkill
from compskill.learning.tasks import get_task, register_task
from compskill.learning.trials import trial_seeds
from compskill.petri import Always, set_condition, set_duration, set_fire_prob
from compskill.tasks.nunchaku.recipe import (
    MentorGrade,
    composite_skill,
    learner_config,
    practice_demos,
)
from compskill.tasks.nunchaku.spec import NUNCHAKU, NUNCHAKU_VISION


def _rate(results) -> dict[str, Any]:
    ok = [r.success for r in results]
    return {
        "success": f"{sum(ok)}/{len(ok)}",
        "rate": float(np.mean(ok)) if ok else 0.0,
        "failures": dict(Counter(str(r.truth.get("failure")) for r in results if not r.success)),
    }


def main(argv: list[str] | None = None) -> int:
    parser = demo_parser(__doc__.splitlines()[0], demos=32, seed=2027)
    parser.add_argument("--trials", type=int, default=150, help="practice trial budget")
    parser.add_argument("--eval", type=int, default=100, help="evaluation trials per skill")
    parser.add_argument(
        "--robust",
        type=int,
        default=40,
        help="trials of the best learned skill per changed nunchaku (stick mass and chain "
        "length 10 %% either way; 0: skip)",
    )
    parser.add_argument("--swing-knots", type=int, default=300)
    parser.add_argument(
        "--vision", action="store_true", help="the task nunchaku_vision (module docstring)"
    )
    parser.add_argument("--release", choices=("eq4", "end"), default="end")
    parser.add_argument(
        "--t1-extra-ms",
        type=int,
        default=0,
        help="run t1 this much longer than the kept rhythm's median (a diagnostic of the "
        "release's timing; the offset study found the best plan 24 ms after the mean trigger)",
    )
    parser.add_argument("--blame", choices=("scored", "labelled"), default="labelled")
    parser.add_argument(
        "--continue-motion",
        nargs="*",
        metavar="POLICY",
        default=None,
        help="while the net waits after these policies' actions (none named: after every "
        "action) their motion goes on instead of the joints stopping "
        "(TaskSpec.continue_motion; the task's default: swing, the swing-up goes on until "
        "t2 fires)",
    )
    parser.add_argument(
        "--hold-still",
        action="store_true",
        help="while the net waits, the joints stop (continue_motion off)",
    )
    parser.add_argument(
        "--condition-spread", choices=("successes", "all_trials"), default="all_trials"
    )
    parser.add_argument(
        "--condition-n-std",
        type=float,
        default=3.0,
        help="Eq. (4) tolerance in standard deviations of the firing states",
    )
    parser.add_argument("--grade", choices=("critic", "truth"), default="truth")
    parser.add_argument(
        "--human-trials",
        type=int,
        default=None,
        help="with --grade truth: the mentor grades only the first N practice trials, the "
        "critic the others (LearnerConfig.human_trials)",
    )
    parser.add_argument(
        "--refit-critic",
        action="store_true",
        help="refit the critic on the mentor's grades of the practice trials after each batch "
        "(LearnerConfig.refit_critic)",
    )
    parser.add_argument("--explore-noise", type=float, default=0.0)
    parser.add_argument(
        "--explore-prior",
        type=float,
        default=0.0,
        help="strength of the pooled Beta prior of the Thompson draws (LearnerConfig)",
    )
    parser.add_argument(
        "--explore-swing",
        action="store_true",
        help="the swing-up explores the rhythms (within each style) batch by batch "
        "(LearnerConfig.explore with a one_rhythm policy)",
    )
    parser.add_argument(
        "--decision-period",
        type=float,
        default=0.001,
        help="seconds between the net's decisions while it waits (a release that fires on a "
        "Bernoulli draw comes that much later each time the draw fails)",
    )
    parser.add_argument(
        "--mistimed",
        default="",
        help="comma-separated release shifts (ms) of the mentor's mistimed attempts whose "
        "failures join the demonstrations (for the critic), e.g. -15,15",
    )
    parser.add_argument(
        "--styles",
        default="back_and_forth",
        help="comma-separated styles whose successful demonstrations train the policies",
    )
    parser.add_argument(
        "--save-skill",
        metavar="DIR",
        help="save the learned skill there (LearnedSkill.save; nunchaku_release_moment.py --skill)",
    )
    args = parser.parse_args(argv)
    if args.quick:
        args.trials, args.eval, args.robust = min(args.trials, 8), min(args.eval, 4), 0
        # fewer demonstrations (load_or_record): mistimed attempts give the critic its failures
        args.mistimed = args.mistimed or ",".join(map(str, QUICK_MISTIMED))
    t0 = time.perf_counter()
    base = NUNCHAKU_VISION if args.vision else NUNCHAKU
    if args.continue_motion is not None or args.hold_still:
        # the task by name, as the trials' workers look it up
        goes_on = False if args.hold_still else (tuple(args.continue_motion) or True)
        register_task(dataclasses.replace(base, continue_motion=goes_on))
    task = get_task(base.name)
    raw, _ = load_or_record(args, catch="feedback" if args.vision else "plan")
    if raw.task != task.name:
        parser.error(f"--demos-file: expected demonstrations of {task.name}, got {raw.task}")
    skill_def = composite_skill(args.release, vision=args.vision)
    shifts = [int(v) for v in args.mistimed.split(",") if v.strip()]
    demos = practice_demos(
        raw,
        args.styles.split(","),
        mistimed_ms=shifts,
        workers=args.workers,
        transition_names=list(skill_def.net.transitions),
    )
    # "end": t2 starts from "always"; with the camera Eq. (4) learns t4's condition (and with
    # "eq4" t2's: the vision net's t3 never fires in a demonstration, so it has none to learn)
    eq4 = args.release == "eq4"
    learned = (("t2", "t4") if eq4 else ("t4",)) if args.vision else eq4
    config = learner_config(
        n_knots={"swing": args.swing_knots, "default": 10},
        explore=("release", "swing") if args.explore_swing else ("release",),
        explore_noise=args.explore_noise,
        explore_prior=args.explore_prior,
        condition_n_std=args.condition_n_std,
        condition_spread=args.condition_spread,
        blame=args.blame,
        learn_conditions=learned,
        vision=args.vision,
        max_trials=args.trials,
        decision_period=args.decision_period,
        workers=args.workers,
        seed=args.seed,
        human_trials=args.human_trials,
        refit_critic=args.refit_critic,
    )
    learner = Learner(skill_def, demos, task, config)
    lfd = learner.learn_from_demonstrations()
    if args.t1_extra_ms:
        for skill in (lfd, learner.lfd_skill):
            seconds = skill.net.transition_info("t1").duration + args.t1_extra_ms * 1e-3
            set_duration(
                skill.net, "t1", seconds, reason=f"study: --t1-extra-ms {args.t1_extra_ms}"
            )
    print(
        f"{len(demos)} demonstrations ({len(demos.successes)} successful, "
        f"{sum('attempt_of' in d.metadata for d in demos)} failed mistimed attempts; styles "
        f"{dict(Counter(d.style for d in demos.successes))}); t1 runs "
        f"{lfd.net.transition_info('t1').duration:.3f} s from "
        f"{len(learner.state.rhythm_demos.get('swing', ()))} demonstrations of one rhythm"
    )
    t2_before = lfd.net.condition("t2").describe()
    grade = MentorGrade() if args.grade == "truth" else None
    t1 = time.perf_counter()
    learner.practise(human=grade)
    practice_s = time.perf_counter() - t1
    if args.save_skill:
        learner.skill.save(args.save_skill)
    recs = learner.records
    eval_seeds = trial_seeds(np.random.SeedSequence([args.seed, 1]), args.eval)
    records = []
    blocks = 30
    # the critic's verdict of each trial: as the mentor saw it, or the grade it gave alone
    said = grade.critic_verdicts if grade is not None else []
    critic = said + [r.graded_success for r in recs[len(said) :]]
    for start in range(0, len(recs), blocks):
        part = recs[start : start + blocks]
        said = critic[start : start + blocks]
        records.append(
            {
                "case": f"practice trials {start + 1}-{start + len(part)}",
                "success": f"{sum(r.truth_success for r in part)}/{len(part)}",
                "rate": float(np.mean([r.truth_success for r in part])),
                "critic_agrees": float(
                    np.mean([r.truth_success == c for r, c in zip(part, said, strict=True)])
                ),
            }
        )
    # the learned policies with the release fired as the swing-up ends (lambda 1): what the
    # learned release plan does without the rebuilt Eq. (4) condition
    at_end = LearnedSkill(
        learner.skill.definition.copy(),
        learner.skill.task,
        dict(learner.skill.policies),
        learner.skill.critic,
        learner.skill.demo_weights,
        learner.skill.demo_styles,
        settings=learner.skill.settings,
    )
    set_condition(at_end.net, "t2", Always(), reason="study: release as the swing-up ends")
    set_fire_prob(at_end.net, "t2", 1.0, reason="study: release as the swing-up ends")
    for label, skill in (
        ("LfD-only", learner.lfd_skill),
        ("learned", learner.skill),
        ("learned, t2 as the swing-up ends", at_end),
    ):
        ev = evaluate_skill(
            skill, eval_seeds, workers=args.workers, decision_period=args.decision_period
        )
        records.append(
            {
                "case": f"{label}, {len(eval_seeds)} fresh seeds",
                **_rate(ev["results"]),
                "critic_agrees": ev["critic_accuracy"],
            }
        )
    base = NUNCHAKU.make_env().physics.params
    for field, factor in [(f, k) for f in ("stick_mass", "chain_length") for k in (0.9, 1.1)]:
        if not args.robust:
            break
        change = {"nunchaku": {field: factor * getattr(base, field)}}
        ev = evaluate_skill(
            at_end,
            eval_seeds[: args.robust],
            workers=args.workers,
            decision_period=args.decision_period,
            env_overrides=change,
        )
        records.append(
            {
                "case": f"learned, t2 as the swing-up ends, {field} x{factor:g}, "
                f"{args.robust} seeds",
                **_rate(ev["results"]),
                "critic_agrees": ev["critic_accuracy"],
            }
        )
    print_table(
        records,
        ["case", "success", "rate", "critic_agrees", "failures"],
        title=f"nunchaku practice (release at {args.release}, graded by {args.grade})",
    )
    weights = [r.demo_weight_by_style for r in recs]
    print("demonstration weight by style, every 30 trials:")
    for k in range(0, len(weights), blocks):
        print(f"  trial {k + 1}: {weights[k]}")
    if weights:
        print(f"  final: {weights[-1]}")
    t2_after = learner.skill.net.condition("t2").describe()
    best = learner.best_tried("release")
    if best is not None:
        # under the kept rhythm, if rhythms explored
        tries = learner.exploration.plan_tries("release").tries
        print(
            f"release: best tried demonstration {best} (seed {demos[best].seed}, "
            f"{demos[best].style}): {int(tries[best, 0])} of {int(tries[best].sum())} trials; "
            f"{int((tries.sum(axis=1) > 0).sum())} demonstrations tried"
        )
    rhythms = learner.exploration.rhythms
    for policy, rhythm in rhythms.items():
        tries = rhythm.bandit.tries
        for g, members in enumerate(rhythm.demos):
            print(
                f"{policy} rhythm {g}: {demos[members[0]].style}, {len(members)} demonstrations, "
                f"{rhythm.seconds[g]:.3f} s: caught in {int(tries[g, 0])} of "
                f"{int(tries[g].sum())} practice trials"
            )
        print(f"{policy}: kept rhythm {learner.best_rhythm(policy)}")
    print(f"t2 condition before practice: {t2_before}")
    print(f"t2 condition after practice:  {t2_after}")
    print(f"lambda_2 after practice: {learner.skill.net.fire_prob('t2'):.3f}")
    adaptations = [a for r in recs for a in r.adaptations]
    print(f"adaptations: {len(adaptations)}; {dict(Counter(a.split(':')[0] for a in adaptations))}")
    took = time.perf_counter() - t0
    print(f"practice {practice_s:.0f} s; done in {took:.0f} s")
    if args.json:
        write_json(
            args.json,
            records,
            args=vars(args),
            t1_duration_s=lfd.net.transition_info("t1").duration,
            t2_condition_before=t2_before,
            t2_condition_after=t2_after,
            fire_prob_t2=[r.fire_probs.get("t2") for r in recs],
            demo_weight_by_style=weights,
            release_tries=learner.exploration.plans["release"].bandit.tries.tolist(),
            release_best=best,
            rhythms={
                k: {"demos": r.demos, "seconds": r.seconds, "current": r.current}
                for k, r in rhythms.items()
            },
            rhythm_tries={k: r.bandit.tries.tolist() for k, r in rhythms.items()},
            trials=[r.to_dict() for r in recs],
            seconds=took,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
