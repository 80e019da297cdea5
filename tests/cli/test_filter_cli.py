"""Tests of ``compskill filter``."""

import csv
import re

import numpy as np
import pytest

from compskill.cli import main


def _capture(path, rate=30.0, delay=1 / 30, duration=2.0, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    taken = np.arange(0.0, duration, 1.0 / rate)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "j1", "j2"])
        for s in taken:
            j1 = np.sin(2 * np.pi * s) + noise * rng.normal()
            w.writerow([repr(float(v)) for v in (s + delay, j1, 0.2 - s)])
    return path


def _read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_filter_command_writes_the_estimates(tmp_path, capsys):
    src = _capture(tmp_path / "cap.csv", noise=1e-3)
    dst = tmp_path / "est.csv"
    argv = ["filter", str(src), "--rate-in", "30", "--delay", "0.0333333333333"]
    rc = main([*argv, "--rate-out", "1000", "-o", str(dst)])
    assert rc == 0
    assert "wrote" in capsys.readouterr().out
    header, table = _read(dst)
    assert header == ["t", "j1", "j2", "j1_d1", "j2_d1"]
    t = table[:, 0]
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=1e-9)
    late = t > 0.5
    err = table[late, 1] - np.sin(2 * np.pi * t[late])
    assert np.sqrt(np.mean(err**2)) < 0.02
    np.testing.assert_allclose(table[late, 2], 0.2 - t[late], atol=1e-2)
    np.testing.assert_allclose(table[late, 4], -1.0, atol=0.05)


def test_filter_command_options(tmp_path):
    src = _capture(tmp_path / "cap.csv", noise=1e-3)
    base = ["filter", str(src), "--rate-in", "30", "--delay", "0.0333333333333"]
    outs = {}
    for name, extra in {
        "default": [],
        "smooth": ["--smooth"],
        "fixed": ["--fixed-q", "--q", "1e3"],
        "order1": ["--order", "1", "--meas-std", "0.01", "--q-min", "1", "--q-max", "1e9"],
    }.items():
        dst = tmp_path / f"{name}.csv"
        assert main([*base, "--rate-out", "500", "-o", str(dst), *extra]) == 0
        outs[name] = _read(dst)[1]
    for name in ("smooth", "fixed", "order1"):
        assert outs[name].shape == outs["default"].shape
        assert not np.array_equal(outs[name], outs["default"]), name


@pytest.mark.parametrize(
    "content, extra, message",
    [
        ("t,j1\n0.0,1\n0.1,2\n0.05,3\n", [], "line 4, column 't': time stamps must increase"),
        ("t,j1\n0.0,1\n0.1,\n", [], r"line 3, column 'j1': empty cell \(missing value\)"),
        ("t,j1\n0.0,1\n0.1,NaN\n", [], "line 3, column 'j1': expected a finite number"),
        ("time,j1\n0.0,1\n0.1,2\n", [], "line 1: no column 't'"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--rate-in", "0"], r"rate_in: must be in \(0, inf\)"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--delay", "-0.1"], r"delay: must be in \[0, inf\)"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--rate-out", "0"], r"rate_out: must be in \(0, inf\)"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--rate-out", "5"], "rate_out: must be >= rate_in"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--rate-in", "30"], "rate_in: the samples arrive"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--order", "-1"], r"order: must be in \[0, inf\]"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--order", "0"], "order: must be >= 1 to write"),
        ("t,j1\n0.0,1\n0.1,2\n0.2,3\n", ["--meas-std", "0"], "meas_std: expected values > 0"),
    ],
)
def test_filter_command_errors(tmp_path, capsys, content, extra, message):
    src = tmp_path / "cap.csv"
    src.write_text(content)
    dst = tmp_path / "est.csv"
    opts = {"--rate-in": "10", "--delay": "0.1", "--rate-out": "100"}
    for flag, value in zip(extra[::2], extra[1::2], strict=True):
        opts[flag] = value
    argv = ["filter", str(src), "-o", str(dst)]
    for flag, value in opts.items():
        argv += [flag, value]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("compskill filter: error: ")
    assert re.search(message, err), err
    assert not dst.exists()


def test_missing_input_file_and_usage(tmp_path, capsys):
    dst = tmp_path / "est.csv"
    argv = ["filter", str(tmp_path / "none.csv"), "--rate-in", "10", "--delay", "0"]
    assert main([*argv, "-o", str(dst)]) == 2
    assert "No such file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["filter", "x.csv", "--rate-in", "10", "-o", str(dst)])  # no --delay
    assert exc.value.code == 2
    assert not dst.exists()


