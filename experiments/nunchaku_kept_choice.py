"""What practice keeps, against what it could have kept: each tried swing-up rhythm and release
plan of a finished nunchaku run, evaluated alone on fresh starts.

Practice explores t1's swing-up rhythms (one per batch) and t2's release plans (one per
trial) by Thompson sampling on graded successes, and when it ends keeps the rhythm, then the
plan under it, of the highest Beta(1 + s, 1 + f) posterior mean. With 6-20 catches in 150
trials over 6-8 rhythms and 32-57 plans, most kept plans rest on one or two tries. This study
reloads a run's last checkpoint (practice over, before it settles), and for every (rhythm,
plan) pair that caught at least ``--min-successes`` graded trials, settles practice on that
pair as the learner would on its best and evaluates the skill on ``--eval`` starts of a
stream that neither practice nor the main job's evaluation uses; the pair the learner kept is
marked.

    python experiments/nunchaku_kept_choice.py --run runs/demo-vision [--eval 40] \
        [--min-successes 1] [--json OUT] [--quick]

``--quick``: 4 starts, the first 3 pairs; its figures mean nothing.
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from pathlib import Path

import numpy as np

from compskill.learning.bandit import best_arm
from compskill.learning.evaluate import evaluate_skill
from compskill.learning.learner import Learner
from compskill.learning.run import evaluation_seeds, load_learner

_STREAM = 6151  # evaluation_seeds(_STREAM + run seed): not the main job's (seed + 1) stream


def _candidates(learner: Learner, min_successes: int) -> list[tuple[str, int, int, int, int]]:
    """``(rhythm policy, rhythm, plan, successes, tries)`` of each pair tried under a rhythm."""
    ex = learner.state.exploration
    (policy,) = ex.rhythms  # the nunchaku recipe explores one rhythm policy, the swing
    (plans,) = ex.plans.values()
    out = []
    for key, bandit in plans.by_rhythm.items():
        g = int(key.split("=")[1])
        for e, (s, f) in enumerate(bandit.tries):
            if s >= min_successes:
                out.append((policy, g, e, int(s), int(s + f)))
    return out


def _settled_on(learner: Learner, policy: str, g: int, e: int):
    """A copy of the learner's state settled on rhythm ``g`` and plan ``e``."""
    state = copy.deepcopy(learner.state)
    practice = learner.practice
    practice.use_rhythm(state, policy, g, f"study: rhythm {g}")
    (name,) = state.exploration.plans
    bandit = state.exploration.plan_tries(name)
    bandit.tries[:] = 0.0
    bandit.tries[e] = (1.0, 0.0)  # the one tried arm: best_plan picks it
    state.exploration.settled = True
    state.skill.policies = practice.fitter.fit_policies(state, state.skill.net)
    return state.skill


def best_under(learner: Learner, key: str) -> int | None:
    """The plan practice keeps under the rhythms ``key``."""
    (plans,) = learner.state.exploration.plans.values()
    return best_arm(plans.under(key).tries)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", required=True, help="a finished nunchaku run folder")
    parser.add_argument("--eval", type=int, default=40, help="fresh starts per pair")
    parser.add_argument("--min-successes", type=int, default=1)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--json", help="write the rows here")
    parser.add_argument("--quick", action="store_true", help="a smoke run (module docstring)")
    args = parser.parse_args()
    if args.eval < 1 or args.min_successes < 1:
        parser.error("--eval and --min-successes: expected >= 1")
    if args.quick:
        args.eval = 4
    run = Path(args.run)
    t0 = time.perf_counter()
    learner = load_learner(run)
    kept = json.loads((run / "summary.json").read_text())
    seeds = evaluation_seeds(_STREAM + learner.config.seed, args.eval)
    final = learner.state.exploration
    policy = next(iter(final.rhythms))
    kept_g = final.best_rhythm(policy)
    rows = []
    candidates = _candidates(learner, args.min_successes)
    if not candidates:
        raise SystemExit(f"{run}: no rhythm and plan caught {args.min_successes} graded trials")
    for policy, g, e, s, n in candidates[:3] if args.quick else candidates:
        skill = _settled_on(learner, policy, g, e)
        res = evaluate_skill(skill, seeds, workers=args.workers)
        key = f"{policy}={g}"
        is_kept = g == kept_g and e == best_under(learner, key)
        rows.append(
            {
                "rhythm": g,
                "plan": e,
                "graded_successes": s,
                "tries": n,
                "rhythm_tries": final.rhythms[policy].bandit.tries[g].tolist(),
                "success_rate": res["success_rate"],
                "kept": bool(is_kept),
            }
        )
        print(
            f"rhythm {g} plan {e:2d}: graded {s}/{n} in practice, rhythm "
            f"{rows[-1]['rhythm_tries']}, fresh starts {res['success_rate']:.2f}"
            + ("  <- kept" if is_kept else "")
        )
    rates = [r["success_rate"] for r in rows]
    print(
        f"{len(rows)} pairs: best {max(rates):.2f}, median {np.median(rates):.2f}; the main "
        f"job's evaluation of the kept skill {kept['eval_success_rate']:.2f} "
        f"({time.perf_counter() - t0:.0f} s)"
    )
    if args.json:
        Path(args.json).write_text(json.dumps({"run": str(run), "eval": args.eval, "rows": rows}))


if __name__ == "__main__":
    main()
