"""The ball-in-a-cup plug-in (examples/ball_in_cup): its environment on dm_control's model, its
camera, its mentor, its skill file and its TaskSpec, found the way a user's task is found."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

pytest.importorskip("dm_control", reason="the ball-in-cup task reads dm-control's model")
from compskill_ball_in_cup import mentor
from compskill_ball_in_cup.env import OBSERVATION_NAMES, BallInCupEnv
from compskill_ball_in_cup.model import CupModel, load_model
from compskill_ball_in_cup.task import ENV_ID, TASK

from compskill.learning.tasks import get_task
from compskill.petri.definition import load_skill


def test_the_model_is_dm_controls_own():
    from dm_control.suite import ball_in_cup

    xml, _ = ball_in_cup.get_model_and_assets()
    m = load_model()
    assert m.nu == 2 and m.opt.timestep == pytest.approx(0.002)
    assert [m.joint(i).name for i in range(m.njnt)] == ["cup_x", "cup_z", "ball_x", "ball_z"]
    assert b"<mujoco" in (xml if isinstance(xml, bytes) else xml.encode())
    package = Path(TASK.skill).parents[1]  # examples/ball_in_cup: no copy of the XML in it
    copies = [p for p in package.rglob("*") if p.is_file() and b"<mujoco" in p.read_bytes()]
    assert copies == []


def test_in_cup_is_dm_controls_criterion():
    m = load_model()
    cup = CupModel(m)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert not cup.in_cup(d)  # the ball hangs below the cup
    tx, tz = d.site_xpos[cup.target_site][[0, 2]]
    d.qpos[cup.qbx] = tx
    d.qpos[cup.qbz] = tz - cup.ball_height
    mujoco.mj_forward(m, d)
    assert cup.in_cup(d)
    d.qpos[cup.qbx] = tx + 0.03  # beyond the target's half size less the ball's radius
    mujoco.mj_forward(m, d)
    assert not cup.in_cup(d)


def test_check_env_passes():
    env = gym.make(ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_observation_names_match_the_task_and_the_skill():
    env = BallInCupEnv()
    assert env.observation_space.shape == (len(OBSERVATION_NAMES),)
    assert TASK.observation_names == OBSERVATION_NAMES
    skill = load_skill(TASK.skill)
    assert skill.state_names == OBSERVATION_NAMES
    assert tuple(skill.net.transitions) == mentor.TRANSITION_NAMES
    env.close()


def test_found_by_name_through_the_entry_point():
    spec = get_task("ball_in_cup")
    assert spec.env_id == ENV_ID and spec.name == "ball_in_cup"


def _run(env: BallInCupEnv, seed: int, n: int, action=(0.3, 0.1)) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n):
        obs, *_ = env.step(np.asarray(action))
        out.append(obs)
    return np.array(out)


def test_same_seed_same_episode_other_seed_other():
    a = _run(BallInCupEnv(), 3, 50)
    b = _run(BallInCupEnv(), 3, 50)
    c = _run(BallInCupEnv(), 4, 50)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_the_estimate_follows_the_true_ball():
    env = BallInCupEnv()
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=0)
    errors = []
    for k in range(300):
        u = 0.6 * np.sin(0.05 * k) * np.array([1.0, 0.0]) + 0.05 * rng.standard_normal(2)
        obs, _r, _te, _tr, info = env.step(u)
        errors.append(math.hypot(obs[4] - info["ball_true"][0], obs[5] - info["ball_true"][1]))
    assert np.median(errors) < 0.01  # m
    assert np.all(np.isfinite(errors))


def test_ground_truth_never_enters_the_observation_between_frames():
    """A jolt of the true ball right after a frame arrived changes nothing the robot senses
    of the ball until the camera's next frame (the ball's world estimate and velocity; its
    position relative to the cup moves with the cup, which the jolt moves through the
    string)."""
    kw = {"camera_rate": 20.0}  # a frame every 5 control ticks
    jolted, plain = BallInCupEnv(**kw), BallInCupEnv(**kw)
    jolted.reset(seed=1)
    plain.reset(seed=1)
    used = jolted.tracker.frames_used
    while True:  # step both until a frame has just arrived
        a = jolted.step(np.zeros(2))[0]
        plain.step(np.zeros(2))
        if jolted.tracker.frames_used > used:
            break
    c = jolted.cup
    jolted.data.qpos[c.qbx] += 0.05
    jolted.data.qvel[c.qbz] += 1.0
    for _ in range(2):  # the next frame is at least 4 ticks away
        a = jolted.step(np.zeros(2))[0]
        b = plain.step(np.zeros(2))[0]
        np.testing.assert_array_equal(a[6:8], b[6:8])
        np.testing.assert_array_equal(jolted.tracker.positions, plain.tracker.positions)
    assert jolted.data.qpos[c.qbx] != plain.data.qpos[c.qbx]


def test_the_held_frames_baseline_runs():
    obs = _run(BallInCupEnv(estimator="hold"), 0, 20)
    assert np.all(np.isfinite(obs))


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"camera_rate": 0.0}, "camera_rate"),
        ({"camera_rate": 500.0}, "camera_rate"),  # faster than the 100 Hz control
        ({"camera_delay_frames": -1.0}, "camera_delay_frames"),
        ({"control_rate": 300.0}, "control_rate"),  # 2 ms does not divide 3.33 ms
        ({"ctrl_limit": 0.0}, "ctrl_limit"),
        ({"estimator": "oracle"}, "estimator"),
        ({"proprio_noise": (1.0, 2.0)}, "proprio_noise"),
        ({"camera_size": (10, 10)}, "camera_size"),
        ({"filter_order": 7}, "filter_order"),
    ],
)
def test_bad_settings_are_named(kwargs, field):
    with pytest.raises((TypeError, ValueError), match=field):
        BallInCupEnv(**kwargs)


def test_bad_reset_options_are_named():
    env = BallInCupEnv()
    with pytest.raises(ValueError, match="options"):
        env.reset(seed=0, options={"speed": 1.0})
    with pytest.raises(ValueError, match=r"options\.angle"):
        env.reset(seed=0, options={"angle": 10.0})


def test_a_bad_action_is_refused():
    env = BallInCupEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step([np.nan, 0.0])


def test_the_motors_are_clipped_to_the_range():
    env = BallInCupEnv(ctrl_limit=0.5)
    env.reset(seed=0)
    *_, info = env.step([3.0, -3.0])
    np.testing.assert_array_equal(info["applied"], [0.5, -0.5])


def test_a_demonstration_is_seeded_and_labelled():
    a = mentor.demonstrate(5, style="pump")
    b = mentor.demonstrate(5, style="pump")
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.controls, b.controls)
    assert a.style == "pump" and a.seed == 5
    assert set(np.unique(a.transition)) <= {1, 2, 3, 4}
    assert a.states.shape[1] == len(OBSERVATION_NAMES)
    assert "t3" in a.transition_scores
    assert a.metadata["outcome"] in ("t5", "t6", "t7", "t8")
    assert a.success == (a.metadata["outcome"] == "t7")


def test_the_jerk_needs_more_than_the_robots_motors():
    demo = mentor.demonstrate(2, style="jerk")
    assert demo.metadata["mentor_ctrl_limit"] == pytest.approx(mentor.JERK_FORCE_SCALE)
    assert demo.metadata["beyond_robot_fraction"] > 0.0
    assert np.max(np.abs(demo.controls)) > 1.0
    pump = mentor.demonstrate(2, style="pump")
    assert np.max(np.abs(pump.controls)) <= 1.0 + 1e-12


def test_bad_mentor_arguments_are_named():
    with pytest.raises(ValueError, match="style"):
        mentor.demonstrate(0, style="lasso")
    with pytest.raises(ValueError, match="seed"):
        mentor.demonstrate(-1)
    with pytest.raises(ValueError, match="jerk_share"):
        mentor.record_demos(2, 0, jerk_share=1.5, workers=1, progress=False)
    with pytest.raises(ValueError, match="camera_rate"):
        mentor.record_demos(2, 0, env_kwargs={"camera_rate": -1.0}, workers=1, progress=False)
    with pytest.raises(TypeError, match="rng"):
        mentor.draw_params("pump", 0)
    with pytest.raises(TypeError, match="style"):
        mentor.draw_params(["pump"], np.random.default_rng(0))
    with pytest.raises(TypeError, match=r"env_kwargs\['ctrl_limit'\]"):
        mentor.demonstrate(0, env_kwargs={"ctrl_limit": "x"})


def test_a_motor_range_the_mentors_jerk_cannot_have_is_named_before_any_worker():
    # the robot's range is within the environment's, but three times it is not
    with pytest.raises(ValueError, match=r"env_kwargs\['ctrl_limit'\].*jerk"):
        mentor.record_demos(2, 0, env_kwargs={"ctrl_limit": 40.0}, progress=False)
    # with no jerk demonstrations the same range is fine
    kw = mentor.mentor_env_kwargs("pump", {"ctrl_limit": 40.0})
    assert kw["ctrl_limit"] == 40.0


def test_record_demos_matches_the_skill_file():
    demos = mentor.record_demos(3, 0, workers=1, progress=False, jerk_share=0.0)
    skill = load_skill(TASK.skill)
    assert demos.task == "ball_in_cup"
    assert tuple(demos.state_names) == skill.state_names
    assert tuple(demos.control_names) == skill.control_names
    assert tuple(demos.transition_names) == tuple(skill.net.transitions)
    assert {d.style for d in demos.demos} == {"pump"}


def test_replay_runs_open_loop_and_is_judged():
    from compskill_ball_in_cup.demo import replay_trials

    demos = mentor.record_demos(4, 0, workers=1, progress=False, jerk_share=0.0)
    rows = replay_trials(demos.demos, [11, 12])
    assert [r["seed"] for r in rows] == [11, 12]
    assert all(isinstance(r["success"], bool) for r in rows)
    with pytest.raises(ValueError, match="successful"):
        replay_trials([d for d in demos.demos if not d.success], [1])
    for seed in (1.7, -1, True):
        with pytest.raises(ValueError, match=r"seeds\[1\]"):
            replay_trials(demos.demos, [11, seed])


def test_a_blown_up_simulation_terminates_the_episode():
    env = BallInCupEnv()
    env.reset(seed=0)
    env.data.qpos[0] = np.nan
    obs, _r, terminated, truncated, info = env.step(np.zeros(2))
    assert terminated and not truncated and info["failure"] == "unstable"
    assert np.all(obs == 0.0)
    _obs, info = env.reset(seed=0)  # and the next episode starts clean
    assert info["failure"] is None


def test_some_catches_are_blunders_aimed_wide():
    rng = np.random.default_rng(0)
    aims = np.array([mentor.draw_params("pump", rng).aim for _ in range(400)])
    assert set(np.unique(np.abs(aims))) == {0.0, mentor.WIDE_AIM}
    assert abs(np.mean(aims != 0) - mentor.BLUNDER_RATE) < 0.05
    assert (aims > 0).any() and (aims < 0).any()


@pytest.mark.slow
def test_the_main_job_runs_end_to_end_small(tmp_path):
    """``compskill demo --task ball_in_cup`` on a few demonstrations and trials: every row of
    its table is there (the figures of so small a run mean nothing)."""
    import json

    from compskill.cli import main as cli

    out = tmp_path / "run"
    argv = ["demo", "--task", "ball_in_cup", "--out", str(out), "--demos", "12",
            "--max-trials", "8", "--trials", "4", "--no-video", "--workers", "2"]  # fmt: skip
    assert cli(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("eval_success_rate", "lfd_only_success_rate", "replay_success_rate"):
        assert 0.0 <= summary[key] <= 1.0
    assert summary["trials"] <= 8
    assert set(summary["demo_weight_by_style"]) <= {"pump", "jerk"}
    assert len((out / "replay.jsonl").read_text().splitlines()) == 4
    assert (out / "plots" / "ball_in_cup_trial.png").is_file() or summary["eval_success_rate"] == 0
