"""The robot: pos'' = clip(push, -limit, limit) - 0.5 vel at 100 Hz, starting near 0."""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np


class ReachEnv(gym.Env):
    """Reach pos = 1 and stay within 0.2 of it; ``info["at_goal"]`` is the ground truth."""

    metadata: ClassVar[dict] = {"render_modes": []}
    dt = 0.01

    def __init__(self, limit: float = 3.0, max_seconds: float = 3.0) -> None:
        self.limit = float(limit)
        self.max_steps = round(max_seconds / self.dt)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (2,), dtype=np.float64)
        self.action_space = gym.spaces.Box(-self.limit, self.limit, (1,), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        start = (options or {}).get("start", self.np_random.uniform(-0.2, 0.2))
        self.s = np.array([float(start), 0.0])
        self.steps = 0
        return self._obs(), {"at_goal": False, "failure": None}

    def _obs(self) -> np.ndarray:
        return self.s + self.np_random.normal(0.0, 0.002, 2)

    def step(self, action):
        a = float(np.clip(action[0], -self.limit, self.limit)) - 0.5 * self.s[1]
        self.s[1] += a * self.dt
        self.s[0] += self.s[1] * self.dt
        self.steps += 1
        info = {"at_goal": bool(abs(self.s[0] - 1.0) < 0.2), "failure": None}
        return self._obs(), 0.0, False, self.steps >= self.max_steps, info
