import dataclasses

import numpy as np
import pytest
from tests.nunchaku_demos import demonstration

from compskill.data import Demonstration, DemoSet, load_demos
from compskill.tasks.nunchaku import mentor
from compskill.tasks.nunchaku._kinematics import hand_fk
from compskill.tasks.nunchaku._library import PLAN_LIBRARY
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._plan import PLAN_NAMES, Plan, plan_bounds, rollout
from compskill.tasks.nunchaku._replay import _shift_release
from compskill.tasks.nunchaku._search import search_plan
from compskill.tasks.nunchaku._swing import SwingParams, SwingUp, track_angles
from compskill.tasks.nunchaku.env import ACTION_NAMES, OBSERVATION_NAMES, NunchakuFlipEnv

# with pytest-xdist, on the worker that holds the shared recordings (tests/nunchaku_demos.py)
pytestmark = pytest.mark.xdist_group("nunchaku_demos")


def _triggered(speed_scale=3.0, seed=0, jerk=False):
    env = NunchakuFlipEnv(speed_scale=speed_scale)
    env.reset(seed=seed)
    ph = env.physics
    caps = ph.limits.velocity_caps / speed_scale
    swing = SwingUp(ph, SwingParams(jerk=jerk), caps)
    cmds = []
    for _ in range(4000):
        cmd = swing.act()
        if cmd is None:
            break
        cmds.append(cmd)
        env.step(np.append(cmd, 1.0))
    return env, swing, np.array(cmds), caps


def test_swing_up_reaches_the_trigger_within_the_robot_limits():
    env, swing, cmds, caps = _triggered()
    assert env.physics.phase == "held"
    assert len(cmds) < 3000  # stick 2 rose past horizontal with energy to go over within 3 s
    assert swing.psi >= swing.p.trigger_angle and swing.rate > 0
    assert np.all(np.abs(cmds) <= 0.8 * caps + 1e-9)


def test_rollout_from_a_snapshot_is_deterministic_and_leaves_the_source_alone():
    env, _, _, caps = _triggered()
    ph = env.physics
    state = ph.get_state()
    before = ph.data.qpos.copy()
    sph = NunchakuPhysics(ph.params, ph.limits, ph.rule)
    plan = Plan(np.array(PLAN_LIBRARY[0]), ph.arm_q(), ph.arm_dq())
    a = rollout(sph, state, plan, caps * 0.95)
    b = rollout(sph, state, plan, caps * 0.95)
    np.testing.assert_array_equal(a.commands, b.commands)
    assert (a.success, a.max_flip, a.steps) == (b.success, b.max_flip, b.steps)
    # replaying the tracked commands open loop reproduces the rollout exactly
    c = rollout(sph, state, plan, caps * 0.95, commands=a.commands, close_step=a.close_step)
    assert (c.success, c.max_flip, c.steps) == (a.success, a.max_flip, a.steps)
    np.testing.assert_array_equal(ph.data.qpos, before)
    late = rollout(sph, state, plan, caps * 0.95, release_shift=5)
    assert late.release_step == a.release_step + 5


def test_plan_reference_starts_at_the_trigger_pose_and_respects_bounds():
    env, _, _, _ = _triggered()
    ph = env.physics
    lo, hi = plan_bounds()
    wild = hi + 10.0
    plan = Plan(wild, ph.arm_q(), ph.arm_dq())
    np.testing.assert_array_equal(plan.theta, hi)
    plan = Plan(np.array(PLAN_LIBRARY[0]), ph.arm_q(), ph.arm_dq())
    np.testing.assert_allclose(hand_fk(plan.q_ref[0]), hand_fk(ph.arm_q()), atol=1e-9)
    assert np.abs(np.diff(plan.q_ref, axis=0)).max() < 0.05  # a smooth 1 kHz reference
    assert len(PLAN_NAMES) == len(lo) == len(PLAN_LIBRARY[0])


def test_search_rejects_a_malformed_library():
    env, _, _, caps = _triggered()
    ph = env.physics
    with pytest.raises(ValueError, match="library"):
        search_plan(
            ph,
            ph.get_state(),
            ph.arm_q(),
            ph.arm_dq(),
            caps,
            np.zeros((1, 3)),
            np.ones(14),
            np.random.default_rng(0),
        )


def test_shift_release_moves_only_the_opening_edge():
    hand = np.array([1.0] * 5 + [0.0] * 4 + [0.55] * 3)
    early = _shift_release(hand, -2)
    late = _shift_release(hand, 2)
    np.testing.assert_array_equal(early, [1, 1, 1, 0, 0, 0, 0, 0, 0, 0.55, 0.55, 0.55])
    np.testing.assert_array_equal(late, [1, 1, 1, 1, 1, 1, 1, 0, 0, 0.55, 0.55, 0.55])


