"""When should the learned nunchaku skill release, and can it tell from what it senses?

A diagnostic of a learned skill (the main job's ``runs/demo/skill`` by default): on fresh
starts, t2 (the release plan) is started a fixed delay of 0..``--max-delay`` ms after the
swing-up's end (t2's condition replaced by :class:`~compskill.petri.conditions.SkillElapsed`,
lambda_2 set to 1; the swing goes on while the net waits, ``TaskSpec.continue_motion``), one
trial per (start, delay), graded on the ground truth. It reports

* the success rate of each fixed delay, and of the best one (chosen on the same starts, so an
  upper bound for one fixed delay);
* the *oracle*: the starts on which some delay catches (a release rule that knew the moment);
* release rules learned from the sensed state: a random forest (scikit-learn) classifies
  "this moment catches" from the sensed state at the moment (``instant``) or from the wrist
  load over the last 20 ms (``wrist 0/10/20 ms``), cross-validated with the starts held out
  (``GroupKFold``); the rule fires at the moment of the highest predicted probability
  (``argmax``) or at the first moment above 0.5 (``first > 0.5``; the latest if none is),
  and its success rate is read off the grid. The grouped ROC AUC says how well the sensed
  state separates the moments that catch from those that do not;
* the same rules learned from the nunchaku's *true* state at the moment (chain angles and
  rates, stick 2's angle; the robot does not sense them), alone and with the sensed state:
  if they do no better, what limits the rule is not the sensing but how irregular the map
  from the state at the release to the catch is for the data at hand.

* ``--start-noise``: the learned skill as it is (its own t2 condition and lambda_2) on
  ``--noise-trials`` evaluation seeds with the environment's start spread (``start_noise``,
  default 0.01: +-1 cm on the fist, +-0.1 rad on the chain) made smaller: how much of the
  failure the spread of the starts explains.

If the oracle is far above the best fixed delay and the learned rules are not, the release
moment is what limits the skill, and neither the sensed state nor (with this much data) the
true one tells it.

Usage::

    python experiments/nunchaku_release_moment.py --skill runs/demo/skill --starts 40 \\
        --max-delay 40 --json runs/release_moment.json      # about 7 min on 2 cores
    python experiments/nunchaku_release_moment.py --quick --skill DIR   # 4 starts x 4 delays
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from compskill.learning.evaluate import evaluate_skill
from compskill.learning.run import evaluation_seeds
from compskill.learning.skill import LearnedSkill
from compskill.learning.tasks import get_task
from compskill.learning.trials import run_trials
from compskill.petri.adapt import set_condition, set_fire_prob
from compskill.petri.conditions import Always, SkillElapsed
from compskill.runtime.primitives import get_primitive
from compskill.tasks.nunchaku.demo import DEFAULTS

#: The seed of the main job's evaluation trials (``compskill demo``: its seed + 1), never used
#: in its learning.
EVAL_SEED = DEFAULTS["seed"] + 1
WRIST = ("wrist_fx", "wrist_fy", "wrist_fz", "wrist_tx", "wrist_ty", "wrist_tz")


def _skill_released_at(folder: str, condition) -> LearnedSkill:
    """The saved skill with t2's condition replaced and lambda_2 set to 1."""
    skill = LearnedSkill.load(folder)
    if "t2" not in skill.net.transitions:
        raise ValueError(f"--skill: {folder} has no transition 't2' (not a nunchaku skill?)")
    set_fire_prob(skill.net, "t2", 1.0, reason="study: release moment")
    set_condition(skill.net, "t2", condition, reason="study: release moment")
    return skill


def _t2_start(result) -> float:
    for e in result.trace.events:
        if e.transition == "t2" and e.event == "start":
            return float(e.time)
    raise RuntimeError(f"seed {result.seed}: t2 never started")


def _run(skill: LearnedSkill, seeds: list[int], workers: int):
    return run_trials(skill.payload(), skill.task, seeds, workers=workers, decision_period=0.001)


