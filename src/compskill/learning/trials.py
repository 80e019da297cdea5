"""Running batches of trials of a learned skill in worker processes.

A batch shares the skill's picklable snapshot (:meth:`LearnedSkill.payload`, sent to each
worker once through ``map_jobs(..., shared=...)``); a trial job is ``(task, env_overrides,
seed, executor_kwargs)``: the task name, changes to the robot's environment arguments (for
robustness studies), the trial's seed and executor options. Each worker keeps one environment
per (task, arguments) so that repeated trials do not rebuild the MuJoCo model.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from compskill.learning.tasks import get_task
from compskill.parallel import map_jobs
from compskill.runtime.executor import TrialResult

__all__ = ["run_trials", "trial_seeds"]

_ENV_CACHE: dict[tuple[str, tuple], Any] = {}


def trial_seeds(seed: int | np.random.SeedSequence, n: int) -> list[int]:
    """``n`` trial seeds from an experiment seed (``SeedSequence`` children, as 32-bit ints)."""
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    return [int(c.generate_state(1)[0]) for c in ss.spawn(n)]


def _env(task: str, overrides: Mapping[str, Any]) -> Any:
    spec = get_task(task)
    # nested arguments (e.g. the nunchaku's physical parameters) are dicts: key by their JSON
    key = (task, json.dumps({**spec.env_kwargs, **overrides}, sort_keys=True, default=repr))
    env = _ENV_CACHE.get(key)
    if env is None:
        env = spec.make_env(**dict(overrides))
        _ENV_CACHE[key] = env
    return env


def run_trial(
    payload: dict[str, Any], job: tuple[str, dict[str, Any], int, dict[str, Any]]
) -> TrialResult:
    """Run one trial job (module-level so that worker processes can call it)."""
    from compskill.learning.skill import LearnedSkill, build_executor

    task, overrides, seed, kwargs = job
    skill, policies = LearnedSkill.from_payload(payload)
    return build_executor(task, skill.net, policies, _env(task, overrides), **kwargs).run(seed)


def run_trials(
    payload: dict[str, Any],
    task: str,
    seeds: Sequence[int],
    *,
    workers: int | None = None,
    env_overrides: Mapping[str, Any] | None = None,
    progress: Callable[[int, TrialResult], Any] | None = None,
    **executor_kwargs: Any,
) -> list[TrialResult]:
    """Run one trial per seed, in parallel, results in seed order."""
    overrides = dict(env_overrides or {})
    jobs = [(task, overrides, int(s), executor_kwargs) for s in seeds]
    return map_jobs(run_trial, jobs, workers=workers, progress=progress, shared=payload)
