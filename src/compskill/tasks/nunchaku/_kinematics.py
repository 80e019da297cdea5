"""Planar kinematics of the arm in its swing plane (J1 = J5 = 0).

With J1 and J5 at zero, J2, J3, J4 and J6 all turn about the world y axis and the fist's
centre moves in the x-z plane. Angles follow MuJoCo's right-hand rule about +y: a direction at
angle ``a`` is ``(sin a, cos a)`` in (x, z), so 0 points up and +pi/2 points forward (+x).

The hand pose is ``(x, z, pitch)``: the fist centre and the angle of the fist's tall axis (the
held stick's axis, chain end first). Forward kinematics::

    J4 = (0, d1) + a2 (sin q2, cos q2) + a3 (sin(q2 + q3), cos(q2 + q3))
    centre = J4 + d5 (sin b, cos b),   b = q2 + q3 + q4,   pitch = b + q6

The inverse is analytic. Pitch is shared between J4 and J6 (``q6 = share * (pitch - pitch0)``)
so that both wrist joints carry the fast pitching of the flip; the elbow stays "up" (q3 >= 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from compskill.tasks.nunchaku._model import A2, A3, D1, D5

__all__ = ["PITCH0", "WORKSPACE", "WRIST_SHARE", "hand_fk", "hand_ik", "hand_state"]

#: Reference pitch (the fist lying forward, palm down) and J6's share of pitch offsets from it.
PITCH0 = np.pi / 2
WRIST_SHARE = 0.5
#: The workspace box of the mentor's fist (x, z in m): it keeps the mentor's search (and its
#: feedback catch) from "catching" the falling stick far from the body.
WORKSPACE = np.array([[0.15, 0.8], [0.2, 0.9]])


def hand_fk(q: np.ndarray) -> np.ndarray:
    """Hand pose from joint angles.

    Parameters
    ----------
    q : ndarray of shape (..., 6)
        Joint angles q1..q6 (q1 and q5 are taken as zero).

    Returns
    -------
    ndarray of shape (..., 3)
        ``(x, z, pitch)`` of the fist centre.
    """
    q = np.asarray(q, dtype=float)
    q2, q3, q4, q6 = q[..., 1], q[..., 2], q[..., 3], q[..., 5]
    a = q2 + q3
    b = a + q4
    x = A2 * np.sin(q2) + A3 * np.sin(a) + D5 * np.sin(b)
    z = D1 + A2 * np.cos(q2) + A3 * np.cos(a) + D5 * np.cos(b)
    return np.stack([x, z, b + q6], axis=-1)


def hand_state(
    q: Sequence[float], dq: Sequence[float]
) -> tuple[float, float, float, float, float, float]:
    """``(x, z, pitch, vx, vz, pitch_rate)`` of the fist centre: :func:`hand_fk` and its time
    derivative, from the joint angles ``q`` and speeds ``dq`` (6 each; q1, q5 and their speeds
    are not read). Plain floats: the physics calls it every step."""
    _, q2, q3, q4, _, q6 = q
    _, w2, w3, w4, _, w6 = dq
    a, b = q2 + q3, q2 + q3 + q4
    wa, wb = w2 + w3, w2 + w3 + w4
    s2, c2, sa, ca, sb, cb = (
        math.sin(q2),
        math.cos(q2),
        math.sin(a),
        math.cos(a),
        math.sin(b),
        math.cos(b),
    )
    x = A2 * s2 + A3 * sa + D5 * sb
    z = D1 + A2 * c2 + A3 * ca + D5 * cb
    vx = A2 * c2 * w2 + A3 * ca * wa + D5 * cb * wb
    vz = -A2 * s2 * w2 - A3 * sa * wa - D5 * sb * wb
    return x, z, b + q6, vx, vz, wb + w6


def hand_ik(pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles that put the fist at ``pose`` (elbow up, pitch shared by J4 and J6).

    Parameters
    ----------
    pose : ndarray of shape (..., 3)
        ``(x, z, pitch)`` targets.

    Returns
    -------
    q : ndarray of shape (..., 6)
        Joint angles (q1 = q5 = 0). Unreachable targets are projected onto the workspace.
    reachable : ndarray of bool, shape (...)
        False where the target was out of reach.
    """
    pose = np.asarray(pose, dtype=float)
    x, z, pitch = pose[..., 0], pose[..., 1], pose[..., 2]
    q6 = WRIST_SHARE * (pitch - PITCH0)
    b = pitch - q6
    wx = x - D5 * np.sin(b)
    wz = z - D5 * np.cos(b) - D1
    dist2 = wx * wx + wz * wz
    c3 = (dist2 - A2 * A2 - A3 * A3) / (2 * A2 * A3)
    reachable = np.abs(c3) <= 1.0
    q3 = np.arccos(np.clip(c3, -1.0, 1.0))
    q2 = np.arctan2(wx, wz) - np.arctan2(A3 * np.sin(q3), A2 + A3 * np.cos(q3))
    q4 = b - q2 - q3
    zero = np.zeros_like(x)
    return np.stack([zero, q2, q3, q4, zero, q6], axis=-1), reachable
