"""``compskill data``: demonstrations in and out of the field's dataset formats.

* ``compskill data export DEMOS.h5 --format minari|lerobot|robomimic -o OUT``
* ``compskill data import IN --format minari|lerobot|robomimic --task TASK -o DEMOS.h5``
* ``compskill data from-capture CAPTURE.csv [...] --rate-in HZ --delay S --labels LABELS.yaml
  --task TASK -o DEMOS.h5``

The formats are :mod:`compskill.data.formats`'s; a capture and its labels file are described in
:mod:`compskill.data.capture`. Exit status 0 on success, 2 for bad input (the message names the
file and the field: a dataset of another task, missing features, a wrong rate), an output that
exists without ``--force`` or cannot be written. Nothing is written on error.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from compskill.cli._paths import output_problem
from compskill.data.formats import FORMATS

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``data`` command group to ``subparsers``."""
    p = subparsers.add_parser(
        "data",
        help="export, import and build demonstration files (Minari, LeRobot, robomimic, capture)",
        description="Demonstrations in and out of Minari, LeRobotDataset v3 and robomimic, "
        "and from a mentor's recorded motion capture.",
    )
    sub = p.add_subparsers(dest="data_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda args: (p.print_help(sys.stderr), 2)[1])

    ex = sub.add_parser("export", help="write a demonstration file in another format")
    ex.add_argument("demos", metavar="DEMOS.h5", help="compskill demonstration file")
    ex.add_argument("--format", choices=FORMATS, required=True)
    ex.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        required=True,
        help="minari: the datasets' root (MINARI_DATASETS_PATH), the dataset goes to "
        "OUT/DATASET_ID; lerobot: the dataset's root folder; robomimic: the HDF5 file",
    )
    ex.add_argument(
        "--dataset-id",
        default=None,
        metavar="ID",
        help="minari only: the dataset's id (default compskill/<task>-demos-v0)",
    )
    ex.add_argument("--force", action="store_true", help="replace an existing output")
    ex.set_defaults(func=run_export)

    im = sub.add_parser("import", help="read a dataset of another format into compskill's")
    im.add_argument(
        "input",
        metavar="IN",
        help="minari: the dataset's folder (ROOT/DATASET_ID); lerobot: its root; robomimic: "
        "the HDF5 file",
    )
    im.add_argument("--format", choices=FORMATS, required=True)
    im.add_argument("--task", required=True, help="the task the demonstrations are of")
    im.add_argument("-o", "--output", metavar="DEMOS.h5", required=True)
    im.add_argument("--force", action="store_true", help="replace an existing output")
    im.set_defaults(func=run_import)

    cap = sub.add_parser(
        "from-capture",
        help="a demonstration file from motion captures (the paper's predictive filter)",
        description="Filter each capture (a 't' column of arrival times and one column per "
        "channel) to the task's control rate, map its channels to the task's state and "
        "control names and label it, all as LABELS.yaml says (compskill.data.capture).",
    )
    cap.add_argument("captures", nargs="+", metavar="CAPTURE.csv")
    cap.add_argument("--rate-in", type=float, required=True, metavar="HZ")
    cap.add_argument(
        "--delay", type=float, required=True, metavar="S", help="each sample's measurement delay"
    )
    cap.add_argument("--labels", required=True, metavar="LABELS.yaml")
    cap.add_argument("--task", required=True)
    cap.add_argument("-o", "--output", metavar="DEMOS.h5", required=True)
    cap.add_argument(
        "--causal",
        action="store_true",
        help="keep the causal (live) estimates; default: RTS-smoothed, from all samples",
    )
    cap.add_argument("--order", type=int, default=3, help="Taylor model order (default 3)")
    cap.add_argument(
        "--meas-std",
        type=float,
        default=1e-3,
        help="measurement noise of the channels LABELS.yaml's meas_std leaves out (default 1e-3)",
    )
    cap.add_argument("--force", action="store_true", help="replace an existing output")
    cap.set_defaults(func=run_from_capture)


def _fail(command: str, message: object) -> int:
    print(f"compskill data {command}: error: {message}", file=sys.stderr)
    return 2


def _output_ok(command: str, out: Path, force: bool, inputs: list[Path]) -> int | None:
    for path in inputs:
        if path.exists() and out.exists() and out.resolve() == path.resolve():
            return _fail(command, f"--output: {out} is the input file {path}")
    if out.exists() and not force:
        return _fail(command, f"--output: {out} exists (use --force to overwrite)")
    problem = output_problem(out)
    if problem is not None:
        return _fail(command, f"--output: {problem}")
    return None


def run_export(args: argparse.Namespace) -> int:
    """``compskill data export``."""
    from compskill.data import load_demos
    from compskill.data.formats import export_demos

    out = Path(args.output)
    # (an existing output: each format's own rule, --force checked by export_demos)
    refused = _output_ok("export", out, True, [Path(args.demos)])
    if refused is not None:
        return refused
    try:
        demos = load_demos(args.demos)
        path = export_demos(demos, args.format, out, force=args.force, dataset_id=args.dataset_id)
    except (OSError, ValueError, TypeError, ImportError) as exc:
        return _fail("export", exc)
    print(f"wrote {len(demos)} demonstrations of {demos.task!r} as {args.format} to {path}")
    if args.format == "minari":
        from compskill.data.minari_format import default_dataset_id

        dataset_id = args.dataset_id or default_dataset_id(demos.task)
        print(
            f'load: MINARI_DATASETS_PATH={out} python -c "import minari; '
            f"minari.load_dataset('{dataset_id}')\""
        )
    return 0


def run_import(args: argparse.Namespace) -> int:
    """``compskill data import``."""
    from compskill.data.formats import import_demos

    out = Path(args.output)
    refused = _output_ok("import", out, args.force, [Path(args.input)])
    if refused is not None:
        return refused
    try:
        demos = import_demos(args.input, args.format, task=args.task)
        demos.save(out)
    except (OSError, ValueError, TypeError, ImportError) as exc:
        return _fail("import", exc)
    print(f"wrote {len(demos)} demonstrations of {demos.task!r} to {out}")
    return 0


def run_from_capture(args: argparse.Namespace) -> int:
    """``compskill data from-capture``."""
    from compskill.data.capture import demos_from_capture

    out = Path(args.output)
    inputs = [Path(p) for p in args.captures] + [Path(args.labels)]
    refused = _output_ok("from-capture", out, args.force, inputs)
    if refused is not None:
        return refused
    try:
        demos = demos_from_capture(
            args.captures,
            args.labels,
            args.task,
            rate_in=args.rate_in,
            delay=args.delay,
            smooth=not args.causal,
            order=args.order,
            meas_std=args.meas_std,
        )
        demos.save(out)
    except (OSError, ValueError, TypeError, ImportError) as exc:
        return _fail("from-capture", exc)
    ok = sum(d.success for d in demos)
    print(f"wrote {len(demos)} demonstrations of {demos.task!r} ({ok} successful) to {out}")
    return 0
