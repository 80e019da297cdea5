"""Make motion-capture files of a mentor's pendulum demonstrations, as a camera would record them.

The pendulum's mentor records its demonstrations (``compskill record pendulum``); each one is
replayed in the task's MuJoCo model (after ``--lead-in`` seconds of rest, none by default) and
watched by a fixed camera (:mod:`compskill.sensing`: 60 Hz, one frame late, 1.5 px noise,
whole pixels) that detects the pole as a segment. Its two
end points, back-projected onto the swing plane, give the cart's position and the pole's angle;
the force the mentor applied is logged with each frame (as a handle's force sensor would).
Each demonstration becomes ``capture_NNN.csv`` (columns ``t`` = the frame's arrival time,
``cart_x``, ``pole_angle``, ``force``), and ``labels.yaml`` holds the mapping to the task's
names and the mentor's labels with its transitions' start times; both go to ``compskill data
from-capture``::

    python examples/capture/make_capture.py --demos 20 --seed 0 -o capture
    compskill data from-capture capture/*.csv --rate-in 60 --delay 0.0166667 \\
        --labels capture/labels.yaml --task pendulum -o capture_demos.h5

No ground truth reaches the CSV but through the camera: positions only, late and noisy.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import mujoco
import numpy as np
import yaml

from compskill.data import Demonstration, DemoSet
from compskill.sensing import PinholeCamera, Segment, SegmentCamera

RATE = 60.0
DELAY_FRAMES = 1.0
#: By default the camera starts with the motion; ``--lead-in S`` runs it S seconds with the
#: mentor at rest first, as a recording may (the labels' ``start`` is then the motion's first
#: moment on the capture's clock).
LEAD_IN = 0.0
#: The plane the pole swings in (the pole body sits 6 cm in front of the rail).
PLANE_POINT = (0.0, -0.06, 0.0)
PLANE_NORMAL = (0.0, 1.0, 0.0)

MAPPING = {
    "states": {
        "cart_pos": "cart_x",
        "cart_vel": "d(cart_x)",
        "pole_cos": "cos(pole_angle)",
        "pole_sin": "sin(pole_angle)",
        "pole_vel": "d(pole_angle)",
        "effort": "force",
    },
    "controls": {"force": "force"},
    # the camera's noise on the swing plane (1.5 px at 2.5 m: 6 mm; on the angle over the
    # 0.5 m pole, about 0.02 rad) with margin for the whole-pixel rounding
    "meas_std": {"cart_x": 0.01, "pole_angle": 0.03, "force": 0.3},
}


def camera() -> PinholeCamera:
    """A camera 2.5 m in front of the rail, looking at its middle."""
    return PinholeCamera.look_at((0.0, -2.5, 0.1), (0.0, 0.0, 0.1), fov_deg=60.0)


def capture_rows(
    model: mujoco.MjModel,
    demo: Demonstration,
    rng: np.random.Generator,
    rate: float = RATE,
    lead_in: float = LEAD_IN,
) -> list[tuple[float, float, float, float]]:
    """``(arrival time, cart_x, pole_angle, force)`` of every frame of one demonstration,
    ``lead_in`` seconds of rest (the first state held, no force) before it."""
    data = mujoco.MjData(model)
    qx = model.jnt_qposadr[model.joint("slider").id]
    qt = model.jnt_qposadr[model.joint("hinge").id]
    cam = SegmentCamera(
        model, camera(), [Segment("pole", geom="pole")], rate=rate, delay_frames=DELAY_FRAMES
    )
    angle_true = np.arctan2(demo.states[:, 3], demo.states[:, 2])
    dt = float(np.median(np.diff(demo.times)))
    lead = round(lead_in / dt)
    rows, last = [], None
    for step in range(-lead, demo.n_steps):
        k = max(step, 0)
        data.time = lead * dt + step * dt
        data.qpos[qx] = demo.states[k, 0]
        data.qpos[qt] = angle_true[k]
        mujoco.mj_forward(model, data)
        if step == -lead:
            cam.reset(data, rng)
        for frame in cam.tick(data):
            if not frame.seen.all():
                continue  # a lost detection: the row is missing from the capture
            ends = cam.camera.unproject_to_plane(frame.pixels[0], PLANE_POINT, PLANE_NORMAL)
            # end 0 is the pole's root (the fromto geom's "from", on the hinge), end 1 its tip
            root, tip = ends[0], ends[1]
            angle = math.atan2(tip[0] - root[0], tip[2] - root[2])
            if last is not None:  # unwrap: the pole turns through +-pi on the way up
                angle = last + (angle - last + math.pi) % (2 * math.pi) - math.pi
            last = angle
            kc = round(frame.capture_time / dt) - lead
            force = float(demo.controls[min(kc, demo.n_steps - 1), 0]) if kc >= 0 else 0.0
            rows.append((frame.arrival_time, float(root[0]), angle, force))
    return rows


def transition_starts(demo: Demonstration, names: list[str], lead_in: float) -> list[list]:
    """``[name or None, start time]`` of each stretch of the demonstration's active transition,
    on the capture's clock."""
    tr = demo.transition.astype(int)
    change = np.flatnonzero(np.diff(tr)) + 1
    starts = np.concatenate([[0], change])
    return [
        [names[tr[i]] if tr[i] >= 0 else None, round(lead_in + float(demo.times[i]), 6)]
        for i in starts
    ]


