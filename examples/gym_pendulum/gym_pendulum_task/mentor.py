"""The mentor: energy pumping to the upright energy, then a PD catch, in two styles.

``gentle`` pumps to the upright energy exactly and succeeds most of the time; ``greedy`` pumps
past it (to an energy drawn per demonstration), arrives too fast for a torque of 2 to catch,
and mostly falls. Each recorded step is labelled with the transition the skill's net would run
(``t1`` swinging while cos < 0.85, then ``t2`` balancing); a demonstration ends as the net
would end it: 3 s of balance, a fall (cos < 0.5) or the 9 s timeout.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from compskill.data import Demonstration, DemoSet
from compskill.data.recording import check_env_kwargs, demo_seeds, run_jobs
from gym_pendulum_task.env import HangingPendulum, wrap
from gym_pendulum_task.task import HOLD_SECONDS

STATE = ["cos", "sin", "vel"]
CONTROL = ["torque"]
TRANSITIONS = ["t0", "t1", "t2", "t3", "t4", "t5"]
#: Upright energy of ``E = vel**2 / 2 + 15 cos`` (Gymnasium's pendulum: acc = 15 sin + 3 u).
UPRIGHT_ENERGY = 15.0


def demonstrate(job: tuple[int, str, dict[str, Any]]) -> Demonstration:
    """One demonstration (module-level, so that worker processes can run it)."""
    seed, style, env_kwargs = job
    env = HangingPendulum(**env_kwargs)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    target = UPRIGHT_ENERGY if style == "gentle" else rng.uniform(22.0, 34.0)
    states, controls, phases = [], [], []
    balance_steps = round(3.0 / env.dt)
    phase, held, upright, arrival = 1, 0, 0, None
    for _ in range(round(9.0 / env.dt)):
        cos, _sin, vel = obs
        if phase == 1 and cos > 0.85:
            phase, arrival = 2, abs(float(vel))
        if phase == 2 and cos < 0.5:
            break
        angle = wrap(env.state[0])
        if phase == 1:
            energy = 0.5 * vel**2 + UPRIGHT_ENERGY * cos
            u = 0.5 * (target - energy) * (1.0 if vel >= 0 else -1.0)
        else:
            u = -(8.0 * angle + 2.0 * vel)
        u = float(np.clip(u, -env.max_torque, env.max_torque))
        states.append(obs)
        controls.append([u])
        phases.append(phase)
        obs, _, _, _, info = env.step(np.array([u]))
        upright = upright + 1 if info["upright"] else 0
        if phase == 2:
            held += 1
            if held >= balance_steps:
                break
    success = held >= balance_steps and obs[0] > 0.9 and upright * env.dt >= HOLD_SECONDS
    t1 = 0.0 if arrival is None else float(np.clip(1.0 - arrival / 6.0, 0.0, 1.0))
    t2 = held / balance_steps
    scores = {"t1": 0.3 + 0.6 * t1}
    if arrival is not None:
        scores["t2"] = 0.9 * t2 if success else 0.3 * t2
    return Demonstration(
        times=np.arange(len(states)) * env.dt,
        states=np.array(states),
        controls=np.array(controls),
        transition=np.array(phases, dtype=np.int16),
        success=bool(success),
        score=0.5 + 0.4 * t1 if success else 0.1 + 0.2 * t2,
        style=style,
        seed=seed,
        transition_scores=scores,
    )


def record_demos(
    n_demos: int,
    seed: int,
    *,
    workers: int | None = None,
    progress: bool = True,
    env_kwargs: dict[str, Any] | None = None,
) -> DemoSet:
    """``n_demos`` labelled demonstrations, ``gentle`` and ``greedy`` in turn."""
    kwargs = check_env_kwargs(env_kwargs)
    seeds = demo_seeds(seed, n_demos)
    jobs = [(s, "greedy" if i % 2 else "gentle", kwargs) for i, s in enumerate(seeds)]
    demos = run_jobs(demonstrate, jobs, workers=workers, progress=progress, desc="pendulum-v1")
    return DemoSet("gym_pendulum", STATE, CONTROL, TRANSITIONS, demos)
