"""``compskill net validate|show|export|import``: work with skill files (adaptive Petri nets).

SKILL is a skill file (YAML) or the name of a built-in skill (``nunchaku_flip``,
``pendulum_swingup``).

* ``net validate SKILL``: exit 0 with one line when valid (structural doubts, such as a dead-end
  place, are printed as warnings on stderr); exit 2 listing every problem.
* ``net show SKILL``: tables of the places and transitions (lambda, condition, policy).
* ``net export SKILL --format pnml|dot|png -o OUT``: write the net; nothing is written when the
  skill is invalid (exit 2).
* ``net import NET.pnml -o SKILL.yaml``: read a PNML P/T net, print the defaults applied, write
  the skill file.

Exit status: 0 success, 2 invalid input or a refused output (it exists and ``--force`` is not
given), as the other commands.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from compskill.cli._paths import blocked_by_file

__all__ = ["format_table", "register", "resolve_skill"]

FORMATS = ("pnml", "dot", "png")


def format_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A plain-text table with a header rule; cells are converted with ``str``."""
    cells = [[str(c) for c in row] for row in rows]
    widths = [max([len(h), *(len(r[i]) for r in cells)]) for i, h in enumerate(headers)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    lines = [fmt.format(*headers).rstrip(), "  ".join("-" * w for w in widths)]
    lines += [fmt.format(*r).rstrip() for r in cells]
    return "\n".join(lines)


def resolve_skill(text: str) -> Path:
    """The path of SKILL: an existing file, else a built-in skill of that name.

    Raises
    ------
    FileNotFoundError
        If it is neither.
    """
    from compskill.learning.tasks import skill_file, skill_names

    path = Path(text)
    if path.is_file():
        return path
    if path.is_dir():
        raise FileNotFoundError(f"skill file not found: {text} is a directory")
    if text in skill_names():
        return skill_file(text)
    raise FileNotFoundError(
        f"skill file not found: {text} (built-in skills: {', '.join(skill_names())})"
    )


def _load(text: str) -> Any:
    """Load SKILL; print the problems and return None when it cannot be loaded."""
    from compskill.petri import SkillFileError, load_skill

    try:
        return load_skill(resolve_skill(text))
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
    except SkillFileError as exc:
        print(f"error: {exc}", file=sys.stderr)
    return None


def _refuse_existing(out: Path, force: bool) -> bool:
    if out.exists() and (out.is_dir() or not force):
        why = "is a directory" if out.is_dir() else "exists (use --force to overwrite)"
        print(f"error: --output: {out} {why}", file=sys.stderr)
        return True
    return False


def _unwritable(out: Path, exc: OSError) -> int:
    blocked = blocked_by_file(out)
    why = f"{blocked} is a file, not a folder" if blocked else exc.strerror or str(exc)
    print(f"error: --output: cannot write {out}: {why}", file=sys.stderr)
    return 2


def register(subparsers: Any) -> None:
    """Add the ``net`` command group to ``subparsers``."""
    p = subparsers.add_parser(
        "net", help="validate, show, export and import skill files (adaptive Petri nets)"
    )
    sub = p.add_subparsers(dest="net_command", metavar="ACTION", required=True)

    v = sub.add_parser("validate", help="check a skill file and list every problem")
    v.add_argument("skill", metavar="SKILL", help="skill file or built-in skill name")
    v.set_defaults(func=run_validate)

    s = sub.add_parser("show", help="print the places and transitions of a skill")
    s.add_argument("skill", metavar="SKILL", help="skill file or built-in skill name")
    s.set_defaults(func=run_show)

    e = sub.add_parser("export", help="write a skill as PNML, Graphviz DOT or PNG")
    e.add_argument("skill", metavar="SKILL", help="skill file or built-in skill name")
    e.add_argument("--format", "-f", choices=FORMATS, default=None, help="default: from OUT")
    e.add_argument("--output", "-o", type=Path, required=True, help="file to write")
    e.add_argument("--force", action="store_true", help="overwrite an existing output file")
    e.set_defaults(func=run_export)

    i = sub.add_parser("import", help="read a PNML P/T net into a skill file")
    i.add_argument("pnml", metavar="NET.pnml", type=Path, help="PNML file")
    i.add_argument("--output", "-o", type=Path, required=True, help="skill file to write")
    i.add_argument("--force", action="store_true", help="overwrite an existing output file")
    i.set_defaults(func=run_import)


def run_validate(args: argparse.Namespace) -> int:
    """``net validate``: 0 when valid, 2 otherwise."""
    skill = _load(args.skill)
    if skill is None:
        return 2
    from compskill.petri import skill_warnings

    net = skill.net
    warnings = skill_warnings(skill)
    print(
        f"OK: {skill.name}: {net.n_places} places, {net.n_transitions} transitions, "
        f"{len(skill.state_names)} state and {len(skill.control_names)} control variables "
        f"({skill.source})" + (f", {len(warnings)} warnings" if warnings else "")
    )
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    return 0


def run_show(args: argparse.Namespace) -> int:
    """``net show``: the summary tables."""
    skill = _load(args.skill)
    if skill is None:
        return 2
    net = skill.net
    m0 = net.initial_marking
    print(f"{skill.name}: {skill.description}".rstrip(": "))
    print(f"state ({len(skill.state_names)}): {', '.join(skill.state_names)}")
    print(f"control ({len(skill.control_names)}): {', '.join(skill.control_names)}\n")
    rows = [
        (p, int(m0[i]), net.place_info(p).role, net.place_info(p).description)
        for i, p in enumerate(net.places)
    ]
    print(format_table(("place", "tokens", "role", "description"), rows) + "\n")
    rows = []
    for t in net.transitions:
        info = net.transition_info(t)
        ends = [f"{info.duration:g} s"] if info.duration is not None else []
        if info.termination is not None:
            ends.append(f"until {info.termination.describe()}")
        rows.append(
            (
                t,
                " ".join(net.inputs(t)) + " -> " + " ".join(net.outputs(t)),
                f"{net.fire_prob(t):.3g}",
                net.condition(t).describe(),
                f"{info.policy} ({info.form})",
                " or ".join(ends) or "instant",
                info.priority,
            )
        )
    headers = ("transition", "arcs", "lambda", "condition", "policy", "action", "prio")
    print(format_table(headers, rows))
    if net.audit:
        print(f"\naudit log: {len(net.audit)} adaptations")
    return 0


def run_export(args: argparse.Namespace) -> int:
    """``net export``: write PNML, DOT or PNG; nothing on an invalid skill."""
    from compskill.petri import SkillFileError
    from compskill.petri.draw import write_png
    from compskill.petri.export import write_dot, write_pnml

    fmt = args.format or args.output.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        print(
            f"error: --format: must be one of {list(FORMATS)} (or an OUT ending in one), "
            f"got {fmt or args.output.name!r}",
            file=sys.stderr,
        )
        return 2
    skill = _load(args.skill)
    if skill is None:
        return 2
    if _refuse_existing(args.output, args.force):
        return 2
    writer = {"pnml": write_pnml, "dot": write_dot, "png": write_png}[fmt]
    try:
        writer(skill, args.output)
    except SkillFileError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file where a folder of the path should be, no permission
        return _unwritable(args.output, exc)
    print(f"wrote {fmt.upper()} of {skill.name} -> {args.output}")
    return 0


def run_import(args: argparse.Namespace) -> int:
    """``net import``: PNML to a skill file, printing the defaults applied."""
    from compskill.petri import SkillFileError, save_skill
    from compskill.petri.export import read_pnml

    try:
        skill, defaults = read_pnml(args.pnml)
    except (FileNotFoundError, SkillFileError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if _refuse_existing(args.output, args.force):
        return 2
    try:
        save_skill(skill, args.output)
    except SkillFileError as exc:  # a net that imports but would not load back as a file
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        return _unwritable(args.output, exc)
    for msg in defaults:
        print(f"default: {msg}")
    print(
        f"imported {skill.name}: {skill.net.n_places} places, {skill.net.n_transitions} "
        f"transitions, {len(defaults)} defaults applied -> {args.output}"
    )
    return 0
