"""Swing-up of the simulated nunchaku mentor: energy pumping, with or without a jerk-up ending.

The free stick (stick 2) hangs from the held stick's chain end like a pendulum. Its swing angle
``psi`` is the direction of stick 2's centre seen from that end, measured from straight down
towards +x (``psi = pi/2``: stick 2 level on the far side, ``psi = pi``: straight up). Energy
pumping moves the fist horizontally with::

    vx = -gain * sin(psi) - centring * (x - x0),   |x - x0| <= max_offset

(measured to get stick 2 over the top in 30/30 attempts within the AUBO speed limits). The fast
style ends with a "jerk-up": when stick 2 rises through ``jerk_angle`` the fist is jerked
away from stick 2 (up and back) at ``jerk_speed`` for ``jerk_time``; in recorded fast
demonstrations its joint commands peak at about 2.3x the robot's limits.

The hand pose reference is integrated from the commanded fist velocity and turned into joint
velocity commands by the analytic inverse kinematics of :mod:`compskill.tasks.nunchaku._kinematics`,
a feed-forward term plus a position loop, capped at ``cap`` times the body's speed limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compskill.tasks.nunchaku._kinematics import hand_ik
from compskill.tasks.nunchaku._physics import NunchakuPhysics

__all__ = [
    "SwingParams",
    "SwingUp",
    "natural_frequency2",
    "swing_angle",
    "track",
    "track_angles",
    "track_feed_forward",
]

DT = 0.001
_KP = 30.0  # 1/s, joint position loop of the tracking controller


def swing_angle(ph: NunchakuPhysics) -> float:
    """``psi``, the angle of stick 2's centre about stick 1's chain end (module docstring)."""
    d = ph.data
    sx, sz, th = d.qpos[ph._s1 : ph._s1 + 3]
    half = ph.params.stick_length / 2
    th2 = ph.stick2_angle()
    root = ph.stick2_tip()
    vx = root[0] + half * np.sin(th2) - (sx + half * np.sin(th))
    vz = root[1] + half * np.cos(th2) - (sz + half * np.cos(th))
    return float(np.arctan2(vx, -vz))


def natural_frequency2(ph: NunchakuPhysics) -> float:
    """Squared small-swing frequency (1/s^2) of stick 2 with the chain hanging from stick 1."""
    p = ph.params
    arm = p.chain_length + p.stick_length / 2
    return 9.81 * arm / (arm**2 + p.stick_length**2 / 12)


@dataclass(frozen=True)
class SwingParams:
    """Parameters of the swing-up (SI units, radians).

    The trigger fires when stick 2 rises through ``trigger_angle`` on the far side with the
    energy to reach ``reach_angle`` (``0.5 psi_rate^2 >= w0^2 (cos psi - cos reach_angle)``).
    With ``jerk``, the jerk-up starts when stick 2 rises through ``jerk_angle`` with the energy
    to reach ``jerk_reach``, and the trigger fires as the burst ends.
    """

    gain: float = 4.0
    centring: float = 1.0
    max_offset: float = 0.2
    cap: float = 0.8
    trigger_angle: float = np.deg2rad(100.0)
    reach_angle: float = np.deg2rad(175.0)
    jerk: bool = False
    jerk_angle: float = np.deg2rad(60.0)
    jerk_reach: float = np.deg2rad(125.0)
    jerk_speed: float = 2.0
    jerk_time: float = 0.08
    near_side_gain: float = 0.4


def track(
    ph: NunchakuPhysics, q_ref: np.ndarray, q_next: np.ndarray, caps: np.ndarray
) -> np.ndarray:
    """Joint velocity commands that move from ``q_ref`` to ``q_next`` in one step, with a
    position loop on the measured joint angles, capped at ``caps`` (all of shape (6,))."""
    return track_angles(ph.data.qpos[ph._arm_qpos], q_ref, q_next, caps)


def track_angles(
    q: np.ndarray, q_ref: np.ndarray, q_next: np.ndarray, caps: np.ndarray
) -> np.ndarray:
    """:func:`track` from given joint angles ``q`` (e.g. the robot's sensed ones)."""
    return track_feed_forward(q, q_ref, (q_next - q_ref) / DT, caps)


def track_feed_forward(
    q: np.ndarray, q_ref: np.ndarray, feed_forward: np.ndarray, caps: np.ndarray
) -> np.ndarray:
    """:func:`track_angles` with its feed-forward ``(q_next - q_ref) / DT`` given (a plan
    computes every step's once): ``clip(feed_forward + KP (q_ref - q), -caps, caps)``, a new
    array."""
    cmd = feed_forward + _KP * (q_ref - q)
    return np.minimum(np.maximum(cmd, -caps, out=cmd), caps, out=cmd)


class SwingUp:
    """Closed-loop swing-up on ground truth.

    :meth:`act` returns the joint commands of the next step, or ``None`` once the trigger has
    fired (then the post-trigger plan takes over).

    Parameters
    ----------
    ph : NunchakuPhysics
        The physics being controlled (ground truth is read from it).
    params : SwingParams
    caps : ndarray of shape (6,)
        Joint speed limits of the body; commands are capped at ``params.cap`` times these.
    """

    def __init__(self, ph: NunchakuPhysics, params: SwingParams, caps: np.ndarray) -> None:
        self.ph = ph
        self.p = params
        self.caps = np.asarray(caps, dtype=float) * params.cap
        self.pose_ref = ph.hand_pose()
        self.q_ref, _ = hand_ik(self.pose_ref)
        self.x0 = float(self.pose_ref[0])
        self.w2 = natural_frequency2(ph)
        self.psi = swing_angle(ph)
        self.rate = 0.0
        self.jerk_until: float | None = None

    def _energy_reaches(self, target: float) -> bool:
        return 0.5 * self.rate**2 >= self.w2 * (np.cos(self.psi) - np.cos(target))

    def act(self) -> np.ndarray | None:
        p, ph = self.p, self.ph
        psi = swing_angle(ph)
        step = (psi - self.psi + np.pi) % (2 * np.pi) - np.pi
        self.rate, self.psi = step / DT, psi
        rising = self.rate > 0 and psi > 0
        t = ph.time
        vel = np.zeros(3)
        if p.jerk:
            if self.jerk_until is None and rising and psi >= p.jerk_angle:
                if self._energy_reaches(p.jerk_reach):
                    self.jerk_until = t + p.jerk_time
            if self.jerk_until is not None:
                if t >= self.jerk_until:
                    return None
                vel[:2] = -p.jerk_speed * np.array([np.sin(psi), -np.cos(psi)])
        elif rising and psi >= p.trigger_angle and self._energy_reaches(p.reach_angle):
            return None
        if self.jerk_until is None:
            off = self.pose_ref[0] - self.x0
            # pump less on the near side: a big swing there lays stick 2 over the fist
            gain = p.gain if psi > 0 else p.gain * p.near_side_gain
            vel[0] = -gain * np.sin(psi) - p.centring * off
            if p.jerk and psi > p.jerk_angle:
                vel[0] = 0.0  # the jerk-up, not the pumping, takes stick 2 over the top
            if (off >= p.max_offset and vel[0] > 0) or (off <= -p.max_offset and vel[0] < 0):
                vel[0] = 0.0
        actual = ph.hand_pose()
        target = self.pose_ref + vel * DT
        # keep the reference near the achievable pose (no wind-up when the commands saturate)
        target[0] = actual[0] + np.clip(target[0] - actual[0], -0.02, 0.02)
        q_next, _ = hand_ik(target)
        cmd = track(ph, self.q_ref, q_next, self.caps)
        self.pose_ref, self.q_ref = target, q_next
        return cmd
