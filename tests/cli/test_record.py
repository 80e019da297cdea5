import pytest

from compskill.cli import main
from compskill.cli import record as record_cli
from compskill.data import load_demos


def _argv(path, *extra, task="pendulum", demos="2"):
    return ["record", task, "--demos", demos, "--seed", "3", "-o", str(path), *extra]


def test_record_writes_a_loadable_file_and_prints_a_summary(tmp_path, capsys):
    path = tmp_path / "demos.h5"
    assert main(_argv(path, "--workers", "1", "--no-progress", "--exact")) == 0
    ds = load_demos(path)
    assert ds.task == "pendulum" and len(ds) == 2
    out = capsys.readouterr().out
    assert "style" in out and "all" in out and "2 demonstrations of 'pendulum'" in out
    for d in ds:
        assert d.style in out


def test_a_set_without_a_failure_is_recorded_larger_until_the_critic_has_both(tmp_path, capsys):
    import numpy as np

    exact = tmp_path / "exact.h5"
    assert main(_argv(exact, "--workers", "1", "--no-progress", "--exact")) == 0
    assert all(d.success for d in load_demos(exact))  # two successes: learn would refuse them
    assert "warning: no failed demonstration among 2" in capsys.readouterr().err
    path = tmp_path / "demos.h5"
    assert main(_argv(path, "--workers", "1", "--no-progress")) == 0
    assert "note: no failed demonstration among 2" in capsys.readouterr().err
    ds = load_demos(path)
    assert len(ds) == 4 and 0 < len(ds.successes) < 4
    for a, b in zip(load_demos(exact), ds, strict=False):  # the larger set begins with them
        np.testing.assert_array_equal(a.controls, b.controls)


def test_existing_output_is_kept_unless_forced(tmp_path, capsys):
    path = tmp_path / "demos.h5"
    path.write_bytes(b"keep me")
    assert main(_argv(path, "--workers", "1", "--no-progress")) == 2
    assert "exists (use --force to overwrite)" in capsys.readouterr().err
    assert path.read_bytes() == b"keep me"
    assert (
        main(_argv(path, "--workers", "1", "--no-progress", "--force", "--exact", demos="1")) == 0
    )
    assert len(load_demos(path)) == 1


@pytest.mark.parametrize(
    ("argv_kwargs", "message"),
    [
        ({"demos": "0"}, "--demos/-n: must be >= 1, got 0"),
        ({"demos": "many"}, "--demos/-n: expected an integer, got 'many'"),
    ],
)
def test_bad_arguments_give_clear_errors_and_write_nothing(tmp_path, capsys, argv_kwargs, message):
    path = tmp_path / "demos.h5"
    with pytest.raises(SystemExit) as exc:
        main(_argv(path, **argv_kwargs))
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not path.exists()


def test_an_unknown_task_exits_2_and_lists_the_known_ones(tmp_path, capsys):
    path = tmp_path / "demos.h5"
    assert main(_argv(path, task="juggling")) == 2
    err = capsys.readouterr().err
    assert "unknown task 'juggling'" in err and "nunchaku" in err and "pendulum" in err
    assert not path.exists()


def test_bad_seed_and_workers_are_rejected(tmp_path, capsys):
    path = tmp_path / "demos.h5"
    for argv in (
        ["record", "pendulum", "--demos", "1", "--seed", "-4", "-o", str(path)],
        _argv(path, "--workers", "0"),
    ):
        with pytest.raises(SystemExit):
            main(argv)
        assert "must be >= " in capsys.readouterr().err
    assert not path.exists()


def test_missing_mentor_module_says_the_task_is_not_available(tmp_path, capsys, monkeypatch):
    import dataclasses

    from compskill.learning import tasks

    spec = tasks.get_task("nunchaku")
    absent = dataclasses.replace(spec, record="compskill.tasks._absent:record_demos")
    monkeypatch.setitem(tasks._TASKS, "nunchaku", absent)
    path = tmp_path / "demos.h5"
    assert main(_argv(path, task="nunchaku")) == 1
    err = capsys.readouterr().err
    assert "task 'nunchaku' is not available" in err and "compskill.tasks._absent" in err
    assert not path.exists()


def test_load_recorder_resolves_the_pendulum_and_rejects_unknown_tasks():
    from compskill.tasks.pendulum.mentor import record_demos

    assert record_cli.load_recorder("pendulum") is record_demos
    with pytest.raises(ValueError, match=r"task: unknown task .juggling.; known:"):
        record_cli.load_recorder("juggling")


def test_more_demonstrations_than_a_file_holds_are_refused_before_recording(
    tmp_path, capsys, monkeypatch
):
    def never(*args, **kwargs):
        raise AssertionError("recorded")

    monkeypatch.setattr(record_cli, "load_recorder", lambda task: never)
    monkeypatch.setattr(record_cli, "MAX_DEMOS", 5)
    path = tmp_path / "demos.h5"
    assert main(_argv(path, "--no-progress", demos="6")) == 2
    assert "--demos: a demonstration file holds at most 5 (MAX_DEMOS), got 6" in (
        capsys.readouterr().err
    )
    assert not path.exists()


def test_recording_more_for_the_critic_stops_at_the_limit(tmp_path, capsys, monkeypatch):
    import numpy as np

    from compskill.data import Demonstration, DemoSet

    asked = []

    def all_succeed(n, seed, **kwargs):  # a set the critic cannot learn from: no failure
        asked.append(n)
        one = Demonstration(
            np.arange(3.0), np.zeros((3, 1)), np.zeros((3, 1)), [0, 0, 0], True, 1.0
        )
        return DemoSet("toy", ["x"], ["u"], ["t0"], [one] * n)

    monkeypatch.setattr(record_cli, "load_recorder", lambda task: all_succeed)
    monkeypatch.setattr(record_cli, "MAX_DEMOS", 5)
    assert main(_argv(tmp_path / "d.h5", "--no-progress", demos="2")) == 0
    assert asked == [2, 4, 5]  # without the limit: 2, 4, 8
    assert len(load_demos(tmp_path / "d.h5")) == 5
