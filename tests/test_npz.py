"""check_npz: an .npz file's arrays are checked from their headers before numpy allocates them."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compskill import _npz
from compskill._npz import check_npz
from compskill.gp import GPPolicy


def _npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    header = f"{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}"
    header += " " * (-(len(header) + 11) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode("latin1")


def _declare(path, name: str, shape: tuple[int, ...]) -> None:
    """Rewrite ``path`` with the array ``name`` replaced by a header declaring ``shape`` and
    no data (the other arrays kept)."""
    with zipfile.ZipFile(path) as zf:
        members = {i.filename: zf.read(i) for i in zf.infolist()}
    members[f"{name}.npy"] = _npy_header(shape)
    with zipfile.ZipFile(path, "w") as zf:
        for member, data in members.items():
            zf.writestr(member, data)


def test_an_array_declared_larger_than_it_is_is_refused_unallocated(tmp_path):
    path = tmp_path / "a.npz"
    np.savez(path, a=np.zeros(3), b=np.ones((2, 2)))
    _declare(path, "b", (2**34,))  # 128 GiB, if numpy were let allocate it
    with pytest.raises(ValueError, match=r"a\.npz: array 'b': its header declares 137,438,953,472"):
        check_npz(path)


def test_arrays_over_the_limit_in_all_are_refused(tmp_path, monkeypatch):
    path = tmp_path / "big.npz"
    np.savez_compressed(path, a=np.zeros(100), b=np.zeros(100))  # 800 bytes each
    check_npz(path, max_bytes=1600)
    with pytest.raises(ValueError, match=r"array 'b': the file's arrays hold more than 1,599"):
        check_npz(path, max_bytes=1599)
    monkeypatch.setattr(_npz, "MAX_NPZ_BYTES", 1000)
    with pytest.raises(ValueError, match="MAX_NPZ_BYTES"):
        check_npz(path)


def test_object_arrays_and_other_files_are_refused(tmp_path):
    path = tmp_path / "obj.npz"
    np.savez(path, a=np.array([{"x": 1}], dtype=object))
    with pytest.raises(ValueError, match="holds Python objects"):
        check_npz(path)
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(ValueError, match=r"text\.npz: not an \.npz file"):
        check_npz(tmp_path / "text.npz")
    with zipfile.ZipFile(tmp_path / "zip.npz", "w") as zf:
        zf.writestr("a.npy", b"hello")
    with pytest.raises(ValueError, match="array 'a': not an array in NumPy's format"):
        check_npz(tmp_path / "zip.npz")


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.lists(st.integers(0, 5), max_size=3),
            st.sampled_from(["<f8", "<i2", "|b1", "<c16", "<U3"]),
        ),
        min_size=1,
        max_size=4,
    ),
    st.booleans(),
)
def test_what_numpy_writes_passes(arrays, compressed):
    import tempfile
    from pathlib import Path

    data = {f"x{i}": np.zeros(tuple(shape), dtype) for i, (shape, dtype) in enumerate(arrays)}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "ok.npz"
        (np.savez_compressed if compressed else np.savez)(path, **data)
        check_npz(path)
        with np.load(path) as z:
            assert sorted(z.files) == sorted(data)


def test_a_policy_file_with_a_declared_huge_array_is_refused(tmp_path):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(20, 2))
    pol = GPPolicy(n_subset=10, n_restarts=0, optimize=False).fit(X, X[:, 0])
    path = tmp_path / "policy.npz"
    pol.save(path)
    _declare(path, "alpha", (2**34,))
    with pytest.raises(ValueError, match=r"policy\.npz: array 'alpha': its header declares"):
        GPPolicy.load(path)
