"""The bounded YAML loader: it stops composing at the node and depth limits, and otherwise loads
what ``yaml.safe_load`` loads."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill.petri import SkillFileError, definition, loads_skill
from compskill.petri._yaml import BoundedLoader, YAMLLimitError


def _load(text: str, max_nodes: int = 10_000, max_depth: int = 64):
    loader = BoundedLoader(text, max_nodes=max_nodes, max_depth=max_depth)
    try:
        return loader.construct_document(loader.get_single_node()), loader
    finally:
        loader.dispose()


def test_composing_stops_at_the_first_node_over_the_limit():
    text = "[" + ", ".join(str(i) for i in range(1000)) + "]"
    loader = BoundedLoader(text, max_nodes=50, max_depth=64)
    with pytest.raises(YAMLLimitError, match="more than 50 nodes"):
        loader.get_single_node()
    assert loader.n_nodes == 51  # the other 950 scalars were never composed


def test_a_document_of_exactly_the_limit_loads():
    assert _load("[1, 2, 3]", max_nodes=4)[0] == [1, 2, 3]  # a sequence and three scalars
    with pytest.raises(YAMLLimitError):
        _load("[1, 2, 3]", max_nodes=3)


def test_an_alias_counts_once_as_written():
    value, loader = _load("a: &x [1, 2]\nb: *x\nc: *x\n")
    assert value == {"a": [1, 2], "b": [1, 2], "c": [1, 2]}
    assert loader.n_nodes == 1 + 3 + 3 + 2  # the mapping, 3 keys, [1, 2] (3 nodes), 2 aliases


def test_block_nesting_is_bounded_without_brackets():
    text = "".join("  " * d + f"k{d}:\n" for d in range(8)) + "  " * 8 + "leaf: 1\n"
    # nine mappings, one inside the other, and the scalar 1: ten levels
    assert _load(text, max_depth=10)[0]["k0"]["k1"]["k2"]["k3"]["k4"]["k5"]["k6"]["k7"]
    with pytest.raises(YAMLLimitError, match="nested deeper than 9 levels"):
        _load(text, max_depth=9)


def test_a_skill_file_over_the_node_limit_is_refused_with_the_limit(monkeypatch):
    monkeypatch.setattr(definition, "MAX_YAML_NODES", 40)
    text = "format: compskill-skill\nstate:\n" + "".join(f"- s{i}\n" for i in range(100))
    with pytest.raises(SkillFileError, match="more than 40 nodes") as info:
        loads_skill(text, "big.yaml")
    # nodes 1-5: the mapping, format, its value, state, the list; node 41 is s35, on line 38
    assert info.value.problems == [
        "(top level): more than 40 nodes (the limit is reached at line 38)"
    ]


def test_a_skill_file_nested_too_deep_in_blocks_is_refused(monkeypatch):
    monkeypatch.setattr(definition, "MAX_YAML_DEPTH", 6)
    text = "name: x\ndescription:\n" + "".join("  " * d + f"k{d}:\n" for d in range(1, 9)) + "  1"
    with pytest.raises(SkillFileError, match=r"nested deeper than 6 levels \(at line"):
        loads_skill(text)


_scalars = st.none() | st.booleans() | st.integers(-(10**6), 10**6) | st.text(max_size=8)
_documents = st.recursive(
    _scalars,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner, max_size=4)
    ),
    max_leaves=20,
)


@settings(max_examples=60, deadline=None)
@given(_documents, st.booleans())
def test_it_loads_what_safe_load_loads(doc, flow):
    text = yaml.safe_dump(doc, default_flow_style=flow, allow_unicode=True)
    assert _load(text)[0] == yaml.safe_load(text)


def test_libyaml_scans_when_pyyaml_has_it():
    from compskill.petri import _yaml

    assert _yaml.LIBYAML == yaml.__with_libyaml__


def test_a_scanner_error_names_the_character_there():
    # PyYAML's scanner names it ("found character '\t' that ..."); libyaml's message does not
    with pytest.raises(yaml.YAMLError, match=r"'\\t'") as info:
        _load("name: x\n\t- a\n")
    assert "line 2, column 1" in str(info.value)
