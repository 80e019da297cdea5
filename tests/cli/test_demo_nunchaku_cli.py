"""``compskill demo`` on the nunchaku (its default task), on a few quickly recorded
demonstrations."""

from __future__ import annotations

import json

import pytest
from tests.cli.test_learning_cli import SUMMARY_KEYS
from tests.nunchaku_demos import demonstration

from compskill.cli import main
from compskill.data import DemoSet, load_demos
from compskill.tasks.nunchaku.demo import README_END, README_START
from compskill.tasks.nunchaku.env import ACTION_NAMES, OBSERVATION_NAMES
from compskill.tasks.nunchaku.mentor import TRANSITION_NAMES

# with pytest-xdist, on the worker that holds the shared recordings (tests/nunchaku_demos.py)
pytestmark = pytest.mark.xdist_group("nunchaku_demos")


@pytest.fixture(scope="module")
def demos_file(tmp_path_factory):
    """Three back_and_forth and one fast demonstration (small search budgets)."""
    demos = [demonstration(s) for s in (3, 5, 8)]
    demos.append(demonstration(4, "fast"))
    path = tmp_path_factory.mktemp("nunchaku") / "demos.h5"
    DemoSet(
        "nunchaku", list(OBSERVATION_NAMES), list(ACTION_NAMES), list(TRANSITION_NAMES), demos
    ).save(path)
    return path


