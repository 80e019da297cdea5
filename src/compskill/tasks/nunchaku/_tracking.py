"""A catch by feedback: the fist moves to meet the flying stick (issue 16, item 3).

From a flip of :data:`START_FLIP` on, the tracker puts the middle of the hand's capture zone on
stick 1's centre, with the fist's pitch set for a 360 deg flip, and follows the stick: the fist
pose that would hold the stick in the middle of the zone is the reference, its rate of change
(from the stick's velocity and spin) the feed-forward, and a position loop of gain
:data:`GAIN` on the joint angles (through the analytic inverse kinematics,
:func:`~compskill.tasks.nunchaku._kinematics.hand_ik`) corrects the rest; the joint commands are
clipped to the body's speed limits. The hand is cupped (:data:`~._plan.READY`) while tracking.

A previous study of the project (``../shared/notes/measured-facts.md``, "Where the learned
nunchaku skill fails") measured this law on the true stick state: 84 of 100 catches against 50
for the open-loop plan on the same starts, still 47 of 60 with the stick's pose 40 ms old or
2 cm / 10 deg off.

The law reads the stick's state in world coordinates. The mentor perceives it directly (the
simulation's state: :func:`stick_state_of`); the robot gets it from the ``-v1`` camera's
fist-relative estimate and its own joint encoders (:func:`stick_state_from_view`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from compskill.tasks.nunchaku._kinematics import WORKSPACE, hand_ik
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._swing import DT

__all__ = [
    "GAIN",
    "START_FLIP",
    "CatchTracker",
    "catch_pose",
    "stick_state_from_view",
    "stick_state_of",
    "zone_depth",
]

#: Flip of stick 1 (relative to the fist, since the release) at which tracking starts (rad).
START_FLIP = math.radians(240.0)
#: Position gain of the tracking loop (1/s).
GAIN = 30.0


def zone_depth(ph: NunchakuPhysics) -> float:
    """The middle of the capture zone's depth along the palm normal (m from the fist centre),
    from the grasp rule of ``ph`` (:meth:`NunchakuPhysics.capture_slack`)."""
    r = ph.params.stick_radius
    lo, hi = ph.x_palm + r - 0.006, ph.x_palm + r + ph.rule.capture_depth
    return 0.5 * (lo + hi)


def catch_pose(
    stick: Sequence[float], target_rel: float, depth: float
) -> tuple[np.ndarray, np.ndarray]:
    """The fist pose that holds the stick in the middle of the capture zone, and its rate.

    Parameters
    ----------
    stick : sequence of 6 float
        Stick 1's world state ``(cx, cz, angle, vx, vz, rate)``: centre (m), axis angle (rad,
        MuJoCo's convention about +y: direction ``(sin a, cos a)`` in (x, z)) and their rates.
    target_rel : float
        The stick's angle relative to the fist's pitch at the catch (rad): its angle when held
        plus one full turn in the flip's direction.
    depth : float
        The capture zone's middle along the palm normal (m, :func:`zone_depth`).

    Returns
    -------
    pose : ndarray of shape (3,)
        ``(x, z, pitch)`` of the fist: pitch ``angle - target_rel``, centre ``c - depth * n``
        with ``n = (cos pitch, -sin pitch)`` the palm normal.
    rate : ndarray of shape (3,)
        Its time derivative: ``dn/dt = -rate * u`` with ``u = (sin pitch, cos pitch)``.
    """
    cx, cz, angle, vx, vz, w = (float(v) for v in stick)
    pitch = angle - target_rel
    sp, cp = math.sin(pitch), math.cos(pitch)
    pose = np.array([cx - depth * cp, cz + depth * sp, pitch])
    rate = np.array([vx + depth * w * sp, vz + depth * w * cp, w])
    return pose, rate


class CatchTracker:
    """Joint velocity commands that track :func:`catch_pose` (module docstring).

    Parameters
    ----------
    caps : ndarray of shape (6,)
        Joint command limits (rad/s).
    depth : float
        The capture zone's middle (m, :func:`zone_depth`).
    gain : float, default :data:`GAIN`
        Position gain (1/s).
    """

    def __init__(self, caps: np.ndarray, depth: float, gain: float = GAIN) -> None:
        self.caps = np.asarray(caps, dtype=float)
        if self.caps.shape != (6,) or not np.all(self.caps > 0):
            raise ValueError(f"caps: expected 6 positive speeds, got {caps!r}")
        if not (math.isfinite(depth) and 0.0 < depth < 0.5):
            raise ValueError(f"depth: expected a depth in (0, 0.5) m, got {depth!r}")
        if not (math.isfinite(gain) and gain > 0):
            raise ValueError(f"gain: expected a positive number, got {gain!r}")
        self.depth = float(depth)
        self.gain = float(gain)

    def command(self, q: np.ndarray, stick: Sequence[float], target_rel: float) -> np.ndarray:
        """Joint velocity commands (6,) from the joint angles ``q`` and the stick's world state
        ``stick`` (as :func:`catch_pose` reads it)."""
        pose, rate = catch_pose(stick, target_rel, self.depth)
        nxt = pose + rate * DT
        for p in (pose, nxt):  # the mentor's workspace: no catch far from the body
            p[0] = min(max(p[0], WORKSPACE[0, 0]), WORKSPACE[0, 1])
            p[1] = min(max(p[1], WORKSPACE[1, 0]), WORKSPACE[1, 1])
        refs, _ = hand_ik(np.stack([pose, nxt]))
        q = np.asarray(q, dtype=float)
        cmd = (refs[1] - refs[0]) / DT + self.gain * (refs[0] - q)
        cmd[0] = cmd[4] = 0.0  # J1 and J5 are held by the planar model
        return np.clip(cmd, -self.caps, self.caps)


def stick_state_of(ph: NunchakuPhysics) -> np.ndarray:
    """Stick 1's true world state ``(cx, cz, angle, vx, vz, rate)``: the mentor's perception."""
    d = ph.data
    return np.concatenate([d.qpos[ph._s1 : ph._s1 + 3], d.qvel[ph._s1v : ph._s1v + 3]])


def stick_state_from_view(view: Sequence[float], hand: Sequence[float]) -> np.ndarray:
    """Stick 1's world state from the ``-v1`` camera's fist-relative estimate.

    Parameters
    ----------
    view : sequence of 6 float
        ``stick1_x, stick1_z, stick1_angle, stick1_vx, stick1_vz, stick1_rate`` of the
        observation (:mod:`compskill.tasks.nunchaku.vision`).
    hand : sequence of 6 float
        ``(x, z, pitch, vx, vz, pitch_rate)`` of the fist from the joint encoders.

    Returns
    -------
    ndarray of shape (6,)
        ``(cx, cz, angle, vx, vz, rate)``: the inverse of ``StickVision.observe``'s map.
    """
    xr, zr, ar, vxr, vzr, wr = (float(v) for v in view)
    hx, hz, pitch, hvx, hvz, hw = (float(v) for v in hand)
    cp, sp = math.cos(pitch), math.sin(pitch)
    # fist frame -> world: r = (x cp + z sp, -x sp + z cp)
    cx = hx + xr * cp + zr * sp
    cz = hz - xr * sp + zr * cp
    # the relative velocity seen from the turning fist, back to the world frame
    ax, az = vxr + hw * zr, vzr - hw * xr
    wx, wz = ax * cp + az * sp, -ax * sp + az * cp
    return np.array([cx, cz, ar + pitch, wx + hvx, wz + hvz, wr + hw])
