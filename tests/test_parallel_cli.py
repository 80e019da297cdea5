"""The shared ``--executor/--address/--workers`` options and their use by ``compskill record``."""

import argparse
import sys

import pytest

from compskill.cli import main
from compskill.cli._executor import add_executor_args, executor_from_args
from compskill.parallel import LocalExecutor, RayExecutor


def _parse(*argv):
    parser = argparse.ArgumentParser()
    add_executor_args(parser)
    return parser.parse_args(list(argv))


def test_defaults_are_a_local_pool_on_every_core():
    args = _parse()
    assert (args.executor, args.address, args.workers) == ("local", None, None)
    assert executor_from_args(args) == LocalExecutor(None)
    assert executor_from_args(_parse("--workers", "3")) == LocalExecutor(3)


def test_ray_with_address():
    pytest.importorskip("ray")
    ex = executor_from_args(_parse("--executor", "ray", "--address", "auto", "-w", "4"))
    assert isinstance(ex, RayExecutor)
    assert (ex.workers, ex.address) == (4, "auto")


def test_address_with_local_executor_is_an_error():
    with pytest.raises(ValueError, match=r"--address: .*needs --executor ray"):
        executor_from_args(_parse("--address", "auto"))


@pytest.mark.parametrize("argv", [["--executor", "dask"], ["--workers", "0"]])
def test_bad_values_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        _parse(*argv)
    assert exc.value.code == 2
    assert f"error: argument {argv[0]}" in capsys.readouterr().err


def test_record_rejects_address_with_local(tmp_path, capsys):
    out = tmp_path / "d.h5"
    argv = ["record", "pendulum", "--demos", "1", "--seed", "0", "-o", str(out)]
    assert main([*argv, "--address", "auto", "--no-progress"]) == 2
    assert "--address" in capsys.readouterr().err
    assert not out.exists()


def test_record_without_ray_installed_says_which_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)
    out = tmp_path / "d.h5"
    argv = ["record", "pendulum", "--demos", "1", "--seed", "0", "-o", str(out)]
    assert main([*argv, "--executor", "ray", "--no-progress"]) == 1
    assert "pip install 'compskill[ray]'" in capsys.readouterr().err
    assert not out.exists()
