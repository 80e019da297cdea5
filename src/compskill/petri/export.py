"""PNML (ISO/IEC 15909-2) import/export and Graphviz DOT export of skills.

**PNML.** A skill is written as a P/T net (net type
``http://www.pnml.org/version-2009/grammar/ptnet``): places with ``initialMarking``,
transitions, arcs with ``inscription`` (the weight), and a ``graphics/position`` from compskill's
layered layout. Everything a P/T net cannot say sits in ``<toolspecific tool="compskill"
version="1">`` elements, which other tools keep or ignore:

* on the net: ``description``, the ``state`` and ``control`` variable names (``<variable
  name=.../>`` children) and the ``audit`` log (JSON);
* on a place: ``role`` and ``description``;
* on a transition: ``policy``, ``form``, ``fire_prob``, ``initial_fire_prob``, ``duration``,
  ``priority``, ``description`` as text, and ``condition`` / ``termination`` as JSON (the skill
  file's dict form).

A round trip (export, import) gives back an equal skill.

**Importing a plain P/T net** (from another tool) applies these defaults and reports each one:
fire_prob 1.0, condition always-true, policy = the transition id, form reactive, no duration;
no state or control variables; the skill name is the net's id. A place without a compskill role
is ``normal``, except a *sink* place (no transition takes tokens from it, so the net stops
there): it becomes terminal, ``failure`` if its id contains "fail" (any case), ``success``
otherwise. The imported skill is then validated like a skill file (:class:`SkillFileError`
listing every problem, for instance a net with no sink and therefore no success place).

**DOT.** Places are circles labelled with their name and token count (terminal places double
circles, green for success, red for failure), transitions black bars labelled with their name,
lambda and condition; arcs carry their weight when it is not 1.
"""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from compskill._io import atomic_write_text
from compskill.petri._layout import positions
from compskill.petri._parse import MAX_COUNT
from compskill.petri._schema import FORMAT_VERSION, MAX_NODES
from compskill.petri.apn import AdaptivePetriNet
from compskill.petri.definition import (
    MAX_YAML_DEPTH,
    SkillDefinition,
    SkillFileError,
    dump_skill,
    read_utf8,
    skill_from_dict,
)

__all__ = [
    "PNML_NS",
    "PTNET_TYPE",
    "TOOL",
    "from_pnml",
    "read_pnml",
    "to_dot",
    "to_pnml",
    "write_dot",
    "write_pnml",
]

PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET_TYPE = "http://www.pnml.org/version-2009/grammar/ptnet"
TOOL = "compskill"
TOOL_VERSION = "1"

_TEXT_FIELDS = ("policy", "form", "fire_prob", "initial_fire_prob", "duration", "priority")
_JSON_FIELDS = ("condition", "termination")
#: How deep each JSON field may nest, so that the skill file it goes into nests at most
#: MAX_YAML_DEPTH levels: a condition sits under the file, ``transitions`` and its transition,
#: the audit log under the file, and the values at the bottom are a level of their own.
_JSON_DEPTH = {"condition": MAX_YAML_DEPTH - 4, "termination": MAX_YAML_DEPTH - 4}
_JSON_DEPTH["audit"] = MAX_YAML_DEPTH - 2


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrib: str) -> ET.Element:
    el = ET.SubElement(parent, tag, attrib)
    if text is not None:
        el.text = text
    return el


def _text_child(parent: ET.Element, tag: str, text: str) -> ET.Element:
    el = _sub(parent, tag)
    _sub(el, "text", text)
    return el


def _tool(parent: ET.Element) -> ET.Element:
    return _sub(parent, "toolspecific", tool=TOOL, version=TOOL_VERSION)


