"""The mentor: a PD reach for 1 s in a ``strong`` style (succeeds) and a ``weak`` one (falls
short), labelled by where the reach ends."""

from __future__ import annotations

from typing import Any

import numpy as np

from compskill.data import Demonstration, DemoSet
from compskill.data.recording import check_env_kwargs, demo_seeds, run_jobs
from reach_plugin.env import ReachEnv

STATE = ["pos", "vel"]
CONTROL = ["push"]
TRANSITIONS = ["t0", "t1", "t2", "t3"]


def demonstrate(job: tuple[int, str, dict[str, Any]]) -> Demonstration:
    """One demonstration (module-level, so that worker processes can run it)."""
    seed, style, env_kwargs = job
    env = ReachEnv(**{**env_kwargs, "limit": 10.0})
    obs, _ = env.reset(seed=seed)
    gain = 12.0 if style == "strong" else 1.0
    states, controls = [], []
    for _ in range(100):
        u = np.array([gain * (1.0 - obs[0]) - 2.0 * obs[1]])
        states.append(obs)
        controls.append(u)
        obs, *_ = env.step(u)
    pos = float(env.s[0])
    success = pos > 0.8
    return Demonstration(
        times=np.arange(100) * env.dt,
        states=np.array(states),
        controls=np.array(controls),
        transition=np.ones(100, dtype=int),
        success=success,
        score=float(np.clip(1.0 - abs(1.0 - pos), 0.0, 1.0)) if success else 0.1,
        style=style,
        seed=seed,
        transition_scores={"t1": 0.9 if success else 0.1},
    )


def record_demos(
    n_demos: int,
    seed: int,
    *,
    workers: int | None = None,
    progress: bool = True,
    env_kwargs: dict[str, Any] | None = None,
) -> DemoSet:
    """``n_demos`` labelled demonstrations, every third one ``weak``."""
    kwargs = check_env_kwargs(env_kwargs)
    seeds = demo_seeds(seed, n_demos)
    jobs = [(s, "weak" if i % 3 == 0 else "strong", kwargs) for i, s in enumerate(seeds)]
    demos = run_jobs(demonstrate, jobs, workers=workers, progress=progress, desc="reach")
    return DemoSet("reach", STATE, CONTROL, TRANSITIONS, demos)
