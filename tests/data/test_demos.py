import h5py
import numpy as np
import pytest

from compskill.data import Demonstration, DemoSet, concat_steps, load_demos


def _demo(n=5, d=3, k=2, seed=0, **kw):
    rng = np.random.default_rng(seed)
    return Demonstration(
        times=np.arange(n) * 1e-3,
        states=rng.normal(size=(n, d)),
        controls=rng.normal(size=(n, k)),
        transition=np.array([0] * (n // 2) + [1] * (n - n // 2)),
        success=kw.get("success", True),
        score=kw.get("score", 0.8),
        style=kw.get("style", "calm"),
        seed=seed,
        transition_scores={"t0": 0.5},
        extras={"ctx": np.ones((n, 2))},
        metadata={"note": "x"},
    )


def _set(demos):
    return DemoSet("toy", ["a", "b", "c"], ["u0", "u1"], ["t0", "t1"], demos)


def test_round_trip(tmp_path):
    ds = _set([_demo(seed=1), _demo(n=7, seed=2, success=False, score=0.1)])
    ds.save(tmp_path / "d.h5")
    back = load_demos(tmp_path / "d.h5")
    assert back.task == "toy" and back.transition_names == ["t0", "t1"]
    assert len(back) == 2
    for a, b in zip(ds, back, strict=True):
        np.testing.assert_array_equal(a.states, b.states)
        np.testing.assert_array_equal(a.transition, b.transition)
        np.testing.assert_array_equal(a.extras["ctx"], b.extras["ctx"])
        assert (a.success, a.score, a.style, a.seed) == (b.success, b.score, b.style, b.seed)
        assert a.transition_scores == b.transition_scores and a.metadata == b.metadata


def test_concat_steps_selects_transition_rows():
    ds = _set([_demo(n=4, seed=1), _demo(n=6, seed=2)])
    x, u, idx = concat_steps(ds.demos, 1)
    assert x.shape == (5, 3) and u.shape == (5, 2)
    np.testing.assert_array_equal(idx, [0, 0, 1, 1, 1])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"score": 1.5}, "score: must be in"),
        ({"times": [0.0, 0.0, 1.0]}, "times: must be strictly increasing"),
        ({"states": np.full((3, 3), np.nan)}, "states: expected finite values"),
        ({"controls": np.zeros((2, 2))}, "controls: expected 3 rows"),
        ({"transition": [0.5, 1, 1]}, "transition: expected an integer array"),
    ],
)
def test_bad_demonstration_names_the_field(change, message):
    kw = dict(
        times=[0.0, 1.0, 2.0],
        states=np.zeros((3, 3)),
        controls=np.zeros((3, 2)),
        transition=[0, 0, 1],
        success=True,
        score=0.5,
    )
    kw.update(change)
    with pytest.raises((ValueError, TypeError), match=message):
        Demonstration(**kw)


def test_set_rejects_mismatched_columns():
    with pytest.raises(ValueError, match=r"demos\[0\].states: expected 2 columns"):
        DemoSet("toy", ["a", "b"], ["u0", "u1"], ["t0", "t1"], [_demo()])


def test_load_rejects_other_version_and_leaves_file(tmp_path):
    path = tmp_path / "d.h5"
    _set([_demo()]).save(path)
    with h5py.File(path, "a") as f:
        f.attrs["format_version"] = 99
    with pytest.raises(ValueError, match="format_version 99 is not supported"):
        load_demos(path)


def test_failed_save_keeps_previous_file(tmp_path):
    path = tmp_path / "d.h5"
    _set([_demo()]).save(path)
    bad = _set([_demo()])
    bad.demos[0].metadata = {"x": object()}  # not JSON-serialisable: the save fails mid-write
    with pytest.raises(TypeError):
        bad.save(path)
    assert len(load_demos(path)) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["d.h5"]


def test_load_names_missing_dataset(tmp_path):
    path = tmp_path / "d.h5"
    _set([_demo()]).save(path)
    with h5py.File(path, "a") as f:
        del f["demo_00000/controls"]
    with pytest.raises(ValueError, match="demo_00000: missing dataset 'controls'"):
        load_demos(path)


def test_saved_files_get_the_usual_permissions(tmp_path):
    import os
    import stat

    from compskill._io import atomic_write_text

    mask = os.umask(0o022)
    try:
        atomic_write_text(tmp_path / "x.txt", "hi")
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "x.txt").stat().st_mode) == 0o644
