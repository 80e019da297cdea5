"""Tests of the CSV side: reading with line/column errors, atomic writing, filter_csv."""

import csv

import numpy as np
import pytest

from compskill.filtering import filter_csv, filter_samples, read_samples_csv


def _write(path, text):
    path.write_text(text, encoding="utf-8")
    return path


def _capture_csv(path, rate=30.0, delay=1 / 30, duration=2.0):
    taken = np.arange(0.0, duration, 1.0 / rate)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["shoulder", "t", "elbow"])
        for s in taken:
            w.writerow([repr(float(v)) for v in (np.sin(2 * np.pi * s), s + delay, 0.5 * s)])
    return path


def test_filter_csv_writes_positions_and_derivatives(tmp_path):
    src = _capture_csv(tmp_path / "in.csv")
    dst = tmp_path / "out" / "est.csv"
    out = filter_csv(src, dst, rate_in=30, delay=1 / 30, rate_out=500, meas_std=1e-6)
    with open(dst, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "shoulder", "elbow", "shoulder_d1", "elbow_d1"]
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (out.t.size, 5)
    np.testing.assert_array_equal(table[:, 0], out.t)
    np.testing.assert_array_equal(table[:, 1:3], out.x[:, :, 0])  # repr round-trips exactly
    np.testing.assert_array_equal(table[:, 3:], out.x[:, :, 1])
    late = table[:, 0] > 0.5
    np.testing.assert_allclose(table[late, 2], 0.5 * table[late, 0], atol=1e-6)  # the ramp
    np.testing.assert_allclose(table[late, 4], 0.5, atol=1e-4)
    # The same as the array API.
    t, Y, names = read_samples_csv(src)
    ref = filter_samples(t, Y, rate_in=30, delay=1 / 30, rate_out=500, meas_std=1e-6)
    np.testing.assert_array_equal(ref.x, out.x)
    assert names == ["shoulder", "elbow"]


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "empty file"),
        ("a,b\n1,2\n", r"line 1: no column 't'"),
        ("t\n0.1\n", "line 1: expected at least one channel column"),
        ("t,a,a\n0,1,2\n", "line 1: column name 'a' appears twice"),
        ("t,,a\n0,1,2\n", "line 1: column 2 has an empty name"),
        ("t,a\n", "no samples after the header"),
        ("t,a\n0.0,1\n0.1,\n", r"line 3, column 'a': empty cell \(missing value\)"),
        ("t,a\n0.0,1\n0.1,nan\n", r"line 3, column 'a': expected a finite number, got 'nan'"),
        ("t,a\n0.0,1\n0.1,inf\n", r"line 3, column 'a': expected a finite number, got 'inf'"),
        ("t,a\n0.0,1\n0.1,x1\n", r"line 3, column 'a': expected a number, got 'x1'"),
        ("t,a\n0.0,1\n0.1\n", "line 3: expected 2 cells, got 1"),
        (
            "t,a\n0.0,1\n\n0.2,1\n0.1,2\n",
            r"line 5, column 't': time stamps must increase, got 0.1 after 0.2 on line 4",
        ),
        ("t,a\n0.0,1\n0.0,2\n", r"line 3, column 't': time stamps must increase"),
    ],
)
def test_read_errors_name_line_and_column(tmp_path, text, message):
    src = _write(tmp_path / "in.csv", text)
    with pytest.raises(ValueError, match=message):
        read_samples_csv(src)


def test_nothing_is_written_on_error(tmp_path):
    src = _write(tmp_path / "in.csv", "t,a\n0.0,1\n0.1,\n")
    dst = tmp_path / "out.csv"
    with pytest.raises(ValueError):
        filter_csv(src, dst, rate_in=10, delay=0.1, rate_out=100)
    assert list(tmp_path.iterdir()) == [src]
    # An existing output is left as it was, also when the rates are the problem.
    dst.write_text("old")
    good = _capture_csv(tmp_path / "good.csv")
    with pytest.raises(ValueError, match="rate_in: the samples arrive every"):
        filter_csv(good, dst, rate_in=60, delay=0.0, rate_out=1000)
    assert dst.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.csv", "in.csv", "out.csv"]


def test_derivative_name_clash(tmp_path):
    src = _write(tmp_path / "in.csv", "t,a,a_d1\n0.0,1,2\n0.1,1,2\n")
    with pytest.raises(ValueError, match=r"output column names would repeat: \['a_d1'\]"):
        filter_csv(src, tmp_path / "o.csv", rate_in=10, delay=0, rate_out=10)
    assert not (tmp_path / "o.csv").exists()


def test_a_wide_capture_reads_and_writes_every_channel(tmp_path):
    # 20,000 columns: the header checks are linear (they once compared every pair of names)
    names = [f"c{j}" for j in range(20_000)]
    src = _write(tmp_path / "wide.csv", "t," + ",".join(names) + "\n0.0," + "1," * 19_999 + "1\n")
    out = filter_csv(src, tmp_path / "o.csv", rate_in=10, delay=0, rate_out=10, order=1)
    assert out.x.shape == (1, 20_000, 2)
    with open(tmp_path / "o.csv", newline="") as fh:
        header = next(csv.reader(fh))
    assert header == ["t", *names, *(f"{n}_d1" for n in names)]
    _write(src, "t," + ",".join(names) + ",c19998\n0.0," + "1," * 20_000 + "1\n")
    with pytest.raises(ValueError, match="line 1: column name 'c19998' appears twice"):
        read_samples_csv(src)
