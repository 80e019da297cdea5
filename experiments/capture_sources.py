"""What does learning from a camera's capture of the pendulum mentor cost, and which part of the
capture costs it?

Records the pendulum mentor's demonstrations, has examples/capture's camera watch them (60 Hz,
one frame late, 1.5 px noise; the force logged with each frame), builds the demonstration set
back with ``compskill data from-capture`` (RTS-smoothed, or causal) and learns the skill from
each set alone (step 3, no practice), run on ``--starts`` fresh seeds. Hybrids on the first
rate's capture say which part matters: on its time grid and with its labels, the mentor's own
states and controls, its states with the mentor's controls, and the mentor's states with its
controls; ``--rates`` tries faster cameras (delay one frame each), and ``--cuts-ms`` the
mentor's own set without its first moments (which a capture starting with the motion misses),
and ``--lead-in`` a camera that watches the mentor at rest before each motion.

    python experiments/capture_sources.py [--demos 20] [--seed 0] [--starts 100] \\
        [--rates 60 240] [--cuts-ms 17] [--lead-in 0.25] [--json OUT]

Answer: docs/data_formats.md ("From a motion capture"). ``--quick``: 11 demonstrations, 4
starts, the mentor's set and the first rate's smoothed capture only.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import make_parser, print_table, write_json

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples" / "capture"))


def _aligned(captured, mentor):
    """Each captured demonstration's rows and the mentor's steps at the same times."""
    for got, ref in zip(captured, mentor, strict=True):
        start = got.metadata.get("start") or 0.0  # the motion's start on the capture's clock
        k = np.round((got.times + got.metadata["t0"] - start) / 1e-3).astype(int)
        keep = k < ref.n_steps
        yield got, ref, np.flatnonzero(keep), k[keep]


def _hybrid(captured, mentor, *, states_from: str, controls_from: str):
    """The capture's time grid, transitions and labels with the states and the controls each
    taken from ``"capture"`` or ``"mentor"``."""
    from compskill.data import Demonstration, DemoSet

    demos = []
    for got, ref, rows, k in _aligned(captured, mentor):
        states = got.states[rows] if states_from == "capture" else ref.states[k]
        controls = got.controls[rows] if controls_from == "capture" else ref.controls[k]
        demos.append(
            Demonstration(
                times=got.times[rows],
                states=states,
                controls=controls,
                transition=got.transition[rows],
                success=got.success,
                score=got.score,
                style=got.style,
                seed=got.seed,
                transition_scores=got.transition_scores,
                metadata={"t0": got.metadata["t0"], "start": got.metadata["start"]},
            )
        )
    return DemoSet(
        captured.task,
        captured.state_names,
        captured.control_names,
        captured.transition_names,
        demos,
    )


def _cut(demos, ms: int):
    """The set with each demonstration's first ``ms`` steps (of 1 ms) left out."""
    from compskill.data import Demonstration, DemoSet

    out = [
        Demonstration(
            times=d.times[ms:] - d.times[ms],
            states=d.states[ms:],
            controls=d.controls[ms:],
            transition=d.transition[ms:],
            success=d.success,
            score=d.score,
            style=d.style,
            seed=d.seed,
            transition_scores=d.transition_scores,
        )
        for d in demos
    ]
    return DemoSet(demos.task, demos.state_names, demos.control_names, demos.transition_names, out)


def _errors(captured, mentor) -> str:
    err = [
        np.abs(
            np.c_[got.states[rows], got.controls[rows]] - np.c_[ref.states[k], ref.controls[k]]
        ).mean(axis=0)
        for got, ref, rows, k in _aligned(captured, mentor)
    ]
    names = [*captured.state_names, *captured.control_names]
    return ", ".join(f"{n} {e:.3g}" for n, e in zip(names, np.mean(err, axis=0), strict=True))


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--demos", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--starts", type=int, default=100)
    parser.add_argument("--fit-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--rates", type=float, nargs="+", default=[60.0], help="the camera's frame rates (Hz)"
    )
    parser.add_argument(
        "--lead-in",
        type=float,
        default=0.0,
        help="seconds the camera watches the mentor at rest before each motion (default 0)",
    )
    parser.add_argument(
        "--cuts-ms",
        type=int,
        nargs="*",
        default=[17],
        help="also learn from the mentor's own set with its first N ms left out",
    )
    args = parser.parse_args()
    if args.quick:
        args.demos, args.starts, args.cuts_ms = 11, 4, []  # seed 0: the 11th fails
    if args.demos < 2 or args.starts < 1:
        parser.error("--demos >= 2 and --starts >= 1 expected")

    from make_capture import write_capture

    from compskill.data.capture import demos_from_capture
    from compskill.learning import Learner, LearnerConfig
    from compskill.learning.evaluate import evaluate_skill
    from compskill.learning.run import evaluation_seeds
    from compskill.petri import load_skill
    from compskill.tasks.pendulum.mentor import record_demos
    from compskill.tasks.pendulum.spec import PENDULUM

    definition = load_skill(PENDULUM.skill)
    seeds = evaluation_seeds(987, args.starts)
    mentor = record_demos(args.demos, args.seed, workers=args.workers, progress=False)
    sets = {"mentor's own": mentor}
    for cut in args.cuts_ms:
        sets[f"mentor's own, first {cut} ms cut"] = _cut(mentor, cut)
    for r, rate in enumerate(args.rates):
        with tempfile.TemporaryDirectory() as tmp:
            csvs = write_capture(mentor, Path(tmp), args.seed, rate, args.lead_in)
            labels = Path(tmp) / "labels.yaml"
            for smooth in (True, False) if r == 0 and not args.quick else (True,):
                kind = "smoothed" if smooth else "causal"
                sets[f"capture {rate:g} Hz, {kind}"] = demos_from_capture(
                    csvs, labels, PENDULUM, rate_in=rate, delay=1 / rate, smooth=smooth, order=2
                )
        if r == 0 and not args.quick:
            smoothed = sets[f"capture {rate:g} Hz, smoothed"]
            for states, controls, label in (
                ("mentor", "mentor", "mentor's states and controls on its grid"),
                ("capture", "mentor", "its states, mentor's controls"),
                ("mentor", "capture", "mentor's states, its controls"),
            ):
                sets[f"capture {rate:g} Hz: {label}"] = _hybrid(
                    smoothed, mentor, states_from=states, controls_from=controls
                )

    records = []
    for name, demos in sets.items():
        t0 = time.perf_counter()
        learner = Learner(
            definition, demos, "pendulum", LearnerConfig.from_dict({"seed": args.fit_seed})
        )
        learner.learn_from_demonstrations()
        out = evaluate_skill(learner.lfd_skill, seeds, workers=args.workers)
        records.append(
            {
                "demonstrations": name,
                "mean_abs_error": _errors(demos, mentor) if "t0" in demos[0].metadata else "-",
                "lfd_only": f"{round(out['success_rate'] * len(seeds))}/{len(seeds)}",
                "lfd_only_success_rate": out["success_rate"],
                "wall_s": round(time.perf_counter() - t0, 1),
            }
        )
        print(records[-1], flush=True)
    print_table(
        records,
        ["demonstrations", "lfd_only", "mean_abs_error"],
        title=f"pendulum LfD-only skill from {args.demos} demonstrations (seed {args.seed}) and "
        f"their camera captures, {args.starts} fresh starts",
    )
    if args.json:
        write_json(
            args.json,
            records,
            demos=args.demos,
            seed=args.seed,
            starts=args.starts,
            fit_seed=args.fit_seed,
            rates=args.rates,
            lead_in=args.lead_in,
        )


if __name__ == "__main__":
    main()
