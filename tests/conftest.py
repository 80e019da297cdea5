"""Test-wide settings: a headless matplotlib backend and a fixed hypothesis profile."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MUJOCO_GL", "egl")

from hypothesis import settings

settings.register_profile("compskill", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("compskill")
