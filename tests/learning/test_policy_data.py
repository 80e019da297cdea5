from types import SimpleNamespace

import numpy as np
import pytest

from compskill.learning.policy_data import (
    PolicyData,
    contextual_rows,
    primitive_rows,
    reactive_rows,
    segments,
)


def _rec(tr):
    n = len(tr)
    return SimpleNamespace(
        times=np.arange(n) * 0.1,
        states=np.arange(2 * n, dtype=float).reshape(n, 2),
        controls=np.arange(n, dtype=float)[:, None],
        transition=np.array(tr),
    )


def test_segments_split_runs_and_switches():
    segs = segments(np.array([-1, 1, 1, 2, 2, -1, 1]), [1, 2], source=7)
    assert [(s.start, s.stop) for s in segs] == [(1, 3), (3, 5), (6, 7)]
    assert all(s.source == 7 for s in segs)
    assert segments(np.array([0, 0]), [1], 0) == []


def test_reactive_rows_thin_and_weight():
    rec = _rec([1] * 10 + [0] * 5)
    data = reactive_rows([rec, rec], [2.0, 0.5], [1], np.array([1]), stride=3, sources=[4, 9])
    assert data.X.shape == (8, 1) and data.U.shape == (8, 1)
    np.testing.assert_array_equal(data.X[:4, 0], [1, 7, 13, 19])
    np.testing.assert_array_equal(data.weight, [2.0] * 4 + [0.5] * 4)
    np.testing.assert_array_equal(data.source, [4] * 4 + [9] * 4)
    with pytest.raises(ValueError, match="weights: must be in"):
        reactive_rows([rec], [0.0], [1], np.array([0]))


def test_contextual_rows_state_at_start_and_held_knots():
    rec = _rec([-1, 1, 1, 1])
    data = contextual_rows([rec], [1.0], [1], np.array([0, 1]), np.array([0.0, 0.1, 0.5]))
    np.testing.assert_array_equal(data.X, [[2.0, 3.0]])
    np.testing.assert_allclose(data.U, [[1.0, 2.0, 3.0]])  # held at the last value after 0.2 s


def test_concat_rejects_empty():
    with pytest.raises(ValueError, match="at least one non-empty"):
        PolicyData.concat([])


def test_primitive_rows_take_the_parameters_at_each_start_and_skip_missing_ones():
    rec = _rec([-1, 1, 1, -1, 1, 1, 1])
    params = np.full((7, 2), np.nan)
    params[1] = [1.0, 2.0]  # the first execution's parameters; the second has none
    rec.extras = {"p": params}
    other = _rec([1, 1, -1])
    other.extras = {"p": np.array([[5.0, 6.0]] * 3)}
    data = primitive_rows([rec, other], [2.0, 1.0], [1], np.array([0, 1]), "p", 2, sources=[4, 9])
    assert data.X.tolist() == [[2.0, 3.0], [0.0, 1.0]]
    assert data.U.tolist() == [[1.0, 2.0], [5.0, 6.0]]
    assert data.weight.tolist() == [2.0, 1.0] and data.source.tolist() == [4, 9]
    rec.extras = {"p": np.zeros((7, 3))}
    with pytest.raises(ValueError, match=r"extras\['p'\]: expected an array of shape \(T, 2\)"):
        primitive_rows([rec], [1.0], [1], np.array([0]), "p", 2)
    unused = _rec([0, 0])  # never ran the transitions: needs no parameters
    assert len(primitive_rows([unused], [1.0], [1], np.array([0]), "p", 2)) == 0