def _fake_demo(controls, seed=0):
    n = len(controls)
    return Demonstration(
        times=np.arange(n) * 0.001,
        states=np.zeros((n, len(OBSERVATION_NAMES))),
        controls=controls,
        transition=np.ones(n, dtype=np.int16),
        success=False,
        score=0.0,
        seed=seed,
    )


def test_replay_holds_the_last_command_and_reports_clipping():
    controls = np.tile(np.r_[np.zeros(6), 1.0], (50, 1))
    controls[:10, 1] = 100.0  # far beyond any speed limit
    out = mentor.replay_on_robot(_fake_demo(controls), {"max_time": 0.2})
    assert out["failure"] == "timed_out" and not out["success"]
    assert out["steps"] == 200  # the last command is held after the recorded ones
    assert out["clipped_fraction"] == pytest.approx(10 / 50)


def test_replay_validates_its_input():
    with pytest.raises(TypeError, match="demo"):
        mentor.replay("not a demo")
    with pytest.raises(ValueError, match="controls"):
        mentor.replay(_fake_demo(np.zeros((5, 3))))
    with pytest.raises(ValueError, match="noise"):
        mentor.replay(_fake_demo(np.zeros((5, 7))), noise=-1.0)


def test_mentor_body_is_three_times_faster():
    kw = mentor.mentor_env_kwargs({"speed_scale": 1.0, "max_time": 4.0})
    assert kw == {"speed_scale": 3.0, "max_time": 4.0}
    with pytest.raises(TypeError, match="env_kwargs"):
        mentor.mentor_env_kwargs([1, 2])


def test_labels_follow_the_net():
    L = mentor._label
    assert L(0, False, "held", False) == mentor.T0
    assert L(5, False, "held", False) == mentor.T1
    assert L(5, True, "held", False) == mentor.T2
    assert L(5, True, "flight", False) == mentor.T3
    assert L(5, True, "flight", True) == mentor.T4
    assert L(5, True, "caught", True) == mentor.T5
    stop = mentor._stop_label
    assert stop({"t_catch": None, "t_release": None}) == mentor.T6
    assert stop({"t_catch": None, "t_release": 1.2}) == mentor.T7
    assert stop({"t_catch": 1.9, "t_release": 1.2}) == mentor.T8


def test_record_demos_validates_arguments():
    with pytest.raises(ValueError, match="n_demos"):
        mentor.record_demos(0, 1)
    with pytest.raises(TypeError, match="seed"):
        mentor.record_demos(1, "x")
    with pytest.raises(ValueError, match="style"):
        mentor.demonstrate(0, "lazy")


@pytest.mark.slow
def test_a_demonstration_is_consistent_and_replays_exactly(tmp_path):
    demo = demonstration(3)
    tr = demo.transition
    assert tr[0] == mentor.T0
    body = tr[:-1] if not demo.success else tr
    assert np.all(np.diff(body) >= 0)  # t0, t1, t2, t3, t4, t5 in order
    assert set(np.unique(tr)) <= set(range(9))
    meta = demo.metadata
    assert meta["trigger_step"] is not None
    assert np.isnan(demo.extras["plan_params"][: meta["trigger_step"]]).all()
    assert np.isfinite(demo.extras["plan_params"][meta["trigger_step"]][[0, *range(2, 14)]]).all()
    # the back-and-forth style stays inside the robot's limits: the robot replays it exactly
    mentor_replay = mentor.replay(demo, mentor.mentor_env_kwargs())
    robot_replay = mentor.replay_on_robot(demo)
    assert mentor_replay["success"] == demo.success
    assert robot_replay["clipped_fraction"] == 0.0
    assert robot_replay["success"] == demo.success
    path = DemoSet(
        "nunchaku",
        list(OBSERVATION_NAMES),
        list(ACTION_NAMES),
        list(mentor.TRANSITION_NAMES),
        [demo],
    ).save(tmp_path / "d.h5")
    back = load_demos(path)
    np.testing.assert_array_equal(back[0].controls, demo.controls)
    assert back[0].metadata["plan_param_names"][1] == "close_delay"


@pytest.mark.slow
def test_record_demos_does_not_depend_on_workers():
    # two worker processes record the set; the cheaper demonstration (the fast one, about 6 s
    # of the back-and-forth's 25) is recorded again in this process and must be the same
    a = mentor.record_demos(2, 7, workers=2, progress=False, budget=4)
    assert [d.style for d in a] == ["fast", "back_and_forth"]
    assert a.transition_names == [f"t{i}" for i in range(9)]
    again = mentor.demonstrate(mentor.demo_seeds(7, 2)[0], "fast", budget=4)
    np.testing.assert_array_equal(a[0].controls, again.controls)
    np.testing.assert_array_equal(a[0].states, again.states)
    assert (a[0].success, a[0].score, a[0].seed) == (again.success, again.score, again.seed)
    # the fast style commands beyond the robot's limits; the robot's replay clips them
    assert mentor.replay_on_robot(a[0])["clipped_fraction"] > 0.1
    assert np.abs(a[0].controls[:, :6]).max() > 1.5 * np.deg2rad(150)


