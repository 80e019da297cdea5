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


def test_learn_takes_its_settings_from_a_yaml_config_and_saves_them(tmp_path, capsys):
    from tests.learning import toy

    from compskill.learning.tasks import register_task

    register_task(toy.TASK)
    (tmp_path / "skill.yaml").write_text(toy.SKILL)
    toy.demos().save(tmp_path / "demos.h5")
    args = ["learn", str(tmp_path / "skill.yaml"), str(tmp_path / "demos.h5"), "--task", "reach"]
    (tmp_path / "bad.yaml").write_text("practice:\n  max_trail: 3\n")
    bad = main([*args, "-o", str(tmp_path / "bad"), "--config", str(tmp_path / "bad.yaml")])
    err = capsys.readouterr().err
    assert bad == 2 and "bad.yaml: practice.max_trail: unknown setting" in err
    assert "batch_size" in err and not (tmp_path / "bad").exists()
    (tmp_path / "learner.yaml").write_text(
        "policies: {max_fit_points: 80, n_subset: 40}\npractice: {max_trials: 8, workers: 1}\n"
        "credit: {lr: 0.2}\nseed: 5\n"
    )
    run = tmp_path / "run"
    cfg = ["--config", str(tmp_path / "learner.yaml"), "--batch-size", "2", "--no-progress"]
    assert main([*args, "-o", str(run), *cfg]) == 0
    saved = json.loads((run / "config.json").read_text())["learner"]
    assert saved["practice"]["max_trials"] == 8 and saved["practice"]["batch_size"] == 2
    assert saved["credit"]["lr"] == 0.2 and saved["seed"] == 5
    assert saved["policies"]["max_fit_points"] == 80
    assert len((run / "trials.jsonl").read_text().splitlines()) == 8


def test_demo_refuses_a_folder_holding_a_run_before_recording(tmp_path, capsys):
    out = tmp_path / "old"
    out.mkdir()
    (out / "config.json").write_text(
        json.dumps({"task": "pendulum", "demos": "d.h5", "learner": {}})
    )
    before = sorted(p.name for p in out.iterdir())
    assert main(["demo", "--task", "pendulum", "--out", str(out), "--demos", "2"]) == 2
    err = capsys.readouterr().err
    assert f"{out} holds a run already" in err and "--force" in err
    assert sorted(p.name for p in out.iterdir()) == before
