"""The compiled causal pass and the NumPy reader agree with the reference code they replace.

``filter_samples`` runs the reference :class:`DualRateKalmanFilter` until it is initialised and
then the compiled per-measurement pass; ``read_samples_csv`` tries NumPy's reader first. Both
must give what the step-by-step filter and the line-by-line reader give.
"""

import copy
import csv
import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill.filtering import DualRateKalmanFilter, TaylorModel, filter_samples
from compskill.filtering import files as files_mod
from compskill.filtering.samples import MAX_VALUES, arrival_steps


@pytest.fixture(autouse=True)
def _always_compiled(monkeypatch):
    """Short captures run through the reference alone; here the compiled pass must run."""
    import compskill.filtering.samples as samples

    monkeypatch.setattr(samples, "COMPILED_FROM_STEPS", 0)


def _reference(t, Y, *, rate_in, delay, rate_out, order, adaptive=True, q=None):
    """Every output step through ``DualRateKalmanFilter.step``, as the docs describe."""
    Y = np.asarray(Y, float).reshape(len(t), -1)
    L = int(np.floor(delay * rate_out + 1e-9))
    steps = arrival_steps(np.asarray(t, float), rate_in, rate_out)
    offsets = np.maximum(steps / rate_out - (t - t[0]) + (delay - L / rate_out), 0.0)
    model = TaylorModel(order, 1.0 / rate_out, L, max(1, round(rate_out / rate_in)))
    kf = DualRateKalmanFilter(model, 1e-6, n_channels=Y.shape[1], adaptive=adaptive, q=q)
    at = dict(zip(steps.tolist(), range(len(t)), strict=True))
    x = []
    for k in range(int(steps[-1]) + 1):
        i = at.get(k)
        x.append(kf.step(Y[i], offsets[i]) if i is not None else kf.step())
    return np.stack(x), kf.q


@settings(max_examples=40, deadline=None)
@given(
    rate_in=st.sampled_from([25.0, 30.0, 60.0, 100.0]),
    ratio=st.sampled_from([1, 2, 7, 10]),
    delay_frames=st.sampled_from([0.0, 0.5, 1.0, 2.3]),
    order=st.integers(0, 4),
    channels=st.integers(1, 3),
    n=st.integers(1, 60),
    jitter=st.booleans(),
    adaptive=st.booleans(),
    seed=st.integers(0, 2**16),
)
def test_the_compiled_pass_gives_what_the_reference_filter_gives(
    rate_in, ratio, delay_frames, order, channels, n, jitter, adaptive, seed
):
    rng = np.random.default_rng(seed)
    rate_out = rate_in * ratio
    gaps = np.ones(n)
    if jitter and ratio >= 7:  # at most 15 % off: two samples never share an output step
        gaps += rng.uniform(-0.15, 0.15, n)
    t = 0.3 + np.cumsum(gaps) / rate_in
    Y = np.cumsum(rng.normal(0.0, 0.05, (n, channels)), axis=0) + rng.normal(0, 1, channels)
    delay = delay_frames / rate_in
    kw = dict(rate_in=rate_in, delay=delay, rate_out=rate_out, order=order)
    got = filter_samples(t, Y, meas_std=1e-3, adaptive=adaptive, **kw)
    want_x, want_q = _reference(t, Y, adaptive=adaptive, **kw)
    assert got.x.shape == want_x.shape
    scale = np.abs(want_x).max(axis=(0, 1)) + 1.0
    np.testing.assert_allclose(got.x / scale, want_x / scale, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got.q, want_q, rtol=1e-9)


def test_a_long_gap_between_samples_is_one_prediction(monkeypatch):
    """A dropped stretch of 200 samples (2 s at 1 kHz out) is bridged as the reference does."""
    import compskill.filtering._compiled as compiled

    calls = []
    real = compiled.causal_pass
    monkeypatch.setattr(compiled, "causal_pass", lambda *a: calls.append(1) or real(*a))
    t = np.r_[np.arange(50), np.arange(250, 300)] / 100.0
    Y = np.sin(2 * np.pi * 0.5 * t)
    kw = dict(rate_in=100.0, delay=0.01, rate_out=1000.0, order=2)
    got = filter_samples(t, Y, meas_std=1e-3, **kw)
    assert calls == [1]  # the compiled pass ran
    want_x, _ = _reference(t, Y, **kw)
    np.testing.assert_allclose(got.x, want_x, rtol=1e-9, atol=1e-9)


