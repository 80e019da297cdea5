"""Crash test: ``compskill learn`` killed with SIGKILL at 20 seeded random moments, resumed after
each, ends with the same skill and trial log as an uninterrupted run, and leaves no process
behind.

The learning process is forked from this one (it runs ``compskill.cli.main``, as the command
does, without paying Python's start-up 20 times); it practises on two local workers, whose pids
are read from ``/proc`` while it runs and must all have ended once the test is over.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from compskill._io import is_temporary
from compskill.cli import main

from . import toy
from .test_checkpoint import CONFIG, _records

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc; forks"),
]

KILLS = 20
SETTINGS = {**CONFIG, "max_trials": 16, "workers": 2}


def _argv(inputs: Path, run: Path, resume: bool) -> list[str]:
    if resume:
        return ["learn", "--resume", str(run), "--no-progress"]
    config = inputs / "learner.json"  # YAML is a superset of JSON
    return [
        "learn", str(inputs / "reach.yaml"), str(inputs / "demos.h5"), "--task", "reach",
        "-o", str(run), "--config", str(config), "--no-progress",
    ]  # fmt: skip


def _child(argv: list[str]) -> None:
    os._exit(main(argv))


def _children(pid: int) -> set[int]:
    """The pids of ``pid``'s child processes (from /proc)."""
    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.add(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _learn(argv: list[str], kill_after: float | None, workers: set[int]) -> bool:
    """Run ``compskill learn`` in a forked process; SIGKILL it after ``kill_after`` seconds.
    Returns whether it was killed (False: it ended by itself, with status 0)."""
    proc = multiprocessing.get_context("fork").Process(target=_child, args=(argv,))
    proc.start()
    start = time.perf_counter()
    while proc.is_alive():
        workers |= _children(proc.pid)
        if kill_after is not None and time.perf_counter() - start >= kill_after:
            os.kill(proc.pid, signal.SIGKILL)
            proc.join()
            return True
        time.sleep(0.005)
    proc.join()
    assert proc.exitcode == 0, f"compskill learn ended with {proc.exitcode}"
    return False


def _skill(run: Path) -> dict:
    folder = run / "skill"
    meta = json.loads((folder / "learned.json").read_text())
    policies = {p.name: dict(np.load(p)) for p in sorted((folder / "policies").glob("*.npz"))}
    return {"yaml": (folder / "skill.yaml").read_text(), "meta": meta, "policies": policies}


def _same_skill(a: dict, b: dict) -> None:
    assert a["yaml"] == b["yaml"]
    assert a["meta"] == b["meta"]
    assert a["policies"].keys() == b["policies"].keys()
    for name, arrays in a["policies"].items():
        for key, value in arrays.items():
            np.testing.assert_array_equal(value, b["policies"][name][key], err_msg=f"{name} {key}")


def _left(run: Path, whole: float) -> float:
    """About how long a session of ``run`` would take to end: a whole run's time, less the
    share of the practice trials its checkpoint has done (at least 0.3 s: loading it)."""
    pointer = run / "checkpoint.json"
    if not pointer.exists():
        return whole
    done = json.loads(pointer.read_text())["n_trials"] / SETTINGS["max_trials"]
    return max(0.3, whole * (1.0 - done))


def _same_run(run: Path, reference: Path) -> None:
    # a session killed while writing leaves its temporary file; the resume removes it
    assert not [p for p in run.rglob(".*") if is_temporary(p.name)]
    assert _records(run) == _records(reference)
    _same_skill(_skill(run), _skill(reference))
    assert json.loads((run / "summary.json").read_text())["trials"] == SETTINGS["max_trials"]


def test_twenty_kills_and_resumes_give_the_uninterrupted_run_and_leave_no_process(tmp_path):
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    (inputs / "reach.yaml").write_text(toy.SKILL)
    toy.demos().save(inputs / "demos.h5")
    (inputs / "learner.json").write_text(json.dumps(SETTINGS))
    workers: set[int] = set()

    reference = tmp_path / "reference"
    t0 = time.perf_counter()
    assert not _learn(_argv(inputs, reference, resume=False), None, workers)
    whole = time.perf_counter() - t0

    rng = np.random.default_rng(20261217)
    runs, kills = [tmp_path / "run0"], 0
    while True:
        run = runs[-1]
        resume = (run / "config.json").exists()
        # a moment anywhere in what is left of the run: start-up, learning from the
        # demonstrations, loading a checkpoint, a batch, a checkpoint being written
        moment = float(rng.uniform(0.0, _left(run, whole))) if kills < KILLS else None
        if _learn(_argv(inputs, run, resume=resume), moment, workers):
            kills += 1
            continue
        _same_run(run, reference)  # it ended by itself: finished, the same as the reference
        if kills == KILLS:
            break
        runs.append(tmp_path / f"run{len(runs)}")
    assert any(json.loads((r / "summary.json").read_text())["resumed"] for r in runs)

    assert workers, "the runs had no worker processes to watch"
    deadline = time.perf_counter() + 10.0
    while time.perf_counter() < deadline and any(_alive(p) for p in workers):
        time.sleep(0.05)
    left = sorted(p for p in workers if _alive(p))
    assert left == [], f"{len(left)} of {len(workers)} worker processes left behind: {left}"
