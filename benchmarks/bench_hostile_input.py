"""Hostile inputs of up to 10 MB through the CLI: is each accepted or refused within 10 s and 1 GB?

Issue 17's target: *any input of at most 10 MB is accepted or refused within 10 s and 1 GB of
memory*. The script generates, deterministically and into a temporary folder, inputs of every
kind a user hands compskill (see :mod:`_hostile_inputs`: skill YAML, PNML, HDF5
demonstrations, CSV captures, run folders, the learner's ``--config``), plus every case of the
committed corpus ``tests/hostile/`` when its manifest exists, and runs each through the command
that reads it (``compskill net validate``, ``net import``, ``learn`` with ``--max-trials 0``,
``filter``, ``run``, ``learn --resume``), each in a fresh subprocess in its own session.

Measured per case, the median over ``--repeats``:

* ``seconds``: wall time from start to exit of the subprocess (Python start-up and imports
  included: about 0.7 s for ``net``, 3 s for ``learn`` on an idle machine); ``cpu_s``: the
  CPU time it used (user + system, its own and its reaped children's), which the machine's
  other work changes less; ``load`` (in the JSON): the 1-minute load average at its start;
* ``peak_mib``: the largest resident set of the case, the greater of its ``ru_maxrss``
  (``os.wait4`` in a small launcher process the case is forked from: exact, the largest single
  process of the tree) and the sum of the tree's resident sets sampled from ``/proc`` every
  20 ms (catches worker processes; psutil is not needed);
* the exit code and the verdict: ``accepted`` (0), ``refused`` (non-zero, with no traceback
  and none of the case's outputs written), ``traceback``, ``wrote`` (refused but left an
  output), ``timeout`` (killed after ``--timeout`` s) or ``memory`` (killed above
  ``--kill-mib``, so that a runaway case cannot take the machine's memory).

A case is within the target when its verdict is ``accepted`` or ``refused``, its time at most
10 s and its peak at most 1 GiB. The ``reference`` cases are ordinary inputs (the built-in
skill, a small recorded set, a learned run folder), for what each command costs anyway; the
worst case and ``all_within_target`` are over the other cases. The JSON file (``--out``,
default ``benchmarks/results/hostile_input.json``) holds every record, the worst time and
memory with their cases, ``all_within_target`` and the cases over the target.

Run: ``python benchmarks/bench_hostile_input.py [--quick] [--out OUT] [--cases SUBSTR]
[--repeats R] [--size-mib S] [--timeout S] [--keep DIR]``.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from _hostile_inputs import CHEAP_CONFIG, GENERATORS, Case, Inputs

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 10.0
TARGET_MIB = 1024.0
MANIFEST = ROOT / "tests" / "hostile" / "cases.yaml"
_PAGE_MIB = os.sysconf("SC_PAGE_SIZE") / 2**20


# A small launcher between this script and each case: a process forked from a large one
# reports the parent's resident set as its own ru_maxrss (the kernel keeps the high-water mark
# of the address space it replaced at exec), so each case is forked from this lean process
# instead, which waits for it and writes the case's exit status and ru_maxrss (KiB).
_LAUNCHER = """
import os, sys
pid = os.fork()
if pid == 0:
    os.execv(sys.executable, [sys.executable, *sys.argv[2:]])
_, status, usage = os.wait4(pid, 0)
with open(sys.argv[1], "w") as fh:
    fh.write(f"{status} {usage.ru_maxrss} {usage.ru_utime + usage.ru_stime}")
