"""Cost of the camera model per control tick: idle ticks, capture ticks, arrival ticks.

``compskill.sensing.SegmentCamera`` is ticked at the 1 kHz control rate; most ticks capture
nothing and return at once, a capture copies the state, computes the kinematics, projects the
tracked end points and casts one ``mj_ray`` per point in view. For each camera rate the script
ticks a simulated ``--seconds`` of a scene with two capsule sticks (four tracked points), an arm
of capsules and a box (``mj_step`` between ticks, so the points move and the caches are those
of a real loop), times every tick on its own with ``perf_counter_ns`` and reports the median
per kind of tick (``idle``: nothing due; ``capture``: a frame taken; ``arrival``: a frame handed
out, and nothing captured), the amortised cost per tick from those medians and their counts (a
mean would be the scheduler's on a shared machine), the 90th percentile of the capture ticks,
and the median ``mj_step`` of the same model for scale. Timer overhead (tens of ns) is included.

    python benchmarks/bench_camera.py [--seconds 20] [--json OUT] [--quick]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from compskill.sensing import PinholeCamera, Segment, SegmentCamera

#: Two sticks joined at a hinge swinging in the plane y = 0 below a capsule arm, a box beside.
SCENE = """
<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" pos="0 0 -1"/>
    <geom name="box" type="box" size="0.05 0.05 0.05" pos="0.25 0.3 -0.3"/>
    <body name="upper" pos="0 0 0.4">
      <joint name="shoulder" type="hinge" axis="0 1 0"/>
      <geom name="upper" type="capsule" fromto="0 0 0 0.3 0 0" size="0.04"/>
      <body name="lower" pos="0.3 0 0">
        <joint name="elbow" type="hinge" axis="0 1 0"/>
        <geom name="lower" type="capsule" fromto="0 0 0 0.3 0 0" size="0.035"/>
        <geom name="fist" type="box" size="0.04 0.04 0.04" pos="0.3 0 0"/>
      </body>
    </body>
    <body name="stick1" pos="0 0 0">
      <joint name="swing1" type="hinge" axis="0 1 0" damping="0.001"/>
      <geom name="stick1" type="capsule" fromto="0 0 0 0 0 -0.3" size="0.013"/>
      <body name="stick2" pos="0 0 -0.3">
        <joint name="swing2" type="hinge" axis="0 1 0" damping="0.001"/>
        <geom name="stick2" type="capsule" fromto="0 0 0 0 0 -0.3" size="0.013"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def _scene():
    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    camera = PinholeCamera.look_at([0.0, 1.49, -0.2], [0.0, 0.0, -0.2])  # the study's distance
    segments = [Segment("stick1", geom="stick1"), Segment("stick2", geom="stick2")]
    return model, data, camera, segments


def _ticks(model, data, cam, seconds: float) -> dict[str, np.ndarray]:
    """Per-tick camera times (us) over ``seconds`` of simulation, by kind of tick."""
    mujoco.mj_resetData(model, data)
    data.qpos[:] = [0.3, -0.8, 2.0, 1.0]  # a swing with the sticks crossing the arm's shadow
    cam.reset(data, rng=0)
    kinds: dict[str, list[int]] = {"idle": [], "capture": [], "arrival": []}
    step_ns = []
    clock = time.perf_counter_ns
    for _ in range(round(seconds / model.opt.timestep)):
        s0 = clock()
        mujoco.mj_step(model, data)
        step_ns.append(clock() - s0)
        due = data.time >= cam.next_capture_time - 1e-9
        s1 = clock()
        got = cam.tick(data)
        dt = clock() - s1
        kinds["capture" if due else "arrival" if got else "idle"].append(dt)
    out = {k: np.array(v) / 1e3 for k, v in kinds.items()}
    out["step"] = np.array(step_ns) / 1e3
    return out


def main(argv: list[str] | None = None) -> int:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated time per rate")
    args = parser.parse_args(argv)
    seconds = 2.0 if args.quick else args.seconds
    model, data, camera, segments = _scene()
    records = []
    for rate in (30.0, 60.0, 120.0, 240.0):
        cam = SegmentCamera(model, camera, segments, rate=rate)
        t = _ticks(model, data, cam, seconds)
        n = {k: len(t[k]) for k in ("idle", "capture", "arrival")}
        med = {k: float(np.median(t[k])) for k in n}
        amortised = sum(n[k] * med[k] for k in n) / sum(n.values())
        records.append(
            {
                "rate_hz": rate,
                "ticks": sum(n.values()),
                "captures": n["capture"],
                "idle_median_us": med["idle"],
                "capture_median_us": med["capture"],
                "arrival_median_us": med["arrival"],
                "amortised_us_per_tick": amortised,
                "capture_p90_us": float(np.percentile(t["capture"], 90)),
                "mj_step_median_us": float(np.median(t["step"])),
            }
        )
    cols = list(records[0])
    print_table(records, cols, title=f"Camera cost per 1 kHz tick ({model.ngeom} geoms, 4 points)")
    if args.json:
        write_json(args.json, records, seconds=seconds, ngeom=model.ngeom, points=4)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
