"""Write the hostile-input corpus of ``tests/hostile/`` (issue 17): one file per input.

Run ``python tests/hostile/make_corpus.py`` from the repository root after changing a case here;
it rewrites the corpus files and ``cases.yaml``, and both are committed (the files are the
corpus; this script says how each was made). The output is deterministic:
``tests/test_hostile_corpus.py`` checks that the committed files are what this script writes.

Each case is one input fed to one ``compskill`` command, with the exit code expected (2: bad
input), fragments of the expected message (the file's name is always expected as well) and
the output path that must not exist afterwards. In ``argv``, ``{input}`` stands for the input's
file name in the test's folder and ``{support}`` files are copied beside it.

A case written by hand (a file and an entry in ``cases.yaml``, for instance a checkpoint or a
run folder) is kept when this script rewrites the manifest: only the entries whose ``id`` this
script makes are replaced.
"""

from __future__ import annotations

import gzip
import io
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
MANIFEST = "cases.yaml"
#: Files of this folder that are not inputs.
NOT_INPUTS = frozenset({"make_corpus.py", MANIFEST})

#: A small valid skill that the skill cases break one way each.
BASE_SKILL = """\
format: compskill-skill
format_version: 1
name: hostile_base
description: the corpus's valid skill, broken one way per case
state: [x, v]
control: [u]
places:
  P0: {tokens: 1, description: start}
  P1: {description: moving}
  PF_ok: {role: success}
  PF_fail: {role: failure}
transitions:
  t0:
    inputs: [P0]
    outputs: [P1]
    policy: start
    condition: {kind: always}
  t1:
    inputs: [P1]
    outputs: [PF_ok]
    policy: reach
    form: reactive
    fire_prob: 0.5
    condition: {kind: above, var: x, value: 0.9}
    duration: 0.5
    termination: {kind: below, var: v, value: 0.1}
    priority: 0
  t2:
    inputs: [P1]
    outputs: [PF_fail]
    policy: stop
    condition: {kind: skill_elapsed, seconds: 10.0}
    priority: 1
audit: []
"""

VALIDATE = ["net", "validate", "{input}"]
SHOW = ["net", "show", "{input}"]
EXPORT_PNML = ["net", "export", "{input}", "-o", "out.pnml"]
EXPORT_DOT = ["net", "export", "{input}", "-o", "out.dot"]
EXPORT_PNG = ["net", "export", "{input}", "--format", "png", "-o", "out.png"]
IMPORT = ["net", "import", "{input}", "-o", "out.yaml"]
FILTER = ["filter", "{input}", "-o", "out.csv", "--rate-in", "30", "--delay", "0.033"]
LEARN_DEMOS = [
    "learn",
    "pendulum_swingup",
    "{input}",
    "--task",
    "pendulum",
    "-o",
    "run",
    "--max-trials",
    "1",
    "--workers",
    "1",
    "--no-progress",
]
#: A valid demonstration file, beside the skill files that ``learn`` is given.
SUPPORT_DEMOS = "support/pendulum_demos.h5"
LEARN_SKILL = [*LEARN_DEMOS[:1], "{input}", "pendulum_demos.h5", *LEARN_DEMOS[3:]]


class Corpus:
    """The cases and their files, collected before anything is written."""

    def __init__(self) -> None:
        self.cases: list[dict[str, Any]] = []
        self.writers: dict[str, Callable[[Path], None]] = {}

    def add(
        self,
        path: str,
        data: bytes | str | Callable[[Path], None],
        argv: list[str],
        message: list[str],
        *,
        output: str | None = None,
        support: tuple[str, ...] = (),
        xfail: str | None = None,
        exit_code: int = 2,
    ) -> None:
        """One case: the input ``path`` (relative to this folder) made from ``data`` (text,
        bytes, or a function writing the file), fed to ``argv``."""
        if path in self.writers:
            raise ValueError(f"path: {path!r} is made twice")
        if isinstance(data, str):
            data = data.encode("utf-8")
        self.writers[path] = data if callable(data) else _bytes_writer(data)
        if output is None and "-o" in argv:
            output = argv[argv.index("-o") + 1]
        case: dict[str, Any] = {
            "id": path.rsplit(".", 1)[0] if "." in path.rsplit("/", 1)[-1] else path,
            "input": path,
            "argv": list(argv),
            "exit": exit_code,
            "message": list(message),
        }
        if output is not None:
            case["output"] = output
        if support:
            case["support"] = list(support)
        if xfail is not None:
            case["xfail"] = xfail
        self.cases.append(case)

    def support(self, path: str, data: bytes | Callable[[Path], None]) -> None:
        """A valid file some cases need beside their input."""
        self.writers[path] = data if callable(data) else _bytes_writer(data)


def _bytes_writer(data: bytes) -> Callable[[Path], None]:
    def write(path: Path) -> None:
        path.write_bytes(data)

    return write


def _sub(text: str, old: str, new: str, count: int = 1) -> str:
    """``text`` with ``old`` replaced; fails when ``old`` is not there (a stale case)."""
    if old not in text:
        raise ValueError(f"case: {old!r} is not in the text it should change")
    return text.replace(old, new, count)


# -- skill files -----------------------------------------------------------------------------
def _alias_bomb(levels: int, fan: int = 9) -> str:
    lines = [f"a0: &a0 [{', '.join(['x'] * fan)}]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * fan)}]" for i in range(1, levels + 1)]
    return "\n".join(lines) + "\n" + BASE_SKILL


def _nested_not_block(depth: int) -> str:
    lines = ["    condition:"]
    for i in range(depth):
        pad = "      " + " " * i
        lines += [f"{pad}kind: not", f"{pad}of:"]
    lines.append("      " + " " * depth + "{kind: always}")
    return _sub(BASE_SKILL, "    condition: {kind: always}", "\n".join(lines))


def _many_places(n: int) -> str:
    places = "".join(f"  Q{i}: {{}}\n" for i in range(n))
    return _sub(BASE_SKILL, "  P0: {tokens: 1", places + "  P0: {tokens: 1")


