"""Save and load of fitted GP policies."""

import json

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from compskill.gp import GPPolicy
from compskill.gp._persist import FORMAT_VERSION


@pytest.fixture
def fitted():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(80, 3))
    U = np.column_stack([np.sin(X[:, 0]), X[:, 1] * X[:, 2]])
    w = rng.uniform(0.5, 1.0, 80)
    pol = GPPolicy(n_subset=30, n_restarts=0, max_fit_points=60, random_state=3)
    return pol.fit(X, U, sample_weight=w), rng.normal(size=(6, 3))


def test_round_trip_gives_identical_predictions(tmp_path, fitted):
    pol, Xq = fitted
    path = tmp_path / "policy.npz"
    pol.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["policy.npz"]  # no temporary left
    back = GPPolicy.load(path)
    assert back.get_params() == {**pol.get_params(), "random_state": 3}
    for a, b in zip(
        pol.predict(Xq, return_std=True), back.predict(Xq, return_std=True), strict=True
    ):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.subset_indices_, pol.subset_indices_)
    assert back.subset_.n_swaps == pol.subset_.n_swaps
    assert back.subset_.residual == pol.subset_.residual
    assert back.selection_length_scale_ == pol.selection_length_scale_
    assert back.selection_jitter_ == pol.selection_jitter_ > 0
    np.testing.assert_array_equal(back.compile()(Xq[0]), pol.compile()(Xq[0]))


def test_round_trip_ard_and_one_dimensional_target(tmp_path):
    rng = np.random.default_rng(1)
    X = rng.normal(size=(30, 2))
    pol = GPPolicy(ard=True, length_scale=[1.0, 2.0], optimize=False, conditioning="none").fit(
        X, X[:, 0]
    )
    pol.save(tmp_path / "p.npz")
    back = GPPolicy.load(tmp_path / "p.npz")
    assert back.subset_ is None
    np.testing.assert_array_equal(back.length_scale_, pol.length_scale_)
    np.testing.assert_array_equal(back.predict(X[:4]), pol.predict(X[:4]))
    assert back.predict(X[:4]).shape == (4,)


def _rewrite_meta(path, **changes):
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    meta = json.loads(str(arrays.pop("meta")))
    meta.update(changes)
    np.savez(path, meta=np.array(json.dumps(meta)), **arrays)


def test_other_format_version_is_a_clear_error(tmp_path, fitted):
    pol, _ = fitted
    path = tmp_path / "p.npz"
    pol.save(path)
    _rewrite_meta(path, format_version=FORMAT_VERSION + 1)
    with pytest.raises(
        ValueError,
        match=f"path: expected format_version {FORMAT_VERSION}, got {FORMAT_VERSION + 1}",
    ):
        GPPolicy.load(path)


def test_not_a_policy_file(tmp_path, fitted):
    pol, _ = fitted
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="has no 'meta' entry"):
        GPPolicy.load(tmp_path / "other.npz")
    (tmp_path / "junk.npz").write_text("not an npz")
    with pytest.raises(ValueError, match="is not an NPZ file"):
        GPPolicy.load(tmp_path / "junk.npz")
    pol.save(tmp_path / "p.npz")
    _rewrite_meta(tmp_path / "p.npz", format="something.else")
    with pytest.raises(ValueError, match=r"path: expected format 'compskill\.gp\.GPPolicy'"):
        GPPolicy.load(tmp_path / "p.npz")
    with pytest.raises(FileNotFoundError, match="path: no such file"):
        GPPolicy.load(tmp_path / "missing.npz")


def test_saving_an_unfitted_policy_fails(tmp_path):
    with pytest.raises(NotFittedError):
        GPPolicy().save(tmp_path / "p.npz")


def test_a_meta_entry_nested_past_the_json_reader_is_a_value_error(tmp_path, fitted):
    pol, _ = fitted
    path = tmp_path / "policy.npz"
    pol.save(path)
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["meta"] = np.array("[" * 100_000 + "]" * 100_000)
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match=r"policy\.npz': its 'meta' entry is not readable JSON"):
        GPPolicy.load(path)
