import pytest

from compskill.parallel import chunk, map_jobs


def _square_seeded(job):
    import numpy as np

    return float(np.random.default_rng(job).normal()) ** 2


def test_results_in_job_order_and_independent_of_workers():
    jobs = list(range(7))
    one = map_jobs(_square_seeded, jobs, workers=1)
    two = map_jobs(_square_seeded, jobs, workers=2)
    assert one == two
    seen = []
    map_jobs(_square_seeded, jobs, workers=2, progress=lambda i, r: seen.append(i))
    assert sorted(seen) == jobs


def test_bad_workers():
    with pytest.raises(ValueError, match="workers: must be in"):
        map_jobs(_square_seeded, [1], workers=0)


def test_chunk():
    assert chunk([1, 2, 3, 4, 5], 2) == [[1, 2], [3, 4], [5]]