def grid(folder: str, seeds: list[int], delays: np.ndarray, workers: int) -> dict:
    """Success and failure per (delay, start); the sensed history of every start."""
    first = _run(_skill_released_at(folder, Always()), seeds, workers)
    t_end = next(
        e.time for e in first[0].trace.events if e.transition == "t1" and e.event == "complete"
    )
    success, failure = [], []
    for d in delays:
        res = _run(_skill_released_at(folder, SkillElapsed(t_end + d / 1000)), seeds, workers)
        for r in res:
            t = _t2_start(r)
            if abs(t - (t_end + d / 1000)) > 1.5e-3:
                raise RuntimeError(f"seed {r.seed}: t2 started at {t:.4f} s, not {d} ms late")
        success.append([bool(r.success) for r in res])
        failure.append([str(r.truth.get("failure")) for r in res])
        print(f"  delay {d:3d} ms: {sum(success[-1])}/{len(seeds)}", flush=True)
    # the last (longest) delay's trials hold every shorter delay's history: the runs are the
    # same up to t2's start
    history = [(r.times, r.states) for r in res]
    return {
        "t_end": t_end,
        "success": np.array(success),
        "failure": np.array(failure),
        "history": history,
    }


class _RecordTruth(gym.Wrapper):
    """Keeps the nunchaku's true state (chain angles and rates, stick 2's angle) at each step:
    what the robot does *not* sense, to tell a sensing limit from a learning one."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.physics = env.unwrapped.physics
        self.dt = env.unwrapped.dt
        self.log: list[np.ndarray] = []

    def reset(self, **kwargs):
        self.log = []
        return super().reset(**kwargs)

    def step(self, action):
        out = super().step(action)
        info = out[-1]
        self.log.append(
            np.r_[info["time"], info["chain_angles"], info["chain_rates"], info["stick2_angle"]]
        )
        return out


def true_states(folder: str, seeds: list[int], g: dict, delays: np.ndarray) -> np.ndarray:
    """The true nunchaku state at each (start, delay)'s release, shape (starts * delays, f):
    the longest delay's trials rerun in this process with :class:`_RecordTruth`."""
    from compskill.learning.skill import build_executor

    skill = _skill_released_at(folder, SkillElapsed(g["t_end"] + delays[-1] / 1000))
    env = _RecordTruth(get_task(skill.task).make_env(info_detail="full"))
    ex = build_executor(skill.task, skill.net, skill.policies, env, decision_period=0.001)
    rows = []
    for seed in seeds:
        ex.run(seed)
        log = np.array(env.log)
        for d in delays:
            # the state after the step that ends at t2's start, which the robot senses then
            k = int(np.searchsorted(log[:, 0], g["t_end"] + d / 1000 - 1e-7))
            rows.append(log[k, 1:])
    return np.array(rows)


def _features(g: dict, delays: np.ndarray, cols: list[int], lags: list[int]) -> np.ndarray:
    """Per (start, delay), the sensed columns ``cols`` at the release and ``lags`` ms before."""
    rows = []
    for times, states in g["history"]:
        for d in delays:
            k = int(np.searchsorted(times, g["t_end"] + d / 1000 - 1e-7))
            rows.append(np.concatenate([states[k - lag, cols] for lag in lags]))
    return np.array(rows)