@pytest.mark.slow
def test_mistimed_attempts_move_only_the_release_and_are_labelled_by_outcome():
    demo = demonstration(3)
    assert demo.success
    trig = demo.metadata["trigger_step"]
    outcomes = {}
    for shift in (-30, 30):
        att = mentor.mistimed(demo, shift)
        # same start and the same commands, except for the opening edge of the hand
        np.testing.assert_array_equal(att.states[:trig], demo.states[:trig])
        np.testing.assert_array_equal(
            att.controls[: len(demo.controls), :6][:trig], demo.controls[:trig, :6]
        )
        opened = int(np.flatnonzero(att.controls[:, 6] < 0.5)[0])
        assert opened == int(np.flatnonzero(demo.controls[:, 6] < 0.5)[0]) + shift
        assert att.extras["plan_params"][trig, 0] == pytest.approx(
            demo.extras["plan_params"][trig, 0] + shift / 1000
        )
        assert att.metadata["attempt_of"] == demo.seed and att.style == demo.style
        assert (att.score <= 0.5) == (not att.success)
        if not att.success:  # the last label is a stop motion into failure
            assert att.transition[-1] in (mentor.T6, mentor.T7, mentor.T8)
        outcomes[shift] = att.success
    assert not all(outcomes.values())  # 30 ms off the mentor's release misses
    both = mentor.mistimed_attempts([demo], (-30, 30), workers=1)
    assert [a.success for a in both] == [outcomes[-30], outcomes[30]]
    pooled = mentor.mistimed_attempts([demo], (-30, 30), workers=2)  # the same on two workers
    for one, two in zip(both, pooled, strict=True):
        np.testing.assert_array_equal(one.controls, two.controls)
        assert (one.success, one.score) == (two.success, two.score)
    assert mentor.mistimed_attempts([dataclasses.replace(demo, success=False)], (30,)) == []
    with pytest.raises(ValueError, match="non-zero"):
        mentor.mistimed(demo, 0)
    with pytest.raises(ValueError, match="shift_ms"):
        mentor.mistimed(demo, 500)
    with pytest.raises(ValueError, match="mistimed_ms"):
        mentor.record_demos(1, 0, mistimed_ms=(0,))


@pytest.mark.slow
def test_replay_trials_replay_the_successes_in_turn_on_the_given_starts():
    ok = demonstration(3)
    assert ok.success
    failed = dataclasses.replace(ok, success=False, seed=99)
    rows = mentor.replay_trials([failed, ok], [ok.seed, 11], workers=1)
    assert [r["seed"] for r in rows] == [ok.seed, 11]
    assert {r["demo_seed"] for r in rows} == {ok.seed}  # the failed one is not replayed
    # on the demonstration's own start, the same as replay_on_robot
    assert rows[0]["success"] == mentor.replay_on_robot(ok)["success"]
    again = mentor.replay_on_robot(ok, seed=11)
    assert rows[1]["max_flip_deg"] == pytest.approx(again["max_flip_deg"])
    with pytest.raises(ValueError, match="at least one successful"):
        mentor.replay_trials([failed], [1])
    with pytest.raises(ValueError, match=r"seeds\[0\]"):
        mentor.replay_trials([ok], [-1])


def test_a_plans_command_is_track_angles_on_its_reference():
    """Plan.command_at precomputes the feed-forward: the same numbers as track_angles on the
    reference's step, at every step, for joint angles near and far from it."""
    env, _, _, caps = _triggered()
    ph = env.physics
    plan = Plan(np.array(PLAN_LIBRARY[0]), ph.arm_q(), ph.arm_dq())
    rng = np.random.default_rng(0)
    n = len(plan.q_ref)
    for k in [*range(0, n, 37), n - 3, n - 2, n - 1, n + 5]:
        q = plan.q_ref[min(k, n - 1)] + rng.normal(0.0, 0.05 if k % 2 else 2.0, 6)
        want = track_angles(q, plan.q_ref[min(k, n - 1)], plan.q_ref[min(k + 1, n - 1)], caps)
        if k >= n - 2:
            want = track_angles(q, plan.q_ref[-1], plan.q_ref[-1], caps)
        np.testing.assert_array_equal(plan.command_at(q, k, caps), want)