@pytest.mark.slow
def test_nunchaku_demo_runs_the_whole_job(tmp_path, capsys, demos_file):
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\n{README_START}\nold table\n{README_END}\n\ntail\n")
    out = tmp_path / "demo"
    argv = ["demo", "--out", str(out), "--demos-file", str(demos_file), "--readme", str(readme)]
    argv += ["--max-trials", "3", "--trials", "3", "--robust", "2", "--forms-trials", "2"]
    argv += ["--mentor-trials", "2"]
    assert main([*argv, "--workers", "2"]) == 0
    printed = capsys.readouterr().out
    assert "replay open loop" in printed or "replayed open loop" in printed
    summary = json.loads((out / "summary.json").read_text())
    # the pendulum's summary keys, and the nunchaku's
    for key in (
        *SUMMARY_KEYS,
        "demo_weight_by_style",
        "replay_success_rate",
        "robustness",
        "lfd_only_by_form",
        "fire_prob_t2",
        "demo_wall_s",
    ):
        assert key in summary, key
    assert summary["task"] == "nunchaku" and summary["trials"] == 3
    # the mentor graded two practice trials, the critic (refitted on them) the third
    assert summary["mentor_graded_trials"] == 2 and summary["critic_graded_trials"] == 1
    assert len(list((out / "graded_trials").glob("*.npz"))) == 2
    assert summary["eval_trials"] == 3 and len(summary["fire_prob_t2"]) == 3
    assert set(summary["robustness"]) == {
        "stick_mass x0.9",
        "stick_mass x1.1",
        "chain_length x0.9",
        "chain_length x1.1",
    }
    assert all(r["trials"] == 2 for r in summary["robustness"].values())
    assert 0.0 <= summary["replay_success_rate"] <= 1.0
    assert len(summary["lfd_only_by_form"]) == 2
    baselines = [json.loads(line) for line in (out / "baselines.jsonl").read_text().splitlines()]
    assert sum(r["skill"] == "replay" for r in baselines) == 3
    # the baselines ran on the evaluation's trials
    evaluated = [json.loads(line) for line in (out / "evaluation.jsonl").read_text().splitlines()]
    learned_seeds = [r["seed"] for r in evaluated if r["skill"] == "learned"]
    assert [r["seed"] for r in baselines if r["skill"] == "replay"] == learned_seeds
    assert [r["seed"] for r in baselines if r.get("change") == "chain_length x1.1"] == (
        learned_seeds[:2]
    )
    # every style learns by default, the swing-up exploring the rhythms of each
    recorded = load_demos(out / "recorded_demos.h5")
    assert len(recorded) == 4
    used = load_demos(out / "demos.h5")
    assert {d.style for d in used.successes} == {d.style for d in recorded.successes}
    assert set(summary["demo_weight_by_style"]) == {d.style for d in recorded.successes}
    config = json.loads((out / "config.json").read_text())["learner"]
    assert config["exploration"]["policies"] == ["release", "swing"]
    for name in ("success_rate", "fire_probs", "demo_weights", "critic", "net", "t2_condition"):
        assert (out / "plots" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert list((out / "videos").glob("*.gif"))
    report = (out / "report.md").read_text()
    assert "## Adaptation log" in report and "{demo_wall_s}" not in report
    text = readme.read_text()
    assert "old table" not in text and text.startswith("# title") and text.endswith("tail\n")
    assert "| **compskill**" in text


def test_nunchaku_demo_rejects_bad_arguments(tmp_path, capsys):
    out = tmp_path / "d"
    assert main(["demo", "--out", str(out), "--trials", "5", "--robust", "6"]) == 2
    assert "--robust and --forms-trials must be at most --trials" in capsys.readouterr().err
    assert main(["demo", "--out", str(out), "--demos-file", str(tmp_path / "none.h5")]) == 2
    assert "--demos-file: no such file" in capsys.readouterr().err
    assert main(["demo", "--task", "pendulum", "--out", str(out), "--robust", "3"]) == 2
    assert "--robust: nunchaku only" in capsys.readouterr().err
    assert main(["demo", "--task", "pendulum", "--out", str(out), "--no-explore-swing"]) == 2
    assert "--explore-swing: nunchaku only" in capsys.readouterr().err
    assert main(["demo", "--out", str(out), "--styles", "lazy"]) == 2
    assert "--styles: expected some of" in capsys.readouterr().err
    from tests.learning import toy

    other = toy.demos(3).save(tmp_path / "reach.h5")
    assert main(["demo", "--out", str(out), "--demos-file", str(other)]) == 2
    err = capsys.readouterr().err
    assert "expected nunchaku demonstrations" in err and "got task 'reach'" in err
    # the camera's job learns from the mentor's feedback catches only
    assert main(["demo", "--vision", "--out", str(out), "--demos-file", str(other)]) == 2
    err = capsys.readouterr().err
    assert "expected nunchaku_vision demonstrations" in err and "catch='feedback'" in err
    assert not out.exists()


@pytest.mark.slow
def test_nunchaku_demo_on_the_camera_runs_the_whole_job(tmp_path):
    """``--vision``: the task nunchaku_vision from feedback demonstrations, end to end."""
    from compskill.learning.skill import LearnedSkill
    from compskill.tasks.nunchaku.env import NunchakuFlipCameraEnv
    from compskill.tasks.nunchaku.vision import CAMERA_OBSERVATION_NAMES

    demos = [demonstration(s, catch="feedback") for s in (3, 5, 8)]
    demos.append(demonstration(4, "fast", catch="feedback"))
    names = list(NunchakuFlipCameraEnv().observation_names)
    path = DemoSet(
        "nunchaku_vision", names, list(ACTION_NAMES), list(TRANSITION_NAMES), demos
    ).save(tmp_path / "feedback.h5")
    out = tmp_path / "demo"
    argv = ["demo", "--vision", "--out", str(out), "--demos-file", str(path), "--no-video"]
    argv += ["--max-trials", "3", "--trials", "3", "--robust", "0", "--forms-trials", "2"]
    assert main([*argv, "--mentor-trials", "2", "--workers", "2"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["task"] == "nunchaku_vision" and summary["eval_trials"] == 3
    assert len(summary["lfd_only_by_form"]) == 2  # the vision net's own forms learn too
    config = json.loads((out / "config.json").read_text())["learner"]["policies"]
    assert config["learn_conditions"] == ["t4"]  # t4's condition on the estimate, by Eq. (4)
    skill = LearnedSkill.load(out / "skill")
    assert skill.task == "nunchaku_vision"
    assert set(CAMERA_OBSERVATION_NAMES) <= set(skill.net.state_names)