def _sine_capture(path, hz=0.7, seconds=3.0):
    t = np.arange(0.0, seconds, 1 / 30)
    y = np.sin(2 * np.pi * hz * t) + np.random.default_rng(0).normal(0, 0.002, t.size)
    path.write_text(
        "t,j1\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y, strict=True))
    )
    return path


def test_an_order_beyond_the_maximum_is_refused_and_nothing_is_written(tmp_path, capsys):
    from compskill.filtering.samples import MAX_ORDER

    src, dst = _sine_capture(tmp_path / "cap.csv"), tmp_path / "est.csv"
    argv = ["filter", str(src), "-o", str(dst), "--rate-in", "30", "--delay", "0.0333"]
    assert main([*argv, "--order", str(MAX_ORDER + 7)]) == 2
    assert f"order: expected an integer in [0, {MAX_ORDER}]" in capsys.readouterr().err
    assert not dst.exists()


def test_an_unbounded_output_rate_is_refused_before_any_work(tmp_path, capsys):
    src, dst = _sine_capture(tmp_path / "cap.csv"), tmp_path / "est.csv"
    argv = ["filter", str(src), "-o", str(dst), "--rate-in", "30", "--delay", "0.0333"]
    assert main([*argv, "--rate-out", "1e9"]) == 2
    assert "numbers; at most 1,000,000 are written unless asked" in capsys.readouterr().err
    assert main([*argv, "--rate-out", "1e9", "--large"]) == 2
    assert "output rows, at most 10,000,000" in capsys.readouterr().err
    assert not dst.exists()


def test_a_large_output_is_written_only_with_large(tmp_path, capsys, monkeypatch):
    import compskill.cli.filter as filter_cli

    monkeypatch.setattr(filter_cli, "MAX_CSV_VALUES", 1000)
    src, dst = _sine_capture(tmp_path / "cap.csv"), tmp_path / "est.csv"
    argv = ["filter", str(src), "-o", str(dst), "--rate-in", "30", "--delay", "0.0333"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "at most 1,000 are written unless asked (compskill filter --large" in err
    assert not dst.exists()
    assert main([*argv, "--large"]) == 0
    assert dst.exists()


def test_the_output_never_overwrites_the_input_or_an_existing_file_without_force(tmp_path, capsys):
    src, dst = _sine_capture(tmp_path / "cap.csv"), tmp_path / "est.csv"
    before = src.read_bytes()
    argv = ["--rate-in", "30", "--delay", "0.0333", "--rate-out", "100"]
    assert main(["filter", str(src), "-o", str(src), *argv, "--force"]) == 2
    assert "is the input file" in capsys.readouterr().err
    assert src.read_bytes() == before
    dst.write_text("keep me")
    assert main(["filter", str(src), "-o", str(dst), *argv]) == 2
    assert "exists (use --force to overwrite)" in capsys.readouterr().err
    assert dst.read_text() == "keep me"
    assert main(["filter", str(src), "-o", str(dst), *argv, "--force"]) == 0
    assert dst.read_text().startswith("t,")


def test_a_diverging_filter_is_an_error_not_nan_rows(monkeypatch):
    import compskill.filtering.samples as samples

    monkeypatch.setattr(samples, "MAX_ORDER", 20)
    t = np.arange(0.0, 3.0, 1 / 30)
    y = np.sin(2 * np.pi * 0.7 * t) + np.random.default_rng(0).normal(0, 0.002, t.size)
    with pytest.raises(FloatingPointError, match="the filter diverged"):
        samples.filter_samples(t, y[:, None], rate_in=30, delay=1 / 30, rate_out=1000, order=15)


def test_a_cell_over_the_csv_field_limit_is_an_error_naming_the_line(tmp_path, capsys):
    # 140,000 characters in one cell: over the csv module's limit (was a _csv.Error traceback);
    # made here rather than kept in tests/hostile/, which holds small files
    src, dst = tmp_path / "cap.csv", tmp_path / "est.csv"
    src.write_text("t,j1\n0.0,1.0\n0.1," + "7" * 140_000 + "\n")
    assert main(["filter", str(src), "-o", str(dst), "--rate-in", "10", "--delay", "0"]) == 2
    err = capsys.readouterr().err
    assert f"{src}, line 3: not readable as CSV (field larger than field limit" in err
    assert not dst.exists()
