"""``compskill filter IN.csv --rate-in HZ --delay SECONDS --rate-out HZ -o OUT.csv``.

Filters a motion capture recorded by a slow or delayed device (e.g. a camera at 30 Hz whose
image processing takes a frame) with the dual-rate Kalman filter of
:mod:`compskill.filtering`: each output row holds the estimate of the motion at that row's time
from the samples arrived by then, plus a ``<name>_d1`` velocity column per channel. The work is
done by :func:`compskill.filtering.filter_csv`; see :mod:`compskill.filtering.samples` for the
timing rules (any delay >= 0; arrivals may be irregular and off the output grid).

An output of more than :data:`~compskill.filtering.files.MAX_CSV_VALUES` numbers (1 M: e.g. one
minute of 8 channels at 1 kHz) is refused unless ``--large`` is given: writing numbers as text
is the slow part (about 3 s a million on the development machine), and a small input must not
start a long job unasked.

Exit status 0 on success, 2 for a bad input file (the message names the file, line and
column), unusable rates, an output that exists without ``--force`` or one that cannot be
written (a file or a folder this user may not write in on its path). Nothing is written on
error.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from compskill.cli._paths import output_problem
from compskill.filtering import filter_csv
from compskill.filtering.files import MAX_CSV_VALUES

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``filter`` command to ``subparsers``."""
    p = subparsers.add_parser(
        "filter",
        help="delay-compensated position and velocity from a slow motion capture (CSV)",
        description=(
            "Estimate each channel's position and velocity at --rate-out from samples that "
            "arrive at --rate-in, each measuring the motion --delay seconds before it arrived. "
            "IN has a column 't' (arrival times, seconds) and one column per channel."
        ),
    )
    p.add_argument("input", metavar="IN.csv", help="capture file")
    p.add_argument("-o", "--output", metavar="OUT.csv", required=True, help="output file")
    p.add_argument("--rate-in", type=float, required=True, metavar="HZ", help="sampling rate")
    p.add_argument(
        "--delay",
        type=float,
        required=True,
        metavar="SECONDS",
        help="measurement delay: each sample measures the motion this long before it arrived",
    )
    p.add_argument(
        "--rate-out", type=float, default=1000.0, metavar="HZ", help="output rate (default 1000)"
    )
    p.add_argument(
        "--order", type=int, default=3, metavar="R", help="Taylor model order r (default 3)"
    )
    p.add_argument(
        "--meas-std",
        type=float,
        default=1e-3,
        metavar="STD",
        help="measurement noise std in the channels' units (default 1e-3)",
    )
    p.add_argument("--q", type=float, default=None, help="initial input intensity q")
    p.add_argument("--q-min", type=float, default=None, help="lower bound for the adapted q")
    p.add_argument("--q-max", type=float, default=None, help="upper bound for the adapted q")
    p.add_argument(
        "--fixed-q", action="store_true", help="keep q at its initial value (no adaptation)"
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument(
        "--large",
        action="store_true",
        help=f"write an output of more than {MAX_CSV_VALUES:,} numbers (refused by default: "
        "about 3 s a million numbers on a slow machine)",
    )
    p.add_argument(
        "--smooth",
        action="store_true",
        help="offline RTS smoothing (each row uses all samples, not only those arrived by then)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``compskill filter``; return the exit status (2 for bad input; nothing written)."""
    out_path, in_path = Path(args.output), Path(args.input)
    if in_path.exists() and out_path.exists() and out_path.resolve() == in_path.resolve():
        print(f"compskill filter: error: --output: {out_path} is the input file", file=sys.stderr)
        return 2
    if out_path.is_dir():
        print(f"compskill filter: error: --output: {out_path} is a directory", file=sys.stderr)
        return 2
    if out_path.exists() and not args.force:
        print(
            f"compskill filter: error: --output: {out_path} exists (use --force to overwrite)",
            file=sys.stderr,
        )
        return 2
    problem = output_problem(out_path)
    if problem is not None:  # a file or a locked folder on the path: refused before filtering
        print(f"compskill filter: error: --output: {problem}", file=sys.stderr)
        return 2
    try:
        out = filter_csv(
            args.input,
            args.output,
            rate_in=args.rate_in,
            delay=args.delay,
            rate_out=args.rate_out,
            order=args.order,
            meas_std=args.meas_std,
            q=args.q,
            q_min=args.q_min,
            q_max=args.q_max,
            adaptive=not args.fixed_q,
            smooth=args.smooth,
            max_values=None if args.large else MAX_CSV_VALUES,
        )
    except (OSError, ValueError, TypeError, FloatingPointError) as exc:
        print(f"compskill filter: error: {exc}", file=sys.stderr)
        return 2
    n_out, n_ch = out.x.shape[:2]
    print(f"wrote {args.output}: {n_out} rows x {n_ch} channels at {args.rate_out:g} Hz")
    return 0
