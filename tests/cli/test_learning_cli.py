"""``compskill learn``, ``run``, ``report`` and ``demo`` on small pendulum runs."""

from __future__ import annotations

import json

import pytest

from compskill.cli import main

#: Keys of the main job's summary.json (the nunchaku's adds its own: test_demo_nunchaku_cli).
SUMMARY_KEYS = (
    "trials",
    "success_rate_final",
    "eval_success_rate",
    "eval_trials",
    "lfd_only_success_rate",
    "critic_accuracy",
    "added_transitions",
    "adaptations",
    "wall_s",
)


@pytest.mark.slow
def test_demo_runs_the_whole_pipeline(tmp_path, capsys):
    out = tmp_path / "demo"
    code = main(
        [
            "demo",
            "--task",
            "pendulum",
            "--out",
            str(out),
            "--demos",
            "12",
            "--max-trials",
            "4",
            "--trials",
            "4",
            "--workers",
            "2",
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "eval_success_rate" in printed and "lfd_only_success_rate" in printed
    summary = json.loads((out / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in summary, key
    assert summary["trials"] == 4 and summary["eval_trials"] == 4
    assert len((out / "trials.jsonl").read_text().splitlines()) == 4
    for name in ("success_rate", "fire_probs", "demo_weights", "critic", "net"):
        assert (out / "plots" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert list((out / "videos").glob("*.gif"))

    # report and run again on the same folder
    assert main(["report", str(out)]) == 0
    assert main(["run", str(out), "--trials", "2", "--no-baseline", "--no-progress"]) == 0
    assert json.loads((out / "summary.json").read_text())["eval_trials"] == 2


def test_bad_arguments_write_nothing(tmp_path, capsys):
    assert (
        main(
            [
                "learn",
                "pendulum_swingup",
                str(tmp_path / "missing.h5"),
                "--env",
                "pendulum",
                "-o",
                str(tmp_path / "run"),
            ]
        )
        == 2
    )
    assert "DEMOS: no such file" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
    assert (
        main(
            [
                "learn",
                "pendulum_swingup",
                str(tmp_path / "x.h5"),
                "--env",
                "nope",
                "-o",
                str(tmp_path / "run"),
            ]
        )
        == 2
    )
    assert "unknown task or environment 'nope'" in capsys.readouterr().err
    assert main(["run", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err
    assert main(["demo", "--out", str(tmp_path / "d"), "--demos", "0"]) == 2
    assert not (tmp_path / "d").exists()