"""


def _session(sid: int) -> list[tuple[int, int]]:
    """(pid, resident pages) of every process in session ``sid`` (a case's process tree)."""
    out = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/stat", "rb") as fh:
                fields = fh.read().rsplit(b")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid:  # the fields after the name: state ppid pgrp session ...
            out.append((int(entry.name), int(fields[21])))
    return out


def _kill_session(sid: int) -> int:
    """Kill what is left of session ``sid``; return how many processes were left."""
    left = _session(sid)
    for pid, _ in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return len(left)


def run_once(case: Case, cwd: Path, timeout: float, kill_mib: float) -> dict[str, Any]:
    """Run ``case`` once in a fresh subprocess; return its measurements."""
    for out in case.writes:  # what an earlier repeat wrote
        if Path(out).is_dir():
            shutil.rmtree(out)
        with contextlib.suppress(NotADirectoryError):  # an output through a file (corpus)
            Path(out).unlink(missing_ok=True)
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1"}
    # beside the case's folder, not in it (a corpus case checks that nothing is written there)
    stem = Path(tempfile.gettempdir()) / "compskill_hostile_{}".format(
        re.sub(r"[^A-Za-z0-9_.-]", "_", case.name)
    )
    err_path, usage_path = stem.with_suffix(".stderr"), stem.with_suffix(".rusage")
    usage_path.unlink(missing_ok=True)
    cmd = [sys.executable, "-I", "-S", "-c", _LAUNCHER, str(usage_path), "-m", "compskill"]
    load = os.getloadavg()[0]
    with open(err_path, "wb") as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [*cmd, *case.argv],
            cwd=cwd,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,
        )
        tree_peak, killed = 0.0, ""
        try:
            while proc.poll() is None:
                pages = sum(n for pid, n in _session(proc.pid) if pid != proc.pid)
                tree_peak = max(tree_peak, pages * _PAGE_MIB)
                elapsed = time.perf_counter() - t0
                if not killed and (elapsed > timeout or tree_peak > kill_mib):
                    killed = "timeout" if elapsed > timeout else "memory"
                    _kill_session(proc.pid)
                time.sleep(0.02)
        except BaseException:  # interrupted: leave no case running
            _kill_session(proc.pid)
            raise
        seconds = time.perf_counter() - t0
    left = _kill_session(proc.pid)
    if usage_path.exists():
        status, maxrss, cpu = usage_path.read_text().split()
        usage_path.unlink()
        rc, maxrss, cpu_s = os.waitstatus_to_exitcode(int(status)), int(maxrss), float(cpu)
    else:  # the launcher was killed with the case
        rc, maxrss, cpu_s = -9, 0, float("nan")
    stderr = err_path.read_text(errors="replace")
    err_path.unlink()
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    wrote = [w for w in case.writes if Path(w).exists()]
    if killed:
        verdict = killed
    elif "Traceback (most recent call last)" in stderr or rc < 0:
        verdict = "traceback"
    elif rc == 0:
        verdict = "accepted"
    else:
        verdict = "wrote" if wrote else "refused"
    return {
        "exit_code": rc,
        "verdict": verdict,
        "seconds": seconds,
        "cpu_s": cpu_s,
        "load": load,
        "peak_mib": max(maxrss / 1024, tree_peak),
        "maxrss_mib": maxrss / 1024,
        "tree_peak_mib": tree_peak,
        "left_behind": left,
        "wrote": wrote,
        "message": (lines[-1] if lines else "")[:300],
    }


def measure(case: Case, cwd: Path, repeats: int, timeout: float, kill_mib: float) -> dict:
    """Median time and memory of ``repeats`` runs of ``case`` (the first run's verdict)."""
    runs = [run_once(case, cwd, timeout, kill_mib) for _ in range(repeats)]
    rec = {**asdict(case), **runs[0]}
    rec["size_mib"] = case.size / 2**20
    rec["seconds"] = statistics.median(r["seconds"] for r in runs)
    rec["cpu_s"] = statistics.median(r["cpu_s"] for r in runs)
    rec["peak_mib"] = statistics.median(r["peak_mib"] for r in runs)
    rec["seconds_all"] = [r["seconds"] for r in runs]
    rec["outcome"] = rec["verdict"]
    rec["within_target"] = bool(
        rec["verdict"] in ("accepted", "refused")
        and all(r["verdict"] == rec["verdict"] for r in runs)
        and rec["seconds"] <= TARGET_S
        and rec["peak_mib"] <= TARGET_MIB
    )
    rec["as_expected"] = case.expect == "either" or (
        (case.expect == "accept") == (rec["verdict"] == "accepted")
    )
    return rec


def _copy_in(source: Path, folder: Path) -> Path:
    target = folder / source.name
    if source.is_dir():
        shutil.copytree(source, target)
    else:
        shutil.copyfile(source, target)
    return target


def _size(path: Path) -> int:
    if path.is_dir():
        return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())
    return path.stat().st_size


