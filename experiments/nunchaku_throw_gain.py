"""Is the learned nunchaku throw too weak? The robot's own loop with its release policy's joint
commands scaled.

The learned camera skill (``compskill demo --vision``) throws by playing one release plan from
its state at t2's start (the plan practice kept). Its misses are under-rotated flips
(``docs/nunchaku_feedback.md``). This study runs the learned skill as it is (net, camera and
filter, every policy, the safety layer) of each ``--run`` folder on ``--starts`` fresh starts
once per ``--gains`` value, with the release policy's joint velocity commands (the controls
named ``dq*``; the hand command is left alone) multiplied by the gain for the whole of t2: gain
1 is the skill itself. A gain above 1 drives the arm faster than the plan's reference (the
plan's tracking loop pulls it back, the safety layer clips at the robot's joint speed limits),
so the throw gives the stick more energy. It prints the catches, the failures and the median
largest flip of each gain. Beside it, why: the state at t2's first tick in the skill's own
trials (gain 1) against the mentor's successful demonstrations of the run's recording
(``recorded_demos.h5``), by style: the camera's estimate of stick 2's rate and angle, the
wrist load and the moving joints' speeds (medians and quartiles).

    python experiments/nunchaku_throw_gain.py --run runs/demo-vision [RUN ...] [--starts 40] \
        [--gains 1.0 1.1 1.2 1.3] [--json OUT] [--quick]

``--quick``: 4 starts, gains 1.0 and 1.2; its figures mean nothing.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from pathlib import Path

import numpy as np

from _common import FRESH_STARTS_STREAM, make_parser, print_table, write_json
from compskill.learning.run import evaluation_seeds
from compskill.learning.skill import LearnedSkill


class ScaledRelease:
    """A release policy whose controls at ``joints`` are multiplied by ``gain``."""

    def __init__(self, inner, joints: np.ndarray, gain: float) -> None:
        self.inner, self.joints, self.gain = inner, joints, float(gain)

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def start(self, x: np.ndarray, t: float):
        return self.inner.start(x, t)

    def __call__(self, x: np.ndarray, tau: float) -> np.ndarray:
        u = np.array(self.inner(x, tau), dtype=float)
        u[self.joints] *= self.gain
        return u


def _gains_of(run: str, starts: int, gains: list[float], trigger: list[dict]) -> list[dict]:
    """The rows of one run folder's skill, one per gain; the trigger table's rows of its
    gain-1 trials join ``trigger``."""
    skill = LearnedSkill.load(Path(run) / "skill")
    if "release" not in skill.policies:
        raise SystemExit(f"--run {run}: the skill has no release policy ({sorted(skill.policies)})")
    executor = skill.executor()
    controls = list(skill.definition.control_names)
    joints = np.array([i for i, c in enumerate(controls) if c.startswith("dq")])
    inner = executor.policies["release"]
    seeds = evaluation_seeds(FRESH_STARTS_STREAM, starts)
    rows = []
    for gain in gains:
        executor.policies["release"] = ScaledRelease(inner, joints, gain)
        trials = [executor.run(s) for s in seeds]
        if gain == 1.0:
            trigger.extend(_trigger_rows(run, trials, skill))
        fails = Counter(t.truth.get("failure") for t in trials if not t.success)
        flips = [t.truth.get("max_flip_deg", float("nan")) for t in trials]
        rows.append(
            {
                "run": run,
                "gain": gain,
                "caught": f"{sum(t.success for t in trials)}/{len(trials)}",
                "success_rate": float(np.mean([t.success for t in trials])),
                "failures": ", ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "-",
                "median_max_flip_deg": round(float(np.nanmedian(flips)), 1),
            }
        )
        print(f"{run}, gain {gain:g}: {rows[-1]['caught']} caught", flush=True)
    return rows


#: What the trigger table compares (state names of the camera's net).
TRIGGER_VARS = ("stick2_rate", "stick2_angle", "wrist_force", "dq2", "dq3", "dq4")


def _trigger_rows(run: str, trials: list, skill: LearnedSkill) -> list[dict]:
    """The state at t2's first tick: the skill's ``trials`` against the mentor's successful
    demonstrations of the run's recording, by style (median and quartiles of each variable)."""
    from compskill.data import load_demos

    names = list(skill.net.state_names)
    idx = [names.index(v) for v in TRIGGER_VARS]
    j2 = skill.net.transitions.index("t2")
    groups: dict[str, list[np.ndarray]] = {"robot": []}
    for t in trials:
        ticks = np.flatnonzero(t.transition == j2)
        if len(ticks):
            groups["robot"].append(t.states[ticks[0], idx])
    demos = load_demos(Path(run) / "recorded_demos.h5")
    di = [list(demos.state_names).index(v) for v in TRIGGER_VARS]
    k2 = list(demos.transition_names).index("t2")
    for d in demos.successes:
        ticks = np.flatnonzero(d.transition == k2)
        if len(ticks):
            groups.setdefault(f"mentor, {d.style}", []).append(d.states[ticks[0], di])
    rows = []
    for who, states in groups.items():
        if not states:
            continue
        x = np.array(states)
        row = {"run": run, "who": who, "n": len(x)}
        for k, v in enumerate(TRIGGER_VARS):
            q1, med, q3 = np.percentile(x[:, k], [25, 50, 75])
            row[v] = f"{med:.2f} ({q1:.2f}..{q3:.2f})"
        rows.append(row)
    return rows


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument(
        "--run", required=True, nargs="+", help="finished nunchaku_vision run folders"
    )
    parser.add_argument("--starts", type=int, default=40)
    parser.add_argument("--gains", type=float, nargs="+", default=[1.0, 1.1, 1.2, 1.3])
    args = parser.parse_args()
    if args.quick:
        args.starts, args.gains = 4, [1.0, 1.2]
    if args.starts < 1 or any(not math.isfinite(g) or g <= 0 for g in args.gains):
        parser.error("--starts: expected >= 1; --gains: expected positive numbers")
    t0 = time.perf_counter()
    trigger: list[dict] = []
    rows = [row for run in args.run for row in _gains_of(run, args.starts, args.gains, trigger)]
    columns = ["run", "gain", "caught", "failures", "median_max_flip_deg"]
    print_table(rows, columns, f"the release's joint commands scaled, {args.starts} starts")
    title = "the state at t2's first tick, median (quartiles): the skill (gain 1) and the mentor"
    print_table(trigger, ["run", "who", "n", *TRIGGER_VARS], title)
    print(f"({time.perf_counter() - t0:.0f} s)")
    if args.json:
        write_json(
            args.json,
            rows,
            runs=args.run,
            starts=args.starts,
            stream=FRESH_STARTS_STREAM,
            trigger=trigger,
        )


if __name__ == "__main__":
    main()
