"""The Ray backend of ``map_jobs`` on one local Ray instance (2 CPUs) shared by the module."""

import numpy as np
import pytest

from compskill.parallel import LocalExecutor, RayExecutor, map_jobs, use_executor
from compskill.tasks.pendulum.mentor import demonstrate

pytestmark = pytest.mark.ray

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def ray2():
    """A local Ray instance with 2 CPUs, started once and shut down after the module's tests."""
    if ray.is_initialized():  # pragma: no cover - left over by another module
        ray.shutdown()
    executor = RayExecutor(workers=2)
    executor.start()
    yield executor
    executor.close()
    assert not ray.is_initialized()


def _normal(seed):
    return float(np.random.default_rng(seed).normal())


def _weighted(shared, seed):
    return float(shared["w"] @ np.random.default_rng(seed).normal(size=shared["w"].shape))


def _fail_on_three(job):
    if job == 3:
        raise ValueError("job 3 failed")
    return job


def _demo_digest(demo):
    return (
        demo.seed,
        demo.style,
        demo.success,
        demo.score,
        demo.states.tobytes(),
        demo.controls.tobytes(),
        demo.transition.tobytes(),
    )


def test_same_demonstrations_on_every_backend(ray2):
    seeds = [3, 11, 4]
    local1 = map_jobs(demonstrate, seeds, workers=1)
    local2 = map_jobs(demonstrate, seeds, executor=LocalExecutor(2))
    on_ray = map_jobs(demonstrate, seeds, executor=ray2)
    assert [d.seed for d in on_ray] == seeds
    digests = [_demo_digest(d) for d in local1]
    assert [_demo_digest(d) for d in local2] == digests
    assert [_demo_digest(d) for d in on_ray] == digests


def test_results_in_job_order_and_progress_once_per_job(ray2):
    jobs = list(range(9))
    seen = []
    out = map_jobs(_normal, jobs, executor=ray2, progress=lambda i, r: seen.append((i, r)))
    assert out == [_normal(j) for j in jobs]
    assert sorted(i for i, _ in seen) == jobs
    assert all(out[i] == r for i, r in seen)


def test_shared_argument_matches_local(ray2):
    shared = {"w": np.linspace(-1.0, 1.0, 50)}
    jobs = list(range(6))
    expected = [_weighted(shared, j) for j in jobs]
    assert map_jobs(_weighted, jobs, executor=ray2, shared=shared) == expected
    assert map_jobs(_weighted, jobs, workers=2, shared=shared) == expected
    assert map_jobs(_weighted, jobs, workers=1, shared=shared) == expected


def test_by_name_and_by_context_reuse_the_running_instance(ray2):
    jobs = list(range(4))
    expected = [_normal(j) for j in jobs]
    assert map_jobs(_normal, jobs, executor="ray", workers=2) == expected
    with use_executor(ray2):
        assert map_jobs(_normal, jobs) == expected
        assert map_jobs(_normal, jobs, workers=1) == expected  # a copy with 1 worker
    assert ray.is_initialized()


def test_job_error_propagates_with_its_type(ray2):
    with pytest.raises(ValueError, match="job 3 failed"):
        map_jobs(_fail_on_three, range(6), executor=ray2)
    assert map_jobs(_fail_on_three, [0, 1], executor=ray2) == [0, 1]


def _blas_threads(_job):
    from threadpoolctl import threadpool_info

    return sorted({info["num_threads"] for info in threadpool_info()})


def test_tasks_run_one_blas_thread_like_the_local_pool(ray2):
    assert map_jobs(_blas_threads, range(2), executor=ray2) == [[1], [1]]


def test_no_jobs_returns_empty_list(ray2):
    assert map_jobs(_normal, [], executor=ray2) == []


def test_record_cli_on_ray_writes_the_same_file_as_local(ray2, tmp_path):
    from compskill.cli import main
    from compskill.data.demos import load_demos

    paths = {name: tmp_path / f"{name}.h5" for name in ("local", "ray")}
    base = ["record", "pendulum", "--demos", "3", "--seed", "5", "--no-progress"]
    assert main([*base, "-o", str(paths["local"]), "--workers", "1"]) == 0
    assert main([*base, "-o", str(paths["ray"]), "--executor", "ray", "--workers", "2"]) == 0
    assert ray.is_initialized()  # the command reused the module's instance and left it running
    local, on_ray = (load_demos(paths[name]) for name in ("local", "ray"))
    assert [_demo_digest(d) for d in on_ray] == [_demo_digest(d) for d in local]