def to_pnml(skill: SkillDefinition) -> str:
    """The PNML document of ``skill`` (validated first, like `save_skill`).

    Raises
    ------
    SkillFileError
        If the skill does not validate.
    """
    dump_skill(skill)
    d = skill.to_dict()
    net = skill.net
    root = ET.Element("pnml", xmlns=PNML_NS)
    el_net = _sub(root, "net", id=skill.name, type=PTNET_TYPE)
    _text_child(el_net, "name", skill.name)
    tool = _tool(el_net)
    if skill.description:
        _sub(tool, "description", skill.description)
    for tag, names in (("state", net.state_names), ("control", skill.control_names)):
        group = _sub(tool, tag)
        for n in names:
            _sub(group, "variable", name=n)
    _sub(tool, "audit", json.dumps(d["audit"]))
    page = _sub(el_net, "page", id="page0")
    pos = positions(net, dx=120.0, dy=90.0)
    for p, pd in d["places"].items():
        el = _sub(page, "place", id=p)
        _text_child(el, "name", p)
        x, y = pos[("place", p)]
        graphics = _sub(el, "graphics")
        _sub(graphics, "position", x=f"{x + 60:g}", y=f"{300 - y:g}")
        if pd["tokens"]:
            _text_child(el, "initialMarking", str(pd["tokens"]))
        t = _tool(el)
        _sub(t, "role", pd["role"])
        if pd.get("description"):
            _sub(t, "description", pd["description"])
    arcs = []
    for name, td in d["transitions"].items():
        el = _sub(page, "transition", id=name)
        _text_child(el, "name", name)
        x, y = pos[("transition", name)]
        graphics = _sub(el, "graphics")
        _sub(graphics, "position", x=f"{x + 60:g}", y=f"{300 - y:g}")
        t = _tool(el)
        for f in _TEXT_FIELDS:
            if f in td:
                _sub(t, f, repr(td[f]) if isinstance(td[f], float) else str(td[f]))
        for f in _JSON_FIELDS:
            if f in td:
                _sub(t, f, json.dumps(td[f]))
        if td.get("description"):
            _sub(t, "description", td["description"])
        arcs += [(p, name, w) for p, w in net.inputs(name).items()]
        arcs += [(name, p, w) for p, w in net.outputs(name).items()]
    for k, (src, dst, w) in enumerate(arcs):
        el = _sub(page, "arc", id=f"a{k}", source=src, target=dst)
        if w != 1:
            _text_child(el, "inscription", str(w))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_pnml(skill: SkillDefinition, path: str | os.PathLike[str]) -> Path:
    """Write `to_pnml` to ``path`` atomically (nothing is written if the skill is invalid)."""
    text = to_pnml(skill)
    atomic_write_text(path, text)
    return Path(path)


# -- import -------------------------------------------------------------------------------
def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _children(el: ET.Element, tag: str) -> list[ET.Element]:
    return [c for c in el if _local(c.tag) == tag]


def _child(el: ET.Element, tag: str) -> ET.Element | None:
    found = _children(el, tag)
    return found[0] if found else None


def _label_text(el: ET.Element, tag: str) -> str | None:
    lab = _child(el, tag)
    if lab is None:
        return None
    txt = _child(lab, "text")
    return None if txt is None or txt.text is None else txt.text.strip()


def _compskill_tool(el: ET.Element) -> ET.Element | None:
    for t in _children(el, "toolspecific"):
        if t.get("tool") == TOOL:
            return t
    return None


def _int(text: str | None, path: str, errors: list[str], default: int) -> int:
    if text is None:
        return default
    text = text.strip()
    if len(text) > 24:
        errors.append(
            f"{path}: expected an integer of at most {MAX_COUNT:,}, got {len(text)} digits"
        )
        return default
    try:
        value = int(text)
    except ValueError:
        errors.append(f"{path}: expected an integer, got {text!r}")
        return default
    if abs(value) > MAX_COUNT:
        errors.append(f"{path}: must be at most {MAX_COUNT:,} in size, got {value}")
        return default
    return value


def _shorten(text: str, n: int = 80) -> str:
    return text if len(text) <= n else f"{text[: n // 2]}...{text[-n // 4 :]}"


