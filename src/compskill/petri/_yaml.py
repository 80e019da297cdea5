"""A YAML loader that stops composing a document at a node count and a depth.

PyYAML's ``SafeLoader`` builds the whole node graph of a document before anything can look at
it, in pure Python: a 1 MB skill file of small nodes took 10-70 s and hundreds of MB to reach
the node limit check (measured in ``benchmarks/bench_hostile_input.py``). :class:`BoundedLoader`
counts the nodes as it composes them and raises :class:`YAMLLimitError` at the first node over
``max_nodes`` or ``max_depth``, and scans with libyaml (``yaml.CParser``, which PyYAML's wheels
include) when it is there: about 2 s for 100,000 nodes on a 2-core machine, whatever the file's
size. The composer, resolver and constructor stay PyYAML's own, so a document loads to the same
objects as with ``yaml.safe_load``; only the scanner's error messages are libyaml's wording.

Aliases are counted once each, as written; what they expand to is checked on the composed graph
(``compskill.petri.definition``).
"""

from __future__ import annotations

import re
from typing import Any

from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.error import MarkedYAMLError
from yaml.resolver import Resolver

try:
    from yaml.cyaml import CParser as _Parser

    LIBYAML = True
except ImportError:  # pragma: no cover - PyYAML built without libyaml
    from yaml.parser import Parser
    from yaml.reader import Reader
    from yaml.scanner import Scanner

    class _Parser(Reader, Scanner, Parser):  # type: ignore[no-redef]
        def __init__(self, stream: str) -> None:
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)

    LIBYAML = False

__all__ = ["LIBYAML", "BoundedLoader", "YAMLLimitError"]

_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")


class YAMLLimitError(Exception):
    """A document over the loader's node count or depth; ``problem`` says which, and where."""

    def __init__(self, problem: str) -> None:
        super().__init__(problem)
        self.problem = problem


class _BoundedComposer(Composer):
    max_nodes: int
    max_depth: int
    n_nodes: int
    depth: int

    def compose_node(self, parent: Any, index: Any) -> Any:
        self.n_nodes += 1
        if self.n_nodes > self.max_nodes:
            line = self.peek_event().start_mark.line + 1
            raise YAMLLimitError(
                f"(top level): more than {self.max_nodes:,} nodes (the limit is reached at "
                f"line {line:,})"
            )
        self.depth += 1
        if self.depth > self.max_depth:
            line = self.peek_event().start_mark.line + 1
            raise YAMLLimitError(
                f"(top level): nested deeper than {self.max_depth} levels (at line {line:,})"
            )
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


class BoundedLoader(_BoundedComposer, _Parser, SafeConstructor, Resolver):
    """``yaml.SafeLoader`` that refuses a document of more than ``max_nodes`` nodes or nested
    deeper than ``max_depth``, while composing it.

    Parameters
    ----------
    stream : str
        The document.
    max_nodes : int
        The most nodes (scalars, sequences, mappings, aliases) the document may hold.
    max_depth : int
        The deepest nesting of collections it may have (a scalar at the top level is depth 1).

    Raises
    ------
    YAMLLimitError
        From ``get_single_node`` at the first node over a limit.
    yaml.YAMLError
        For text that is not YAML.
    """

    def __init__(self, stream: str, *, max_nodes: int, max_depth: int) -> None:
        _Parser.__init__(self, stream)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self.max_nodes, self.max_depth = int(max_nodes), int(max_depth)
        self.n_nodes = self.depth = 0
        self._text = stream

    def get_single_node(self) -> Any:
        try:
            return super().get_single_node()
        except MarkedYAMLError as exc:
            if LIBYAML:
                _name_the_character(exc, self._text)
            raise


def _name_the_character(exc: MarkedYAMLError, text: str) -> None:
    """Add the character at the problem's mark to a libyaml message ("found character that
    cannot start any token": PyYAML's own scanner names it, libyaml does not)."""
    mark = exc.problem_mark
    if mark is None or not exc.problem:
        return
    lines = _BREAK.split(text, maxsplit=mark.line + 1)
    if mark.line < len(lines) and mark.column < len(lines[mark.line]):
        exc.problem += f" (the character there is {lines[mark.line][mark.column]!r})"
