"""A one-dimensional reaching task with a scripted mentor: fast fixtures for learner tests."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import register, registry

from compskill.data import Demonstration, DemoSet
from compskill.learning.tasks import HoldJudge, TaskSpec, register_task
from compskill.petri import loads_skill
from compskill.runtime.primitives import MotionPrimitive, register_primitive
from compskill.runtime.safety import SafetyLimits

SKILL = """
format: compskill-skill
format_version: 1
name: reach
state: [pos, vel]
control: [push]
places:
  P0: {tokens: 1}
  P1: {}
  P2: {}
  PF_ok: {role: success}
  PF_fail: {role: failure}
transitions:
  t0: {inputs: [P0], outputs: [P1], policy: none}
  t1:
    inputs: [P1]
    outputs: [P2]
    policy: drive
    duration: 1.0
  t2:
    inputs: [P2]
    outputs: [PF_ok]
    policy: none
    condition: {kind: above, var: pos, value: 0.8}
  t3:
    inputs: [P2]
    outputs: [PF_fail]
    policy: none
    condition: {kind: below, var: pos, value: 0.8}
    priority: 1
"""


class Reach(gym.Env):
    """pos'' = clip(push, -limit, limit) - 0.5 vel at 100 Hz; goal: pos near 1."""

    dt = 0.01

    def __init__(self, limit: float = 3.0):
        self.limit = limit
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (2,), dtype=np.float64)
        self.action_space = gym.spaces.Box(-limit, limit, (1,), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = np.array([self.np_random.uniform(-0.2, 0.2), 0.0])
        return self._obs(), {}

    def _obs(self):
        return self.s + self.np_random.normal(0, 0.002, 2)

    def step(self, u):
        a = float(np.clip(u[0], -self.limit, self.limit)) - 0.5 * self.s[1]
        self.s[1] += a * self.dt
        self.s[0] += self.s[1] * self.dt
        info = {"at_goal": abs(self.s[0] - 1.0) < 0.2, "failure": None}
        return self._obs(), 0.0, False, False, info


if "compskill-test/Reach-v0" not in registry:
    register(id="compskill-test/Reach-v0", entry_point=Reach)

TASK = TaskSpec(
    name="reach",
    env_id="compskill-test/Reach-v0",
    env_kwargs={},
    observation_names=("pos", "vel"),
    policy_inputs={"default": ("pos", "vel")},
    skill="reach",
    safety=lambda env: SafetyLimits([-env.limit], [env.limit]),
    judge=lambda: HoldJudge("at_goal", 0.0),
    max_seconds=3.0,
)
register_task(TASK)


def skill():
    return loads_skill(SKILL)


def demonstrate(seed: int, gain: float, style: str) -> Demonstration:
    """PD reaching for 1 s (transition t1), labelled by the final position."""
    env = Reach(limit=10.0)
    obs, _ = env.reset(seed=seed)
    X, U = [], []
    for _ in range(100):
        u = np.array([gain * (1.0 - obs[0]) - 2.0 * obs[1]])
        X.append(obs)
        U.append(u)
        obs, *_ = env.step(u)
    pos = env.s[0]
    success = pos > 0.8
    return Demonstration(
        times=np.arange(100) * env.dt,
        states=np.array(X),
        controls=np.array(U),
        transition=np.ones(100, dtype=int),
        success=success,
        score=float(np.clip(1 - abs(1 - pos), 0, 1)) if success else 0.1,
        style=style,
        seed=seed,
        transition_scores={"t1": 0.9 if success else 0.1},
    )


def demos(n: int = 12) -> DemoSet:
    """Strong demonstrations succeed, weak ones fall short."""
    out = [demonstrate(i, 12.0 if i % 3 else 1.0, "strong" if i % 3 else "weak") for i in range(n)]
    return DemoSet("reach", ["pos", "vel"], ["push"], ["t0", "t1", "t2", "t3"], out)


# The same task on a robot whose actuator is much weaker than the mentor's: the reach falls
# short, trials end through the stop motion t3 from P2, and practice keeps adapting.
WEAK = TaskSpec(**{**TASK.__dict__, "name": "reach-weak", "env_kwargs": {"limit": 0.8}})
register_task(WEAK)


class GainPrimitive(MotionPrimitive):
    """The mentor's PD reach as a one-parameter motion: ``push = gain (1 - pos) - 2 vel``."""

    name = "toy_gain"
    param_names = ("gain",)
    extras_key = "gain"
    n_controls = 1

    def start(self, theta, x, state_names):
        gain = float(theta[0])
        pos, vel = list(state_names).index("pos"), list(state_names).index("vel")

        def motion(x, tau):
            return np.array([gain * (1.0 - x[pos]) - 2.0 * x[vel]])

        return motion


