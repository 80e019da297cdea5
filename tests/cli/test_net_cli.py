"""``compskill net``: exit codes, messages, and no output for bad input."""

from __future__ import annotations

import pytest
import yaml

from compskill.cli import main
from compskill.learning.tasks import skill_file
from compskill.petri import load_skill


@pytest.fixture
def bad_skill(tmp_path):
    d = yaml.safe_load(skill_file("pendulum_swingup").read_text())
    d["transitions"]["t2"]["fire_prob"] = 1.5
    d["transitions"]["t3"]["inputs"] = ["P7"]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    return path


def test_validate_ok(capsys):
    assert main(["net", "validate", "nunchaku_flip"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and out[0].startswith("OK: nunchaku_flip: 6 places, 9 transitions")


def test_validate_lists_every_problem_and_exits_2(bad_skill, capsys):
    assert main(["net", "validate", str(bad_skill)]) == 2
    err = capsys.readouterr().err
    assert "2 problems" in err
    assert "transitions.t2.fire_prob: must be in [0, 1], got 1.5" in err
    assert "transitions.t3.inputs: unknown place 'P7'" in err


def test_validate_missing_file(tmp_path, capsys):
    assert main(["net", "validate", str(tmp_path / "nope.yaml")]) == 2
    assert "skill file not found" in capsys.readouterr().err


def test_show_prints_the_tables(capsys):
    assert main(["net", "show", "pendulum_swingup"]) == 0
    out = capsys.readouterr().out
    for text in (
        "place",
        "PF_success",
        "transition",
        "lambda",
        "pole_cos < 0.85",
        "swing (reactive)",
    ):
        assert text in out
    assert "3 s or until pole_cos < 0.5" in out


@pytest.mark.parametrize(
    ("fmt", "magic"), [("pnml", b"<?xml"), ("dot", b"digraph"), ("png", b"\x89PNG")]
)
def test_export_each_format(tmp_path, capsys, fmt, magic):
    out = tmp_path / f"net.{fmt}"
    assert main(["net", "export", "nunchaku_flip", "--format", fmt, "-o", str(out)]) == 0
    assert out.read_bytes().startswith(magic)
    assert main(["net", "export", "nunchaku_flip", "-o", str(out)]) == 2  # exists, no --force
    assert "exists (use --force to overwrite)" in capsys.readouterr().err
    assert main(["net", "export", "nunchaku_flip", "-o", str(out), "--force"]) == 0


@pytest.mark.parametrize("fmt", ["pnml", "dot", "png"])
def test_export_of_a_bad_skill_writes_nothing(tmp_path, bad_skill, capsys, fmt):
    out = tmp_path / "out" / f"net.{fmt}"
    assert main(["net", "export", str(bad_skill), "-f", fmt, "-o", str(out)]) == 2
    assert "transitions.t2.fire_prob" in capsys.readouterr().err
    assert not out.parent.exists()


def test_export_needs_a_known_format(tmp_path, capsys):
    assert main(["net", "export", "nunchaku_flip", "-o", str(tmp_path / "net.svg")]) == 2
    assert "--format: must be one of" in capsys.readouterr().err
    assert not (tmp_path / "net.svg").exists()


def test_import_round_trip_and_plain_defaults(tmp_path, capsys):
    pnml = tmp_path / "net.pnml"
    assert main(["net", "export", "pendulum_swingup", "-o", str(pnml)]) == 0
    out = tmp_path / "skill.yaml"
    assert main(["net", "import", str(pnml), "-o", str(out)]) == 0
    assert "0 defaults applied" in capsys.readouterr().out
    assert load_skill(out) == load_skill(skill_file("pendulum_swingup"))

    plain = tmp_path / "plain.pnml"
    plain.write_text(
        '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml"><net id="n" '
        'type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">'
        '<place id="a"><initialMarking><text>1</text></initialMarking></place><place id="b"/>'
        '<transition id="t"/><arc id="x" source="a" target="t"/><arc id="y" source="t" target="b"/>'
        "</page></net></pnml>"
    )
    out2 = tmp_path / "plain.yaml"
    assert main(["net", "import", str(plain), "-o", str(out2)]) == 0
    printed = capsys.readouterr().out
    assert "default: places.b: sink place, role 'success'" in printed
    assert "default: transitions.t: fire_prob 1.0" in printed
    assert load_skill(out2).net.place_info("b").role == "success"


def test_import_of_an_unusable_net_writes_nothing(tmp_path, capsys):
    cyclic = tmp_path / "cyclic.pnml"
    cyclic.write_text(
        '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml"><net id="n" '
        'type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">'
        '<place id="a"><initialMarking><text>1</text></initialMarking></place>'
        '<transition id="t"/><arc id="x" source="a" target="t"/><arc id="y" source="t" target="a"/>'
        "</page></net></pnml>"
    )
    out = tmp_path / "skill.yaml"
    assert main(["net", "import", str(cyclic), "-o", str(out)]) == 2
    assert "no terminal place with role 'success'" in capsys.readouterr().err
    assert not out.exists()


def test_validate_prints_structural_warnings_but_succeeds(tmp_path, capsys):
    d = yaml.safe_load(skill_file("pendulum_swingup").read_text())
    d["places"]["P9"] = {}
    path = tmp_path / "warn.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    assert main(["net", "validate", str(path)]) == 0
    captured = capsys.readouterr()
    assert captured.out.rstrip().endswith("2 warnings")
    assert "warning: places.P9: not reachable" in captured.err
