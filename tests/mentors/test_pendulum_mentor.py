import numpy as np
import pytest

from compskill.data import load_demos
from compskill.data.recording import demo_seeds, format_summary, summarize
from compskill.tasks.pendulum.env import DEFAULT_OBS_NOISE, OBSERVATION_NAMES, PendulumSwingUpEnv
from compskill.tasks.pendulum.mentor import (
    STYLES,
    TRANSITION_NAMES,
    PendulumMentor,
    demonstrate,
    draw_params,
    lqr_gain,
    record_demos,
)

# Seed 1 gives both styles, successes and failures among 8 demonstrations.
SEED, N = 1, 8


@pytest.fixture(scope="module")
def demos():
    return record_demos(N, SEED, workers=1, progress=False)


def test_names_and_layout(demos):
    assert demos.task == "pendulum"
    assert demos.state_names == list(OBSERVATION_NAMES)
    assert demos.control_names == ["force"]
    assert demos.transition_names == list(TRANSITION_NAMES)
    assert len(demos) == N
    for d in demos:
        np.testing.assert_allclose(d.times, np.arange(d.n_steps) * 1e-3)
        assert d.states.shape == (d.n_steps, 6) and d.controls.shape == (d.n_steps, 1)
        # Swing (t1) first, then catch and balance (t2) once the mentor decided to catch.
        assert set(np.unique(d.transition)) <= {1, 2} and d.transition[0] == 1
        assert np.all(np.diff(d.transition) >= 0)
        assert d.style in STYLES
        assert d.metadata["outcome"] in ("t3", "t4", "t5")
        assert d.success == (d.metadata["outcome"] == "t3")


def test_batch_has_successes_and_failures_of_both_styles(demos):
    assert 1 <= sum(d.success for d in demos) <= N - 1
    assert {d.style for d in demos} == set(STYLES)
    rows = {r.style: r for r in summarize(demos)}
    assert rows["all"].count == N
    assert rows["gentle"].success_rate > rows["forceful"].success_rate
    assert "forceful" in format_summary(summarize(demos))


def test_labels_order_successes_above_failures(demos):
    ok = [d.score for d in demos if d.success]
    bad = [d.score for d in demos if not d.success]
    assert min(ok) > max(bad)
    for d in demos:
        assert set(d.transition_scores) <= {"t1", "t2"} and "t1" in d.transition_scores
        assert ("t2" in d.transition_scores) == bool(np.any(d.transition == 2))


def test_controls_are_commands_and_applied_force_is_clipped(demos):
    limit = PendulumSwingUpEnv().force_limit
    for d in demos:
        applied = d.extras["applied_force"]
        np.testing.assert_allclose(applied, np.clip(d.controls[:, 0], -limit, limit))
        over = np.abs(d.controls[:, 0]) > limit + 1e-9
        if d.style == "gentle":
            assert not over.any()
    forceful = [d for d in demos if d.style == "forceful"]
    assert any(d.metadata["saturated_fraction"] > 0 for d in forceful)


def test_states_are_noisy_observations_not_ground_truth(demos):
    d = demos[1]
    env_seed = int(np.random.SeedSequence(d.seed).generate_state(2, dtype=np.uint32)[0])
    # Replaying the applied forces without sensor noise reproduces the true trajectory.
    env = PendulumSwingUpEnv(obs_noise=0.0)
    truth = [env.reset(seed=env_seed)[0]]
    for u in d.extras["applied_force"][:-1]:
        truth.append(env.step(np.array([u]))[0])
    residual = d.states - np.array(truth)
    std = residual.std(axis=0)
    np.testing.assert_allclose(std, DEFAULT_OBS_NOISE, rtol=0.2)
    assert np.abs(residual.mean(axis=0)).max() < 0.01
    radius = np.hypot(d.states[:, 2], d.states[:, 3])
    assert not np.allclose(radius, 1.0, atol=1e-6)


