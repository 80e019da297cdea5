"""The nunchaku main job over several demonstration seeds: one run's figure is one draw.

Runs ``compskill demo`` (the nunchaku job; ``--vision``: the robot's camera, else the paper's
senses) once per ``--seeds`` value, each recording its own demonstrations with the simulated
mentor, learning (150 practice trials) and evaluating on 100 seeds that learning never used
(``evaluation_seeds(seed + 1, 100)``), and prints each run's success rates beside the mean, the
smallest and the spread. Issue 16's target: every seed >= 0.85, mean >= 0.90.

    python benchmarks/bench_demo_seeds.py [--seeds 2027 2028 2029] [--vision] \\
        [--out runs/bench_demo_seeds] [--json OUT] [--quick]

Each run writes its whole folder under ``--out`` (``seed<N>/``: report, plots, the skill); the
changed nunchakus, the skill file's forms and the videos are left out (``--robust 0
--forms-trials 0 --no-video``): the main job itself measures those. ``--quick``: 6
demonstrations, 8 practice trials, 4 evaluation seeds; its figures mean nothing.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from _common import make_parser, print_table, write_json


def run_seed(seed: int, out: Path, *, vision: bool, quick: bool, workers: int | None) -> dict:
    """One main job; its summary's figures."""
    from compskill.cli import main as cli

    argv = ["demo", "--seed", str(seed), "--out", str(out), "--force"]
    argv += ["--robust", "0", "--forms-trials", "0", "--no-video"]
    argv += ["--vision"] if vision else ["--no-vision"]
    if quick:
        argv += ["--demos", "6", "--max-trials", "8", "--trials", "4", "--mentor-trials", "4"]
    if workers is not None:
        argv += ["--workers", str(workers)]
    t0 = time.perf_counter()
    code = cli(argv)
    if code != 0:
        raise SystemExit(f"compskill demo --seed {seed}: exit {code}")
    summary = json.loads((out / "summary.json").read_text())
    return {
        "seed": seed,
        "eval_success_rate": summary["eval_success_rate"],
        "lfd_only_success_rate": summary["lfd_only_success_rate"],
        "replay_success_rate": summary["replay_success_rate"],
        "practice_caught": summary.get("success_rate_final"),
        "demo_weight_by_style": summary.get("demo_weight_by_style"),
        "wall_s": time.perf_counter() - t0,
    }


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[2027, 2028, 2029])
    parser.add_argument(
        "--vision", action="store_true", help="the job on the robot's camera (demo --vision)"
    )
    parser.add_argument("--out", type=Path, default=Path("runs/bench_demo_seeds"))
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    if len(set(args.seeds)) != len(args.seeds) or any(s < 0 for s in args.seeds):
        parser.error(f"--seeds: expected distinct seeds >= 0, got {args.seeds}")
    records = [
        run_seed(
            s, args.out / f"seed{s}", vision=args.vision, quick=args.quick, workers=args.workers
        )
        for s in args.seeds
    ]
    rates = np.array([r["eval_success_rate"] for r in records])
    stats = {
        "mean": float(rates.mean()),
        "min": float(rates.min()),
        "max": float(rates.max()),
        "std": float(rates.std(ddof=1)) if len(rates) > 1 else 0.0,
    }
    print_table(
        records,
        ["seed", "eval_success_rate", "lfd_only_success_rate", "replay_success_rate", "wall_s"],
        title=f"nunchaku main job ({'camera' if args.vision else 'touch and wrist load'}) "
        "by demonstration seed, 100 unseen evaluation seeds each",
    )
    print(
        f"mean {stats['mean']:.2f}, min {stats['min']:.2f}, max {stats['max']:.2f}, "
        f"std {stats['std']:.2f} over {len(rates)} seeds; target: each >= 0.85, mean >= 0.90"
    )
    if args.json:
        write_json(
            args.json,
            records,
            seeds=args.seeds,
            eval_success_rate=rates.tolist(),
            vision=args.vision,
            quick=args.quick,
            **stats,
        )


if __name__ == "__main__":
    main()