register_primitive(GainPrimitive())


def primitive_demos(n: int = 12) -> DemoSet:
    """:func:`demos` with each one's gain in ``extras["gain"]`` at its start (NaN elsewhere)."""
    out = []
    for i in range(n):
        gain = 12.0 if i % 3 else 1.0
        d = demonstrate(i, gain, "strong" if i % 3 else "weak")
        extras = np.full((len(d.times), 1), np.nan)
        extras[0] = gain
        out.append(dataclasses.replace(d, extras={"gain": extras}))
    return DemoSet("reach", ["pos", "vel"], ["push"], ["t0", "t1", "t2", "t3"], out)


#: The reach task whose contextual ``drive`` policy predicts the gain of :class:`GainPrimitive`.
PRIMITIVE = TaskSpec(**{**TASK.__dict__, "name": "reach-gain", "primitives": {"drive": "toy_gain"}})
register_task(PRIMITIVE)


def contextual_skill():
    """:func:`skill` with t1 (the ``drive`` policy) contextual."""
    from compskill.petri import skill_from_dict

    d = skill().to_dict()
    d["transitions"]["t1"]["form"] = "contextual"
    return skill_from_dict(d)


# A reach in two parts, for a swing-like rhythm policy followed by a release-like primitive:
# t1 (``drive``, contextual) brings the position near 0.5 in one of two rhythms, t4 (``kick``,
# the one-parameter GainPrimitive) finishes the reach from there.
TWO_PART = TaskSpec(
    **{
        **TASK.__dict__,
        "name": "reach-two-part",
        "skill": "reach-two-part",
        "primitives": {"kick": "toy_gain"},
        "max_seconds": 4.0,
    }
)
register_task(TWO_PART)


def two_part_skill():
    """:func:`contextual_skill` with t4 (``kick``, contextual, 1 s) between P2 and a new P3."""
    from compskill.petri import skill_from_dict

    d = contextual_skill().to_dict()
    d["name"] = "reach-two-part"
    d["places"]["P3"] = {}
    for t in ("t2", "t3"):
        d["transitions"][t]["inputs"] = ["P3"]
    d["transitions"]["t4"] = {
        "inputs": ["P2"],
        "outputs": ["P3"],
        "policy": "kick",
        "form": "contextual",
        "duration": 1.0,
    }
    return skill_from_dict(d)


def two_part_demos() -> DemoSet:
    """Twelve two-part reaches: ``short`` drives of 0.4 s (seeds 0-5) and ``long`` ones of
    1.2 s (6-11), then a kick of 1 s with gain 12 (even seeds) or 1 (odd), recorded in
    ``extras["gain"]`` at the kick's first step. Four of the six weak kicks fall short."""
    out = []
    for i in range(12):
        env = Reach(limit=10.0)
        obs, _ = env.reset(seed=i)
        n_drive = 40 if i < 6 else 120
        gain = 12.0 if i % 2 == 0 else 1.0
        X, U, T = [], [], []
        for k in range(n_drive + 100):
            if k < n_drive:
                u = np.array([(20.0 if i < 6 else 4.0) * (0.5 - obs[0]) - 4.0 * obs[1]])
            else:
                u = np.array([gain * (1.0 - obs[0]) - 2.0 * obs[1]])
            X.append(obs)
            U.append(u)
            T.append(1 if k < n_drive else 2)
            obs, *_ = env.step(u)
        extras = np.full((len(X), 1), np.nan)
        extras[n_drive] = gain
        success = bool(env.s[0] > 0.8)
        out.append(
            Demonstration(
                times=np.arange(len(X)) * env.dt,
                states=np.array(X),
                controls=np.array(U),
                transition=np.array(T),
                success=success,
                score=0.9 if success else 0.1,
                style="short" if i < 6 else "long",
                seed=i,
                transition_scores={"t1": 0.9, "t4": 0.9 if success else 0.1},
                extras={"gain": extras},
            )
        )
    return DemoSet("reach-two-part", ["pos", "vel"], ["push"], ["t0", "t1", "t4", "t2", "t3"], out)
