"""examples/capture: a mentor's demonstrations seen by a camera, back through ``compskill data
from-capture``: the states, controls, labels and transitions come back close to the mentor's."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from compskill.cli import main
from compskill.data import load_demos

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "capture" / "make_capture.py"
LEAD_IN = 0.25  # --lead-in: the rest the camera sees before the motion


@pytest.mark.slow
def test_capture_example_recovers_the_demonstrations(tmp_path):
    out = tmp_path / "cap"
    done = subprocess.run(
        [
            sys.executable,
            str(SCRIPT),
            "--demos",
            "2",
            "--seed",
            "3",
            "--workers",
            "1",
            "--lead-in",
            str(LEAD_IN),
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    csvs = sorted(out.glob("capture_*.csv"))
    assert len(csvs) == 2
    header = csvs[0].read_text().splitlines()[0]
    assert header == "t,cart_x,pole_angle,force"  # positions and the logged force only
    demos_path = tmp_path / "capture.h5"
    code = main(
        [
            "data",
            "from-capture",
            *map(str, csvs),
            "--rate-in",
            "60",
            "--delay",
            str(1 / 60),
            "--labels",
            str(out / "labels.yaml"),
            "--task",
            "pendulum",
            "--order",
            "2",
            "-o",
            str(demos_path),
        ]
    )
    assert code == 0
    mentor, captured = load_demos(out / "mentor_demos.h5"), load_demos(demos_path)
    for ref, got in zip(mentor, captured, strict=True):
        assert (got.success, got.score, got.style, got.seed) == pytest.approx(
            (ref.success, ref.score, ref.style, ref.seed)
        )
        k = np.round((got.times + got.metadata["t0"] - LEAD_IN) / 1e-3).astype(int)
        assert k[0] == 0  # the demonstration starts with the motion (the rest before it cut)
        keep = k < ref.n_steps
        err = np.abs(got.states[keep] - ref.states[k[keep]]).mean(axis=0)
        # measured (seed 3, these 2; seed 0, 20): 0.003 m, 0.06 m/s, 0.006, 0.007, 0.15-0.17 rad/s
        assert err[0] < 0.02 and err[2] < 0.03 and err[3] < 0.05 and err[4] < 1.0, err
        assert (got.transition[keep] == ref.transition[k[keep]]).mean() > 0.98
