"""PNML import parses the document as a stream, within MAX_XML_ELEMENTS elements."""

from __future__ import annotations

import pytest

from compskill.petri import SkillFileError, export, from_pnml

_HEAD = (
    '<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">'
    '<place id="p0"><initialMarking><text>1</text></initialMarking></place><place id="p1"/>'
    '<transition id="t0"/><arc id="a" source="p0" target="t0"/>'
    '<arc id="b" source="t0" target="p1"/>'
)
_TAIL = "</page></net></pnml>"


def test_a_document_over_the_element_limit_is_refused_where_it_passes_it(monkeypatch):
    monkeypatch.setattr(export, "MAX_XML_ELEMENTS", 50)
    skill, _ = from_pnml(_HEAD + "<g/>" * 40 + _TAIL)  # 10 elements of the net and 40 more
    assert skill.net.places == ("p0", "p1")
    with pytest.raises(SkillFileError, match="more than 50 XML elements"):
        from_pnml(_HEAD + "<g/>" * 41 + _TAIL)
    # the stream stops at the limit: what follows it is never parsed
    broken = _HEAD + "<g/>" * 200_000 + "<not closed" + _TAIL
    with pytest.raises(SkillFileError, match="more than 50 XML elements") as info:
        from_pnml(broken)
    assert "well-formed" not in str(info.value)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "no element found"),
        ("<pnml><net>", "no element found"),
        ("<a></b>", "mismatched tag: line 1, column 5"),
        (
            '<?xml version="1.0"?><!DOCTYPE a [<!ENTITY e0 "lollollol">'
            + "".join(f'<!ENTITY e{k} "{f"&e{k - 1};" * 10}">' for k in range(1, 9))
            + "]><a>&e8;</a>",
            "amplification",
        ),
    ],
)
def test_xml_errors_are_named_as_before(text, message):
    with pytest.raises(SkillFileError, match=f"not well-formed XML: .*{message}"):
        from_pnml(text)
