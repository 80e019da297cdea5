"""The mentor's skill file: a YAML definition of an adaptive Petri net (paper Section II-A).

Format (``format: compskill-skill``, ``format_version: 1``)::

    format: compskill-skill
    format_version: 1
    name: pendulum_swingup
    description: free text
    state: [cart_pos, cart_vel, pole_cos, pole_sin, pole_vel, effort]   # state vector names
    control: [force]                                                    # control vector names
    places:
      P0: {tokens: 1, description: at rest}           # role defaults to normal
      PF_success: {role: success}                     # terminal: success | failure
    transitions:
      t1:
        inputs: [P1]              # place names, or {place: weight}; weights default to 1
        outputs: [P1]
        policy: swing             # default: the transition's name
        form: reactive            # reactive | contextual
        fire_prob: 1.0            # lambda_i in [0, 1]
        condition: {kind: below, var: pole_cos, value: 0.85}     # default: always
        duration: 0.5             # seconds (optional)
        termination: {kind: above, var: pole_cos, value: 0.85}   # optional
        priority: 0               # conflict priority, higher first (see compskill.petri.apn)
        description: free text
    audit: []                     # adaptation records, written by compskill

Condition kinds: ``always``; ``above``/``below`` (``var``, ``value``); ``between`` (``var``,
``low``, ``high``); ``place_elapsed``/``skill_elapsed`` (``seconds``); ``all``/``any`` (``of``: a
list); ``not`` (``of``: one condition); ``prototype`` (``vars``, ``center``, ``tolerance``,
``n_samples``; learned by Eq. (4)). After an adaptation a saved file also holds
``initial_fire_prob`` (the reset value) where it differs from ``fire_prob``.

Loading validates everything and raises one :class:`SkillFileError` listing *every* problem,
each with the path of the bad field (``transitions.t2.fire_prob: must be in [0, 1], got 1.5``).
Saving validates first and writes atomically, so a bad skill never reaches the disk.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from compskill._io import atomic_write_text
from compskill.petri._schema import FORMAT, FORMAT_VERSION, net_from_dict, net_to_dict
from compskill.petri._yaml import BoundedLoader, YAMLLimitError
from compskill.petri.apn import AdaptivePetriNet
from compskill.petri.net import TransitionInfo

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "SkillDefinition",
    "SkillFileError",
    "check_skill_file",
    "dump_skill",
    "load_skill",
    "loads_skill",
    "loads_yaml",
    "read_utf8",
    "save_skill",
    "skill_from_dict",
    "skill_warnings",
]


class SkillFileError(ValueError):
    """A skill file (or dict) with problems; ``problems`` lists every one of them."""

    def __init__(self, problems: list[str], source: str = "skill") -> None:
        self.problems = list(problems)
        self.source = source
        n = len(self.problems)
        body = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{source}: {n} problem{'s' if n != 1 else ''}:\n{body}")


@dataclass(eq=False)
class SkillDefinition:
    """A skill: its adaptive Petri net plus the names around it.

    Parameters
    ----------
    name : str
        The skill's name.
    net : AdaptivePetriNet
        The net; it also holds the state names, place roles, per-transition metadata and the
        audit log.
    control_names : tuple of str
        Names of the control vector's components.
    description : str
        Free text.
    """

    name: str
    net: AdaptivePetriNet
    control_names: tuple[str, ...] = ()
    description: str = ""
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.net, AdaptivePetriNet):
            raise TypeError(f"net: expected an AdaptivePetriNet, got {type(self.net).__name__}")
        self.control_names = tuple(self.control_names)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state vector's components (``net.state_names``)."""
        return self.net.state_names

    def transition_info(self, transition: str) -> TransitionInfo:
        """Policy name, form, duration, termination, priority and description of ``transition``."""
        return self.net.transition_info(transition)

    def to_dict(self) -> dict[str, Any]:
        """The skill-file dict (what `save_skill` writes)."""
        return net_to_dict(self.net, self.name, self.description, list(self.control_names))

    def copy(self) -> SkillDefinition:
        """An independent copy (the net is copied)."""
        return SkillDefinition(
            self.name, self.net.copy(), self.control_names, self.description, self.source
        )

    def equals(self, other: object, *, audit: bool = True) -> bool:
        """Value equality (``audit=False`` ignores the audit logs)."""
        return (
            isinstance(other, SkillDefinition)
            and (self.name, self.control_names, self.description)
            == (other.name, other.control_names, other.description)
            and self.net.equals(other.net, audit=audit)
        )

    def __eq__(self, other: object) -> bool:
        return self.equals(other)

    __hash__ = None  # type: ignore[assignment]


