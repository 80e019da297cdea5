"""The firing trace and the reference discrete-event run."""

from __future__ import annotations

import numpy as np
import pytest

from compskill.learning.tasks import skill_file
from compskill.petri import FiringTrace, load_skill, simulate


def _pendulum_signal(rise: float = 4.0):
    def fn(t, running):
        return np.array([0.0, 0.0, -np.cos(min(t / rise, 1.0) * np.pi), 0.0, 0.0, 0.0])

    return fn


def test_pendulum_run_follows_the_definition():
    net = load_skill(skill_file("pendulum_swingup")).net
    trace = simulate(net, _pendulum_signal(), rng=0)
    fired = trace.fired()
    assert fired[0] == "t0" and fired[-2:] == ["t2", "t3"]
    assert set(fired[1:-2]) == {"t1"}
    assert net.outcome(trace.final_marking()) == "success"
    # t2 starts when pole_cos first exceeds 0.85 and runs its 3 s hold
    (t_catch,) = trace.times_at("t2", "start")
    assert np.isclose(trace.times_at("t2", "complete")[0] - t_catch, 3.0)
    pole_cos = trace.states_at("t2")[:, net.state_names.index("pole_cos")]
    assert pole_cos[0] > 0.85
    # every recorded marking is the previous one changed by the event's pre or post column
    m = net.initial_marking
    for e in trace:
        j = net.transition_index(e.transition)
        m = m - net.pre[:, j] if e.event == "start" else m + net.post[:, j]
        assert tuple(m) == e.marking and min(m) >= 0


def test_pendulum_that_never_rises_times_out():
    net = load_skill(skill_file("pendulum_swingup")).net
    trace = simulate(net, lambda t, r: np.array([0, 0, -1.0, 0, 0, 0]), rng=0, max_time=20)
    assert trace.fired()[-1] == "t5"
    assert trace.times_at("t5")[0] >= 15.0
    assert net.outcome(trace.final_marking()) == "failure"


def test_same_seed_same_trace_and_other_seed_differs():
    net = load_skill(skill_file("nunchaku_flip")).net
    i = net.state_names.index("wrist_force")

    def signal(t, running):
        x = np.zeros(len(net.state_names))
        x[i] = 25.0 * abs(np.sin(3 * t))
        return x

    a = simulate(net, signal, rng=11, max_time=9)
    b = simulate(net, signal, rng=11, max_time=9)
    assert a == b and len(a) > 4
    others = [simulate(net, signal, rng=s, max_time=9) for s in range(12, 20)]
    assert any(o != a for o in others)


def test_place_clock_survives_self_loops():
    """t7 (2 s in P2) fires although the self-loop t3 keeps handing the token back to P2."""
    net = load_skill(skill_file("nunchaku_flip")).net
    iw, ib = net.state_names.index("wrist_force"), net.state_names.index("touch_back")

    def signal(t, running):
        x = np.zeros(len(net.state_names))
        x[iw] = 30.0
        x[ib] = 5.0 if t > 0.4 else 0.0  # the chain stays on the back of the hand
        return x

    trace = simulate(net, signal, rng=1, max_time=10)
    fired = trace.fired()
    assert "t3" in fired and fired[-1] == "t7"
    t_enter = trace.times_at("t2", "complete")[0]
    waited = trace.times_at("t7")[0] - t_enter
    # t7 is decided when a 0.1 s t3 action hands the token back: at most one t3 late
    assert 2.0 - 1e-9 <= waited <= 2.0 + net.transition_info("t3").duration + 1e-9


def test_trace_jsonl_round_trip(tmp_path):
    net = load_skill(skill_file("pendulum_swingup")).net
    trace = simulate(net, _pendulum_signal(), rng=0)
    path = trace.save(tmp_path / "trace.jsonl")
    assert FiringTrace.load(path) == trace
    lines = path.read_text().splitlines()
    assert len(lines) == len(trace) + 1


def test_trace_rejects_bad_events():
    trace = FiringTrace(["A", "B"], ["t"], ["x"])
    trace.record(1.0, "start", "t", [0, 0], [0.0])
    with pytest.raises(ValueError, match="must not go back in time"):
        trace.record(0.5, "complete", "t", [0, 1], [0.0])
    with pytest.raises(ValueError, match="event: must be one of"):
        trace.record(2.0, "fire", "t", [0, 1], [0.0])
    with pytest.raises(ValueError, match=r"state: expected shape \(1\)"):
        trace.record(2.0, "complete", "t", [0, 1], [0.0, 1.0])
    with pytest.raises(ValueError, match="trace: line 3"):
        FiringTrace.from_jsonl(trace.to_jsonl() + '{"time": 0}\n')
    assert trace.states_at("t", "complete").shape == (0, 1)


def test_simulate_refuses_an_instantaneous_loop():
    from compskill.petri import AdaptivePetriNet

    net = AdaptivePetriNet(["A", "F"], ["loop"], [[1], [0]], [[1], [0]], [1, 0])
    with pytest.raises(RuntimeError, match="instantaneous firings"):
        simulate(net, lambda t, r: np.zeros(0), rng=0, max_time=0.01)