def _skill_cases(c: Corpus) -> None:
    b = BASE_SKILL
    s = "skill/"

    def bad(name: str, text: str | bytes, message: list[str], argv: list[str] = VALIDATE) -> None:
        c.add(f"{s}{name}.yaml", text, argv, message)

    def edit(name: str, old: str, new: str, message: list[str], argv: list[str] = VALIDATE) -> None:
        bad(name, _sub(b, old, new), message, argv)

    # the bytes: empty, not text, not UTF-8
    bad("empty", b"", ["the file is empty"])
    bad("comments_only", b"# a skill\n# to come\n", ["the file is empty"])
    bad("latin1", _sub(b, "start}", "d\xe9part}").encode("latin-1"), ["not UTF-8 text"], EXPORT_PNG)
    bad("utf16_bom", b.encode("utf-16"), ["not UTF-8", "UTF-16 byte-order mark"], EXPORT_PNML)
    bad("utf16_le_no_bom", b.encode("utf-16-le"), ["unacceptable character #x0000"])
    bad("nul_byte", _sub(b, "moving}", "mov\x00ing}"), ["unacceptable character #x0000"])
    bad("control_character", _sub(b, "start}", "st\x07art}"), ["unacceptable character #x0007"])
    bad("utf32", b.encode("utf-32"), ["not UTF-8 text"])
    bad("binary", bytes(range(256)) * 2, ["not UTF-8 text", "byte 0x80 at offset 128"])
    bad("gzip", gzip.compress(b.encode(), mtime=0), ["not UTF-8 text"], SHOW)
    # the document's shape
    bad("top_level_list", "- P0\n- P1\n", ["(top level): expected a mapping, got list"])
    bad("top_level_string", "just some words\n", ["(top level): expected a mapping, got str"])
    bad("top_level_null", "~\n", ["(top level): expected a mapping, got NoneType"])
    bad("top_level_number", "42\n", ["(top level): expected a mapping, got int"], EXPORT_DOT)
    bad("two_documents", b + "---\n" + b, ["not valid YAML", "expected a single document"])
    bad("not_yaml", "{[}: ]\n", ["not valid YAML"])
    bad("tab_indent", _sub(b, "  P1:", "\tP1:"), ["not valid YAML", "'\\t'"])
    bad("unclosed_quote", _sub(b, "name: hostile_base", 'name: "hostile_base'), ["not valid YAML"])
    bad("pnml_given_as_skill", _pnml_doc(), ["(top level): expected a mapping, got str"])
    # the header
    edit("unknown_top_key", "audit: []", "audit: []\ncolour: blue", ["(top level).colour"])
    edit("missing_name", "name: hostile_base\n", "", ["name: missing"])
    edit("name_with_space", "name: hostile_base", "name: hostile base", ["name: expected a name"])
    edit("wrong_format", "format: compskill-skill", "format: petri", ["format: must be"], SHOW)
    edit("format_version_2", "format_version: 1", "format_version: 2", ["reads version 1, got 2"])
    edit("format_version_text", "format_version: 1", "format_version: '1'", ["got '1'"])
    edit(
        "description_number",
        "description: the corpus's valid skill, broken one way per case",
        "description: 42",
        ["description: expected text, got 42"],
    )
    edit("state_not_a_list", "state: [x, v]", "state: x_and_v", ["state: expected a list"])
    edit("state_duplicate", "state: [x, v]", "state: [x, v, x]", ["state[2]: duplicate name"])
    edit("state_bad_name", "state: [x, v]", "state: [x, 1v]", ["state[1]: expected a name"])
    edit("control_mapping", "control: [u]", "control: {u: 1}", ["control: expected a list"])
    # places
    places_block = b[b.index("places:") : b.index("transitions:")]
    edit("places_missing", places_block, "", ["places: expected a non-empty mapping"])
    edit("places_empty", places_block, "places: {}\n", ["places: expected a non-empty mapping"])
    edit("place_bad_name", "  P1: {desc", "  P 1: {desc", ["places.P 1: expected a name"])
    edit("place_name_number", "  P1: {desc", "  1: {desc", ["places.1: expected a name"])
    edit("place_unknown_key", "P1: {desc", "P1: {colour: red, desc", ["places.P1.colour: unknown"])
    edit("place_is_a_list", "P1: {description: moving}", "P1: [moving]", ["places.P1: expected"])
    edit("tokens_negative", "tokens: 1", "tokens: -1", ["places.P0.tokens: must be >= 0"], SHOW)
    edit("tokens_float", "tokens: 1", "tokens: 1.5", ["places.P0.tokens: expected an integer"])
    edit("tokens_nan", "tokens: 1", "tokens: .nan", ["places.P0.tokens: expected an integer"])
    edit("tokens_bool", "tokens: 1", "tokens: true", ["places.P0.tokens: expected an integer"])
    edit(
        "tokens_5000_digits", "tokens: 1", "tokens: " + "7" * 5000, ["P0.tokens: an integer of 5,"]
    )
    edit("tokens_30_digits", "tokens: 1", "tokens: " + "1" + "0" * 30, ["must be at most 1,000,"])
    edit("no_initial_token", "tokens: 1", "tokens: 0", ["no place holds an initial token"])
    edit("role_unknown", "role: failure", "role: doom", ["places.PF_fail.role: must be one of"])
    edit("no_success_place", "role: success", "role: failure", ["no terminal place with role"])
    edit("too_many_places", b, _many_places(1001), ["at most 1,000 places, got 1,005"])
    # transitions and arcs
    edit(
        "transitions_missing", b[b.index("transitions:") : b.index("audit:")], "", ["transitions:"]
    )
    edit("transition_not_mapping", "  t2:\n    inputs", "  t2: go\n  t9:\n    inputs", ["t2:"])
    edit("transition_unknown_key", "policy: stop", "policy: stop\n    speed: 3", ["t2.speed: unkn"])
    edit("transition_named_as_place", "  t2:", "  P1:", ["transitions.P1: name already used"])
    edit("inputs_missing", "    inputs: [P0]\n", "", ["transitions.t0.inputs: missing"])
    edit("inputs_empty", "inputs: [P0]", "inputs: []", ["t0.inputs: a transition needs at"])
    edit(
        "input_to_nowhere",
        "inputs: [P0]",
        "inputs: [P9]",
        ["t0.inputs: unknown place 'P9'"],
        EXPORT_DOT,
    )
    edit("output_to_nowhere", "outputs: [PF_ok]", "outputs: [PF_nowhere]", ["t1.outputs: unkn"])
    edit("inputs_a_number", "inputs: [P0]", "inputs: 7", ["t0.inputs: expected a list of places"])
    edit("arc_weight_zero", "inputs: [P0]", "inputs: {P0: 0}", ["t0.inputs.P0: must be >= 1"])
    edit("arc_weight_huge", "inputs: [P0]", "inputs: {P0: 1000000000000}", ["must be at most"])
    edit("arc_weight_float", "inputs: [P0]", "inputs: [{P0: 1.5}]", ["t0.inputs.P0: expected an"])
    edit(
        "terminal_as_input",
        "inputs: [P1]\n    outputs: [PF_fail]",
        "inputs: [PF_ok]\n    outputs: [PF_fail]",
        ["place 'PF_ok' is terminal"],
    )
    bad(
        "cycle_without_success",
        _sub(_sub(b, "outputs: [PF_ok]", "outputs: [P0]"), "PF_ok: {role: success}", "PF_ok: {}"),
        ["no terminal place with role 'success'"],
        SHOW,
    )
    edit("fire_prob_above_one", "fire_prob: 0.5", "fire_prob: 1.5", ["t1.fire_prob: must be in"])
    edit("fire_prob_negative", "fire_prob: 0.5", "fire_prob: -0.1", ["t1.fire_prob: must be in"])
    edit(
        "fire_prob_nan",
        "fire_prob: 0.5",
        "fire_prob: .nan",
        ["t1.fire_prob: expected a finite"],
        EXPORT_PNML,
    )
    edit(
        "fire_prob_400_digits",
        "fire_prob: 0.5",
        "fire_prob: " + "9" * 400,
        ["transitions.t1.fire_prob: an integer of 400 characters"],
    )
    edit("fire_prob_text", "fire_prob: 0.5", "fire_prob: high", ["t1.fire_prob: expected a numb"])
    edit("fire_prob_date", "fire_prob: 0.5", "fire_prob: 2001-12-14", ["datetime.date"])
    edit("fire_prob_binary", "fire_prob: 0.5", "fire_prob: !!binary aGk=", ["t1.fire_prob: exp"])
    edit("form_unknown", "form: reactive", "form: proactive", ["t1.form: must be one of"])
    edit("policy_empty", "policy: reach", "policy: ''", ["t1.policy: expected a policy name"])
    edit(
        "duration_zero",
        "duration: 0.5",
        "duration: 0",
        ["t1.duration: must be in (0, inf)"],
        EXPORT_PNG,
    )
    edit("priority_float", "priority: 0", "priority: 0.5", ["t1.priority: expected an integer"])
    edit("priority_huge", "priority: 0", "priority: -99999999999", ["t1.priority: must be at"])
    # conditions
    cond = "condition: {kind: above, var: x, value: 0.9}"
    edit("condition_a_word", cond, "condition: always", ["t1.condition: expected a mapping"])
    edit("condition_kind_unknown", cond, "condition: {kind: sometimes}", ["t1.condition.kind"])
    edit(
        "condition_kind_list",
        cond,
        "condition: {kind: [above], var: x, value: 1}",
        ["transitions.t1.condition.kind: must be one of", "got ['above']"],
    )
    edit(
        "termination_kind_mapping",
        "termination: {kind: below",
        "termination: {kind: {a: 1}",
        ["transitions.t1.termination.kind: must be one of", "got {'a': 1}"],
    )
    edit("condition_no_kind", cond, "condition: {var: x, value: 0.9}", ["condition.kind: must"])
    edit("condition_missing_value", cond, "condition: {kind: above, var: x}", ["value: missing"])
    edit("condition_unknown_var", cond, "condition: {kind: above, var: y, value: 1}", ["'y'"])
    edit("condition_extra_key", cond, cond[:-1] + ", low: 1}", ["t1.condition.low: unknown"])
    edit("between_reversed", cond, "condition: {kind: between, var: x, low: 2, high: 1}", ["low"])
    edit("elapsed_negative", "seconds: 10.0", "seconds: -1", ["t2.condition.seconds: must be"])
    edit("all_of_mapping", cond, "condition: {kind: all, of: {kind: always}}", ["condition.of:"])
    edit("not_of_list", cond, "condition: {kind: not, of: [x]}", ["t1.condition.of: expected"])
    edit(
        "prototype_lengths",
        cond,
        "condition: {kind: prototype, vars: [x, v], center: [1], tolerance: [1, 1]}",
        ["condition.center: expected 2 values"],
    )
    edit(
        "prototype_tolerance",
        cond,
        "condition: {kind: prototype, vars: [x], center: [1], tolerance: [-1]}",
        ["condition.tolerance[0]: must be in"],
    )
    edit(
        "prototype_duplicate_vars",
        cond,
        "condition: {kind: prototype, vars: [x, x], center: [1, 1], tolerance: [1, 1]}",
        ["condition.vars: names must be unique"],
    )
    edit(
        "termination_bad",
        "termination: {kind: below",
        "termination: {kind: under",
        ["t1.termination.kind: must be one of"],
    )
    bad(
        "not_nested_200_flow",
        _sub(b, cond, "condition: " + "{kind: not, of: " * 200 + "{kind: always}" + "}" * 200),
        ["brackets nested deeper than 64"],
    )
    bad("not_nested_70_block", _nested_not_block(70), ["nested deeper than 64 levels"])
    # audit log
    edit("audit_mapping", "audit: []", "audit: {a: 1}", ["audit: expected a list of records"])
    edit("audit_record_junk", "audit: []", "audit: [1, {action: x}]", ["audit[0]: expected a"])
    # YAML's own traps
    bad("duplicate_top_key", b + "name: other\n", ["name: duplicate name (lines 3 and 35)"])
    edit("duplicate_place", "  P1: {", "  P0: {}\n  P1: {", ["places.P0: duplicate name"])
    edit("duplicate_transition", "  t2:", "  t1:", ["transitions.t1: duplicate name"], SHOW)
    edit(
        "duplicate_in_flow",
        "P1: {description: moving}",
        "P1: {role: normal, role: success}",
        ["places.P1.role: duplicate name"],
    )
    bad("alias_bomb_9_levels", _alias_bomb(9), ["at most 100,000 are allowed"], EXPORT_PNML)
    bad("recursive_alias", "a: &a [1, *a]\n" + b, ["a recursive alias"], SHOW)
    alias_chain = "\n".join(["a0: &a0 [x]"] + [f"a{i}: &a{i} [*a{i - 1}]" for i in range(1, 70)])
    bad("deep_alias_chain", alias_chain + "\n" + b, ["levels through its aliases"])
    deep_block = "".join(f"{' ' * i}k{i}:\n" for i in range(70)) + " " * 70 + "v\n"
    bad("deep_block_mappings", deep_block, ["nested deeper than 64 levels"])
    bad("deep_flow_lists", "x: " + "[" * 500 + "]" * 500 + "\n", ["brackets nested deeper"])
    bad("undefined_alias", "a: *nowhere\n" + b, ["not valid YAML", "nowhere"])
    bad(
        "python_tag",
        _sub(b, "audit: []", "audit: !!python/object/apply:os.system [ls]"),
        ["not valid YAML", "python/object/apply"],
    )
    bad("unhashable_key", "? [a, b]\n: 1\n" + b, ["not valid YAML", "unhashable key"])
    bad("merge_of_scalars", _sub(b, "P1: {desc", "P1: {<<: [1, 2], desc"), ["not valid YAML"])
    c.add(
        f"{s}a_directory.yaml",
        _directory_writer("keep.txt", b"not a skill\n"),
        VALIDATE,
        ["is a directory"],
    )

    # learn reads the skill file too, beside a valid demonstration file
    def learn(name: str, text: str | bytes, message: str) -> None:
        c.add(f"{s}{name}.yaml", text, LEARN_SKILL, [message], support=(SUPPORT_DEMOS,))

    learn("learn_places_missing", _sub(b, places_block, ""), "places: expected a non-empty")
    learn("learn_binary", bytes(range(256)), "not UTF-8 text")
    learn("learn_alias_bomb", _alias_bomb(8), "at most 100,000 are allowed")
    c.support(SUPPORT_DEMOS, _write_h5(_demo_spec((True, False))))


