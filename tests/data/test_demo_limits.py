"""load_demos reads at most MAX_DEMO_BYTES of datasets from one file, checked from their
shapes before anything is read."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from compskill.data import Demonstration, DemoSet, demos, load_demos


def _demo(n: int, seed: int) -> Demonstration:
    rng = np.random.default_rng(seed)
    return Demonstration(
        times=np.arange(n) * 1e-3,
        states=rng.normal(size=(n, 3)),
        controls=rng.normal(size=(n, 1)),
        transition=np.zeros(n, dtype=np.int16),
        success=bool(seed % 2),
        score=0.5,
    )


def _nbytes(path) -> int:
    total = 0
    with h5py.File(path) as f:
        for g in f.values():
            total += sum(ds.nbytes for ds in g.values())
    return total


def test_a_file_over_the_limit_is_refused_naming_the_dataset_it_reaches(tmp_path, monkeypatch):
    path = tmp_path / "d.h5"
    DemoSet("toy", ["a", "b", "c"], ["u"], ["t0"], [_demo(50, 0), _demo(50, 1)]).save(path)
    total = _nbytes(path)  # 2 x 50 rows x (8 + 24 + 8 + 2) bytes
    monkeypatch.setattr(demos, "MAX_DEMO_BYTES", total)
    assert len(load_demos(path)) == 2
    monkeypatch.setattr(demos, "MAX_DEMO_BYTES", total - 1)
    with pytest.raises(ValueError, match=r"d\.h5: demo_00001\.transition: declares 100 bytes") as e:
        load_demos(path)
    assert f"past the {total - 1:,} bytes" in str(e.value) and "MAX_DEMO_BYTES" in str(e.value)


def test_deflated_zeros_within_the_ratio_are_refused_unread(tmp_path, monkeypatch):
    path = tmp_path / "zeros.h5"
    DemoSet("toy", ["a", "b", "c"], ["u"], ["t0"], [_demo(5, 0)]).save(path)
    with h5py.File(path, "a") as f:  # 2.4 MB of zeros in a few KB: well within _MAX_RATIO
        del f["demo_00000/states"]
        f["demo_00000"].create_dataset(
            "states", data=np.zeros((100_000, 3)), chunks=(10_000, 3), compression="gzip"
        )
    assert 100_000 * 3 * 8 < demos._MAX_RATIO * path.stat().st_size
    monkeypatch.setattr(demos, "MAX_DEMO_BYTES", 2**20)
    read = []
    getitem = h5py.Dataset.__getitem__
    monkeypatch.setattr(
        h5py.Dataset, "__getitem__", lambda ds, key: read.append(ds.name) or getitem(ds, key)
    )
    with pytest.raises(ValueError, match=r"demo_00000\.states: declares 2,400,000 bytes"):
        load_demos(path)
    assert "/demo_00000/states" not in read


def test_more_demonstrations_than_the_limit_are_neither_saved_nor_read(tmp_path, monkeypatch):
    three = DemoSet("toy", ["a", "b", "c"], ["u"], ["t0"], [_demo(4, k) for k in range(3)])
    three.save(tmp_path / "three.h5")
    monkeypatch.setattr(demos, "MAX_DEMOS", 2)
    with pytest.raises(ValueError, match=r"at most 2 demonstrations \(MAX_DEMOS\), got 3"):
        three.save(tmp_path / "again.h5")
    assert not (tmp_path / "again.h5").exists()
    read = []
    monkeypatch.setattr(h5py.Dataset, "__getitem__", lambda ds, key: read.append(ds.name))
    with pytest.raises(ValueError, match=r"three\.h5: holds 3 groups; .* at most 2 demonstrations"):
        load_demos(tmp_path / "three.h5")
    assert read == []