def skill_from_dict(obj: Any, source: str = "skill") -> SkillDefinition:
    """Build a skill from its plain-dict form, validating everything.

    Raises
    ------
    SkillFileError
        Listing every problem, each prefixed with the path of the bad field.
    """
    errors: list[str] = []
    head, net = net_from_dict(obj, errors)
    if errors or net is None:
        raise SkillFileError(errors or ["(top level): could not build the net"], source)
    return SkillDefinition(head["name"], net, tuple(head["control"]), head["description"], source)


_QUOTED_OR_COMMENT = re.compile(r"\"(?:[^\"\\]|\\.)*\"|'[^']*'|#[^\n]*")
#: A skill file's YAML may hold, and expand to through its aliases, at most this many nodes
#: (composing stops at the first node over: compskill.petri._yaml).
MAX_YAML_NODES = 100_000
#: ... and nest at most this deep.
MAX_YAML_DEPTH = 64
#: An integer scalar longer than this is refused unread (no count of a skill needs 10 digits).
MAX_INT_DIGITS = 100
_INT_TAG = "tag:yaml.org,2002:int"


def _check_nodes(root: yaml.Node, errors: list[str]) -> None:
    """Duplicate mapping keys, recursive aliases, and the size and depth the document expands
    to, each node visited once (an alias shares its anchor's node, so a chain of aliases is a
    small graph that would expand exponentially if walked as a tree)."""
    sizes: dict[int, int] = {}
    depth_of: dict[int, int] = {}
    # iterative post-order walk: (node, path, depth, children pushed?)
    stack: list[tuple[yaml.Node, str, int, bool]] = [(root, "", 1, False)]
    on_path: set[int] = set()
    while stack:
        node, path, depth, expanded = stack.pop()
        nid = id(node)
        if isinstance(node, yaml.ScalarNode):
            sizes[nid] = 1
            depth_of[nid] = 1
            if node.tag == _INT_TAG and len(node.value) > MAX_INT_DIGITS:
                # PyYAML would fail on it with a bare ValueError (Python's int-to-str limit)
                errors.append(
                    f"{path or '(top level)'}: an integer of {len(node.value):,} characters, "
                    f"at most {MAX_INT_DIGITS} are read"
                )
            continue
        pairs = node.value if isinstance(node, yaml.MappingNode) else None
        children: list[tuple[yaml.Node, str]] = []
        if pairs is not None:
            for key, value in pairs:
                k = key.value if isinstance(key, yaml.ScalarNode) else None
                children += [(key, path), (value, f"{path}.{k}" if path else str(k))]
        else:
            children = [(item, f"{path}[{i}]") for i, item in enumerate(node.value)]
        if expanded:
            on_path.discard(nid)
            sizes[nid] = 1 + sum(sizes[id(c)] for c, _ in children)
            depth_of[nid] = 1 + max((depth_of[id(c)] for c, _ in children), default=0)
            continue
        if nid in sizes:
            continue
        if nid in on_path:
            errors.append(f"{path or '(top level)'}: a recursive alias (it contains itself)")
            return
        if depth > MAX_YAML_DEPTH:
            errors.append(f"{path or '(top level)'}: nested deeper than {MAX_YAML_DEPTH} levels")
            return
        on_path.add(nid)
        if pairs is not None:
            seen: dict[Any, int] = {}
            for key, _ in pairs:
                k = key.value if isinstance(key, yaml.ScalarNode) else None
                sub = f"{path}.{k}" if path else str(k)
                if k is not None and k in seen:
                    errors.append(
                        f"{sub}: duplicate name (lines {seen[k] + 1} and {key.start_mark.line + 1})"
                    )
                elif k is not None:
                    seen[k] = key.start_mark.line
        stack.append((node, path, depth, True))
        stack += [(c, sub, depth + 1, False) for c, sub in reversed(children) if id(c) not in sizes]
    if depth_of.get(id(root), 0) > MAX_YAML_DEPTH:
        errors.append(
            f"(top level): nested deeper than {MAX_YAML_DEPTH} levels through its aliases"
        )
    elif sizes.get(id(root), 0) > MAX_YAML_NODES:
        errors.append(
            f"(top level): the document expands to {sizes[id(root)]:,} nodes through its "
            f"aliases, at most {MAX_YAML_NODES:,} are allowed"
        )


