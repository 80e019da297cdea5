"""``compskill net-demo``: runs end to end, writes loadable files, is reproducible."""

from __future__ import annotations

import json

from compskill.cli import main
from compskill.petri import FiringTrace, PrototypeCondition, load_skill
from compskill.petri.export import read_pnml


def test_demo_writes_an_adapted_net_and_traces(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["net-demo", "--out", str(out), "--episodes", "3", "--seed", "5"]) == 0
    printed = capsys.readouterr().out
    assert "synthetic signal, not physics" in printed and "outcome" in printed
    skill = load_skill(out / "nunchaku_flip.adapted.yaml")
    assert isinstance(skill.net.condition("t2"), PrototypeCondition)
    assert [r.action for r in skill.net.audit] == ["decay", "update_condition", "reset_fire_prob"]
    assert read_pnml(out / "nunchaku_flip.adapted.pnml")[0] == skill
    assert (out / "nunchaku_flip.adapted.dot").read_text().startswith("digraph")
    assert (out / "nunchaku_flip.adapted.png").read_bytes()[:4] == b"\x89PNG"
    episodes = json.loads((out / "episodes.json").read_text())["episodes"]
    assert len(episodes) == 6
    for ep in episodes:
        trace = FiringTrace.load(out / "traces" / f"episode_{ep['episode']:03d}.jsonl")
        assert trace.fired() == ep["fired"] and trace.fired()[0] == "t0"

    again = tmp_path / "again"
    assert main(["net-demo", "--out", str(again), "--episodes", "3", "--seed", "5"]) == 0
    assert (again / "episodes.json").read_text() == (out / "episodes.json").read_text()


def test_demo_rejects_bad_arguments(tmp_path, capsys):
    assert main(["net-demo", "--out", str(tmp_path), "--episodes", "0"]) == 2
    assert "--episodes >= 1" in capsys.readouterr().err