def corpus_cases(root: Path, manifest: Path = MANIFEST) -> list[Case]:
    """The committed corpus's cases (``tests/hostile/cases.yaml``), or none without it.

    As ``tests/test_hostile_corpus.py`` runs them: each case's input (and its support files)
    copied into a folder of its own under ``root``, ``{input}`` in its arguments replaced by the
    copy's name; the command runs in that folder (see :attr:`Case.cwd`)."""
    if not manifest.is_file():
        return []
    import yaml

    cases = []
    for entry in yaml.safe_load(manifest.read_text())["cases"]:
        folder = root / "corpus" / entry["id"].replace("/", "__")
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        source = manifest.parent / entry["input"]
        name = _copy_in(source, folder).name
        for rel in entry.get("support", []):
            _copy_in(manifest.parent / rel, folder)
        argv = [a.replace("{input}", name) for a in entry["argv"]]
        writes = (
            [str(folder / entry["output"].replace("{input}", name))] if "output" in entry else []
        )
        expect = "accept" if entry["exit"] == 0 else "refuse"
        note = "xfail: " + entry["xfail"] if "xfail" in entry else ""
        cases.append(
            Case(
                f"corpus:{entry['id']}",
                "corpus",
                argv,
                _size(source),
                expect,
                writes,
                note,
                cwd=str(folder),
            )
        )
    return cases


