"""Simulation speed of compskill's environments on one core, without rendering.

For each environment the script times ``env.step`` (the full Gymnasium step: physics,
observation and ``info``) at the 1 kHz control rate and reports steps per second and the
real-time factor (simulated seconds per wall-clock second; >= 5 is the target):

* ``compskill/NunchakuFlip-v0``, three workloads: ``hold`` (zero joint commands, hand closed),
  ``swing`` (the commands of the mentor's energy-pumping swing-up, recorded first and then
  replayed, so the controller's cost is not counted) and ``flip`` (a recorded demonstration's
  full command sequence: swing-up, release, chain rolling and catch, the contact-heavy part);
* ``compskill/PendulumSwingUp-v0`` (when that environment is installed): a sinusoidal force.

Each figure is the median over ``--repeats`` runs. Run:
``python benchmarks/bench_envs.py [--quick] [--json OUT]``.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from compskill.tasks.nunchaku.env import NunchakuFlipEnv


def _time_actions(env, actions: np.ndarray, seed: int) -> tuple[float, int]:
    """Wall time of stepping ``actions`` from ``reset(seed)`` (restarting after an episode end)."""
    env.reset(seed=seed)
    n = 0
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        n += 1
        if term or trunc:
            env.reset(seed=seed)
    return time.perf_counter() - t0, n


def _swing_actions(n: int, seed: int) -> np.ndarray:
    from compskill.tasks.nunchaku._swing import SwingParams, SwingUp

    env = NunchakuFlipEnv()
    env.reset(seed=seed)
    swing = SwingUp(env.physics, SwingParams(), env.physics.limits.velocity_caps)
    out = []
    for _ in range(n):
        cmd = swing.act()
        if cmd is None:  # past the trigger: keep the last command's direction at rest
            cmd = np.zeros(6)
        a = np.append(cmd, 1.0)
        out.append(a)
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    return np.array(out)


def _flip_demo(seed: int):
    from compskill.tasks.nunchaku.mentor import demonstrate

    return demonstrate(seed, "back_and_forth", margin_check=False)


def _record(name: str, workload: str, seconds: list[float], steps: int, dt: float) -> dict:
    med = float(np.median(seconds))
    sps = steps / med
    return {
        "env": name,
        "workload": workload,
        "steps": steps,
        "steps_per_s": round(sps),
        "real_time_factor": round(sps * dt, 2),
    }


def main(argv: list[str] | None = None) -> int:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    repeats = 2 if args.quick else args.repeats
    n = 1000 if args.quick else 4000
    records = []

    env = NunchakuFlipEnv()
    hold = np.tile(np.r_[np.zeros(6), 1.0], (n, 1))
    runs = [_time_actions(env, hold, 0) for _ in range(repeats)]
    records.append(_record("NunchakuFlip-v0", "hold", [r[0] for r in runs], runs[0][1], env.dt))

    swing = _swing_actions(n, 0)
    runs = [_time_actions(env, swing, 0) for _ in range(repeats)]
    records.append(_record("NunchakuFlip-v0", "swing", [r[0] for r in runs], runs[0][1], env.dt))

    if not args.quick:
        demo = _flip_demo(1)
        mentor = NunchakuFlipEnv(speed_scale=3.0)
        runs = [_time_actions(mentor, demo.controls, demo.seed) for _ in range(repeats)]
        rec = _record("NunchakuFlip-v0", "flip", [r[0] for r in runs], runs[0][1], env.dt)
        rec["demo_success"] = demo.success
        records.append(rec)

    if importlib.util.find_spec("compskill.tasks.pendulum.env") is not None:
        from compskill.tasks.pendulum.env import PendulumSwingUpEnv

        pend = PendulumSwingUpEnv()
        force = float(pend.action_space.high[0])
        acts = (0.5 * force * np.sin(np.arange(n) * 0.005))[:, None]
        runs = [_time_actions(pend, acts, 0) for _ in range(repeats)]
        records.append(
            _record("PendulumSwingUp-v0", "sine force", [r[0] for r in runs], runs[0][1], pend.dt)
        )

    cols = ["env", "workload", "steps", "steps_per_s", "real_time_factor"]
    print_table(records, cols, title="Environment speed (one core, no rendering)")
    if args.json:
        write_json(args.json, records, repeats=repeats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