def _json_depth(value: Any) -> int:
    """How deep lists and objects nest in a JSON value (iteratively: no recursion limit)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        v, depth = stack.pop()
        if isinstance(v, (list, dict)):
            deepest = max(deepest, depth)
            stack += [(c, depth + 1) for c in (v.values() if isinstance(v, dict) else v)]
    return deepest


def _tool_value(tool: ET.Element, field: str, path: str, errors: list[str]) -> Any:
    el = _child(tool, field)
    if el is None:
        return None
    text = el.text or ""
    if field in ("description", "policy", "form"):
        return text  # kept verbatim: compskill writes leaf text without indentation
    text = text.strip()
    if field in _JSON_FIELDS or field == "audit":
        try:
            value = json.loads(text)
            too_deep = _json_depth(value) > _JSON_DEPTH[field]
        except ValueError as exc:  # not JSON, or an integer too long for Python to read
            why = exc.msg if isinstance(exc, json.JSONDecodeError) else str(exc).split(":")[0]
            errors.append(f"{path}.{field}: expected JSON, got {_shorten(text)!r} ({why})")
            return None
        except RecursionError:  # nested beyond what the decoder reads
            too_deep = True
        if too_deep:
            errors.append(
                f"{path}.{field}: JSON nested deeper than {_JSON_DEPTH[field]} levels (the "
                f"skill file it makes may nest {MAX_YAML_DEPTH})"
            )
            return None
        return value
    if field in ("fire_prob", "initial_fire_prob", "duration"):
        try:
            return float(text)
        except ValueError:
            errors.append(f"{path}.{field}: expected a number, got {text!r}")
            return None
    if field == "priority":
        return _int(text, f"{path}.{field}", errors, 0)
    return text


#: A PNML document holds at most this many XML elements: a chain of MAX_NODES places and
#: MAX_NODES - 1 transitions with conditions, as compskill writes it, has 19,002 (labels, arcs,
#: graphics and compskill's data included). The document is parsed as a stream and refused
#: at the first element over, so that 10 MB of 2.6 million empty elements is not built into a
#: tree first (4 s and 300 MB).
MAX_XML_ELEMENTS = 200_000


def _parse_xml(text: str, source: str) -> ET.Element:
    """The document's root element; a SkillFileError for XML that is not well-formed or holds
    more than :data:`MAX_XML_ELEMENTS` elements."""
    parser = ET.XMLPullParser(events=("start",))
    root, n, step = None, 0, 1 << 16
    try:
        for i in range(0, len(text) + 1, step):
            parser.feed(text[i : i + step])
            for _, el in parser.read_events():
                root = el if root is None else root
                n += 1
            if n > MAX_XML_ELEMENTS:
                raise SkillFileError(
                    [
                        f"(document): more than {MAX_XML_ELEMENTS:,} XML elements (a net of "
                        f"{MAX_NODES:,} places and transitions as compskill writes it has "
                        "about 20,000)"
                    ],
                    source,
                )
        parser.close()
    except ET.ParseError as exc:
        raise SkillFileError([f"(document): not well-formed XML: {exc}"], source) from exc
    if root is None:  # close() raises first for a document without an element
        raise SkillFileError(["(document): not well-formed XML: no element found"], source)
    return root


def from_pnml(text: str, source: str = "pnml") -> tuple[SkillDefinition, list[str]]:
    """Import a PNML P/T net as a skill; return it and the defaults applied.

    Parameters
    ----------
    text : str
        The PNML document.
    source : str
        Name used in messages.

    Returns
    -------
    skill : SkillDefinition
    defaults : list of str
        One message per default applied (empty for a net written by compskill).

    Raises
    ------
    SkillFileError
        If the document is not PNML, or the net does not make a valid skill; every problem
        is listed.
    """
    errors: list[str] = []
    defaults: list[str] = []
    root = _parse_xml(text, source)
    nets = _children(root, "net") if _local(root.tag) == "pnml" else []
    if not nets:
        raise SkillFileError(["(document): expected <pnml> with a <net> element"], source)
    el_net = nets[0]
    if len(nets) > 1:
        defaults.append(f"the document holds {len(nets)} nets; imported only the first")
    if el_net.get("type") != PTNET_TYPE:
        defaults.append(f"net type {el_net.get('type')!r} is not {PTNET_TYPE!r}; read as P/T net")
    tool = _compskill_tool(el_net)
    d: dict[str, Any] = {"format_version": FORMAT_VERSION, "name": el_net.get("id") or "imported"}
    if tool is None:
        defaults.append("no compskill data: no state or control variables declared")
        d["state"], d["control"], d["audit"] = [], [], []
    else:
        if _child(tool, "description") is not None:
            d["description"] = _child(tool, "description").text or ""
        for tag in ("state", "control"):
            group = _child(tool, tag)
            d[tag] = [] if group is None else [v.get("name") for v in _children(group, "variable")]
        d["audit"] = _tool_value(tool, "audit", "net", errors) or []
    # A final marking (process-mining tools write <finalmarkings>) names the places that hold
    # tokens when the net is done: read them as success places, not as places of the net.
    final: dict[str, int] = {}
    for fm in _children(el_net, "finalmarkings"):
        el_net.remove(fm)
        for marking in _children(fm, "marking"):
            for ref in _children(marking, "place"):
                pid = ref.get("idref") or ""
                txt = _child(ref, "text")
                count = None if txt is None or txt.text is None else txt.text
                n = _int(count, f"finalmarkings.{pid}", errors, 1)
                final[pid] = max(final.get(pid, 0), n)
    places: dict[str, dict] = {}
    trans: dict[str, dict] = {}
    arcs: list[ET.Element] = []
    for el in el_net.iter():
        tag = _local(el.tag)
        if tag in ("referencePlace", "referenceTransition"):
            errors.append(f"{tag} {el.get('id')!r}: reference nodes are not supported")
        elif tag in ("place", "transition"):
            if len(places if tag == "place" else trans) >= MAX_NODES:
                limit = f"a skill net holds at most {MAX_NODES:,} {tag}s"
                raise SkillFileError([f"{tag}s: {limit}; the document has more"], source)
            nid = el.get("id") or ""
            if not nid:
                errors.append(f"{tag}s: a <{tag}> without an id")
                continue
            if nid in places or nid in trans:
                errors.append(f"{tag}s.{nid}: duplicate id")
                continue
            (places if tag == "place" else trans)[nid] = {"_el": el}
        elif tag == "arc":
            arcs.append(el)
    for pid, pd in places.items():
        el = pd.pop("_el")
        pd["tokens"] = _int(
            _label_text(el, "initialMarking"), f"places.{pid}.initialMarking", errors, 0
        )
        t = _compskill_tool(el)
        if t is not None:
            for f in ("role", "description"):
                if _child(t, f) is not None:
                    text = _child(t, f).text or ""
                    pd[f] = text if f == "description" else text.strip()
    for tid, td in trans.items():
        el = td.pop("_el")
        td["inputs"], td["outputs"] = {}, {}
        t = _compskill_tool(el)
        if t is None:
            defaults.append(
                f"transitions.{tid}: fire_prob 1.0, condition always, policy {tid!r}, form reactive"
            )
            continue
        for f in (*_TEXT_FIELDS, *_JSON_FIELDS, "description"):
            v = _tool_value(t, f, f"transitions.{tid}", errors)
            if v is not None:
                td[f] = v
    for a in arcs:
        src, dst, aid = a.get("source"), a.get("target"), a.get("id")
        w = _int(_label_text(a, "inscription"), f"arcs.{aid}.inscription", errors, 1)
        if src in places and dst in trans:
            trans[dst]["inputs"][src] = trans[dst]["inputs"].get(src, 0) + w
        elif src in trans and dst in places:
            trans[src]["outputs"][dst] = trans[src]["outputs"].get(dst, 0) + w
        else:
            errors.append(f"arcs.{aid}: must join a place and a transition, got {src!r} -> {dst!r}")
    for pid, n in final.items():
        if pid not in places:
            errors.append(f"finalmarkings.{pid}: names no place of the net")
        elif n > 0 and "role" not in places[pid]:
            places[pid]["role"] = "success"
            defaults.append(f"places.{pid}: in the final marking, role 'success'")
    consumed = {p for td in trans.values() for p in td["inputs"]}
    for pid, pd in places.items():
        if "role" not in pd and pid not in consumed:
            pd["role"] = "failure" if "fail" in pid.lower() else "success"
            defaults.append(f"places.{pid}: sink place, role {pd['role']!r}")
    d["places"], d["transitions"] = places, trans
    if errors:
        raise SkillFileError(errors, source)
    return skill_from_dict(d, source), defaults


def read_pnml(path: str | os.PathLike[str]) -> tuple[SkillDefinition, list[str]]:
    """Import the PNML file ``path``; see `from_pnml`.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    SkillFileError
        Listing every problem.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"PNML file not found: {p}{' is a directory' * p.is_dir()}")
    return from_pnml(read_utf8(p), str(p))


