"""Without a display and without MUJOCO_GL, importing compskill picks a headless OpenGL
platform, so Gymnasium's env checker (which renders) passes on a headless machine."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest


@pytest.mark.parametrize("env_id", ["compskill/PendulumSwingUp-v0", "compskill/NunchakuFlip-v0"])
def test_check_env_renders_headless_without_mujoco_gl(env_id):
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("MUJOCO_GL", "DISPLAY", "PYOPENGL_PLATFORM", "WAYLAND_DISPLAY")
    }
    code = (
        "import compskill, gymnasium as gym, os\n"
        "from gymnasium.utils.env_checker import check_env\n"
        f"e = gym.make({env_id!r}, render_mode='rgb_array')\n"
        "check_env(e.unwrapped, skip_render_check=False)\n"
        "e.reset(seed=0); print(os.environ['MUJOCO_GL'], e.render().shape)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("egl (")


def test_a_users_choice_of_backend_stands():
    env = {**os.environ, "MUJOCO_GL": "osmesa"}
    code = "import compskill, os; print(os.environ['MUJOCO_GL'])"
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert proc.stdout.strip() == "osmesa"
