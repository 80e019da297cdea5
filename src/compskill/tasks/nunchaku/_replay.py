"""Open-loop replays of nunchaku demonstrations: on the robot, on the mentor body, perturbed.

:func:`replay_on_robot` is the "replay" baseline (the robot repeats the mentor's commands within
its own limits); :func:`check_margin` replays a success on the mentor body with the release
shifted by +-5 ms and with noise on the joint commands, the margin an imitator needs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from compskill._validation import check_int, check_real
from compskill.data import Demonstration
from compskill.data.recording import check_env_kwargs
from compskill.tasks.nunchaku._search import COMMAND_NOISE, SHIFT_MS
from compskill.tasks.nunchaku.env import ACTION_NAMES, NunchakuFlipEnv

__all__ = ["MENTOR_SPEED_SCALE", "check_margin", "mentor_env_kwargs", "replay", "replay_on_robot"]

MENTOR_SPEED_SCALE = 3.0


def mentor_env_kwargs(env_kwargs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The mentor body's environment arguments: the robot's with 3x the joint speed limits."""
    kw = check_env_kwargs(env_kwargs)
    kw["speed_scale"] = float(kw.get("speed_scale", 1.0)) * MENTOR_SPEED_SCALE
    kw.pop("render_mode", None)
    return kw


def replay(
    demo: Demonstration,
    env_kwargs: Mapping[str, Any] | None = None,
    *,
    release_shift_ms: int = 0,
    noise: float = 0.0,
    noise_seed: int = 0,
    noise_from: int = 0,
    seed: int | None = None,
) -> dict[str, Any]:
    """Replay a demonstration's controls open loop and report the ground-truth outcome.

    Parameters
    ----------
    demo : Demonstration
        A nunchaku demonstration (its ``seed`` resets the environment).
    env_kwargs : dict, optional
        Arguments of the body that replays (``NunchakuFlipEnv`` keywords); the commands are
        clipped to that body's speed limits.
    release_shift_ms : int, default 0
        Move the opening of the hand this many milliseconds later (negative: earlier).
    noise : float, default 0.0
        Standard deviation (rad/s) of white noise added to the joint commands from step
        ``noise_from`` on.
    noise_seed : int, default 0
        Seed of that noise.
    noise_from : int, default 0
        First step with noise (:func:`check_margin` uses the trigger step: the swing-up is
        closed loop in any execution; the open-loop flip-and-catch is what must have margin).
    seed : int, optional
        Seed of the environment's reset (default: the demonstration's own, its start).

    Returns
    -------
    dict
        ``success``, ``failure``, ``max_flip_deg``, ``steps``, ``clipped_fraction`` (share of
        steps whose joint commands exceeded the body's limits).

    Raises
    ------
    ValueError
        If the demonstration's controls do not have the environment's 7 components.
    """
    if not isinstance(demo, Demonstration):
        raise TypeError(f"demo: expected a Demonstration, got {type(demo).__name__}")
    if demo.controls.shape[1] != len(ACTION_NAMES):
        raise ValueError(
            f"demo.controls: expected {len(ACTION_NAMES)} columns, got {demo.controls.shape[1]}"
        )
    shift = check_int(release_shift_ms, "release_shift_ms", low=-1000, high=1000)
    reset_seed = demo.seed if seed is None else check_int(seed, "seed", low=0)
    noise = check_real(noise, "noise", low=0.0)
    controls = demo.controls.copy()
    if shift:
        controls[:, 6] = _shift_release(controls[:, 6], shift)
    if noise > 0:
        gen = np.random.default_rng(check_int(noise_seed, "noise_seed", low=0))
        start = check_int(noise_from, "noise_from", low=0)
        controls[start:, :6] += noise * gen.standard_normal((len(controls) - start, 6))
    kw = check_env_kwargs(env_kwargs)
    kw.pop("render_mode", None)
    env = NunchakuFlipEnv(**kw)
    obs, _ = env.reset(seed=reset_seed)
    low, high = env.action_space.low, env.action_space.high
    clipped = int(np.any((controls < low - 1e-9) | (controls > high + 1e-9), axis=1).sum())
    info, steps = play_open_loop(env, controls, obs)
    env.close()
    return {
        "success": bool(info["success"]),
        "failure": info["failure"],
        "max_flip_deg": float(np.rad2deg(info["max_flip"])),
        "steps": steps,
        "clipped_fraction": clipped / max(1, len(controls)),
    }


def play_open_loop(
    env: NunchakuFlipEnv,
    controls: np.ndarray,
    obs: np.ndarray,
    on_step: Callable[[int, np.ndarray], Any] | None = None,
) -> tuple[dict[str, Any], int]:
    """Step a reset ``env`` with ``controls`` until the episode ends; return the last ``info``
    and the number of steps.

    After the recorded commands the last one is held (the hand stays closed) until the episode
    ends, so that a catch a little later than the recorded one can still be held.
    ``on_step(step, obs)`` sees each observation before its command (``obs``: the reset's).
    """
    info: dict[str, Any] = {"success": False, "failure": None, "max_flip": 0.0}
    steps = 0
    n_max = max(len(controls), round(env.max_time / env.dt))
    for i in range(n_max):
        if on_step is not None:
            on_step(i, obs)
        obs, _, terminated, truncated, info = env.step(controls[min(i, len(controls) - 1)])
        steps += 1
        if terminated or truncated:
            break
    return info, steps


def _shift_release(hand: np.ndarray, shift: int) -> np.ndarray:
    """Move the first opening of the hand command (the release) by ``shift`` steps."""
    opened = np.flatnonzero(hand < 0.5)
    if len(opened) == 0:
        return hand
    start = int(opened[0])
    end = start
    while end < len(hand) and hand[end] < 0.5:
        end += 1
    out = hand.copy()
    new_start = int(np.clip(start + shift, 1, end))
    out[start:end] = 0.0
    if new_start > start:
        out[start:new_start] = hand[start - 1]
    else:
        out[new_start:start] = 0.0
    return out


def replay_on_robot(
    demo: Demonstration, env_kwargs: Mapping[str, Any] | None = None, *, seed: int | None = None
) -> dict[str, Any]:
    """Replay a demonstration's controls open loop on the robot body (within its limits).

    The "replay" baseline: the robot repeats what the mentor commanded, clipped to its own
    joint speed limits, from the same start (or from the start of ``seed``'s reset). See
    :func:`replay` for the returned dict.
    """
    return replay(demo, env_kwargs, seed=seed)


def check_margin(
    demo: Demonstration,
    env_kwargs: Mapping[str, Any] | None = None,
    *,
    shift_ms: int = SHIFT_MS,
    noise: float = COMMAND_NOISE,
) -> dict[str, bool]:
    """Whether a demonstration still succeeds on the mentor body when perturbed.

    Three open-loop replays on the mentor body: the release ``shift_ms`` earlier, later, and
    white noise of ``noise`` rad/s on the joint commands from the trigger on. ``"all"`` is True
    if all three succeed.
    """
    kw = mentor_env_kwargs(env_kwargs)
    start = int(demo.metadata.get("trigger_step") or 0)
    out = {
        f"release_-{shift_ms}ms": replay(demo, kw, release_shift_ms=-shift_ms)["success"],
        f"release_+{shift_ms}ms": replay(demo, kw, release_shift_ms=shift_ms)["success"],
        "noise": replay(demo, kw, noise=noise, noise_seed=demo.seed, noise_from=start)["success"],
    }
    out["all"] = all(out.values())
    return out