# -- DOT ----------------------------------------------------------------------------------
def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(skill: SkillDefinition | AdaptivePetriNet) -> str:
    """Graphviz DOT text of a skill's net (or of a net)."""
    net = skill.net if isinstance(skill, SkillDefinition) else skill
    if not isinstance(net, AdaptivePetriNet):
        raise TypeError(f"skill: expected a SkillDefinition or AdaptivePetriNet, got {skill!r}")
    name = skill.name if isinstance(skill, SkillDefinition) else "net"
    lines = [f"digraph {_q(name)} {{", "  rankdir=LR;", '  node [fontname="Helvetica"];']
    colours = {"success": "darkgreen", "failure": "firebrick", "normal": "black"}
    m0 = net.initial_marking
    for i, p in enumerate(net.places):
        role = net.place_info(p).role
        shape = "circle" if role == "normal" else "doublecircle"
        tokens = "\u25cf" * int(m0[i]) if 0 < m0[i] <= 3 else (str(int(m0[i])) if m0[i] else "")
        label = p + ("\n" + tokens if tokens else "")
        lines.append(
            f"  {_q(p)} [shape={shape}, width=0.7, color={colours[role]}, label={_q(label)}];"
        )
    for t in net.transitions:
        label = f"{t}\n\u03bb={net.fire_prob(t):.3g}\n{net.condition(t).describe()}"
        lines.append(
            f"  {_q(t)} [shape=box, style=filled, fillcolor=black, width=0.12, height=0.6, "
            f'label="", xlabel={_q(label)}];'
        )
    for t in net.transitions:
        for p, w in net.inputs(t).items():
            lab = f" [label={_q(str(w))}]" if w != 1 else ""
            lines.append(f"  {_q(p)} -> {_q(t)}{lab};")
        for p, w in net.outputs(t).items():
            lab = f" [label={_q(str(w))}]" if w != 1 else ""
            lines.append(f"  {_q(t)} -> {_q(p)}{lab};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_dot(skill: SkillDefinition | AdaptivePetriNet, path: str | os.PathLike[str]) -> Path:
    """Write `to_dot` to ``path`` atomically."""
    text = to_dot(skill)
    atomic_write_text(path, text)
    return Path(path)
