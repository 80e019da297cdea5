"""Trials per second on each backend of :func:`compskill.parallel.map_jobs`, and its overhead.

A *trial* here is one pendulum swing-up demonstration,
:func:`compskill.mentors.pendulum.demonstrate` with its own seed: a MuJoCo rollout at 1 kHz of
2-5 s of simulated time with the mentor's controller in the loop, which costs about what a
practice trial of a learned skill costs (``compskill.learning.trials.run_trial`` needs a learned
skill's payload, which takes minutes to build, so it is not used here). The trials of a batch are
independent jobs, the workload of learning from evaluation and of recording.

Cases, each timed over ``--repeats`` repeats taken in turn (so that a change of the machine's
load affects every case alike), reported as medians:

* ``local1``: :class:`~compskill.parallel.LocalExecutor` with 1 worker (in this process);
* ``local2``: a local process pool of 2 workers (started for each batch, as ``map_jobs`` does);
* ``ray2``: :class:`~compskill.parallel.RayExecutor` on a local Ray instance with 2 CPUs
  (started once before the timings; ``ray_init_s`` is its start-up time).

``speedup_local2`` and ``speedup_ray2`` are trial rates relative to ``local1``. The overhead per
job is the time of a batch of trivial jobs (each returns its argument) divided by the number of
jobs, pool start-up included; ``overhead_ms_*_payload`` repeat it with an 8 MB array that every
job needs, once inside every job and once as ``shared=`` (sent to each worker once). Every case
checks that its results equal ``local1``'s. The load average (``os.getloadavg``) is recorded
before and after each case, since other work on the machine slows every case.

Run: ``python benchmarks/bench_scaling.py [--quick] [--json OUT] [--trials N] [--repeats R]``.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from compskill.mentors.pendulum import demonstrate
from compskill.parallel import JobExecutor, LocalExecutor, RayExecutor, default_workers, map_jobs

PAYLOAD_MB = 8


def trial(seed: int) -> tuple[int, bool, float, int]:
    """One trial: a pendulum demonstration; returns what identifies its outcome."""
    demo = demonstrate(seed)
    return demo.seed, bool(demo.success), float(demo.score), int(demo.n_steps)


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
    parser.add_argument("--trials", type=int, default=None, help="trials per batch (default 16)")
    parser.add_argument("--repeats", type=int, default=None, help="repeats (default 3)")
    parser.add_argument("--jobs", type=int, default=None, help="trivial jobs per batch (400)")
    args = parser.parse_args(argv)
    n_trials = args.trials or (4 if args.quick else 16)
    repeats = args.repeats or (1 if args.quick else 3)
    n_noop = args.jobs or (50 if args.quick else 400)
    n_payload = 20 if args.quick else 100
    seeds = list(range(1000, 1000 + n_trials))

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
    map_jobs(trial, seeds[:2], executor=ray_ex)
    executors: dict[str, JobExecutor] = {
        "local1": LocalExecutor(1),
        "local2": LocalExecutor(2),
        "ray2": ray_ex,
    }
    reference = map_jobs(trial, seeds, workers=1)

    times: dict[str, list[float]] = {name: [] for name in executors}
    loads: dict[str, list[float]] = {name: [] for name in executors}
    same = dict.fromkeys(executors, True)
    for _ in range(repeats):
        for name, ex in executors.items():
            elapsed, out, l0, l1 = _time(lambda ex=ex: map_jobs(trial, seeds, executor=ex))
            times[name].append(elapsed)
            loads[name] += [l0, l1]
            same[name] &= out == reference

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
    print_table(records[:3], [*columns, "load_median"], title="\nTrials (pendulum demos)")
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
            n_trials=n_trials,
            repeats=repeats,
            **summary,
        )
    return 0 if summary["same_results"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
