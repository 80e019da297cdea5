"""What the robot's camera tells it about the flying nunchaku: estimate error and cost per tick.

``compskill/NunchakuFlip-v1`` observes each stick's pose and rates relative to the fist from a
camera (issue 16). This script records mentor demonstrations (``--demos`` seeds of each style
on the mentor body), replays each one's controls open loop in ``NunchakuFlipCameraEnv`` under
every camera set-up, and compares the observed state of stick 1 (the one that flips) with the
simulation's truth over the flight, from the release to the catch (``info["phase"] ==
"flight"``), the 100-300 ms in which touch and the wrist's load say nothing. The replays are
the same motion in every set-up (the camera does not act on the world), so the rows differ only
by what is seen and how it is estimated:

* the camera rate (30, 60, 120, 240 Hz) and its delay (0, 1, 2 frames), with the dual-rate
  filter of Taylor order 2 (the default) and 3, and with the raw frames held (``hold``);
* per row: the median and 90th percentile of the absolute error of stick 1's angle relative to
  the fist (deg) and of its rate (rad/s), the median error of its centre in the fist frame
  (mm), the share of flight ticks with an estimate (``cam_ready``), and how often the error of
  the centre's x lies within two of the reported ``stick1_std`` (a calibrated estimate: about
  0.95 for a Gaussian error; the filter's variance reflects the pixel noise it was told, not
  the error of the Taylor model's prediction).

It also times ``env.step`` of ``-v0`` and of ``-v1`` on the same replay (median over the
steps, same run): the camera, the filter and the observation's part of a control tick.

    python benchmarks/bench_vision.py [--demos 2] [--json OUT] [--quick]

Success against the camera rate needs a policy that acts on what it sees (issue 16, items 3-5);
this script measures the input such a policy gets.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from compskill.tasks.nunchaku.env import (
    CAMERA_OBSERVATION_NAMES,
    OBSERVATION_NAMES,
    NunchakuFlipCameraEnv,
    NunchakuFlipEnv,
)
from compskill.tasks.nunchaku.mentor import demonstrate, mentor_env_kwargs

IDX = {n: i for i, n in enumerate((*OBSERVATION_NAMES, *CAMERA_OBSERVATION_NAMES))}


def _setups(quick: bool) -> list[dict]:
    rates = (60.0,) if quick else (30.0, 60.0, 120.0, 240.0)
    delays = (1.0,) if quick else (0.0, 1.0, 2.0)
    out = [{"rate": r, "delay_frames": d, "estimator": "filter", "order": 2} for r in rates
           for d in delays]  # fmt: skip
    out += [{"rate": r, "delay_frames": 1.0, "estimator": "filter", "order": 3} for r in rates]
    out += [{"rate": r, "delay_frames": 1.0, "estimator": "hold", "order": 2} for r in rates]
    return out


def _wrap(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2 * np.pi) - np.pi


def _replay(controls: np.ndarray, seed: int, camera: dict | None) -> dict[str, np.ndarray]:
    """Replay ``controls`` from reset ``seed``; the flight ticks' observed and true state."""
    kw = mentor_env_kwargs(None)
    env = NunchakuFlipCameraEnv(camera=camera, **kw) if camera else NunchakuFlipEnv(**kw)
    env.reset(seed=seed)
    ph = env.physics
    rows, step_us = [], []
    for a in controls:
        t0 = time.perf_counter_ns()
        obs, _, term, trunc, info = env.step(a)
        step_us.append((time.perf_counter_ns() - t0) / 1e3)
        if camera and info["phase"] == "flight":
            hx, hz, pitch, _, _, hw = ph._hand_state()
            x, z, angle = info["stick1_pose"]
            rx, rz = x - hx, z - hz
            cp, sp = math.cos(pitch), math.sin(pitch)
            true = (
                angle - pitch,
                float(ph.data.qvel[ph._s1v + 2]) - hw,
                rx * cp - rz * sp,
                rx * sp + rz * cp,
            )
            seen = [obs[IDX[k]] for k in ("stick1_angle", "stick1_rate", "stick1_x", "stick1_z")]
            rows.append((*seen, *true, obs[IDX["stick1_std"]], obs[IDX["cam_ready"]]))
        if term or trunc:
            break
    return {"rows": np.array(rows).reshape(-1, 10), "step_us": np.array(step_us)}


def main(argv: list[str] | None = None) -> int:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--demos", type=int, default=2, help="demonstrations of each style")
    args = parser.parse_args(argv)
    n_demos = 1 if args.quick else args.demos
    demos = []
    t0 = time.perf_counter()
    for style in ("back_and_forth", "fast"):
        for seed in range(n_demos):
            d = demonstrate(seed, style, margin_check=False)
            demos.append((seed, style, d.controls, bool(d.success)))
    print(f"recorded {len(demos)} demonstrations in {time.perf_counter() - t0:.0f} s", flush=True)
    records = []
    for setup in _setups(args.quick):
        rows = np.concatenate([_replay(c, s, setup)["rows"] for s, _, c, _ in demos])
        ready = rows[:, 9] > 0
        r = rows[ready]
        e_angle = np.degrees(np.abs(_wrap(r[:, 0] - r[:, 4])))
        e_rate = np.abs(r[:, 1] - r[:, 5])
        e_pos = 1000 * np.hypot(r[:, 2] - r[:, 6], r[:, 3] - r[:, 7])
        within = np.abs(r[:, 2] - r[:, 6]) <= 2 * r[:, 8]
        records.append(
            {
                **setup,
                "flight_ticks": len(rows),
                "ready_share": float(ready.mean()) if len(rows) else math.nan,
                "angle_err_median_deg": float(np.median(e_angle)),
                "angle_err_p90_deg": float(np.percentile(e_angle, 90)),
                "rate_err_median": float(np.median(e_rate)),
                "rate_err_p90": float(np.percentile(e_rate, 90)),
                "centre_err_median_mm": float(np.median(e_pos)),
                "within_2std": float(within.mean()),
            }
        )
        print(records[-1], flush=True)
    cols = list(records[0])
    print_table(records, cols, title="Stick 1 in flight: camera estimate vs truth")
    timing = []
    for s, style, controls, _ in demos[:2]:
        v0 = _replay(controls, s, None)["step_us"]
        v1 = _replay(controls, s, {"rate": 60.0})["step_us"]
        timing.append(
            {
                "seed": s,
                "style": style,
                "steps": len(v0),
                "v0_step_median_us": float(np.median(v0)),
                "v1_step_median_us": float(np.median(v1)),
                "v1_step_mean_us": float(v1.mean()),
                "v0_step_mean_us": float(v0.mean()),
            }
        )
    print_table(timing, list(timing[0]), title="env.step, -v0 and -v1 (60 Hz), same replay")
    if args.json:
        write_json(
            args.json,
            records,
            timing=timing,
            demos=[{"seed": s, "style": st, "success": ok} for s, st, _, ok in demos],
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