def _directory_writer(name: str, data: bytes) -> Callable[[Path], None]:
    def write(path: Path) -> None:
        path.mkdir()
        (path / name).write_bytes(data)

    return write


# -- PNML ------------------------------------------------------------------------------------
PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"


def _pnml_doc(
    places: str | None = None, trans: str | None = None, arcs: str | None = None, net: str = ""
) -> str:
    """A plain P/T net: p0 (marked) -> t0 -> p1 -> t1 -> done (a sink, read as success)."""
    if places is None:
        places = (
            '<place id="p0"><initialMarking><text>1</text></initialMarking></place>'
            '<place id="p1"/><place id="done"/>'
        )
    if trans is None:
        trans = '<transition id="t0"/><transition id="t1"/>'
    if arcs is None:
        arcs = (
            '<arc id="a0" source="p0" target="t0"/><arc id="a1" source="t0" target="p1"/>'
            '<arc id="a2" source="p1" target="t1"/><arc id="a3" source="t1" target="done"/>'
        )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<pnml><net id="hostile" type="{PTNET}">{net}<page id="g">\n'
        f"{places}\n{trans}\n{arcs}\n</page></net></pnml>\n"
    )


_T1_TOOL = '<transition id="t1"><toolspecific tool="compskill" version="1">{}</toolspecific>'