def read_utf8(path: Path) -> str:
    """The text of ``path``, which must be UTF-8 (a skill or PNML file).

    Raises
    ------
    SkillFileError
        If it is not UTF-8 text, naming the first bad byte and where it is.
    """
    data = path.read_bytes()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        hint = (
            " (it starts with a UTF-16 byte-order mark)"
            if data[:2] in (b"\xff\xfe", b"\xfe\xff")
            else ""
        )
        raise SkillFileError(
            [
                f"(file): not UTF-8 text{hint}: byte 0x{data[exc.start]:02x} at offset "
                f"{exc.start} (save the file as UTF-8)"
            ],
            str(path),
        ) from None


def _flow_depth(text: str) -> int:
    """The deepest nesting of YAML flow brackets (``[`` ``{``) outside quotes and comments.

    Checked before parsing: PyYAML's scanner takes time quadratic in that depth (3,000 levels:
    over 10 s), so a deep one is refused before the scanner sees it. Quoted scalars and
    comments are cut out first; an unbalanced closing bracket can only lower the count."""
    if text.count("[") + text.count("{") <= MAX_YAML_DEPTH:
        return 0
    code = np.frombuffer(_QUOTED_OR_COMMENT.sub("", text).encode("utf-8", "replace"), np.uint8)
    step = ((code == ord("[")) | (code == ord("{"))).astype(np.int32)
    step -= (code == ord("]")) | (code == ord("}"))
    return int(np.cumsum(step).max(initial=0))


def _parse_yaml(text: str, source: str, *, empty_ok: bool = False) -> Any:
    if _flow_depth(text) > MAX_YAML_DEPTH:
        raise SkillFileError(
            [f"(top level): brackets nested deeper than {MAX_YAML_DEPTH} levels"], source
        )
    loader = None
    try:
        # the reader refuses control characters (a NUL: UTF-16 read as UTF-8)
        loader = BoundedLoader(text, max_nodes=MAX_YAML_NODES, max_depth=MAX_YAML_DEPTH)
        node = loader.get_single_node()
        if node is None:
            if empty_ok:
                return None
            raise SkillFileError(["(top level): the file is empty"], source)
        errors: list[str] = []
        _check_nodes(node, errors)
        if errors:
            raise SkillFileError(errors, source)
        return loader.construct_document(node)
    except YAMLLimitError as exc:
        raise SkillFileError([exc.problem], source) from None
    except yaml.YAMLError as exc:
        raise SkillFileError([f"(top level): not valid YAML: {exc}"], source) from exc
    except RecursionError as exc:
        raise SkillFileError(
            [f"(top level): nested too deeply to read (at most {MAX_YAML_DEPTH} levels)"], source
        ) from exc
    finally:
        if loader is not None:
            loader.dispose()


def loads_yaml(text: str, source: str = "yaml") -> Any:
    """Parse a YAML document within a skill file's limits; ``None`` if it holds nothing.

    At most :data:`MAX_YAML_NODES` nodes as written and through its aliases, at most
    :data:`MAX_YAML_DEPTH` levels deep, no mapping key twice. The learner's settings file
    (:func:`compskill.learning.config.load_config`) is read with it too.

    Raises
    ------
    SkillFileError
        Listing every problem (YAML syntax, a limit, duplicate keys), named by ``source``.
    """
    return _parse_yaml(text, source, empty_ok=True)


