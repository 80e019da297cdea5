"""The executor's semantics on a one-dimensional toy robot (fast, no physics engine)."""

import gymnasium as gym
import numpy as np
import pytest

from compskill.petri import loads_skill
from compskill.runtime.executor import SkillExecutor
from compskill.runtime.policy import FunctionPolicy
from compskill.runtime.safety import SafetyLayer, SafetyLimits

SKILL = """
format: compskill-skill
format_version: 1
name: reach
state: [pos, vel]
control: [push]
places:
  P0: {tokens: 1}
  P1: {}
  PF_ok: {role: success}
  PF_fail: {role: failure}
transitions:
  t0: {inputs: [P0], outputs: [P1], policy: none}
  t1:
    inputs: [P1]
    outputs: [P1]
    policy: drive
    condition: {kind: below, var: pos, value: 1.0}
    duration: 0.05
    termination: {kind: above, var: pos, value: 1.0}
  t2:
    inputs: [P1]
    outputs: [PF_ok]
    policy: none
    condition: {kind: above, var: pos, value: 1.0}
  t3:
    inputs: [P1]
    outputs: [PF_fail]
    policy: none
    condition: {kind: skill_elapsed, seconds: 2.0}
    priority: 1
"""


class Toy(gym.Env):
    """pos'' = push, 1 ms steps; observation (pos, vel, noise)."""

    dt = 1e-3

    def __init__(self):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (3,))
        self.action_space = gym.spaces.Box(-5.0, 5.0, (1,))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = np.array([0.0, 0.0])
        return self._obs(), {}

    def _obs(self):
        return np.array([*self.s, self.np_random.normal()])

    def step(self, u):
        self.s[1] += float(u[0]) * self.dt
        self.s[0] += self.s[1] * self.dt
        return self._obs(), 0.0, bool(self.s[0] > 5), False, {"pos": self.s[0]}


def _executor(push=3.0, **kw):
    skill = loads_skill(SKILL)
    pol = {"drive": FunctionPolicy(lambda x, tau: [push], 1)}
    return SkillExecutor(skill.net, pol, Toy(), ["pos", "vel", "noise"], **kw)


def test_reaches_success_place_with_consistent_trace():
    res = _executor().run(seed=3)
    assert res.outcome == "success" and res.stop_reason is None
    fired = res.trace.fired()
    assert fired[0] == "t0" and fired[-1] == "t2" and set(fired[1:-1]) == {"t1"}
    # t1 runs in 50 ms slices until pos > 1; the record labels those ticks with t1's index
    assert set(np.unique(res.transition)) == {1}
    assert res.states[-1, 0] > 0.99 and np.all(np.diff(res.times) > 0)
    assert np.allclose(res.controls, 3.0)


def test_same_seed_same_trial_and_timeout_wins_when_stuck():
    a, b = _executor().run(seed=1), _executor().run(seed=1)
    np.testing.assert_array_equal(a.states, b.states)
    stuck = _executor(push=0.0).run(seed=1)
    assert stuck.outcome == "failure" and stuck.trace.fired()[-1] == "t3"
    assert stuck.duration == pytest.approx(2.0, abs=0.02)


def test_safety_clips_and_stops():
    lim = SafetyLimits([-1.0], [1.0], state_bounds={"vel": (-0.5, 0.5)})
    ex = _executor(push=3.0, safety=SafetyLayer(lim, ["pos", "vel"], 1e-3))
    res = ex.run(seed=0, profile=True)
    assert np.all(res.controls <= 1.0)
    assert res.stop_reason.startswith("unsafe: vel=")
    assert res.outcome is None and res.overhead_s is not None
    assert len(res.overhead_s) == len(res.times)


def test_time_limit_and_validation():
    res = _executor(push=0.0, max_seconds=0.5).run(seed=0)
    assert res.stop_reason == "time limit" and len(res.times) == 500
    skill = loads_skill(SKILL)
    with pytest.raises(ValueError, match=r"state variables \['vel'\] are not observed"):
        SkillExecutor(skill.net, {}, Toy(), ["pos", "x", "y"])
    with pytest.raises(ValueError, match=r"policies\.drive: produces 2 controls"):
        SkillExecutor(
            skill.net,
            {"drive": FunctionPolicy(lambda x, t: [0, 0], 2)},
            Toy(),
            ["pos", "vel", "noise"],
        )


def test_continue_motion_keeps_the_completed_action_running_while_the_net_waits():
    once = SKILL.replace(
        "condition: {kind: below, var: pos, value: 1.0}",
        "condition: {kind: not, of: {kind: place_elapsed, seconds: 0.01}}",
    )
    skill = loads_skill(once)  # t1 runs once for 50 ms; then the net waits for pos > 1
    pol = {"drive": FunctionPolicy(lambda x, tau: [10.0 * tau], 1)}  # a ramp in its own time
    waits = SkillExecutor(skill.net, pol, Toy(), ["pos", "vel", "noise"]).run(seed=0)
    assert waits.trace.fired() == ["t0", "t1", "t3"]  # frozen after 50 ms: never gets there
    assert np.all(waits.controls[waits.transition == -1] == 0.0)
    goes_on = SkillExecutor(
        skill.net, pol, Toy(), ["pos", "vel", "noise"], continue_motion=True
    ).run(seed=0)
    assert goes_on.trace.fired() == ["t0", "t1", "t2"]
    waiting = goes_on.transition == -1
    # the ramp went on in t1's own time after t1 completed
    np.testing.assert_allclose(goes_on.controls[waiting, 0], 10.0 * goes_on.times[waiting])
    named = SkillExecutor(skill.net, pol, Toy(), ["pos", "vel", "noise"], continue_motion=["drive"])
    np.testing.assert_array_equal(named.run(seed=0).controls, goes_on.controls)
    other = SkillExecutor(skill.net, pol, Toy(), ["pos", "vel", "noise"], continue_motion=["x"])
    np.testing.assert_array_equal(other.run(seed=0).controls, waits.controls)
    for bad in (1, "drive", [3]):
        with pytest.raises(TypeError, match="continue_motion"):
            SkillExecutor(skill.net, pol, Toy(), ["pos", "vel", "noise"], continue_motion=bad)
