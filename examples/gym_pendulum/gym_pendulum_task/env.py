"""Gymnasium's ``Pendulum-v1`` (20 Hz, torque limit 2), started hanging, with a ground truth.

The dynamics, the rate and the limits are Gymnasium's (:class:`PendulumEnv`, not a copy): only
the start and ``info`` change. The angle is 0 upright; a trial starts within 0.2 rad of hanging
with a small speed, and ``info["upright"]`` says the pendulum is within 0.3 rad of upright.
"""

from __future__ import annotations

import numpy as np
from gymnasium.envs.classic_control.pendulum import PendulumEnv


def wrap(angle: float) -> float:
    """``angle`` in [-pi, pi)."""
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


class HangingPendulum(PendulumEnv):
    """``Pendulum-v1`` started hanging; ``info["upright"]`` is the ground truth."""

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        rng = self.np_random
        self.state = np.array([np.pi + rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3)])
        return self._get_obs(), {"upright": False, "failure": None}

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        info = {**info, "upright": bool(abs(wrap(self.state[0])) < 0.3), "failure": None}
        return obs, reward, terminated, truncated, info
