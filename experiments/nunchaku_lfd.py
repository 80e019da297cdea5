"""LfD-only learning of the nunchaku flip with each policy form, against the replay baseline.

Records labelled demonstrations with the simulated mentor (or loads them), learns LfD-only
skills (:meth:`Learner.learn_from_demonstrations`: policies, Eq. (4) conditions, critic; no
practice) from the skill file ``nunchaku_flip`` in three variants and measures them on fresh
seeds with :func:`evaluate_skill`:

``skill_forms``
    the forms of the skill file: ``t1`` swing reactive; ``t2`` release, ``t3`` back-palm
    contact, ``t4`` regrasp contextual (GP from the state when the transition fires to the
    control at ``n_knots`` knots);
``all_reactive``
    every transition reactive (a per-step GP from the sensed state to the control);
``swing_contextual``
    a trajectory-level swing-up: t1 contextual (``--swing-knots`` knots), started once and run
    for the demonstrations' swing duration, learned from the largest swing mode of the
    successful ``back_and_forth`` demonstrations only (and every failure, for the critic); the
    other transitions as in the skill file; reported with how many trials fired t2 and let go
    of the stick (no handover diagnostic). Then with t2 running the task's planned release for
    1.5 s (through the flight and the catch): the learner's GP from the state to the plan, and
    each of the mode's demonstrated plans held fixed, t2 fired by its Eq. (4) condition or at
    the end of the swing-up.

The task's ``release`` policy is the ``nunchaku_plan`` motion primitive
(:mod:`compskill.tasks.nunchaku.primitive`) wherever t2 is contextual, so in
``skill_forms`` too, where it runs for the skill file's 0.15 s and the contextual back-palm
and regrasp policies (controls at knots) follow.

Baselines and diagnostics:

``replay``
    every demonstration's commands replayed open loop on the robot (:func:`replay_on_robot`,
    clipped to the robot's speed limits), from the demonstration's own start;
``knot replay K=...``
    each successful demonstration replayed on the robot up to its trigger, then its own
    post-trigger commands through ``K`` knots and linear interpolation with its own timing:
    what a perfect contextual regression of ``K`` knots could do;
``handover``
    (k-fold over the successful demonstrations) the held-out demonstration's commands replayed
    on the robot up to its trigger step, then the learned ``release``, ``back_palm_contact``,
    ``regrasp`` and ``stop_motion`` policies in sequence, each for the median duration of its
    transition in the training demonstrations. This leaves out the net's switching (which the
    full evaluation tests) and measures whether a policy form can do the ballistic part
    from a state the mentor reached;
``knot_error``
    for the contextual policies, the leave-one-fold-out error of the predicted knot controls
    against the held-out demonstration's, in rad/s (measured-facts.md: 0.02-0.12 rad/s was
    enough to miss the catch).

Usage::

    python experiments/nunchaku_lfd.py --demos 12 --eval 10 --json runs/nunchaku_lfd.json
    python experiments/nunchaku_lfd.py --quick
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import (
    QUICK_MISTIMED,
    demo_parser,
    demo_plan,
    load_or_record,
    print_table,
    swing_modes,
    write_json,
)
from compskill.data import DemoSet
from compskill.learning import Learner, LearnerConfig, evaluate_skill
from compskill.learning.policy_data import segments
from compskill.learning.trials import trial_seeds
from compskill.petri import skill_from_dict
from compskill.petri.definition import load_skill
from compskill.runtime.policy import ContextualPolicy
from compskill.tasks.nunchaku.mentor import replay_on_robot
from compskill.tasks.nunchaku.spec import NUNCHAKU, align_demos

VARIANTS = ("skill_forms", "all_reactive")
#: The ballistic chain after the trigger, in the order the mentor runs it.
CHAIN = ("t2", "t3", "t4", "t5")


def _skill(variant: str):
    """The skill file, with every transition reactive for ``all_reactive``."""
    skill = load_skill(NUNCHAKU.skill)
    if variant == "skill_forms":
        return skill
    d = skill.to_dict()
    for t in d["transitions"].values():
        t["form"] = "reactive"
    return skill_from_dict(d, source=f"{NUNCHAKU.skill} ({variant})")


def _swing_mode_set(demos: DemoSet) -> tuple[DemoSet, list]:
    """The largest swing mode of the successful ``back_and_forth`` demonstrations (see
    ``_common.swing_modes``) and every failed demonstration (for the critic)."""
    bf = [d for d in demos.successes if d.style == "back_and_forth"]
    mode = max(swing_modes(bf), key=len)
    ids = {id(d) for d in mode}
    keep = [d for d in demos if id(d) in ids or not d.success]
    subset = DemoSet(
        task=demos.task,
        state_names=list(demos.state_names),
        control_names=list(demos.control_names),
        transition_names=list(demos.transition_names),
        demos=keep,
    )
    return subset, mode


def _swing_contextual_skill(mode: list, release_duration: float | None = None):
    """The skill file with a trajectory-level swing-up: t1 contextual (one motion from the state
    at its start, the commands at ``n_knots`` knots), started once (while the place time is
    below 0.3 s; the skill file's self-loop restarts it while ``wrist_force < 20``), without the
    ``wrist_force > 20`` termination (true at the first millisecond of motion), and running for
    the median of the demonstrations' swing durations (the knots cover the 90th percentile).
    ``release_duration`` sets t2's (a planned release runs through the flight and the catch)."""
    d = load_skill(NUNCHAKU.skill).to_dict()
    t1 = d["transitions"]["t1"]
    t1["form"] = "contextual"
    t1["condition"] = {"kind": "not", "of": {"kind": "place_elapsed", "seconds": 0.3}}
    t1.pop("termination", None)
    steps = [int(x.metadata["trigger_step"]) - 1 for x in mode]  # t1 spans steps 1..trigger-1
    t1["duration"] = float(np.median(steps)) * 1e-3
    if release_duration is not None:
        d["transitions"]["t2"]["duration"] = float(release_duration)
    return skill_from_dict(d, source=f"{NUNCHAKU.skill} (swing_contextual)")


class FixedPlan:
    """One plan for every state, in place of the release policy's GP: a demonstration's."""

    def __init__(self, theta: np.ndarray) -> None:
        self.theta = np.asarray(theta, dtype=float)

    def compile(self):
        return lambda x: self.theta

    def predict(self, X: np.ndarray) -> np.ndarray:
        return np.repeat(self.theta[None, :], len(X), axis=0)


def _plan_release_rows(subset, mode, eval_seeds, args) -> tuple[list[dict[str, Any]], dict]:
    """t2 as the planned release of the library (the task's ``nunchaku_plan`` primitive,
    running 1.5 s: through the flight and the catch): the learner's GP from the state to the
    plan, and each of the mode's demonstrated plans held fixed (what weighting one
    demonstration up to the exclusion of the others would give), with t2 fired by its Eq. (4)
    condition or at the end of the swing-up (condition ``always``)."""
    cases = []
    for trigger in ("Eq. (4)", "end of swing"):
        skill_def = _swing_contextual_skill(mode, release_duration=1.5)
        if trigger == "end of swing":
            d = skill_def.to_dict()
            d["transitions"]["t2"]["condition"] = {"kind": "always"}
            skill_def = skill_from_dict(d, source=f"{NUNCHAKU.skill} (release at end of swing)")
        config = _swing_config(args, 3.0)
        config.policies.learn_conditions = trigger == "Eq. (4)"
        lfd = Learner(skill_def, subset, NUNCHAKU, config).learn_from_demonstrations()
        cases.append((trigger, "GP state -> plan", lfd, None))
        for d in mode:
            cases.append((trigger, f"demo {d.seed}'s plan", lfd, demo_plan(d)))
    rows, details = [], {}
    for trigger, label, lfd, theta in cases:
        pm = lfd.policies["release"]
        learned = pm.gp
        if theta is not None:
            pm.gp = FixedPlan(theta)
        case = f"lfd swing_contextual + planned release, t2 at {trigger}: {label}"
        record, details[case] = _evaluate(case, lfd, eval_seeds, args.workers)
        pm.gp = learned
        rows.append(record)
    return rows, details


def _evaluate(case: str, lfd, eval_seeds, workers: int, learn_s: float | None = None):
    """Evaluate an LfD-only skill on ``eval_seeds``: the table's record and the trials."""
    t0 = time.perf_counter()
    ev = evaluate_skill(lfd, eval_seeds, workers=workers)
    trials = [_trial_summary(r) for r in ev["results"]]
    t2s = [r["t2_start_s"] for r in trials if r["t2_start_s"] is not None]
    record = {
        "case": case,
        "success": f"{sum(r['success'] for r in trials)}/{len(trials)}",
        "rate": ev["success_rate"],
        "failures": ev["failures"],
        "critic_accuracy": ev["critic_accuracy"],
        "t2_start_median_s": float(np.median(t2s)) if t2s else None,
        "t2_fired": len(t2s),
        "released": sum(r["t_release"] is not None for r in trials),
        "max_flip_median_deg": float(np.median([r["max_flip_deg"] for r in trials])),
        "learn_s": learn_s,
        "seconds": time.perf_counter() - t0,
    }
    return record, trials


def _swing_config(args, n_std: float) -> LearnerConfig:
    """The learner's settings of the contextual swing-up variants."""
    return LearnerConfig.from_dict(
        {
            "workers": args.workers,
            "seed": args.seed,
            "n_knots": {"swing": args.swing_knots, "default": 10},
            "condition_n_std": n_std,
        }
    )


def _replay(demos: DemoSet) -> list[dict[str, Any]]:
    rows = []
    for i, d in enumerate(demos):
        r = replay_on_robot(d, NUNCHAKU.env_kwargs)
        rows.append(
            {
                "demo": i,
                "style": d.style,
                "mentor_success": d.success,
                "success": r["success"],
                "failure": r["failure"],
                "clipped_fraction": r["clipped_fraction"],
            }
        )
    return rows


def _trial_summary(res) -> dict[str, Any]:
    fired = res.trace.fired()
    t2 = res.trace.times_at("t2")
    return {
        "seed": res.seed,
        "success": res.success,
        "failure": res.truth.get("failure"),
        "outcome": res.outcome,
        "stop_reason": res.stop_reason,
        "duration_s": res.duration,
        "t2_start_s": float(t2[0]) if len(t2) else None,
        "max_flip_deg": res.truth.get("max_flip_deg"),
        "t_release": res.truth.get("t_release"),
        "fired": " ".join(dict.fromkeys(fired)),
    }


def _median_durations(demos: DemoSet, names: list[str]) -> dict[str, float]:
    out = {}
    for t in CHAIN:
        j = names.index(t)
        durs = [
            (s.stop - s.start) * 1e-3
            for d in demos.successes
            for s in segments(d.transition, [j], 0)
        ]
        out[t] = float(np.median(durs)) if durs else 0.0
    return out


def _handover(skill, demo, durations: dict[str, float], names: list[str]) -> dict[str, Any]:
    """Replay ``demo`` up to its trigger on the robot, then run the learned ballistic chain."""
    env = NUNCHAKU.make_env()
    obs, info = env.reset(seed=demo.seed)
    trig = int(demo.metadata["trigger_step"])
    done = False
    for k in range(trig):
        obs, _, term, trunc, info = env.step(demo.controls[k])
        if term or trunc:
            done = True
            break
    policies = skill.runtime_policies()
    net = skill.net
    state_idx = [NUNCHAKU.observation_names.index(s) for s in net.state_names]
    low, high = env.action_space.low, env.action_space.high
    u = np.zeros(env.action_space.shape)
    if not done:
        for t in CHAIN:
            pol = policies.get(net.transition_info(names.index(t)).policy)
            if pol is None:
                continue
            x = obs[state_idx]
            pol.start(x, 0.0)
            for k in range(max(1, round(durations[t] / env.dt))):
                u = np.clip(pol(obs[state_idx], k * env.dt), low, high)
                obs, _, term, trunc, info = env.step(u)
                if term or trunc:
                    done = True
                    break
            if done:
                break
    while not done:  # hold the last control until the episode ends
        obs, _, term, trunc, info = env.step(u)
        done = term or trunc
    env.close()
    return {
        "seed": demo.seed,
        "style": demo.style,
        "success": bool(info["success"]),
        "failure": info["failure"],
        "max_flip_deg": float(np.rad2deg(info["max_flip"])),
        "released": info["t_release"] is not None,
    }


def _knot_replay(demo, names: list[str], n_knots: int) -> dict[str, Any]:
    """The demonstration's own post-trigger commands through the contextual representation.

    Replays ``demo`` on the robot up to its trigger, then for each of ``t2..t5`` its own
    recorded controls sampled at ``n_knots`` knots over its own segment and linearly
    interpolated (:class:`ContextualPolicy` with a perfect regression): the best a contextual
    policy of ``n_knots`` knots can do, with the mentor's own timing.
    """
    env = NUNCHAKU.make_env()
    env.reset(seed=demo.seed)
    info: dict[str, Any] = {}
    done = False
    trig = int(demo.metadata["trigger_step"])
    plan = []
    for t in CHAIN:
        for seg in segments(demo.transition, [names.index(t)], 0):
            tt = demo.times[seg.start : seg.stop] - demo.times[seg.start]
            kt = np.linspace(0.0, max(tt[-1], 1e-3), n_knots)
            u = demo.controls[seg.start : seg.stop]
            knots = np.stack([np.interp(kt, tt, u[:, c]) for c in range(u.shape[1])], 1)
            pol = ContextualPolicy(lambda x, k=knots: k.ravel(), kt, u.shape[1])
            plan.append((pol, seg.stop - seg.start))
    steps = [demo.controls[k] for k in range(trig)]
    for pol, n in plan:
        pol.start(np.zeros(1), 0.0)
        steps += [pol(None, k * env.dt).copy() for k in range(n)]
    u = steps[-1]
    n_max = round(env.max_time / env.dt)
    for k in range(n_max):
        _, _, term, trunc, info = env.step(steps[k] if k < len(steps) else u)
        if term or trunc:
            done = True
            break
    env.close()
    return {
        "seed": demo.seed,
        "style": demo.style,
        "success": bool(done and info["success"]),
        "failure": info.get("failure"),
        "max_flip_deg": float(np.rad2deg(info.get("max_flip", 0.0))),
    }


def _knot_error(skill, demo, names: list[str]) -> dict[str, float]:
    """RMS error (rad/s, moving joints' commands) of each contextual policy's knots on ``demo``,
    and (key ``"<t>_mean"``) that of the training targets' mean as the prediction."""
    out = {}
    for t in ("t2", "t3", "t4"):
        j = names.index(t)
        pm = skill.policies.get(skill.net.transition_info(j).policy)
        if pm is None or pm.form != "contextual" or pm.primitive is not None:
            continue  # a primitive predicts a motion's parameters, not knots
        segs = segments(demo.transition, [j], 0)
        if not segs:
            continue
        s = segs[0]
        x = demo.states[s.start, [list(skill.net.state_names).index(v) for v in pm.inputs]]
        pred = np.asarray(pm.gp.predict(x[None, :])).reshape(len(pm.knot_times), -1)
        tt = demo.times[s.start : s.stop] - demo.times[s.start]
        u = demo.controls[s.start : s.stop]
        true = np.stack([np.interp(pm.knot_times, tt, u[:, c]) for c in range(u.shape[1])], 1)
        mean = np.asarray(pm.gp.y_mean_).reshape(pm.knot_times.shape[0], -1)
        cols = [1, 2, 3, 5]  # the joints that move
        out[t] = float(np.sqrt(np.mean((pred[:, cols] - true[:, cols]) ** 2)))
        out[f"{t}_mean"] = float(np.sqrt(np.mean((mean[:, cols] - true[:, cols]) ** 2)))
    return out


def _folds(demos: DemoSet, k: int) -> list[tuple[DemoSet, list[int]]]:
    ok = [i for i, d in enumerate(demos) if d.success]
    out = []
    for f in range(k):
        held = ok[f::k]
        train = [d for i, d in enumerate(demos) if i not in held]
        out.append(
            (
                DemoSet(
                    demos.task,
                    demos.state_names,
                    demos.control_names,
                    demos.transition_names,
                    train,
                ),
                held,
            )
        )
    return out


def _rate_record(case: str, rows: list[dict[str, Any]], seconds: float | None) -> dict[str, Any]:
    return {
        "case": case,
        "success": f"{sum(h['success'] for h in rows)}/{len(rows)}",
        "rate": float(np.mean([h["success"] for h in rows])) if rows else 0.0,
        "by_style": {
            st: f"{sum(h['success'] for h in rows if h['style'] == st)}/"
            f"{sum(h['style'] == st for h in rows)}"
            for st in sorted({h["style"] for h in rows})
        },
        "failures": dict(Counter(str(h["failure"]) for h in rows if not h["success"])),
        "seconds": seconds,
    }


def main(argv: list[str] | None = None) -> int:
    parser = demo_parser(__doc__.splitlines()[0], demos=12, seed=2026)
    parser.add_argument("--eval", type=int, default=10, help="evaluation trials per variant")
    parser.add_argument("--folds", type=int, default=3, help="folds of the handover diagnostic")
    parser.add_argument(
        "--swing-knots", type=int, default=300, help="knots of the contextual swing-up"
    )
    args = parser.parse_args(argv)
    if args.quick:
        # fewer demonstrations (load_or_record), with mistimed attempts: the critic needs a
        # failed one, and the mentor fails rarely
        args.eval, args.folds = min(args.eval, 4), 2
    raw, record_s = load_or_record(args, QUICK_MISTIMED if args.quick else ())
    if sum("attempt_of" not in d.metadata for d in raw) != args.demos:
        raise SystemExit(
            f"--demos-file {args.demos_file}: holds {len(raw)} demos, --demos {args.demos}"
        )
    if all(d.success for d in raw):
        raise SystemExit(
            f"all {len(raw)} demonstrations succeeded: the learner's critic needs at least one "
            "failed demonstration (Critic.fit); record more with --demos"
        )
    base = load_skill(NUNCHAKU.skill)
    names = list(base.net.transitions)
    demos = align_demos(raw, names)
    print(
        f"{len(demos)} demonstrations ({len(demos.successes)} successful) seed {args.seed}; "
        f"transitions relabelled from {raw.transition_names} to the skill's {names}"
    )
    eval_seeds = trial_seeds(np.random.SeedSequence([args.seed, 1]), args.eval)
    demo_seeds = {d.seed for d in demos}
    if demo_seeds & set(eval_seeds):
        raise SystemExit("evaluation seeds overlap the demonstrations' seeds")

    t0 = time.perf_counter()
    replay = _replay(demos)
    replay_s = time.perf_counter() - t0
    records: list[dict[str, Any]] = []
    for style in [*sorted({r["style"] for r in replay}), "all"]:
        rows = [r for r in replay if style in ("all", r["style"])]
        records.append(
            {
                "case": f"replay ({style})",
                "success": f"{sum(r['success'] for r in rows)}/{len(rows)}",
                "rate": float(np.mean([r["success"] for r in rows])),
                "failures": dict(Counter(str(r["failure"]) for r in rows if not r["success"])),
                "seconds": replay_s,
            }
        )

    details: dict[str, Any] = {"replay": replay}
    ok = [i for i, d in enumerate(demos) if d.success]
    for n_knots in sorted({10, 50, 1000}):
        t0 = time.perf_counter()
        rows = [_knot_replay(demos[i], names, n_knots) for i in ok]
        records.append(_rate_record(f"knot replay K={n_knots}", rows, time.perf_counter() - t0))
        details[f"knot_replay_{n_knots}"] = rows
    cfg = LearnerConfig.from_dict({"workers": args.workers, "seed": args.seed})
    for variant in VARIANTS:
        skill_def = _skill(variant)
        t0 = time.perf_counter()
        lfd = Learner(skill_def, demos, NUNCHAKU, cfg).learn_from_demonstrations()
        learn_s = time.perf_counter() - t0
        record, trials = _evaluate(f"lfd {variant}", lfd, eval_seeds, args.workers, learn_s)
        records.append(record)
        details[variant] = {
            "trials": trials,
            "conditions": {t: lfd.net.condition(t).describe() for t in lfd.net.transitions},
            "forms": {n: pm.form for n, pm in lfd.policies.items()},
        }
        # handover and knot errors, k-fold over the successful demonstrations
        t0 = time.perf_counter()
        hand, knots = [], []
        for train, held in _folds(demos, args.folds):
            fold_skill = Learner(skill_def, train, NUNCHAKU, cfg).learn_from_demonstrations()
            durations = _median_durations(train, names)
            for i in held:
                hand.append(_handover(fold_skill, demos[i], durations, names))
                knots.append(_knot_error(fold_skill, demos[i], names))
        hand_s = time.perf_counter() - t0
        durations = _median_durations(demos, names)
        inside = [_handover(lfd, demos[i], durations, names) for i in ok]
        records.append(_rate_record(f"handover {variant} (held out)", hand, hand_s))
        records.append(_rate_record(f"handover {variant} (in sample)", inside, None))
        rec = records[-2]
        for t in ("t2", "t3", "t4"):
            for suffix in ("", "_mean"):
                v = [k[t + suffix] for k in knots if t + suffix in k]
                if v:
                    rec[f"knot_rms_{t}{suffix}"] = float(np.median(v))
        details[variant]["handover"] = hand
        details[variant]["handover_in_sample"] = inside
        details[variant]["knot_error"] = knots

    # a trajectory-level swing-up from one swing mode (nunchaku_phases.py: the mean command
    # of one mode reaches the trigger from every start, the mean of all modes from none)
    subset, mode = _swing_mode_set(demos)
    if len(mode) < 2:
        print(f"swing_contextual: skipped, the largest swing mode has {len(mode)} demonstration")
    else:
        skill_def = _swing_contextual_skill(mode)
        # the Eq. (4) box from a handful of trigger states is narrow: also with a wider one
        for n_std in (2.0, 3.0):
            t0 = time.perf_counter()
            learner = Learner(skill_def, subset, NUNCHAKU, _swing_config(args, n_std))
            lfd = learner.learn_from_demonstrations()
            learn_s = time.perf_counter() - t0
            case = f"lfd swing_contextual ({len(mode)} demos of one mode, Eq. (4) at {n_std:g} std)"
            record, trials = _evaluate(case, lfd, eval_seeds, args.workers, learn_s)
            records.append(record)
            key = "swing_contextual" if n_std == 2.0 else f"swing_contextual_{n_std:g}std"
            details[key] = {
                "trials": trials,
                "mode_trigger_steps": [int(d.metadata["trigger_step"]) for d in mode],
                "t1_duration_s": skill_def.net.transition_info("t1").duration,
                "conditions": {t: lfd.net.condition(t).describe() for t in lfd.net.transitions},
            }

        plan_rows, plan_details = _plan_release_rows(subset, mode, eval_seeds, args)
        records += plan_rows
        details["planned_release"] = plan_details

    cols = [
        "case",
        "success",
        "rate",
        "by_style",
        "t2_fired",
        "released",
        "max_flip_median_deg",
        "failures",
        "critic_accuracy",
        "t2_start_median_s",
        "knot_rms_t2",
        "knot_rms_t2_mean",
        "knot_rms_t3",
        "knot_rms_t3_mean",
        "knot_rms_t4",
        "knot_rms_t4_mean",
        "learn_s",
        "seconds",
    ]
    print_table(records, cols, title="nunchaku LfD-only, replay and handover")
    for variant in [v for v in (*VARIANTS, "swing_contextual") if v in details]:
        print_table(
            details[variant]["trials"][:6],
            ["seed", "success", "failure", "outcome", "stop_reason", "t2_start_s", "fired"],
            title=f"\n{variant}: first evaluation trials",
        )
    if args.json:
        write_json(
            args.json,
            records,
            args=vars(args),
            n_demos=len(demos),
            n_successful_demos=len(demos.successes),
            demo_styles=dict(Counter(d.style for d in demos)),
            demo_seeds=sorted(demo_seeds),
            eval_seeds=eval_seeds,
            record_s=record_s,
            details=details,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