def write_capture(
    demos: DemoSet, out: Path, seed: int, rate: float = RATE, lead_in: float = LEAD_IN
) -> list[Path]:
    """Write one CSV per demonstration and ``labels.yaml`` into ``out``; return the CSVs."""
    from compskill.learning.tasks import get_task

    env = get_task("pendulum").make_env()
    model = env.unwrapped.model
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    paths, labels = [], {}
    for i, demo in enumerate(demos):
        path = out / f"capture_{i:03d}.csv"
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t", "cart_x", "pole_angle", "force"])
            for row in capture_rows(model, demo, rng, rate, lead_in):
                w.writerow([f"{v:.9g}" for v in row])
        labels[path.name] = {
            "success": bool(demo.success),
            "score": round(float(demo.score), 6),
            "style": demo.style,
            "seed": int(demo.seed),
            "transition_scores": {k: round(float(v), 6) for k, v in demo.transition_scores.items()},
            "start": lead_in,
            "end": round(lead_in + float(demo.times[-1]), 6),
            "transitions": transition_starts(demo, demos.transition_names, lead_in),
        }
        paths.append(path)
    env.close()
    doc = {**MAPPING, "demos": labels}
    (out / "labels.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    return paths


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--demos", type=int, default=20, help="demonstrations to record (default 20)")
    p.add_argument("--seed", type=int, default=0, help="the mentor's and the camera's seed")
    p.add_argument("--workers", type=int, default=None, help="recording processes")
    p.add_argument(
        "--rate", type=float, default=RATE, help=f"the camera's frame rate (default {RATE:g} Hz)"
    )
    p.add_argument(
        "--lead-in",
        type=float,
        default=LEAD_IN,
        help="seconds the camera runs with the mentor at rest before the motion (default 0)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="folder for the captures")
    args = p.parse_args(argv)
    from compskill.tasks.pendulum.mentor import record_demos

    demos = record_demos(args.demos, args.seed, workers=args.workers, progress=False)
    args.output.mkdir(parents=True, exist_ok=True)
    demos.save(args.output / "mentor_demos.h5")
    paths = write_capture(demos, args.output, args.seed, args.rate, args.lead_in)
    print(
        f"wrote {len(paths)} captures and labels.yaml to {args.output} "
        f"(the mentor's own demonstrations: {args.output / 'mentor_demos.h5'})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
