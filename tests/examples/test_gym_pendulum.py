"""The example of a new user's task on Gymnasium's own Pendulum-v1
(``examples/gym_pendulum``): its env passes Gymnasium's checker, its mentor's two styles
succeed as documented, and the task learns through the CLI by reference."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

EXAMPLE = Path(__file__).parents[2] / "examples" / "gym_pendulum"
SRC = Path(__file__).parents[2] / "src"
REF = "gym_pendulum_task.task:TASK"


@pytest.fixture(autouse=True)
def _on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(EXAMPLE))


# Pendulum-v1's own action space is [-2, 2]: the checker's advice to normalise it is about
# Gymnasium's env, which the example keeps as it is
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
def test_the_env_passes_gymnasiums_checker_and_starts_hanging():
    from gym_pendulum_task.env import HangingPendulum

    env = HangingPendulum()
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert obs[0] < -0.97 and info["upright"] is False  # cos of the angle: hanging
    assert env.dt == 0.05 and env.max_torque == 2.0  # Gymnasium's own rate and limit


def test_the_mentors_gentle_style_succeeds_and_the_greedy_one_mostly_falls():
    from gym_pendulum_task.mentor import record_demos

    demos = record_demos(20, 1, workers=1, progress=False)
    rate = {
        style: np.mean([d.success for d in demos if d.style == style])
        for style in ("gentle", "greedy")
    }
    assert rate["gentle"] >= 0.9 and rate["greedy"] <= 0.5
    for d in demos:  # every step labelled t1 (swinging) or t2 (balancing), in that order
        assert set(np.unique(d.transition)) <= {1, 2}
        assert np.all(np.diff(d.transition) >= 0)


def test_the_lfd_skill_balances_where_a_refinement_without_restarts_lost_the_balance():
    # demonstration set 2 of 40, experiment seed 0: the balance GP's refinement on its subset,
    # started only from the first fit's near-noise-free optimum, ended in the "everything is
    # noise" optimum (length scale 0.01, a constant policy): 0 of 100 fresh trials balanced
    from gym_pendulum_task.mentor import record_demos
    from gym_pendulum_task.task import TASK

    from compskill.learning import Learner, LearnerConfig
    from compskill.learning.evaluate import evaluate_skill
    from compskill.learning.run import evaluation_seeds
    from compskill.petri import load_skill

    demos = record_demos(40, 2, workers=1, progress=False)
    learner = Learner(load_skill(TASK.skill), demos, TASK, LearnerConfig(seed=0))
    skill = learner.learn_from_demonstrations()
    assert learner.state.hyper["balance"]["length_scale"] > 0.1
    out = evaluate_skill(skill, evaluation_seeds(987, 10), workers=1)
    assert out["success_rate"] >= 0.8


@pytest.mark.slow
def test_the_task_learns_through_the_cli_by_reference(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(EXAMPLE), str(SRC)])}

    def compskill(*argv):
        proc = subprocess.run(
            [sys.executable, "-m", "compskill", *argv],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert proc.returncode == 0, proc.stdout + proc.stderr
        return proc.stdout

    compskill("record", REF, "--demos", "12", "--seed", "1", "-o", "d.h5")
    skill = str(EXAMPLE / "gym_pendulum_task" / "pendulum.yaml")
    compskill("learn", skill, "d.h5", "--env", REF, "-o", "run", "--max-trials", "8")
    compskill("run", "run", "--trials", "10", "--seed", "987", "--no-progress")
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["eval_trials"] == 10
    assert 0.0 <= summary["lfd_only_success_rate"] <= 1.0