def _prepare(root: Path, size: int) -> Inputs:
    """The valid files the cases start from: small demonstrations, a run folder learned from
    them without practice, and about ``size`` bytes of recorded demonstrations."""
    from compskill.tasks.pendulum.mentor import record_demos

    t0 = time.perf_counter()
    demos = root / "demos_small.h5"
    small = record_demos(12, 0, workers=2, progress=False)  # seed 0: the 11th one fails
    small.save(demos)
    run = root / "base.run"
    shutil.rmtree(run, ignore_errors=True)
    args = ["--task", "pendulum", "-o", str(run), "--max-trials", "0", "-w", "1", "--no-progress"]
    subprocess.run(
        [sys.executable, "-m", "compskill", "learn", "pendulum_swingup", str(demos), *args],
        check=True,
        capture_output=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    per_demo = demos.stat().st_size / len(small)
    n = max(2, int(size / per_demo * 0.97))
    recorded = root / "demos_recorded.h5"
    ds = record_demos(n, 1, workers=2, progress=False)
    while True:
        ds.save(recorded)
        if recorded.stat().st_size <= size or len(ds) <= 2:
            break
        ds.demos = ds.demos[:-1]
    print(f"prepared the valid inputs in {time.perf_counter() - t0:.1f} s", flush=True)
    return Inputs(root, size, demos, run, recorded)


def _reference_cases(inp: Inputs) -> list[Case]:
    """The valid inputs themselves: what each command costs on ordinary data (``ref_learn``
    with the default settings, ``ref_learn_cheap`` with those the HDF5 cases use)."""
    cheap = inp.path("cheap_learner.yaml")
    cheap.write_text(CHEAP_CONFIG)
    size = inp.demos.stat().st_size
    cases = [
        Case("ref_validate", "reference", ["net", "validate", "pendulum_swingup"], 0, "accept")
    ]
    for name, extra in (("ref_learn", []), ("ref_learn_cheap", ["--config", str(cheap)])):
        run = inp.path(f"{name}.run")
        argv = ["learn", "pendulum_swingup", str(inp.demos), "-o", str(run), "--task", "pendulum"]
        argv += ["--max-trials", "0", "-w", "1", "--no-progress", *extra]
        cases.append(Case(name, "reference", argv, size, "accept", [str(run)]))
    argv = ["run", str(inp.run), "--trials", "1", "--no-baseline", "-w", "1", "--no-progress"]
    return [*cases, Case("ref_run", "reference", argv, 0, "accept")]


COLUMNS = [
    "name",
    "kind",
    "size_mib",
    "exit_code",
    "outcome",
    "seconds",
    "cpu_s",
    "peak_mib",
    "within_target",
]


def main(argv: list[str] | None = None) -> int:
    parser = make_parser(__doc__.split("\n\n")[0])
    parser.add_argument("--out", dest="json", help="the same as --json")
    parser.set_defaults(json=str(ROOT / "benchmarks" / "results" / "hostile_input.json"))
    parser.add_argument("--cases", default=None, help="run only cases whose name contains this")
    parser.add_argument("--repeats", type=int, default=1, help="runs of each case (median)")
    parser.add_argument("--size-mib", type=float, default=None, help="input size (default 10)")
    parser.add_argument("--timeout", type=float, default=60.0, help="kill a case after S s")
    parser.add_argument("--kill-mib", type=float, default=4096.0, help="kill a case above this")
    parser.add_argument("--keep", default=None, help="generate the inputs into DIR and keep them")
    parser.add_argument("--no-corpus", action="store_true", help="skip tests/hostile/")
    args = parser.parse_args(argv)
    size_mib = args.size_mib or (1.0 if args.quick else 10.0)
    size = int(size_mib * 2**20)
    if args.keep:
        root = Path(args.keep)
        root.mkdir(parents=True, exist_ok=True)
        tmp = None
    else:
        tmp = tempfile.TemporaryDirectory(prefix="compskill_hostile_")
        root = Path(tmp.name)
    try:
        inp = _prepare(root, size)
        makers = [g for g in GENERATORS if args.cases is None or args.cases in g.__name__]
        cases = [c for c in _reference_cases(inp) if args.cases is None or args.cases in c.name]
        for make in makers:
            t0 = time.perf_counter()
            case = make(inp)
            print(
                f"made {case.name} ({case.size / 2**20:.2f} MiB) in "
                f"{time.perf_counter() - t0:.1f} s",
                flush=True,
            )
            cases.append(case)
        if not args.no_corpus:
            corpus = corpus_cases(root)
            cases += [c for c in corpus if args.cases is None or args.cases in c.name]
            print(
                f"corpus: {len(corpus)} cases from {MANIFEST}"
                if corpus
                else f"corpus: no {MANIFEST}, skipped",
                flush=True,
            )
        records = []
        for case in cases:
            cwd = Path(case.cwd) if case.cwd else root
            rec = measure(case, cwd, args.repeats, args.timeout, args.kill_mib)
            records.append(rec)
            print(
                f"{rec['name']:24s} {rec['outcome']:9s} rc={rec['exit_code']:<4d} "
                f"{rec['seconds']:6.2f} s {rec['peak_mib']:7.1f} MiB  {rec['message'][:90]}",
                flush=True,
            )
    finally:
        if tmp is not None:
            tmp.cleanup()
    print()
    print_table(records, COLUMNS, title=f"hostile inputs of up to {size_mib:g} MiB")
    # the target is the inputs'; the reference cases (ordinary inputs) show the commands' cost
    inputs = [r for r in records if r["kind"] != "reference"] or records
    worst_t = max(inputs, key=lambda r: r["seconds"])
    worst_m = max(inputs, key=lambda r: r["peak_mib"])
    failing = [r["name"] for r in inputs if not r["within_target"]]
    reference_over = [r["name"] for r in records if r not in inputs and not r["within_target"]]
    unexpected = [r["name"] for r in records if not r["as_expected"]]
    print(
        f"\nworst time {worst_t['seconds']:.2f} s ({worst_t['name']}), worst memory "
        f"{worst_m['peak_mib']:.0f} MiB ({worst_m['name']}); "
        f"{len(inputs) - len(failing)}/{len(inputs)} inputs within {TARGET_S:g} s and "
        f"{TARGET_MIB:g} MiB" + (f"; over: {', '.join(failing)}" if failing else "")
    )
    if reference_over:
        print(f"reference cases over the target: {', '.join(reference_over)}")
    if unexpected:
        print(f"not as expected (accepted a bad input or refused a good one): {unexpected}")
    write_json(
        args.json,
        records,
        target={"seconds": TARGET_S, "memory_mib": TARGET_MIB, "size_mib": size_mib},
        memory_measure="max(ru_maxrss of os.wait4, sum of the tree's /proc RSS every 20 ms)",
        repeats=args.repeats,
        worst_seconds=worst_t["seconds"],
        worst_seconds_case=worst_t["name"],
        worst_peak_mib=worst_m["peak_mib"],
        worst_peak_case=worst_m["name"],
        all_within_target=not failing,
        over_target=failing,
        reference_over_target=reference_over,
        not_as_expected=unexpected,
    )
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
