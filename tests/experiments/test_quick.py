"""Each study of ``experiments/`` runs its ``--quick`` mode to the end and writes its JSON.

The studies run as a user runs them (``python experiments/<study>.py --quick``), in a
subprocess whose working folder is ``tmp_path``; the nunchaku ones record a few
demonstrations with the simulated mentor first, which takes minutes on 2 cores (``slow``).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"


def run_quick(study: str, cwd: Path, *args: str) -> str:
    """Run ``experiments/<study> --quick *args`` in ``cwd``; its stdout (exit status 0)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(
        [sys.executable, str(EXPERIMENTS / study), "--quick", *args],
        cwd=cwd,
        env={**os.environ, "MPLBACKEND": "Agg"},
        capture_output=True,
        text=True,
        check=False,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    print(f"{study} --quick: {time.perf_counter() - t0:.1f} s wall, {cpu:.1f} s CPU")
    tail = f"{res.stdout[-4000:]}\n{res.stderr[-4000:]}"
    assert res.returncode == 0, f"{study}: exit {res.returncode}\n{tail}"
    return res.stdout


def records(path: Path) -> list[dict]:
    """The records of a study's ``--json`` file (``benchmarks/_common.write_json``)."""
    data = json.loads(path.read_text())
    assert data["environment"]["python"]
    assert data["records"]
    return data["records"]


def test_capture_rate_quick(tmp_path):
    out = run_quick("capture_rate.py", tmp_path, "--workers", "2", "--json", "out.json")
    assert "done in" in out
    data = json.loads((tmp_path / "out.json").read_text())
    assert [r["ratio"] for r in data["rows"]] == [5.0, 10.0, 15.0, 30.0]
    assert not list(tmp_path.glob("*.png"))  # no figure without --plot


@pytest.mark.experiments
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("study", ["nunchaku_phases.py", "nunchaku_lfd.py"])
def test_nunchaku_study_quick(tmp_path, study):
    out = run_quick(study, tmp_path, "--json", "out.json")
    assert "|" in out
    assert all("case" in r for r in records(tmp_path / "out.json"))


@pytest.mark.experiments
@pytest.mark.timeout(1800)
def test_practice_then_skill_studies_quick(tmp_path):
    """The practice study's learned skill is the release-moment and feedback-catch studies'
    input."""
    out = run_quick(
        "nunchaku_practice.py", tmp_path, "--json", "practice.json", "--save-skill", "skill"
    )
    assert "nunchaku practice" in out
    assert any(r["case"].startswith("learned") for r in records(tmp_path / "practice.json"))
    out = run_quick(
        "nunchaku_release_moment.py", tmp_path, "--skill", "skill", "--json", "release.json"
    )
    assert "release moment" in out
    rules = [r["rule"] for r in records(tmp_path / "release.json")]
    assert rules[0] == "release as the swing-up ends (0 ms)"
    out = run_quick(
        "nunchaku_feedback_catch.py", tmp_path, "--skill", "skill", "--json", "catch.json"
    )
    rows = records(tmp_path / "catch.json")
    assert rows[0]["mode"] == "open_loop" and rows[-1]["mode"] == "gp_relabelled"
    assert all(r["success"].endswith("/4") for r in rows)  # --quick: 4 starts a mode
    run_quick(
        "nunchaku_feedback_catch.py",
        tmp_path,
        *("--skill", "skill", "--sweep", "--json", "sweep.json", "--plot", "sweep.png"),
    )
    rows = records(tmp_path / "sweep.json")
    assert rows[0]["mode"] == "true state" and len(rows) == 3  # --quick: 3 cameras
    assert (tmp_path / "sweep.png").stat().st_size > 0


def test_pendulum_swing_gain_quick(tmp_path):
    out = run_quick("pendulum_swing_gain.py", tmp_path, "--json", "out.json")
    assert "swing policy scaled" in out
    rows = records(tmp_path / "out.json")
    assert [r["gain"] for r in rows] == [1.0, 0.9]  # --quick: the first two gains
    assert all(r["success"].endswith("/4") for r in rows)


def test_pendulum_fit_seed_quick(tmp_path):
    out = run_quick("pendulum_fit_seed.py", tmp_path, "--hold-from", "1", "--json", "out.json")
    assert "hyperparameters fitted or held" in out
    rows = records(tmp_path / "out.json")
    # --quick: one set, one fit seed; fitted, the balance length scale held, seed 1's held
    assert [r["held"] for r in rows] == ["fitted", "balance 3", "all of seed 1"]
    assert "balance l=3.0" in rows[1]["hyperparameters"]
    assert all(r["success"].endswith("/4") for r in rows)


def test_capture_sources_quick(tmp_path):
    out = run_quick("capture_sources.py", tmp_path, "--json", "out.json")
    assert "their camera captures" in out
    rows = records(tmp_path / "out.json")
    # --quick: the mentor's own set and the 60 Hz smoothed capture, 4 starts each
    assert [r["demonstrations"] for r in rows] == ["mentor's own", "capture 60 Hz, smoothed"]
    assert all(r["lfd_only"].endswith("/4") for r in rows)
    assert rows[1]["mean_abs_error"].startswith("cart_pos ")


def test_ball_in_cup_camera_quick(tmp_path):
    pytest.importorskip("compskill_ball_in_cup")
    out = run_quick("ball_in_cup_camera.py", tmp_path, "--json", "out.json")
    assert "catch law on what the robot senses" in out
    rows = records(tmp_path / "out.json")
    # --quick: the truth, then 100 Hz one frame late through the filter and held
    assert [(r["sees"], r["rate_hz"]) for r in rows] == [
        ("truth", "-"),
        ("filter", 100.0),
        ("hold", 100.0),
    ]
    assert all(
        r["starts"] == 2 and 0 <= r["catches_no_blunder"] <= r["starts_no_blunder"] <= 2
        for r in rows
    )


@pytest.mark.experiments
@pytest.mark.timeout(1800)
def test_kept_choice_throw_oracle_and_throw_gain_studies_quick(tmp_path):
    """The three studies read a finished camera main job's run folder (a quick one here)."""
    from compskill.cli import main as cli

    argv = ["demo", "--vision", "--out", str(tmp_path / "run"), "--no-video", "--robust", "0"]
    argv += ["--forms-trials", "0", "--demos", "6", "--max-trials", "8", "--trials", "4"]
    assert cli([*argv, "--mentor-trials", "4"]) == 0
    out = run_quick("nunchaku_throw_oracle.py", tmp_path, "--run", "run", "--json", "o.json")
    oracle = json.loads((tmp_path / "o.json").read_text())
    assert oracle["starts"] == 6 and len(oracle["rows"]) == 6 and "oracle" in out
    out = run_quick("nunchaku_throw_gain.py", tmp_path, "--run", "run", "--json", "g.json")
    rows = records(tmp_path / "g.json")
    # --quick: 4 starts at gains 1 (the skill itself) and 1.2
    assert [r["gain"] for r in rows] == [1.0, 1.2] and "joint commands scaled" in out
    assert {r["run"] for r in rows} == {"run"}
    assert all(r["caught"].endswith("/4") and 0 <= r["success_rate"] <= 1 for r in rows)
    trigger = json.loads((tmp_path / "g.json").read_text())["trigger"]
    # the mentor's successful demonstrations by style beside the skill's own trials
    assert all(r["who"] == "robot" or r["who"].startswith("mentor, ") for r in trigger)
    assert any(r["who"].startswith("mentor, ") for r in trigger)
    assert all("stick2_rate" in r and r["n"] >= 1 for r in trigger)
    kept = subprocess.run(
        [sys.executable, str(EXPERIMENTS / "nunchaku_kept_choice.py"), "--quick", "--run", "run"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    # a quick run's practice may catch nothing: then the study says so and exits non-zero
    assert kept.returncode == 0 or "no rhythm and plan caught" in kept.stderr, kept.stderr