def _json_not_chain(n: int) -> str:
    """A condition in JSON: ``n`` nested ``not`` around ``always``."""
    return '{"kind": "not", "of": ' * n + '{"kind": "always"}' + "}" * n


def _with_tool(fields: str) -> str:
    return _sub(_pnml_doc(), '<transition id="t1"/>', _T1_TOOL.format(fields) + "</transition>")


def _pnml_cases(c: Corpus) -> None:
    doc = _pnml_doc()
    p = "pnml/"

    def bad(name: str, text: str | bytes, message: list[str], argv: list[str] = IMPORT) -> None:
        c.add(f"{p}{name}.pnml", text, argv, message)

    def edit(name: str, old: str, new: str, message: list[str]) -> None:
        bad(name, _sub(doc, old, new), message)

    mark = "<initialMarking><text>1</text></initialMarking>"
    bad("empty", b"", ["not well-formed XML"])
    bad("not_xml", "places: [p0]\n", ["not well-formed XML"])
    bad("truncated", doc[: len(doc) // 2], ["not well-formed XML"])
    bad("binary", bytes(range(256)) * 2, ["not UTF-8 text"])
    bad("latin1", _sub(doc, 'id="hostile"', 'id="h\xf4te"').encode("latin-1"), ["not UTF-8"])
    bad("utf16_bom", doc.encode("utf-16"), ["UTF-16 byte-order mark"])
    bad("wrong_root", "<petrinet><net id='n'/></petrinet>", ["expected <pnml> with a <net>"])
    bad("no_net", "<pnml><page/></pnml>", ["expected <pnml> with a <net> element"])
    bad("empty_net", f'<pnml><net id="n" type="{PTNET}"/></pnml>', ["places: expected a non-"])
    bad("unbound_prefix", "<x:pnml><net id='n'/></x:pnml>", ["not well-formed XML", "unbound"])
    bad(
        "xxe_text",
        '<?xml version="1.0"?>\n<!DOCTYPE pnml [<!ENTITY x SYSTEM '
        '"file:///etc/passwd">]>\n'
        + _sub(doc, '<?xml version="1.0" encoding="UTF-8"?>\n', "").replace(
            '<place id="p1"/>', '<place id="p1"><name><text>&x;</text></name></place>'
        ),
        ["not well-formed XML"],
    )
    bad(
        "xxe_attribute",
        '<?xml version="1.0"?><!DOCTYPE pnml [<!ENTITY x SYSTEM '
        '"file:///etc/passwd">]><pnml><net id="&x;"/></pnml>',
        ["external entity"],
    )
    laughs = "".join(f'<!ENTITY l{i} "{("&l" + str(i - 1) + ";") * 10}">' for i in range(1, 10))
    bad(
        "billion_laughs",
        f'<?xml version="1.0"?><!DOCTYPE pnml [<!ENTITY l0 "lol">{laughs}]>'
        f'<pnml><net id="n"><name><text>&l9;</text></name></net></pnml>',
        ["not well-formed XML", "amplification"],
    )
    bad(
        "external_dtd",
        '<?xml version="1.0"?><!DOCTYPE pnml SYSTEM "http://example.com/x.dtd">'
        '<pnml><net id="n"/></pnml>',
        ["places: expected a non-empty"],
    )
    bad("nul_character_reference", _sub(doc, 'id="p1"', 'id="p&#0;1"'), ["not well-formed XML"])
    edit("arc_to_nowhere", 'target="done"', 'target="nowhere"', ["arcs.a3: must join a place"])
    edit("arc_from_nowhere", 'source="p0"', 'source="ghost"', ["arcs.a0: must join a place"])
    edit("arc_place_to_place", 'source="t0" target="p1"', 'source="p0" target="p1"', ["arcs.a1"])
    edit("arc_without_source", 'id="a2" source="p1" ', 'id="a2" ', ["arcs.a2: must join"])
    edit(
        "inscription_zero",
        'target="t0"/>',
        'target="t0"><inscription><text>0</text></inscription></arc>',
        ["t0.inputs.p0: must be >= 1"],
    )
    edit(
        "inscription_text",
        'target="t0"/>',
        'target="t0"><inscription><text>two</text></inscription></arc>',
        ["arcs.a0.inscription: expected an integer"],
    )
    edit(
        "marking_text",
        mark,
        "<initialMarking><text>one</text></initialMarking>",
        ["places.p0.initialMarking: expected an integer, got 'one'"],
    )
    edit(
        "marking_negative",
        mark,
        "<initialMarking><text>-3</text></initialMarking>",
        ["places.p0.tokens: must be >= 0"],
    )
    edit(
        "marking_float",
        mark,
        "<initialMarking><text>1.5</text></initialMarking>",
        ["places.p0.initialMarking: expected an integer"],
    )
    edit(
        "marking_40_digits",
        mark,
        f"<initialMarking><text>{'9' * 40}</text></initialMarking>",
        ["initialMarking: expected an integer of at most 1,000,000,000, got 40 digits"],
    )
    edit(
        "marking_ten_billion",
        mark,
        "<initialMarking><text>10000000000</text></initialMarking>",
        ["initialMarking: must be at most 1,000,000,000"],
    )
    edit("no_marking", mark, "", ["places: no place holds an initial token"])
    edit("place_without_id", '<place id="p1"/>', "<place/>", ["places: a <place> without an id"])
    edit(
        "transition_without_id",
        '<transition id="t1"/>',
        "<transition/>",
        ["transitions: a <transition> without an id"],
    )
    edit(
        "duplicate_place_id",
        '<place id="done"/>',
        '<place id="p1"/><place id="done"/>',
        ["places.p1: duplicate id"],
    )
    edit(
        "place_and_transition_same_id",
        '<transition id="t1"/>',
        '<transition id="p1"/><transition id="t1"/>',
        ["transitions.p1: duplicate id"],
    )
    edit(
        "reference_place",
        "</page>",
        '<referencePlace id="r0" ref="p0"/></page>',
        ["referencePlace 'r0': reference nodes are not supported"],
    )
    edit(
        "no_sink",
        "</page>",
        '<arc id="a4" source="done" target="t0"/></page>',
        ["no terminal place with role 'success'"],
    )
    edit("net_id_with_space", 'id="hostile"', 'id="a net"', ["name: expected a name"])
    edit(
        "final_marking_nowhere",
        "</page></net>",
        "</page><finalmarkings><marking><place "
        'idref="ghost"><text>1</text></place></marking></finalmarkings></net>',
        ["finalmarkings.ghost: names no place"],
    )
    edit(
        "final_marking_text",
        "</page></net>",
        "</page><finalmarkings><marking><place "
        'idref="done"><text>many</text></place></marking></finalmarkings></net>',
        ["finalmarkings.done: expected an integer"],
    )
    bad(
        "tool_fire_prob_text",
        _with_tool("<fire_prob>likely</fire_prob>"),
        ["transitions.t1.fire_prob: expected a number, got 'likely'"],
    )
    bad("tool_fire_prob_nan", _with_tool("<fire_prob>nan</fire_prob>"), ["expected a finite"])
    bad(
        "tool_condition_not_json",
        _with_tool("<condition>{kind: always}</condition>"),
        ["transitions.t1.condition: expected JSON"],
    )
    bad(
        "tool_condition_nested_2000",
        _with_tool("<condition>" + "[" * 2000 + "]" * 2000 + "</condition>"),
        ["transitions.t1.condition: JSON nested deeper than 60"],
    )
    bad(
        "tool_condition_not_100_deep",
        _with_tool(f"<condition>{_json_not_chain(100)}</condition>"),
        ["transitions.t1.condition: JSON nested deeper than 60"],
    )
    bad(
        "tool_condition_kind_list",
        _with_tool('<condition>{"kind": ["above"]}</condition>'),
        ["transitions.t1.condition.kind: must be one of"],
    )
    bad(
        "tool_condition_5000_digits",
        _with_tool(
            f'<condition>{{"kind": "above", "var": "x", "value": {"9" * 5000}}}</condition>'
        ),
        ["transitions.t1.condition: expected JSON"],
    )
    bad(
        "tool_condition_unknown_kind",
        _with_tool('<condition>{"kind": "maybe"}</condition>'),
        ["transitions.t1.condition.kind: must be one of"],
    )
    bad(
        "tool_role_unknown",
        _sub(
            doc,
            '<place id="done"/>',
            '<place id="done"><toolspecific '
            'tool="compskill" version="1"><role>winner</role></toolspecific></place>',
        ),
        ["places.done.role: must be one of"],
    )
    bad(
        "tool_audit_not_list",
        _sub(
            doc,
            'type="' + PTNET + '">',
            'type="' + PTNET + '">'
            '<toolspecific tool="compskill" version="1"><audit>{"a": 1}</audit></toolspecific>',
        ),
        ["audit: expected a list of records"],
    )
    many = "".join(f'<place id="q{i}"/>' for i in range(1001))
    edit("too_many_places", '<place id="p1"/>', many, ["places: a skill net holds at most 1,000"])
    bad("skill_yaml_given_as_pnml", BASE_SKILL, ["not well-formed XML"])
    c.add(
        f"{p}a_directory.pnml",
        _directory_writer("keep.txt", b"not a net\n"),
        IMPORT,
        ["is a directory"],
    )


# -- HDF5 demonstration files ----------------------------------------------------------------
PENDULUM_STATE = ["cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel", "effort"]
PENDULUM_TRANSITIONS = ["t0", "t1", "t2", "t3", "t4", "t5"]


def _demo_spec(outcomes: tuple[bool, ...] = (True,)) -> dict[str, Any]:
    """A pendulum demonstration file as plain data: one short demonstration per outcome
    (success or not), named as the built-in ``pendulum_swingup`` skill names them. With a
    success and a failure, ``learn`` takes it."""
    rng = np.random.default_rng(17)
    demos = {}
    for i, success in enumerate(outcomes):
        n = 6
        demos[f"demo_{i:05d}"] = {
            "datasets": {
                "times": np.arange(n) * 0.01,
                "states": np.round(rng.normal(size=(n, 6)), 3),
                "controls": np.round(rng.normal(size=(n, 1)), 3),
                "transition": np.array([0, 1, 1, 2, 2, 3 if success else 4], dtype=np.int16),
            },
            "attrs": {
                "success": success,
                "score": 0.9 if success else 0.1,
                "style": "calm",
                "seed": i,
                "transition_scores": "{}",
                "metadata": "{}",
            },
        }
    return {
        "attrs": {
            "format": "compskill-demos",
            "format_version": 1,
            "task": "pendulum",
            "state_names": json.dumps(PENDULUM_STATE),
            "control_names": json.dumps(["force"]),
            "transition_names": json.dumps(PENDULUM_TRANSITIONS),
        },
        "groups": demos,
    }


def _write_h5(spec: dict[str, Any]) -> Callable[[Path | io.BytesIO], None]:
    def write(path: Path | io.BytesIO) -> None:
        with h5py.File(path, "w", libver="latest") as f:
            for k, v in spec["attrs"].items():
                f.attrs[k] = v
            for name, g in spec["groups"].items():
                if callable(g):
                    g(f, name)
                    continue
                grp = f.create_group(name)
                for k, v in g["datasets"].items():
                    if callable(v):
                        v(grp, k)
                    else:
                        grp.create_dataset(k, data=v)
                for k, v in g["attrs"].items():
                    grp.attrs[k] = v

    return write


def _h5_cases(c: Corpus) -> None:
    h = "hdf5/"

    def bad(
        name: str,
        change: Callable[[dict[str, Any]], Any] | bytes,
        message: list[str],
        *,
        outcomes: tuple[bool, ...] = (True,),
        xfail: str | None = None,
    ) -> None:
        """A file the loader refuses; ``outcomes`` as `_demo_spec` (a loader's case needs one
        demonstration, one that ``learn`` refuses a success and a failure)."""
        if isinstance(change, bytes):
            data: bytes | Callable[[Path], None] = change
        else:
            spec = _demo_spec(outcomes)
            change(spec)
            data = _write_h5(spec)
        c.add(f"{h}{name}.h5", data, LEARN_DEMOS, message, xfail=xfail)

    d0 = "demo_00000"

    def ds(spec: dict[str, Any], name: str, value: Any, demo: str = d0) -> None:
        spec["groups"][demo]["datasets"][name] = value

    def attr(spec: dict[str, Any], name: str, value: Any, demo: str | None = d0) -> None:
        target = spec["attrs"] if demo is None else spec["groups"][demo]["attrs"]
        if value is None:
            del target[name]
        else:
            target[name] = value

    whole = io.BytesIO()  # a valid file's bytes, for the cases that cut or garble them
    _write_h5(_demo_spec((True, False)))(whole)
    whole = whole.getvalue()
    bad("not_hdf5", b"times,states\n0,1\n", ["not an HDF5 file"])
    bad("empty_file", b"", ["not an HDF5 file"])
    bad("truncated", whole[: len(whole) // 2], ["not an HDF5 file"])
    bad("signature_only", whole[:8] + bytes(64), ["not an HDF5 file"])
    bad("no_format", lambda s: attr(s, "format", None, None), ["attribute 'format' must be"])
    bad("wrong_format", lambda s: attr(s, "format", "compskill-skill", None), ["'format' must"])
    bad("format_version_2", lambda s: attr(s, "format_version", 2, None), ["format_version 2"])
    bad("no_state_names", lambda s: attr(s, "state_names", None, None), ["'state_names'"])
    bad("state_names_not_json", lambda s: attr(s, "state_names", "[x,", None), ["expected JSON"])
    bad(
        "state_names_duplicate",
        lambda s: attr(s, "state_names", json.dumps(["x", "x"]), None),
        ["state_names: names must be unique"],
    )
    bad(
        "unexpected_group",
        lambda s: s["groups"].update(junk=_demo_spec()["groups"][d0]),
        ["unexpected group 'junk'"],
    )
    bad(
        "missing_times",
        lambda s: s["groups"][d0]["datasets"].pop("times"),
        ["demo_00000: missing dataset 'times'"],
    )
    bad("missing_success", lambda s: attr(s, "success", None), ["missing attribute 'success'"])
    bad("states_1d", lambda s: ds(s, "states", np.zeros(6)), ["demo_00000.states:"])
    bad(
        "states_5_columns",
        lambda s: ds(s, "states", np.zeros((6, 5))),
        ["demos[0].states: expected 6 columns, got 5"],
    )
    bad("states_text", lambda s: ds(s, "states", np.array([[b"a"] * 6] * 6)), ["states"])
    bad("states_nan", lambda s: ds(s, "states", np.full((6, 6), np.nan)), ["states: expected"])
    bad(
        "states_complex",
        lambda s: ds(s, "states", np.zeros((6, 6), dtype=np.complex128)),
        ["demo_00000.states: expected real numbers, got complex"],
    )
    bad(
        "times_inf",
        lambda s: ds(s, "times", np.array([0, 0.01, np.inf, 0.03, 0.04, 0.05])),
        ["demo_00000.times: expected finite values"],
    )
    bad(
        "times_not_increasing",
        lambda s: ds(s, "times", np.array([0, 0.01, 0.01, 0.03, 0.04, 0.05])),
        ["demo_00000.times: must be strictly increasing"],
    )
    bad("times_empty", lambda s: ds(s, "times", np.zeros(0)), ["at least one step, got 0"])
    bad(
        "controls_short",
        lambda s: ds(s, "controls", np.zeros((4, 1))),
        ["demo_00000.controls: expected 6 rows (one per time), got 4"],
    )
    bad(
        "transition_float",
        lambda s: ds(s, "transition", np.zeros(6)),
        ["demo_00000.transition: expected an integer array"],
    )
    bad(
        "transition_out_of_range",
        lambda s: ds(s, "transition", np.full(6, 9, np.int16)),
        ["transition: index 9 is out of range for 6 transitions"],
    )
    bad(
        "transition_below_minus_1",
        lambda s: ds(s, "transition", np.full(6, -5, np.int16)),
        ["demo_00000.transition: indices must be >= -1, got -5"],
    )
    bad("score_above_one", lambda s: attr(s, "score", 1.5), ["demo_00000.score: must be in"])
    bad(
        "metadata_not_json",
        lambda s: attr(s, "metadata", "{oops"),
        ["demo_00000.metadata: expected JSON"],
    )
    bad(
        "extras_wrong_length",
        lambda s: ds(s, "extras", _group({"ctx": np.zeros((2, 1))})),
        ["demo_00000.extras.ctx: expected first axis of length 6"],
    )
    # a file's structure: links, groups where datasets belong, sizes it cannot hold
    bad(
        "demo_is_a_dataset",
        lambda s: s["groups"].update({d0: _dataset(np.zeros(3))}),
        ["demo_00000: expected a group of datasets, got a Dataset"],
    )
    bad(
        "states_a_group",
        lambda s: ds(s, "states", _group({"a": np.zeros(3)})),
        ["demo_00000.states: expected a dataset, got a Group"],
    )
    bad(
        "extras_a_dataset",
        lambda s: ds(s, "extras", np.zeros(6)),
        ["demo_00000.extras: expected a group of datasets"],
    )
    bad(
        "times_dangling_link",
        lambda s: ds(s, "times", _link(h5py.SoftLink("/nowhere"))),
        ["demo_00000.times: a link to '/nowhere', which is not in the file"],
    )
    bad(
        "times_external_link",
        lambda s: ds(s, "times", _link(h5py.ExternalLink("/etc/passwd", "/x"))),
        ["demo_00000.times: a link to '/etc/passwd'"],
    )
    bad(
        "demo_dangling_link",
        lambda s: s["groups"].update(demo_00001=_link(h5py.SoftLink("/gone"))),
        ["demo_00001: a link to '/gone', which is not in the file"],
    )
    bad(
        "states_declared_huge",
        lambda s: ds(s, "states", _unwritten((10**12, 6))),
        ["demo_00000.states: declares 48,000,000,000,000 bytes", "more than the file"],
    )
    bad(
        "transition_wraps_int16",
        lambda s: ds(s, "transition", np.full(6, 2**32, np.int64)),
        ["demo_00000.transition: indices must be <= 32767, got 4294967296"],
    )
    bad(
        "success_text",
        lambda s: attr(s, "success", "false"),
        ["demo_00000.success: expected true or false, got 'false'"],
    )
    bad(
        "score_text",
        lambda s: attr(s, "score", "high"),
        ["demo_00000.score: expected a real number, got 'high'"],
    )
    bad("seed_text", lambda s: attr(s, "seed", "abc"), ["demo_00000.seed: expected an integer"])
    bad(
        "metadata_nested_2000",
        lambda s: attr(s, "metadata", "[" * 2000 + "]" * 2000),
        ["demo_00000.metadata: expected JSON"],
    )
    bad(
        "format_version_array",
        lambda s: attr(s, "format_version", np.array([1, 1]), None),
        ["format_version array([1, 1]) is not supported"],
    )
    bad(
        "task_not_text",
        lambda s: attr(s, "task", np.arange(3), None),
        ["attribute 'task' must be text"],
    )
    # files that load but do not fit the skill or the task
    both = (True, False)
    bad("empty_set", lambda s: s["groups"].clear(), ["successful demonstration"])
    bad("no_failure", lambda s: None, ["no failed one among 2"], outcomes=(True, True))
    bad("no_success", lambda s: attr(s, "success", False), ["successful"])
    bad("another_task", lambda s: attr(s, "task", "nunchaku", None), ["nunchaku"], outcomes=both)
    other_state = json.dumps(["a", "b", "c", "d", "e", "f"])
    bad("state_names_of_another_skill", lambda s: attr(s, "state_names", other_state, None),
        ["state_names"], outcomes=both)  # fmt: skip
    other_transitions = json.dumps(["u0", "u1", "u2", "u3", "u4", "u5"])
    bad("transition_names_of_another_skill", lambda s: attr(s, "transition_names",
        other_transitions, None), ["transition_names"], outcomes=both)  # fmt: skip


def _dataset(data: np.ndarray) -> Callable[[h5py.Group, str], None]:
    def write(parent: h5py.Group, name: str) -> None:
        parent.create_dataset(name, data=data)

    return write


def _link(link: h5py.SoftLink | h5py.ExternalLink) -> Callable[[h5py.Group, str], None]:
    def write(parent: h5py.Group, name: str) -> None:
        parent[name] = link

    return write


def _unwritten(shape: tuple[int, ...]) -> Callable[[h5py.Group, str], None]:
    """A dataset declared with ``shape`` whose chunks are never written (it reads as zeros)."""

    def write(parent: h5py.Group, name: str) -> None:
        parent.create_dataset(name, shape=shape, dtype="f8", chunks=(1024, *shape[1:]))

    return write


def _group(datasets: dict[str, np.ndarray]) -> Callable[[h5py.Group, str], None]:
    def write(parent: h5py.Group, name: str) -> None:
        g = parent.create_group(name)
        for k, v in datasets.items():
            g.create_dataset(k, data=v)

    return write


# -- CSV motion captures (compskill filter) --------------------------------------------------
def _capture(n: int = 12) -> str:
    rows = ["t,joint_a,joint_b"]
    rows += [f"{i / 30:.4f},{math.sin(i / 5):.4f},{math.cos(i / 5):.4f}" for i in range(n)]
    return "\n".join(rows) + "\n"


def _csv_cases(c: Corpus) -> None:
    good = _capture()
    lines = good.splitlines(keepends=True)
    v = "csv/"

    def bad(name: str, text: str | bytes, message: list[str]) -> None:
        c.add(f"{v}{name}.csv", text, FILTER, message)

    def row(i: int, new: str) -> str:
        return "".join([*lines[:i], new + "\n", *lines[i + 1 :]])

    bad("empty", b"", ["empty file, expected a header row"])
    bad("header_only", lines[0], ["no samples after the header"])
    bad("blank_lines_only", "\n\n\n", ["line 1: no column 't'"])
    bad("no_t_column", good.replace("t,joint_a", "time,joint_a", 1), ["line 1: no column 't'"])
    bad("only_t_column", "t\n0\n0.1\n0.2\n", ["line 1: expected at least one channel"])
    bad("duplicate_column", good.replace("joint_b", "joint_a", 1), ["'joint_a' appears twice"])
    bad("empty_column_name", good.replace(",joint_b", ",", 1), ["column 3 has an empty name"])
    bad("non_numeric", row(3, "0.0667,abc,0.9"), ["line 4, column 'joint_a': expected a number"])
    bad("nan_cell", row(4, "0.1000,nan,0.9"), ["line 5, column 'joint_a': expected a finite"])
    bad("inf_cell", row(5, "0.1333,0.1,-inf"), ["line 6, column 'joint_b': expected a finite"])
    bad("empty_cell", row(2, "0.0333,,0.9"), ["line 3, column 'joint_a': empty cell"])
    bad("time_goes_back", row(6, "0.0100,0.1,0.2"), ["line 7, column 't': time stamps must"])
    bad("duplicate_time", row(3, lines[2].split(",")[0] + ",0.1,0.2"), ["line 4, column 't'"])
    bad("ragged_short", row(4, "0.1000,0.5"), ["line 5: expected 3 cells, got 2"])
    bad("ragged_long", row(4, "0.1000,0.5,0.5,0.5"), ["line 5: expected 3 cells, got 4"])
    bad("binary", bytes(range(1, 256)) * 2, ["not UTF-8 text: byte 0x80 at offset 127"])
    bad("latin1", good.replace("joint_a", "jo\xefnt_a", 1).encode("latin-1"), ["not UTF-8 text"])
    bad("utf16", good.encode("utf-16"), ["not UTF-8 text: byte 0xff at offset 0"])
    bad("semicolons", good.replace(",", ";"), ["line 1: no column 't'"])
    bad("time_text", row(2, "soon,0.1,0.2"), ["line 3, column 't': expected a number"])
    c.add(f"{v}a_directory.csv", _directory_writer("keep.txt", b"t,x\n"), FILTER, ["directory"])


# -- output paths through a file ----------------------------------------------------------
def _path_cases(c: Corpus) -> None:
    """A file standing where a folder of the output path should be: the input is that file."""
    blocker = b"a file, not a folder\n"
    net = "support/plain_net.pnml"
    capture = "support/capture.csv"
    in_the_way = ["--output: cannot write", "is a file, not a folder"]
    for name, argv, support, message in (
        ("net_export", ["net", "export", "pendulum_swingup", "-o", "{input}/out.pnml"], (), []),
        ("net_import", ["net", "import", "plain_net.pnml", "-o", "{input}/out.yaml"], (net,), []),
        (
            "filter",
            [*FILTER[:1], "capture.csv", "-o", "{input}/out.csv", *FILTER[4:]],
            (capture,),
            in_the_way,
        ),
        (
            "filter_deeper",
            [*FILTER[:1], "capture.csv", "-o", "{input}/sub/out.csv", *FILTER[4:]],
            (capture,),
            in_the_way,
        ),
        (
            "record",
            [
                "record",
                "pendulum",
                "--demos",
                "1",
                "--seed",
                "0",
                "-o",
                "{input}/demos.h5",
                "--workers",
                "1",
                "--no-progress",
            ],
            (),
            in_the_way,
        ),
        (
            "learn",
            [
                *LEARN_DEMOS[:2],
                "pendulum_demos.h5",
                *LEARN_DEMOS[3:5],
                "-o",
                "{input}/run",
                *LEARN_DEMOS[7:],
            ],
            (SUPPORT_DEMOS,),
            [],
        ),
    ):
        c.add(f"paths/{name}_through_a_file", blocker, argv, message, support=support)
    c.support(net, _pnml_doc().encode())
    c.support(capture, _capture().encode())


# -- run folders (compskill report) --------------------------------------------------------
#: JSON nested past the JSON reader (a RecursionError where read bare).
DEEP_JSON = "[" * 5000 + "]" * 5000
#: A trials.jsonl record with the fields its readers rely on (learning.run.RECORD_FIELDS).
TRIAL = {
    "trial": 0,
    "truth_success": True,
    "graded_success": True,
    "fire_probs": {},
    "demo_weight_by_style": {},
    "transition_scores": {},
}


def _run_folder(damage: dict[str, bytes]) -> Callable[[Path], None]:
    """A run folder with the files ``compskill report`` reads before it draws (a skill it
    never loads), ``damage`` replacing some of them."""
    files = {
        "skill/learned.json": b"{}\n",
        "config.json": json.dumps({"task": "pendulum", "demos": "demos.h5", "learner": {}}),
        "summary.json": json.dumps({"task": "pendulum", "trials": 1}),
        "trials.jsonl": json.dumps(TRIAL) + "\n",
        "evaluation.jsonl": json.dumps({"skill": "learned", "success": True, "seed": 1}) + "\n",
    }
    files.update(damage)

    def write(path: Path) -> None:
        for rel, data in files.items():
            target = path / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data.encode() if isinstance(data, str) else data)

    return write


def _run_cases(c: Corpus) -> None:
    """Damaged run-folder files: refused before a plot is written."""
    report = ["report", "{input}"]
    first = {
        "trials.jsonl": json.dumps(TRIAL) + "\n",
        "evaluation.jsonl": json.dumps({"skill": "learned", "success": True, "seed": 1}) + "\n",
    }
    for name, rel, data, message in (
        ("summary_nested", "summary.json", DEEP_JSON, "summary.json: JSON nested too deeply"),
        ("summary_not_utf8", "summary.json", b'{"task": "\xff"}', "summary.json: not UTF-8"),
        ("config_nested", "config.json", DEEP_JSON, "config.json: JSON nested too deeply"),
        (
            "trials_nested",
            "trials.jsonl",
            first["trials.jsonl"] + DEEP_JSON + "\n",
            "trials.jsonl: line 2: not valid JSON (nested too deeply)",
        ),
        (
            "trials_not_an_object",
            "trials.jsonl",
            first["trials.jsonl"] + "[0]\n",
            "trials.jsonl: line 2: expected a JSON object, got list",
        ),
        (
            "trials_missing_field",
            "trials.jsonl",
            json.dumps({k: v for k, v in TRIAL.items() if k != "graded_success"}) + "\n",
            "trials.jsonl: line 1: field 'graded_success': expected bool, missing",
        ),
        (
            "evaluation_nested",
            "evaluation.jsonl",
            first["evaluation.jsonl"] + DEEP_JSON + "\n",
            "evaluation.jsonl: line 2: not valid JSON (nested too deeply)",
        ),
        (
            "evaluation_not_utf8",
            "evaluation.jsonl",
            first["evaluation.jsonl"].encode() + b'{"skill": "\xe9"}\n',
            "evaluation.jsonl: line 2: not UTF-8",
        ),
    ):
        c.add(f"run/report_{name}", _run_folder({rel: data}), report, [message])


def build() -> Corpus:
    """Every case of the corpus (nothing written yet)."""
    c = Corpus()
    _skill_cases(c)
    _pnml_cases(c)
    _h5_cases(c)
    _csv_cases(c)
    _path_cases(c)
    _run_cases(c)
    return c


def write(root: Path = HERE) -> list[dict[str, Any]]:
    """Write the corpus's files under ``root`` and its manifest ``root/cases.yaml``, keeping
    the entries written by hand; return the manifest's cases."""
    corpus = build()
    for rel, writer in corpus.writers.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.is_dir():
            for sub in sorted(path.rglob("*"), reverse=True):
                sub.rmdir() if sub.is_dir() else sub.unlink()
            path.rmdir()
        elif path.exists():
            path.unlink()
        writer(path)
    made = {case["id"] for case in corpus.cases}
    manifest = root / MANIFEST
    old = yaml.safe_load(manifest.read_text()) if manifest.exists() else None
    kept = [case for case in (old or {}).get("cases", []) if case["id"] not in made]
    cases = corpus.cases + kept
    header = (
        "# The hostile-input corpus: one case per input file (tests/test_hostile_corpus.py).\n"
        "# Written by tests/hostile/make_corpus.py; an entry added by hand (with its file) is\n"
        "# kept when the script runs again. Fields: input (the file or folder, relative to\n"
        "# tests/hostile), argv ({input} is its name in the test's folder; support files lie\n"
        "# beside it), exit, message (fragments of stderr; the input's name is expected too),\n"
        "# output (must not exist afterwards), xfail (a strict xfail, with its reason).\n"
    )
    text = yaml.safe_dump({"cases": cases}, sort_keys=False, width=100, allow_unicode=True)
    manifest.write_text(header + text)
    return cases


if __name__ == "__main__":
    cases = write(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE)
    print(f"wrote {len(cases)} cases")
