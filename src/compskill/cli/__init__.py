"""The ``compskill`` command.

Each command group lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` (a callable taking the parsed
arguments and returning the exit status). Add a group by listing its module in ``_COMMANDS``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from compskill import __version__

__all__ = ["build_parser", "main"]

# Command modules, in the order they appear in ``compskill --help``.
_COMMANDS: tuple[str, ...] = ("demo", "record", "data", "learning", "filter", "net", "net_demo")


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every command group registered."""
    parser = argparse.ArgumentParser(
        prog="compskill",
        description="Robot composite skill learning from definition, demonstration and evaluation.",
    )
    parser.add_argument("--version", action="version", version=f"compskill {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMANDS:
        module = importlib.import_module(f"compskill.cli.{name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``compskill`` command; return its exit status."""
    # Offscreen rendering (videos) without a display: ``import compskill`` chose EGL there.
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return 2
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
