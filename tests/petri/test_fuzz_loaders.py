"""Fuzzing the skill-file and PNML loaders: on any text or bytes, and on valid files broken
line by line, they return a skill or raise their documented error (SkillFileError), nothing
else; a skill that loads saves and loads back equal."""

from __future__ import annotations

import json
import re
from xml.sax.saxutils import escape as xml_escape

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from compskill.learning.tasks import skill_file
from compskill.petri import SkillFileError, dump_skill, load_skill, loads_skill
from compskill.petri.export import from_pnml, read_pnml, to_pnml

SKILLS = {name: skill_file(name).read_text() for name in ("pendulum_swingup", "nunchaku_flip")}
PNML = {name: to_pnml(loads_skill(text)) for name, text in SKILLS.items()}

#: Values a YAML scalar is replaced with: other types, bad numbers, YAML's own traps.
YAML_VALUES = (
    "~", "[]", "{}", "''", "-1", "0", "1.5", "1e400", ".nan", "-.inf", "true", "2001-12-14",
    "99999999999999999999999999999", "9" * 120, "[a, b]", "{kind: [above]}", "{kind: {a: 1}}",
    "{kind: not, of: {kind: not}}", "&a [*a]", "*nowhere", "!!binary aGk=", "!!set {a}",
    "!!python/object:os.system", "'\\x00'", '"\\ud800"', "\t", "{<<: [1]}", "? [a]", "P0", "t1",
)  # fmt: skip
#: Texts an XML element or attribute is given instead of its own.
PNML_VALUES = (
    "", "-1", "1.5", "nan", "inf", "9" * 40, "9" * 5000, "one", "[]", "{}", '{"kind": [1]}',
    '{"kind": "not", "of": 7}', "[" * 3000, '{"kind": "above"}', "&amp;", "&x;", "<", "p0", "t0",
    "success", "reactive", '"' * 3,
)  # fmt: skip


def _refused_or_round_trips(load, *args) -> None:
    """``load(*args)`` gives a skill that saves and loads back equal, or a SkillFileError."""
    try:
        got = load(*args)
    except SkillFileError as exc:
        assert exc.problems and all(isinstance(p, str) and p for p in exc.problems)
        return
    skill = got[0] if isinstance(got, tuple) else got
    assert loads_skill(dump_skill(skill)).equals(skill)


def _yaml_value(line: str, new: str) -> str | None:
    """``line`` with the value after its ``key:`` replaced, or None when it has none."""
    m = re.match(r"(\s*-?\s*[\w.]+:\s)", line)
    return None if m is None else f"{m.group(1)}{new}\n"


def _xml_value(line: str, new: str) -> str | None:
    """``line`` with its first element text or attribute value replaced, or None."""
    for pattern, repl in ((r">[^<]*<", f">{new}<"), (r'="[^"]*"', f'="{new}"')):
        m = re.search(pattern, line)
        if m is not None:
            return line[: m.start()] + repl + line[m.end() :]
    return None


@st.composite
def mutated(draw, texts: dict[str, str], values: tuple[str, ...], replace) -> str:
    """A valid file's text with a few lines deleted, duplicated, swapped or given another
    value (``replace(line, value)``), then maybe cut short."""
    lines = texts[draw(st.sampled_from(sorted(texts)))].splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(("delete", "duplicate", "swap", "value", "value")))
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "value":
            new = replace(lines[i], draw(st.sampled_from(values) | st.text(max_size=8)))
            lines[i] = lines[i] if new is None else new
    text = "".join(lines)
    if draw(st.booleans()):
        text = text[: draw(st.integers(0, len(text)))]
    return text


broken_skills = mutated(SKILLS, YAML_VALUES, _yaml_value)
broken_pnml = mutated(PNML, PNML_VALUES, _xml_value)

_KEYS = ("kind", "var", "value", "low", "high", "seconds", "of", "vars", "center", "tolerance")
_leaves = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.integers(10**300, 10**400)
    | st.floats()
    | st.text(max_size=6)
    | st.sampled_from(["always", "above", "not", "all", "prototype", "pole_cos", "x"])
)


class Deep(int):
    """A chain of ``not`` conditions this deep, written out as text (the YAML and JSON
    writers recurse and would stop short of it)."""

    def text(self, quote: str) -> str:
        q = quote
        head = "{" + f"{q}kind{q}: {q}not{q}, {q}of{q}: "
        return head * self + "{" + f"{q}kind{q}: {q}always{q}" + "}" * (self + 1)


#: What a condition field may hold: anything JSON holds, condition-shaped or not, or a chain
#: of ``not`` far deeper than any skill needs.
conditions = st.recursive(
    _leaves,
    lambda inner: (
        st.lists(inner, max_size=3)
        | st.dictionaries(st.sampled_from(_KEYS) | st.text(max_size=4), inner, max_size=4)
        | st.fixed_dictionaries({"kind": _leaves | inner}, optional=dict.fromkeys(_KEYS[1:], inner))
    ),
    max_leaves=12,
) | st.integers(50, 2000).map(Deep)


LOADERS = {"skill": loads_skill, "pnml": from_pnml}
FILE_READERS = {"skill.yaml": load_skill, "net.pnml": read_pnml}


@pytest.mark.parametrize("kind", sorted(LOADERS))
@given(text=st.text(max_size=400))
def test_a_loader_on_any_text(kind, text):
    _refused_or_round_trips(LOADERS[kind], text)


@pytest.mark.parametrize("name", sorted(FILE_READERS))
@given(data=st.binary(max_size=400))
def test_a_file_reader_on_any_bytes(tmp_path_factory, name, data):
    path = tmp_path_factory.mktemp("fuzz") / name
    path.write_bytes(data)
    _refused_or_round_trips(FILE_READERS[name], path)


@given(broken_skills)
def test_the_skill_loader_on_broken_skill_files(text):
    _refused_or_round_trips(loads_skill, text)


@given(broken_pnml)
def test_the_pnml_reader_on_broken_exports(text):
    _refused_or_round_trips(from_pnml, text)


def _with_a_hole(field: str) -> str:
    d = yaml.safe_load(SKILLS["pendulum_swingup"])
    d["transitions"]["t1"][field] = "HOLE"
    return yaml.safe_dump(d, sort_keys=False)


#: The pendulum's skill file with the value of t1's condition or termination left open.
WITH_A_HOLE = {field: _with_a_hole(field) for field in ("condition", "termination")}


@given(st.sampled_from(["condition", "termination"]), conditions)
def test_the_skill_loader_on_any_condition(field, value):
    flow = value.text("") if isinstance(value, Deep) else yaml.safe_dump(value, width=10**6)
    text = WITH_A_HOLE[field].replace("HOLE", flow.removesuffix("\n...\n"))
    _refused_or_round_trips(loads_skill, text)


@given(st.sampled_from(["condition", "termination"]), conditions)
def test_the_pnml_reader_on_any_condition(field, value):
    text = PNML["pendulum_swingup"]
    start = text.index(f"<{field}>") + len(field) + 2
    end = text.index(f"</{field}>", start)
    payload = value.text('"') if isinstance(value, Deep) else json.dumps(value)
    _refused_or_round_trips(from_pnml, text[:start] + xml_escape(payload) + text[end:])


@pytest.mark.parametrize("name", sorted(SKILLS))
def test_the_unbroken_files_load(name):
    """The fuzzers start from valid files (else every mutation would be refused anyway)."""
    assert loads_skill(SKILLS[name]).equals(from_pnml(PNML[name])[0])