def loads_skill(text: str, source: str = "skill") -> SkillDefinition:
    """Parse and validate a skill file's text.

    Raises
    ------
    SkillFileError
        Listing every problem (YAML syntax, duplicate names, schema).
    """
    return skill_from_dict(_parse_yaml(text, source), source)


def load_skill(path: str | os.PathLike[str]) -> SkillDefinition:
    """Load and validate a skill file.

    Parameters
    ----------
    path : path-like
        A YAML skill file.

    Returns
    -------
    SkillDefinition

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    SkillFileError
        Listing every problem of the file.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"skill file not found: {p}{' is a directory' * p.is_dir()}")
    return loads_skill(read_utf8(p), str(p))


def check_skill_file(path: str | os.PathLike[str]) -> list[str]:
    """Every problem of a skill file, or an empty list when it is valid.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    """
    try:
        load_skill(path)
    except SkillFileError as exc:
        return exc.problems
    return []


def skill_warnings(skill: SkillDefinition) -> list[str]:
    """Structural doubts about a valid skill: legal, but probably not what the mentor meant.

    * a ``normal`` place that no transition leaves (a token there ends the skill as neither
      success nor failure);
    * a place that no chain of arcs reaches from the initially marked places;
    * a transition that can never be enabled for the same reason.

    Returns
    -------
    list of str
        One message per doubt, prefixed with the path of the place or transition.
    """
    net = skill.net
    reached = {p for p, m in zip(net.places, net.initial_marking, strict=True) if m > 0}
    fired: set[str] = set()
    grew = True
    while grew:  # structural reachability: a transition may fire once all its inputs are reached
        grew = False
        for t in net.transitions:
            if t not in fired and set(net.inputs(t)) <= reached:
                fired.add(t)
                new = set(net.outputs(t)) - reached
                reached |= new
                grew = True
    out = []
    for i, p in enumerate(net.places):
        if net.place_info(p).role == "normal" and not net.pre[i].any():
            out.append(
                f"places.{p}: no transition leaves this normal place, so a token there ends the "
                "skill as neither success nor failure (give it role success or failure?)"
            )
        if p not in reached:
            out.append(f"places.{p}: not reachable from the initially marked places")
    out += [
        f"transitions.{t}: can never be enabled (its input places are not reachable)"
        for t in net.transitions
        if t not in fired
    ]
    return out


class _Dumper(yaml.SafeDumper):
    """Block style for the structure, flow style for small leaves (conditions, name lists)."""


def _represent_dict(dumper: yaml.SafeDumper, data: dict) -> yaml.Node:
    flat = all(not isinstance(v, (dict, list)) for v in data.values()) or (
        data.get("kind") is not None and len(str(data)) < 90
    )
    return dumper.represent_mapping("tag:yaml.org,2002:map", data, flow_style=flat and bool(data))


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flat = all(not isinstance(v, (dict, list)) for v in data) or len(str(data)) < 60
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flat)


_Dumper.add_representer(dict, _represent_dict)
_Dumper.add_representer(list, _represent_list)


def dump_skill(skill: SkillDefinition) -> str:
    """The YAML text of ``skill``, validated by parsing it back.

    Raises
    ------
    SkillFileError
        If the skill would not load back (for example it has no success place).
    """
    if not isinstance(skill, SkillDefinition):
        raise TypeError(f"skill: expected a SkillDefinition, got {type(skill).__name__}")
    text = (
        f"# compskill skill file (format {FORMAT} v{FORMAT_VERSION}), written by "
        "compskill.petri.save_skill\n"
        + yaml.dump(skill.to_dict(), Dumper=_Dumper, sort_keys=False, width=100)
    )
    back = loads_skill(text, skill.name or "skill")
    if not back.equals(skill):
        raise SkillFileError(["(internal): the saved text does not load back equal"], skill.name)
    return text


def save_skill(skill: SkillDefinition, path: str | os.PathLike[str]) -> Path:
    """Validate ``skill`` and write it to ``path`` atomically (nothing is written on error).

    Raises
    ------
    SkillFileError
        If the skill does not validate; ``path`` is then untouched.
    """
    text = dump_skill(skill)
    atomic_write_text(path, text)
    return Path(path)