def test_holding_more_numbers_than_the_bound_is_refused(monkeypatch):
    import compskill.filtering.samples as samples

    t = np.arange(100) / 100.0
    kw = dict(rate_in=100.0, delay=0.0, rate_out=1000.0, order=3)
    assert MAX_VALUES >= 2**20
    monkeypatch.setattr(samples, "MAX_VALUES", 8000)
    filter_samples(t, np.c_[t, t], **kw)  # 991 rows x 2 channels x 4 states: 7,928
    with pytest.raises(ValueError, match=r"rate_out: .* smoothed hold .* numbers, at most"):
        filter_samples(t, np.c_[t, t], smooth=True, **kw)
    with pytest.raises(ValueError, match=r"hold 11,892 numbers, at most 8,000"):
        filter_samples(t, np.c_[t, t, t], **kw)


# --- the reader -------------------------------------------------------------------------------

_ODD = [" 1.5", "2.5 ", "1e3", "-0", ".5", "5.", "+3", "1_000", "nan", "inf", "", " ", "x"]
_ODD += ["0x10", "1,5", "\u0661", "1e400", '"4"', "\t7"]
_CELLS = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=64).map(repr),
    st.integers(-(10**6), 10**6).map(str),
    st.sampled_from(_ODD),
)


def _slow(text, tmp_path, monkeypatch):
    monkeypatch.setattr(files_mod, "_read_fast", lambda text, where: None)
    try:
        return _read(text, tmp_path / "slow.csv")
    finally:
        monkeypatch.undo()


def _read(text, path):
    path.write_text(text, encoding="utf-8", newline="")
    try:
        return files_mod.read_samples_csv(path)
    except ValueError as exc:
        return str(exc).replace(str(path), "FILE")


@settings(max_examples=150, deadline=None)
@given(
    rows=st.lists(st.lists(_CELLS, min_size=1, max_size=3), min_size=0, max_size=6),
    crlf=st.booleans(),
    blank=st.booleans(),
)
def test_the_fast_reader_reads_what_the_line_reader_reads(rows, crlf, blank, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("csv")
    t = [repr(0.1 * (i + 1)) for i in range(len(rows))]
    lines = ["t,a,b"] + [",".join([ti, *r]) for ti, r in zip(t, rows, strict=True)]
    if blank:
        lines.insert(min(2, len(lines)), "")
    text = ("\r\n" if crlf else "\n").join(lines) + "\n"
    with pytest.MonkeyPatch.context() as mp:
        slow = _slow(text, tmp, mp)
    fast = _read(text, tmp / "fast.csv")
    if isinstance(slow, str) or isinstance(fast, str):
        assert fast == slow
    else:
        np.testing.assert_array_equal(fast[0], slow[0])
        np.testing.assert_array_equal(fast[1], slow[1])
        assert fast[2] == slow[2]


def test_the_fast_reader_reads_a_written_capture_exactly(tmp_path):
    rng = np.random.default_rng(3)
    table = np.c_[np.arange(1, 2001) / 30.0, rng.normal(size=(2000, 4))]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["a", "t", "b", "c", "d"])
    w.writerows(table[:, [1, 0, 2, 3, 4]].tolist())
    assert files_mod._read_fast(buf.getvalue(), "x") is not None  # this is the fast path
    (tmp_path / "c.csv").write_text(buf.getvalue())
    t, Y, names = files_mod.read_samples_csv(tmp_path / "c.csv")
    np.testing.assert_array_equal(t, table[:, 0])
    np.testing.assert_array_equal(Y, table[:, [1, 2, 3, 4]])
    assert names == ["a", "b", "c", "d"]


# --- the control loop's compiled frame update and table -----------------------------------


def test_the_compiled_frame_update_and_table_match_advance_and_present_table():
    from compskill.filtering import _compiled

    rng = np.random.default_rng(5)
    model = TaylorModel(2, 1e-3, 16, 17)
    a = DualRateKalmanFilter(model, 1e-6, n_channels=4)
    for _ in range(4):
        a.advance(17, rng.normal(size=4))
    b = copy.deepcopy(a)
    for g in (17, 16, 40, 1):
        z = rng.normal(size=4)
        mask = rng.random(4) > 0.3
        off = float(rng.uniform(0, 1e-3))
        a.advance(g, np.where(mask, z, np.nan), off, mask=mask)
        _compiled.fuse_frame(b, g, np.where(mask, z, 0.0), off, mask)
        np.testing.assert_allclose(b.x, a.x, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(b.P, a.P, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(b.q, a.q, rtol=1e-10)
        assert (b.steps, b.n_measurements) == (a.steps, a.n_measurements)
        X, V = np.empty((20, 4, 3)), np.empty((20, 4, 3))
        _compiled.present_rows(b, X, V)
        Xa, Va = a.present_table(20)
        np.testing.assert_allclose(X, Xa, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(V, Va, rtol=1e-9)