def learned_rules(
    g: dict, names: list[str], delays: np.ndarray, seed: int, truth: np.ndarray
) -> list[dict]:
    """Grouped-CV release rules from the sensed state (module docstring)."""
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import GroupKFold, cross_val_predict

    S = g["success"]
    n_delays, n_starts = S.shape
    y = S.T.reshape(-1)
    groups = np.repeat(np.arange(n_starts), n_delays)
    wrist = [names.index(n) for n in WRIST]
    instant = _features(g, delays, list(range(len(names))), [0])
    cases = {
        "instant (every sensed variable)": instant,
        "wrist 0/10/20 ms": _features(g, delays, wrist, [0, 10, 20]),
        "true nunchaku state (not sensed)": truth,
        "true nunchaku state + every sensed variable": np.c_[truth, instant],
    }
    out = []
    for label, X in cases.items():
        if y.all() or not y.any():
            out.append({"rule": label, "auc": None, "argmax": None, "first > 0.5": None})
            continue
        clf = RandomForestClassifier(300, min_samples_leaf=3, random_state=seed, n_jobs=2)
        cv = GroupKFold(min(8, n_starts))
        p = cross_val_predict(clf, X, y, groups=groups, cv=cv, method="predict_proba")[:, 1]
        P = p.reshape(n_starts, n_delays)
        best = np.argmax(P, axis=1)
        above = [np.flatnonzero(row > 0.5) for row in P]
        first = [a[0] if len(a) else n_delays - 1 for a in above]
        out.append(
            {
                "rule": label,
                "auc": float(roc_auc_score(y, p)),
                "argmax": float(np.mean([S[k, i] for i, k in enumerate(best)])),
                "first > 0.5": float(np.mean([S[k, i] for i, k in enumerate(first)])),
            }
        )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = make_parser(__doc__.split("\n")[0])
    parser.add_argument("--skill", default="runs/demo/skill", help="a saved nunchaku skill")
    parser.add_argument("--starts", type=int, default=40, help="fresh starts (evaluation seeds)")
    parser.add_argument("--max-delay", type=int, default=40, help="latest release delay (ms)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--start-noise",
        default="0.01,0.005,0.0025,0.001",
        help="comma-separated start spreads for the learned skill as it is ('' to skip)",
    )
    parser.add_argument("--noise-trials", type=int, default=100, help="trials per start spread")
    args = parser.parse_args(argv)
    if args.quick:
        args.starts, args.max_delay, args.noise_trials = 4, 3, 2
        args.start_noise = args.start_noise.split(",")[0]
    try:
        spreads = [float(v) for v in args.start_noise.split(",") if v.strip()]
    except ValueError:
        parser.error(f"--start-noise: expected comma-separated numbers, got {args.start_noise!r}")
    if any(not 0 <= v <= 0.05 for v in spreads):
        parser.error(f"--start-noise: expected spreads in 0..0.05, got {spreads}")
    if args.noise_trials < 1:
        parser.error("--noise-trials: expected at least 1")
    if args.starts < 2:
        parser.error("--starts: expected at least 2")
    if not 0 <= args.max_delay <= 500:
        parser.error("--max-delay: expected 0..500 ms")
    if not Path(args.skill).is_dir():
        parser.error(f"--skill: {args.skill} is not a saved skill (run `make demo` first)")
    t0 = time.perf_counter()
    seeds = evaluation_seeds(EVAL_SEED, args.starts)
    delays = np.arange(args.max_delay + 1)
    skill = LearnedSkill.load(args.skill)
    names = list(skill.net.state_names)
    # the saved skill names its motion primitives by the name they register under: register
    # the task's (the trials' forked workers inherit them)
    for ref in get_task(skill.task).primitives.values():
        get_primitive(ref)
    g = grid(args.skill, seeds, delays, args.workers)
    S = g["success"]
    per_delay = S.mean(axis=1)
    best = int(np.argmax(per_delay))
    records = [
        {"rule": "release as the swing-up ends (0 ms)", "success": float(per_delay[0])},
        {
            "rule": f"best fixed delay ({delays[best]} ms, chosen on these starts)",
            "success": float(per_delay[best]),
        },
        {"rule": "oracle: some delay catches", "success": float(S.any(axis=0).mean())},
    ]
    truth = true_states(args.skill, seeds, g, delays)
    for r in learned_rules(g, names, delays, seed=0, truth=truth):
        records.append(
            {"rule": f"learned, {r['rule']}, argmax", "success": r["argmax"], "auc": r["auc"]}
        )
        records.append(
            {
                "rule": f"learned, {r['rule']}, first > 0.5",
                "success": r["first > 0.5"],
                "auc": r["auc"],
            }
        )
    if spreads:
        skill = LearnedSkill.load(args.skill)
        noise_seeds = evaluation_seeds(EVAL_SEED, args.noise_trials)
        for spread in spreads:
            ev = evaluate_skill(
                skill,
                noise_seeds,
                workers=args.workers,
                env_overrides={"start_noise": spread},
                decision_period=0.001,
            )
            records.append(
                {
                    "rule": f"the learned skill as it is, start spread {spread:g} "
                    f"({args.noise_trials} trials)",
                    "success": ev["success_rate"],
                }
            )
    elapsed = time.perf_counter() - t0
    print_table(
        records,
        ["rule", "success", "auc"],
        title=f"release moment, {args.starts} starts x {len(delays)} delays ({elapsed:.0f} s)",
    )
    rows = [
        "".join(
            "#" if s else ("m" if f == "missed_catch" else ".")
            for s, f in zip(S[:, i], g["failure"][:, i], strict=True)
        )
        for i in range(S.shape[1])
    ]
    print("per start, delay 0 -> max ('#' catch, 'm' missed_catch, '.' other failure):")
    print("\n".join(rows))
    if args.json:
        write_json(
            args.json,
            records,
            skill=args.skill,
            starts=args.starts,
            delays_ms=delays.tolist(),
            success_per_delay=per_delay.tolist(),
            grid=rows,
            seconds=elapsed,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
