"""Trials per second on each backend of :func:`compskill.parallel.map_jobs`, and its overhead.

What a *trial* is depends on ``--trial``:

* ``demo`` (default): one pendulum swing-up demonstration,
  :func:`compskill.tasks.pendulum.mentor.demonstrate` with its own seed, a MuJoCo rollout at
  1 kHz of
  2-5 s of simulated time with the mentor's controller in the loop (the recording workload);
* ``skill``: one practice trial of a learned pendulum skill,
  ``compskill.learning.trials.run_trial``, the skill executed at 1 kHz behind its safety layer
  for up to 20 s of simulated time (the learner's workload). The skill is learned first from 16
  recorded demonstrations (about 15 s, not timed) and its payload is the ``shared`` argument of
  every batch.

The trials of a batch are independent jobs, each with its own seed.

Cases, each timed over ``--repeats`` repeats taken in turn (so that a change of the machine's
load affects every case alike), reported as medians:

* ``local1``: :class:`~compskill.parallel.LocalExecutor` with 1 worker (in this process);
* ``local2``: a local process pool of 2 workers (started for each batch, as ``map_jobs`` does);
* ``ray2``: :class:`~compskill.parallel.RayExecutor` on a local Ray instance with 2 CPUs
  (started once before the timings; ``ray_init_s`` is its start-up time).

``speedup_local2`` and ``speedup_ray2`` are trial rates relative to ``local1``. Each trial also
measures its own CPU time (``time.process_time`` in the worker): ``cpu_ms_per_trial`` is its
median, and ``cores_used`` the trials' CPU seconds over the batch's wall time, the number of
cores the batch actually got; on a machine busy with other work, ``cores_used`` with 2 workers
stays well under 2 and bounds the speedup. The overhead per
job is the time of a batch of trivial jobs (each returns its argument) divided by the number of
jobs, pool start-up included; ``overhead_ms_*_payload`` repeat it with an 8 MB array that every
job needs, once inside every job and once as ``shared=`` (sent to each worker once). Every case
checks that its results equal ``local1``'s. The load average (``os.getloadavg``) is recorded
before and after each case, since other work on the machine slows every case.

A batch's wall time is set by its longest jobs, and trials differ in length (a demonstration
runs until its swing-up and catch are done), so the default batch of 48 trials keeps that tail
small against the batch; with 16 a batch the tail alone costs about 0.1 of the speedup (measured
on an idle 2-core machine: 1.65x with 16 trials a batch, 1.82x with 48).

Run: ``python benchmarks/bench_scaling.py [--quick] [--json OUT] [--trials N] [--repeats R]``.
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from compskill.parallel import (
    NO_SHARED,
    JobExecutor,
    LocalExecutor,
    RayExecutor,
    default_workers,
    map_jobs,
)
from compskill.tasks.pendulum.mentor import demonstrate

PAYLOAD_MB = 8


def _digest(states: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(states).tobytes()).hexdigest()[:16]


def trial(seed: int) -> tuple[tuple[int, bool, float, str], float]:
    """One trial: a pendulum demonstration; returns what identifies its outcome, CPU seconds."""
    t0 = time.process_time()
    demo = demonstrate(seed)
    outcome = (demo.seed, bool(demo.success), float(demo.score), _digest(demo.states))
    return outcome, time.process_time() - t0


_SKILL_TASK = "pendulum"


def skill_trial(payload: dict[str, Any], seed: int) -> tuple[tuple[int, bool, float, str], float]:
    """One practice trial of the learned skill whose payload is ``payload``."""
    from compskill.learning.trials import run_trial

    t0 = time.process_time()
    result = run_trial(payload, (_SKILL_TASK, {}, seed, {}))
    outcome = (seed, bool(result.success), float(result.duration), _digest(result.states))
    return outcome, time.process_time() - t0


def learned_payload() -> dict[str, Any]:
    """The payload of a pendulum skill learned from 16 demonstrations (seed 0)."""
    from compskill.learning.config import LearnerConfig, PolicyConfig, PracticeConfig
    from compskill.learning.learner import Learner
    from compskill.learning.tasks import get_task
    from compskill.petri import load_skill
    from compskill.tasks.pendulum.mentor import record_demos

    spec = get_task(_SKILL_TASK)
    demos = record_demos(16, 0, progress=False)
    config = LearnerConfig(
        policies=PolicyConfig(n_subset=40, max_fit_points=80), practice=PracticeConfig(workers=1)
    )
    learner = Learner(load_skill(spec.skill), demos, spec, config)
    return learner.learn_from_demonstrations().payload()


def noop(job: int) -> int:
    """A trivial job, for the per-job overhead."""
    return job


def payload_job(job: tuple[np.ndarray, int]) -> float:
    """A trivial job that carries a large array."""
    arr, i = job
    return float(arr[i])


def shared_payload_job(arr: np.ndarray, i: int) -> float:
    """The same with the array as the shared argument."""
    return float(arr[i])


def _load() -> float:
    return float(os.getloadavg()[0])


def _time(fn: Callable[[], Any]) -> tuple[float, Any, float, float]:
    load0 = _load()
    t0 = time.perf_counter()
    out = fn()
    elapsed = time.perf_counter() - t0
    return elapsed, out, load0, _load()


def main(argv: list[str] | None = None) -> int:
    parser = make_parser(__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=None, help="trials per batch (default 48)")
    parser.add_argument("--repeats", type=int, default=None, help="repeats (default 3)")
    parser.add_argument("--jobs", type=int, default=None, help="trivial jobs per batch (400)")
    parser.add_argument(
        "--trial", choices=("demo", "skill"), default="demo", help="what a trial is (see above)"
    )
    args = parser.parse_args(argv)
    n_trials = args.trials or (4 if args.quick else 48)
    repeats = args.repeats or (1 if args.quick else 3)
    n_noop = args.jobs or (50 if args.quick else 400)
    n_payload = 20 if args.quick else 100
    seeds = list(range(1000, 1000 + n_trials))
    if args.trial == "skill":
        t0 = time.perf_counter()
        shared = learned_payload()
        print(f"learned the skill in {time.perf_counter() - t0:.1f} s", flush=True)
        fn: Callable[..., Any] = skill_trial
    else:
        shared, fn = NO_SHARED, trial

    print(
        f"{n_trials} trials a batch, {repeats} repeats, {default_workers()} usable cores, "
        f"load {_load():.2f}",
        flush=True,
    )
    t0 = time.perf_counter()
    ray_ex = RayExecutor(workers=2)
    ray_ex.start()
    ray_init_s = time.perf_counter() - t0
    # The Ray workers' start-up and first imports (MuJoCo, the mentor) are not timed; a local
    # pool forks this process, which has imported them already.
    map_jobs(fn, seeds[:2], executor=ray_ex, shared=shared)
    executors: dict[str, JobExecutor] = {
        "local1": LocalExecutor(1),
        "local2": LocalExecutor(2),
        "ray2": ray_ex,
    }
    reference = [outcome for outcome, _cpu in map_jobs(fn, seeds, workers=1, shared=shared)]

    times: dict[str, list[float]] = {name: [] for name in executors}
    loads: dict[str, list[float]] = {name: [] for name in executors}
    cores: dict[str, list[float]] = {name: [] for name in executors}
    cpu_ms: dict[str, list[float]] = {name: [] for name in executors}
    same = dict.fromkeys(executors, True)
    for _ in range(repeats):
        for name, ex in executors.items():
            elapsed, out, l0, l1 = _time(
                lambda ex=ex: map_jobs(fn, seeds, executor=ex, shared=shared)
            )
            times[name].append(elapsed)
            loads[name] += [l0, l1]
            same[name] &= [outcome for outcome, _cpu in out] == reference
            cpu = [c for _outcome, c in out]
            cores[name].append(sum(cpu) / elapsed)
            cpu_ms[name].append(float(np.median(cpu)) * 1e3)

    overhead: dict[str, float] = {}
    overhead_loads: dict[str, list[float]] = {}
    arr = np.arange(PAYLOAD_MB * 2**20 // 8, dtype=np.float64)
    payload_jobs = [(arr, i) for i in range(n_payload)]
    overhead_cases: dict[str, Callable[[], Any]] = {
        "local": lambda: map_jobs(noop, range(n_noop), executor=executors["local2"]),
        "ray": lambda: map_jobs(noop, range(n_noop), executor=ray_ex),
        "local_payload": lambda: map_jobs(payload_job, payload_jobs, workers=2),
        "local_shared": lambda: map_jobs(
            shared_payload_job, range(n_payload), workers=2, shared=arr
        ),
        "ray_payload": lambda: map_jobs(payload_job, payload_jobs, executor=ray_ex),
        "ray_shared": lambda: map_jobs(
            shared_payload_job, range(n_payload), executor=ray_ex, shared=arr
        ),
    }
    for name, fn in overhead_cases.items():
        n_jobs = n_noop if name in ("local", "ray") else n_payload
        samples = []
        overhead_loads[name] = []
        for _ in range(repeats):
            elapsed, _out, l0, l1 = _time(fn)
            samples.append(elapsed / n_jobs * 1e3)
            overhead_loads[name] += [l0, l1]
        overhead[name] = float(np.median(samples))
    ray_ex.close()

    rate = {name: n_trials / float(np.median(ts)) for name, ts in times.items()}
    records = []
    for name in executors:
        records.append(
            {
                "case": name,
                "trials": n_trials,
                "median_s": float(np.median(times[name])),
                "trials_per_s": rate[name],
                "speedup": rate[name] / rate["local1"],
                "same_results": same[name],
                "cpu_ms_per_trial": float(np.median(cpu_ms[name])),
                "cores_used": float(np.median(cores[name])),
                "load_median": float(np.median(loads[name])),
            }
        )
    for name, ms in overhead.items():
        records.append(
            {
                "case": f"overhead_{name}",
                "trials": n_noop if name in ("local", "ray") else n_payload,
                "overhead_ms": ms,
                "load_median": float(np.median(overhead_loads[name])),
            }
        )
    columns = ["case", "trials", "median_s", "trials_per_s", "speedup", "same_results"]
    columns += ["cpu_ms_per_trial", "cores_used"]
    what = "pendulum demonstrations" if args.trial == "demo" else "learned pendulum skill"
    print_table(records[:3], [*columns, "load_median"], title=f"\nTrials ({what})")
    print_table(
        records[3:],
        ["case", "trials", "overhead_ms", "load_median"],
        title=f"\nOverhead per job (ms; payload cases carry {PAYLOAD_MB} MB)",
    )
    summary = {
        "trials_per_s_local1": rate["local1"],
        "trials_per_s_local2": rate["local2"],
        "trials_per_s_ray2": rate["ray2"],
        "speedup_local2": rate["local2"] / rate["local1"],
        "speedup_ray2": rate["ray2"] / rate["local1"],
        "cores_used_local1": float(np.median(cores["local1"])),
        "cores_used_local2": float(np.median(cores["local2"])),
        "cores_used_ray2": float(np.median(cores["ray2"])),
        "overhead_ms_local": overhead["local"],
        "overhead_ms_ray": overhead["ray"],
        "overhead_ms_local_payload": overhead["local_payload"],
        "overhead_ms_local_shared": overhead["local_shared"],
        "overhead_ms_ray_payload": overhead["ray_payload"],
        "overhead_ms_ray_shared": overhead["ray_shared"],
        "ray_init_s": ray_init_s,
        "same_results": all(same.values()),
        "loadavg_end": list(os.getloadavg()),
    }
    print(
        f"\nspeedup 1 -> 2 local workers: {summary['speedup_local2']:.2f}x, "
        f"Ray with 2 workers: {summary['speedup_ray2']:.2f}x; Ray start-up {ray_init_s:.1f} s; "
        f"load at the end {os.getloadavg()[0]:.2f} on {default_workers()} cores",
        flush=True,
    )
    if args.json:
        write_json(
            args.json,
            records,
            benchmark="scaling",
            trial=args.trial,
            n_trials=n_trials,
            repeats=repeats,
            **summary,
        )
    return 0 if summary["same_results"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
