"""Does the robot's camera limit the ball-in-a-cup catch? The mentor's own law on the estimate.

The ball-in-a-cup mentor (``examples/ball_in_cup``) swings and catches on the true state. Here
it sees what the robot sees instead: the cup's encoders and the camera's estimate of the ball
(the observation of ``compskill/BallInCup-v0``), through the dual-rate filter or
the raw frames held, for each camera rate and delay. The law is the mentor's ``pump`` style
with the parameters of each start's seed; a start is a success when the demonstration is
labelled one (the ball held in the cup). The table counts the starts where the mentor's draw
was no blunder (a catch aimed wide on purpose, about one in seven) and, beside, all of them. The
question is whether what the robot senses is good enough for the catch, before any learning.

    python experiments/ball_in_cup_camera.py [--starts 30] [--rates 30 60 100] \\
        [--delays 0 1 2] [--json OUT]

Answer: docs/adding_a_skill.md ("What the camera must see"). ``--quick``: 2 starts, 100 Hz
one frame late.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from _common import make_parser, print_table, write_json


def _sensed(obs: np.ndarray, info: dict[str, Any]) -> dict[str, Any]:
    """What the robot senses, in the mentor's own terms."""
    from compskill_ball_in_cup.env import OBSERVATION_NAMES

    o = dict(zip(OBSERVATION_NAMES, obs, strict=True))
    return {
        **info,
        "cup_true": (o["cup_x"], o["cup_z"], o["cup_vx"], o["cup_vz"]),
        "ball_true": (o["ball_x"], o["ball_z"]),
        "ball_vel_true": (o["ball_vx"], o["ball_vz"]),
        "string_slack": math.hypot(o["ball_x"], o["ball_z"]) < 0.29,
    }


def _trial(seed: int, env_kwargs: dict[str, Any], sensed: bool) -> tuple[bool, bool]:
    """Whether the start caught, and whether the mentor's draw for it was a blunder."""
    from compskill_ball_in_cup import mentor

    demo = mentor.demonstrate(
        seed, style="pump", env_kwargs=env_kwargs, perceive=_sensed if sensed else None
    )
    return bool(demo.success), demo.metadata["params"]["aim"] != 0.0


def _job(job: tuple[int, dict[str, Any], bool]) -> tuple[bool, bool]:
    return _trial(*job)


def main() -> None:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--starts", type=int, default=30)
    parser.add_argument("--rates", type=float, nargs="+", default=[30.0, 60.0, 100.0])
    parser.add_argument("--delays", type=float, nargs="+", default=[0.0, 1.0, 2.0])
    parser.add_argument("--seed", type=int, default=0, help="first start's seed")
    args = parser.parse_args()
    if args.quick:
        args.starts, args.rates, args.delays = 2, [100.0], [1.0]
    if args.starts < 1 or any(r <= 0 or r > 100 for r in args.rates) or min(args.delays) < 0:
        parser.error("--starts >= 1, --rates in (0, 100] Hz (the control rate) and --delays >= 0")

    from compskill.parallel import map_jobs

    seeds = list(range(args.seed, args.seed + args.starts))
    rows = []
    t0 = time.perf_counter()
    setups = [("truth", "-", "-", {}, False)]
    for rate in args.rates:
        for delay in args.delays:
            for est in ("filter", "hold"):
                kw = {"camera_rate": rate, "camera_delay_frames": delay, "estimator": est}
                setups.append((est, rate, delay, kw, True))
    for sensed_by, rate, delay, kw, sensed in setups:
        res = map_jobs(_job, [(s, kw, sensed) for s in seeds])
        plain = [ok for ok, blunder in res if not blunder]
        rows.append(
            {
                "sees": sensed_by,
                "rate_hz": rate,
                "delay_frames": delay,
                "catches": sum(ok for ok, _ in res),
                "starts": len(seeds),
                "catches_no_blunder": sum(plain),
                "starts_no_blunder": len(plain),
            }
        )
        print(f"  {sensed_by:6s} {rate!s:>6} Hz, delay {delay!s:>4}: {sum(plain)}/{len(plain)}")
    print_table(
        rows,
        ["sees", "rate_hz", "delay_frames", "catches_no_blunder", "starts_no_blunder", "catches"],
        title="the mentor's catch law on what the robot senses",
    )
    if args.json:
        write_json(
            args.json, rows, starts=args.starts, wall_s=time.perf_counter() - t0, quick=args.quick
        )


if __name__ == "__main__":
    main()