def test_same_seed_same_set_whatever_the_worker_count():
    a = record_demos(3, 11, workers=1, progress=False)
    b = record_demos(3, 11, workers=2, progress=False)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.states, y.states)
        np.testing.assert_array_equal(x.controls, y.controls)
        assert (x.seed, x.style, x.score) == (y.seed, y.style, y.score)
    assert [d.seed for d in a] == demo_seeds(11, 3)


def test_demonstrate_is_reproducible_from_the_stored_seed(demos):
    d = demos[0]
    again = demonstrate(d.seed)
    np.testing.assert_array_equal(again.states, d.states)
    assert again.style == d.style and again.score == d.score


def test_hdf5_round_trip(demos, tmp_path):
    path = demos.save(tmp_path / "pendulum.h5")
    back = load_demos(path)
    assert back.state_names == demos.state_names and len(back) == len(demos)
    for x, y in zip(demos, back, strict=True):
        np.testing.assert_array_equal(x.states, y.states)
        np.testing.assert_array_equal(x.transition, y.transition)
        np.testing.assert_array_equal(x.extras["applied_force"], y.extras["applied_force"])
        assert x.metadata == y.metadata and x.transition_scores == y.transition_scores


def test_env_kwargs_reach_the_robot():
    ds = record_demos(1, 0, workers=1, progress=False, env_kwargs={"force_limit": 8.0})
    assert ds[0].metadata["robot_force_limit"] == 8.0
    assert np.abs(ds[0].extras["applied_force"]).max() <= 8.0 + 1e-9


def test_draw_params_stay_in_the_style_ranges():
    rng = np.random.default_rng(0)
    for style, ranges in STYLES.items():
        for _ in range(20):
            p = draw_params(style, rng)
            for name, (lo, hi) in vars(ranges).items():
                assert lo <= getattr(p, name) <= hi, name


@pytest.mark.parametrize("frame_skip", [1, 10])
def test_lqr_gain_stabilises_the_upright_at_the_control_period(frame_skip):
    env = PendulumSwingUpEnv(obs_noise=0.0, frame_skip=frame_skip)
    k = lqr_gain(env.model, np.array([10.0, 50.0, 1.0, 1.0]), 0.05, frame_skip)
    assert k.shape == (4,)
    env.reset(options={"state": [0.0, 0.1, 0.0, 0.0]})
    for _ in range(2000 // frame_skip):
        p = env.physics
        s = np.array(
            [p.cart_position(), p.pole_angle(), p.cart_velocity(), p.pole_angular_velocity()]
        )
        env.step(np.array([-k @ s]))
    assert abs(env.physics.pole_angle()) < 0.01 and abs(env.physics.cart_position()) < 0.05


def test_mentor_stays_within_its_planned_force():
    env = PendulumSwingUpEnv()
    params = draw_params("forceful", np.random.default_rng(3))
    mentor = PendulumMentor(params, env, np.random.default_rng(0))
    _, info = env.reset(seed=0)
    commands = []
    for _ in range(500):
        u = mentor.act(info)
        commands.append(u)
        info = env.step(np.array([u]))[4]
    assert np.abs(commands).max() <= mentor.f_plan
    assert mentor.f_plan == pytest.approx(params.force_scale * env.force_limit)


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda: record_demos(0, 1, progress=False), ValueError, "n_demos: must be in"),
        (lambda: record_demos(2, -1, progress=False), ValueError, "seed: must be in"),
        (lambda: record_demos(2, 1.5, progress=False), TypeError, "seed: expected an integer"),
        (lambda: record_demos(2, 1, workers=0, progress=False), ValueError, "workers: must be"),
        (
            lambda: record_demos(2, 1, progress=False, env_kwargs={"pole_mass": -1.0}),
            ValueError,
            "pole_mass: must be in",
        ),
        (lambda: record_demos(2, 1, env_kwargs=[1]), TypeError, "env_kwargs: expected a dict"),
        (lambda: demonstrate(1, style="sloppy"), ValueError, "style: must be one of"),
    ],
)
def test_bad_arguments_name_the_field(call, error, message):
    with pytest.raises(error, match=message):
        call()
