import sys

import numpy as np
import pytest

from compskill.parallel import (
    LocalExecutor,
    RayExecutor,
    chunk,
    current_executor,
    make_executor,
    map_jobs,
    use_executor,
)


def _square_seeded(job):
    return float(np.random.default_rng(job).normal()) ** 2


def _offset(shared, job):
    return float(shared["offset"] + np.random.default_rng(job).normal())


def _blas_threads(_job):
    from threadpoolctl import threadpool_info

    return sorted({info["num_threads"] for info in threadpool_info()})


def _fail_on_two(job):
    if job == 2:
        raise RuntimeError("job 2 failed")
    return job


def test_results_in_job_order_and_independent_of_workers():
    jobs = list(range(7))
    one = map_jobs(_square_seeded, jobs, workers=1)
    two = map_jobs(_square_seeded, jobs, workers=2)
    assert one == two
    seen = []
    map_jobs(_square_seeded, jobs, workers=2, progress=lambda i, r: seen.append(i))
    assert sorted(seen) == jobs


def test_executor_objects_and_names_give_the_same_results():
    jobs = list(range(5))
    expected = map_jobs(_square_seeded, jobs, workers=1)
    assert map_jobs(_square_seeded, jobs, executor=LocalExecutor(2)) == expected
    assert map_jobs(_square_seeded, jobs, executor="local", workers=2) == expected
    assert LocalExecutor(1).map(_square_seeded, jobs) == expected
    assert map_jobs(_square_seeded, jobs, executor=LocalExecutor(2), workers=1) == expected
    assert LocalExecutor(2).with_workers(1) == LocalExecutor(1)
    assert make_executor("local", workers=2) == LocalExecutor(2)


@pytest.mark.parametrize("workers", [1, 2])
def test_shared_argument_is_passed_first(workers):
    jobs = list(range(5))
    shared = {"offset": 10.0}
    out = map_jobs(_offset, jobs, workers=workers, shared=shared)
    assert out == [_offset(shared, j) for j in jobs]


def test_shared_none_is_a_value():
    def first(shared, job):
        return (shared, job)

    assert map_jobs(first, [1], workers=1, shared=None) == [(None, 1)]


def test_use_executor_sets_the_default_for_the_block():
    assert current_executor() is None
    ex = LocalExecutor(1)
    with use_executor(ex):
        assert current_executor() is ex
        assert map_jobs(_square_seeded, [1, 2]) == [_square_seeded(1), _square_seeded(2)]
        assert map_jobs(_square_seeded, [1, 2], workers=2) == [
            _square_seeded(1),
            _square_seeded(2),
        ]
    assert current_executor() is None
    with pytest.raises(TypeError, match="executor: expected a JobExecutor"):
        with use_executor("local"):
            pass


def test_jobs_run_one_blas_thread_unless_told_otherwise():
    assert map_jobs(_blas_threads, range(2), workers=2) == [[1], [1]]
    assert map_jobs(_blas_threads, range(2), workers=1) == [[1], [1]]
    two = LocalExecutor(2, threads_per_worker=2).map(_blas_threads, range(2))
    assert all(max(t) <= 2 for t in two)
    with pytest.raises(ValueError, match="threads_per_worker: must be in"):
        LocalExecutor(2, threads_per_worker=0)


def test_job_error_propagates_from_the_pool():
    with pytest.raises(RuntimeError, match="job 2 failed"):
        map_jobs(_fail_on_two, range(4), workers=2)


def test_bad_workers():
    with pytest.raises(ValueError, match="workers: must be in"):
        map_jobs(_square_seeded, [1], workers=0)
    with pytest.raises(ValueError, match="workers: must be in"):
        LocalExecutor(0)
    with pytest.raises(TypeError, match="workers: expected an integer"):
        RayExecutor(workers=1.5)


def test_bad_executor_arguments_name_the_field():
    with pytest.raises(ValueError, match="executor: must be one of"):
        make_executor("dask")
    with pytest.raises(ValueError, match=r"address: .*executor='ray'"):
        make_executor("local", address="auto")
    with pytest.raises(ValueError, match="address: only with executor='ray'"):
        map_jobs(_square_seeded, [1], address="auto")
    with pytest.raises(TypeError, match="executor: expected 'local', 'ray', a JobExecutor"):
        map_jobs(_square_seeded, [1], executor=object())
    with pytest.raises(TypeError, match="address: expected a str"):
        RayExecutor(address=6379)
    with pytest.raises(ValueError, match="address: expected a non-empty str"):
        RayExecutor(address=" ")


def test_missing_ray_says_which_extra_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # makes ``import ray`` fail
    with pytest.raises(ImportError, match=r"pip install 'compskill\[ray\]'"):
        map_jobs(_square_seeded, [1, 2], executor="ray")
    with pytest.raises(ImportError, match=r"pip install 'compskill\[ray\]'"):
        RayExecutor(2).start()


def test_chunk():
    assert chunk([1, 2, 3, 4, 5], 2) == [[1, 2], [3, 4], [5]]
