"""Physics of the nunchaku challenge: the MuJoCo model, named accessors and the grasp rule.

:class:`NunchakuPhysics` owns one ``MjModel``/``MjData`` pair. It steps the arm's velocity
servos and the hand's tendons at 1 kHz and applies the grasp rule of :class:`CatchRule` after
every step, and it judges the trial on ground truth (:meth:`NunchakuPhysics.outcome`). The
Gymnasium environment and the simulated mentor (which searches on a second instance) share it.

The grasp rule
--------------
The grip is a weld between the hand and stick 1 that the hand's state switches:

* **release**: the held stick is let go once the fingers are opening (hand command below
  ``command_threshold``) and the measured closure has fallen below ``release_closure``;
* **catch**: a free stick is caught when the fingers are closing (command at or above
  ``command_threshold``, closure at least ``catch_closure``) while the stick lies inside the
  hand: its axis between the palm face and the closing fingers (``capture_depth``), the point of
  its axis level with the fist centre on its grippable length (``end_margin`` from either end),
  its axis within ``max_angle`` of the fist's tall axis (chain end up), and its speed relative
  to the hand at that point below ``max_rel_speed`` and ``max_rel_spin``. The weld then holds
  the current relative pose, anchored at that point of the stick (its pose is written into
  ``model.eq_data`` before the weld is switched on), so nothing jumps.

Outcome (ground truth)
----------------------
*flip* is the rotation of stick 1 relative to the fist since the release. Success: a catch with
``|flip| >= min_flip`` after the chain (or a stick) has rolled on the back of the fist (its touch
sensor read at least ``roll_contact`` N during the flight), and the stick still held
``hold_time`` later. Failures: ``missed_catch``
(caught with too little flip or without the roll over the back, or not caught within
``catch_window`` after the release),
``dropped`` (stick 1 more than ``drop_distance`` from the fist, or let go during the hold),
``unstable`` (MuJoCo's bad-acceleration warning), ``timed_out`` (set by the environment).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from compskill._validation import check_real
from compskill.tasks.nunchaku._kinematics import hand_state
from compskill.tasks.nunchaku._model import (
    BodyLimits,
    HandGeometry,
    NunchakuParams,
    build_mjcf,
)

__all__ = ["PHASES", "CatchRule", "NunchakuPhysics"]


def _span(idx: np.ndarray) -> slice | np.ndarray:
    """``idx`` as a slice when its indices are consecutive (a view: no copy, a third of the
    cost of the fancy index on MjData's arrays at every tick), else ``idx`` itself."""
    idx = np.asarray(idx)
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


PHASES = ("held", "flight", "caught", "success", "failed")
_CLOSURE_FULL = np.pi  # tendon length (sum of the two finger joint angles) of a closed finger
_CLOSE_TARGET = 3.4  # tendon target of a full command: past closed, so that the fingers squeeze
_HOLD_GAIN = 20.0  # 1/s, the velocity loop that holds J1 and J5
#: What :meth:`NunchakuPhysics.contacts` reports: its key, the pair of geom roles (fist 1,
#: finger 2, stick 1 3, chain 4, stick 2 5; see ``_classify_geoms``).
_CONTACT_PAIRS = (
    ("stick1_hand", (1, 3)),
    ("chain_hand", (1, 4)),
    ("stick2_hand", (1, 5)),
    ("stick1_fingers", (2, 3)),
    ("stick2_fingers", (2, 5)),
    ("sticks", (3, 5)),
)


@dataclass(frozen=True)
class CatchRule:
    """Thresholds of the grasp rule and of the success judgement (SI units, radians)."""

    command_threshold: float = 0.5
    catch_closure: float = 0.35
    release_closure: float = 0.6
    capture_depth: float = 0.035
    end_margin: float = 0.02
    max_angle: float = np.deg2rad(40.0)
    max_rel_speed: float = 2.5
    max_rel_spin: float = 30.0
    min_flip: float = np.deg2rad(300.0)
    hold_time: float = 0.3
    catch_window: float = 1.2
    drop_distance: float = 0.6
    roll_contact: float = 1.0

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            object.__setattr__(self, name, check_real(getattr(self, name), name, low=0.0))


class NunchakuPhysics:
    """The simulated arm, hand and nunchaku with the grasp rule.

    Parameters
    ----------
    params : NunchakuParams, optional
        The nunchaku.
    limits : BodyLimits, optional
        Joint speed and torque limits of the body.
    rule : CatchRule, optional
        Grasp rule and judging thresholds.
    """

    def __init__(
        self,
        params: NunchakuParams | None = None,
        limits: BodyLimits | None = None,
        rule: CatchRule | None = None,
    ) -> None:
        self.params = params or NunchakuParams()
        self.limits = limits or BodyLimits()
        self.rule = rule or CatchRule()
        self.hand_geometry = HandGeometry()
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(self.params, self.limits))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._arm_qpos = np.array([m.jnt_qposadr[m.joint(f"q{j}").id] for j in range(1, 7)])
        self._arm_dof = np.array([m.jnt_dofadr[m.joint(f"q{j}").id] for j in range(1, 7)])
        self._s1 = m.jnt_qposadr[m.joint("stick1_x").id]  # x, z, hinge are consecutive
        self._s1v = m.jnt_dofadr[m.joint("stick1_x").id]
        self._chain = np.array(
            [m.jnt_qposadr[m.joint(f"chain{i}").id] for i in range(self.params.n_links)]
            + [m.jnt_qposadr[m.joint("stick2_hinge").id]]
        )
        self._chain_v = np.array(
            [m.jnt_dofadr[m.joint(f"chain{i}").id] for i in range(self.params.n_links)]
            + [m.jnt_dofadr[m.joint("stick2_hinge").id]]
        )
        self._q_arm, self._v_arm = _span(self._arm_qpos), _span(self._arm_dof)
        self._q_chain, self._v_chain = _span(self._chain), _span(self._chain_v)
        self.hand_body = m.body("hand").id
        self.stick1_body = m.body("stick1").id
        self.stick2_body = m.body("stick2").id
        self.grip = m.equality("grip").id
        self._fingers = [f"f{i}" for i in range(len(self.hand_geometry.finger_z))] + ["th"]
        self._tendons = np.array([m.tendon(f"{n}_tendon").id for n in self._fingers])
        self._n_fingers = len(self._fingers)
        self._sens = {}
        for k in range(m.nsensor):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SENSOR, k)
            adr, dim = m.sensor_adr[k], m.sensor_dim[k]
            self._sens[name] = slice(adr, adr + dim)
        self._finger_touch = np.concatenate(
            [
                np.arange(self._sens[f"{n}_t{j}"].start, self._sens[f"{n}_t{j}"].stop)
                for n in self._fingers
                for j in (1, 2)
            ]
        )
        self._s_touch, self._s_tendons = _span(self._finger_touch), _span(self._tendons)
        self._geom_role = self._classify_geoms()
        self._pair_bit = self._contact_bits()
        self._i_back = self._sens["back"].start
        hg = self.hand_geometry
        self.x_palm = hg.half_depth
        self.x_grasp = hg.half_depth + self.params.stick_radius + 0.001
        self._ctrl = np.zeros(m.nu)
        self._fingers_qpos = np.array(
            [m.jnt_qposadr[m.joint(f"{n}_j{k}").id] for n in self._fingers for k in (1, 2)]
        )
        self._fingers_closed = np.full(len(self._fingers_qpos), 1.5)
        self._q_hold = np.zeros(6)
        self.hand_cmd = 1.0
        self._reset_fsm()
        self._settle_fingers()

    # ------------------------------------------------------------------ set-up
    def _settle_fingers(self) -> None:
        """Find the closed fingers' pose on the held stick, so that a reset starts gripping."""
        from compskill.tasks.nunchaku._kinematics import PITCH0, hand_ik

        q, _ = hand_ik(np.array([0.45, 0.55, PITCH0]))
        chain = np.zeros(self.params.n_links + 1)
        chain[0] = np.pi / 2
        self.reset(q, chain)
        for _ in range(300):
            self.step(np.zeros(6), 1.0)
        self._fingers_closed = self.data.qpos[self._fingers_qpos].copy()

    def _classify_geoms(self) -> np.ndarray:
        m = self.model
        role = np.zeros(
            m.ngeom, dtype=np.int8
        )  # 0 other, 1 fist, 2 finger, 3 stick1, 4 chain, 5 stick2
        for g in range(m.ngeom):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            if name in ("palm", "fist_top", "fist_bottom"):
                role[g] = 1
            elif name.startswith(("f", "th")) and "_g" in name:
                role[g] = 2
            elif name == "stick1":
                role[g] = 3
            elif name.startswith("link"):
                role[g] = 4
            elif name == "stick2":
                role[g] = 5
        return role

    def _contact_bits(self) -> np.ndarray:
        """``ngeom x ngeom`` table: the bit of :data:`_CONTACT_PAIRS` a geom pair's contact
        sets (0 for the pairs :meth:`contacts` does not report)."""
        role = self._geom_role
        bits = np.zeros((len(role), len(role)), dtype=np.int64)
        for k, (_, (a, b)) in enumerate(_CONTACT_PAIRS):
            pair = np.outer(role == a, role == b)
            bits[pair | pair.T] |= 1 << k
        return bits

    def _reset_fsm(self) -> None:
        self.phase = "held"
        self.t_release: float | None = None
        self.t_catch: float | None = None
        self.rel0 = 0.0
        self.failure: str | None = None
        self.catch_point: float | None = None
        self.max_flip = 0.0
        self.back_peak = 0.0
        self._bad0 = int(self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number)

    def reset(self, q_arm: np.ndarray, chain_angles: np.ndarray) -> None:
        """Put the arm at ``q_arm`` with stick 1 gripped and the chain at ``chain_angles``.

        Parameters
        ----------
        q_arm : ndarray of shape (6,)
            Joint angles.
        chain_angles : ndarray of shape (n_links + 1,)
            Hinge angles of the links and of stick 2 (each relative to its parent).
        """
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._arm_qpos] = q_arm
        mujoco.mj_kinematics(m, d)
        hand_x, hand_z, pitch = self.hand_pose()
        n = np.array([np.cos(pitch), -np.sin(pitch)])  # palm normal in (x, z)
        u = np.array([np.sin(pitch), np.cos(pitch)])  # the fist's tall axis
        centre = np.array([hand_x, hand_z]) + self.x_grasp * n
        centre += (self.params.grasp_offset - self.params.stick_length / 2) * u
        d.qpos[self._s1 : self._s1 + 3] = (centre[0], centre[1], pitch)
        d.qpos[self._chain] = chain_angles
        d.qpos[self._fingers_qpos] = self._fingers_closed
        tendon_target = _CLOSE_TARGET
        d.ctrl[6:] = tendon_target
        mujoco.mj_kinematics(m, d)
        self._write_weld(self.params.grasp_offset - self.params.stick_length / 2)
        d.eq_active[self.grip] = 1
        mujoco.mj_forward(m, d)
        self._hs = self._hand_state()
        self._q_hold = np.array(q_arm, dtype=float)
        self._reset_fsm()

    def _write_weld(self, t_anchor: float) -> None:
        """Weld the current relative pose, anchored at stick 1's axis point ``t_anchor``."""
        m, d = self.model, self.data
        h, s = self.hand_body, self.stick1_body
        anchor = np.array([0.0, 0.0, t_anchor])
        world = d.xpos[s] + d.xmat[s].reshape(3, 3) @ anchor
        rel_pos = d.xmat[h].reshape(3, 3).T @ (world - d.xpos[h])
        q_inv = np.empty(4)
        mujoco.mju_negQuat(q_inv, d.xquat[h])
        rel_q = np.empty(4)
        mujoco.mju_mulQuat(rel_q, q_inv, d.xquat[s])
        m.eq_data[self.grip, 0:3] = anchor
        m.eq_data[self.grip, 3:6] = rel_pos
        m.eq_data[self.grip, 6:10] = rel_q
        m.eq_data[self.grip, 10] = 1.0
        m.eq_data[self.grip, 11] = 0.0

    # ------------------------------------------------------------------ accessors
    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def held(self) -> bool:
        return bool(self.data.eq_active[self.grip])

    def arm_q(self) -> np.ndarray:
        return self.data.qpos[self._q_arm].copy()

    def arm_dq(self) -> np.ndarray:
        return self.data.qvel[self._v_arm].copy()

    def arm_tau(self) -> np.ndarray:
        return self.data.qfrc_actuator[self._v_arm].copy()

    @property
    def hand_state(self) -> tuple[float, float, float, float, float, float]:
        """:meth:`_hand_state` as of the last :meth:`step`, :meth:`reset` or :meth:`set_state`
        (computed once there: the grasp rule, the observation and ``info`` all read it)."""
        return self._hs

    def _hand_state(self) -> tuple[float, float, float, float, float, float]:
        """``(x, z, pitch, vx, vz, pitch_rate)`` of the fist centre from the joint state."""
        d = self.data
        return hand_state(d.qpos[self._q_arm].tolist(), d.qvel[self._v_arm].tolist())

    def hand_pose(self) -> np.ndarray:
        """``(x, z, pitch)`` of the fist centre in the swing plane (from the joint angles)."""
        return np.array(self._hand_state()[:3])

    def hand_pitch_rate(self) -> float:
        return self._hand_state()[5]

    def stick1_pose(self) -> np.ndarray:
        """``(x, z, angle)`` of stick 1's centre and axis (chain end direction)."""
        return self.data.qpos[self._s1 : self._s1 + 3].copy()

    def stick2_angle(self) -> float:
        """World angle of stick 2's axis (from the chain towards its free end)."""
        qpos = self.data.qpos
        return float(qpos[self._s1 + 2] + qpos[self._q_chain].sum())

    def stick2_tip(self) -> np.ndarray:
        """(x, z) of stick 2's chain end."""
        p = self.data.xpos[self.stick2_body]
        return np.array([p[0], p[2]])

    def chain_angles(self) -> np.ndarray:
        return self.data.qpos[self._q_chain].copy()

    def chain_rates(self) -> np.ndarray:
        return self.data.qvel[self._v_chain].copy()

    def closure(self) -> float:
        """Measured hand closure in [0, 1] (mean finger tendon length over the closed length)."""
        c = float(self.data.ten_length[self._s_tendons].sum()) / (_CLOSURE_FULL * self._n_fingers)
        return min(max(c, 0.0), 1.0)

    def relative_angle(self) -> float:
        """Stick 1's in-plane angle relative to the fist (continuous, radians)."""
        qpos = self.data.qpos
        q = qpos[self._q_arm].tolist()
        return float(qpos[self._s1 + 2]) - (q[1] + q[2] + q[3] + q[5])

    def flip(self) -> float:
        """Rotation of stick 1 relative to the fist since the release (radians, signed)."""
        if self.t_release is None:
            return 0.0
        return self.relative_angle() - self.rel0

    def sensors(self) -> dict[str, np.ndarray | float]:
        """Touch (N) and wrist force/torque (N, N m) readings, noise free."""
        s = self.data.sensordata
        return {
            "touch_fingers": float(s[self._s_touch].sum()),
            "touch_palm": float(s[self._sens["palm"]][0]),
            "touch_back": float(s[self._sens["back"]][0]),
            "force": s[self._sens["wrist_force"]].copy(),
            "torque": s[self._sens["wrist_torque"]].copy(),
        }

    def contacts(self) -> dict[str, bool]:
        """Which parts of the nunchaku touch the fist or the fingers now (each of
        ``stick1_hand, chain_hand, stick2_hand, stick1_fingers, stick2_fingers, sticks``)."""
        d = self.data
        n = d.ncon
        bits = 0
        if n:  # one table look-up a contact (it runs every tick, for the info)
            g = d.contact.geom[:n]
            bits = int(np.bitwise_or.reduce(self._pair_bit[g[:, 0], g[:, 1]]))
        return {key: bool(bits >> k & 1) for k, (key, _) in enumerate(_CONTACT_PAIRS)}

    # ------------------------------------------------------------------ stepping
    def step(self, dq_cmd: np.ndarray, hand_cmd: float) -> None:
        """Advance 1 ms with joint velocity commands and a hand closure command.

        ``dq_cmd`` is clipped to the body's speed limits; J1 and J5 are held at their reset
        angles by a velocity loop (the model is planar), whatever their commands.
        """
        d = self.data
        ctrl = self._ctrl
        ctrl[:6] = dq_cmd
        q = d.qpos[self._q_arm]
        ctrl[0] = -_HOLD_GAIN * (q[0] - self._q_hold[0])
        ctrl[4] = -_HOLD_GAIN * (q[4] - self._q_hold[4])
        ctrl[6:] = min(max(hand_cmd, 0.0), 1.0) * _CLOSE_TARGET
        d.ctrl[:] = ctrl
        self.hand_cmd = hand_cmd
        mujoco.mj_step(self.model, d)
        self._hs = self._hand_state()
        self._update(hand_cmd)

    def _update(self, hand_cmd: float) -> None:
        if self.phase in ("success", "failed"):
            return
        d, rule = self.data, self.rule
        if int(d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number) > self._bad0:
            self._fail("unstable")
            return
        closing = hand_cmd >= rule.command_threshold
        if self.phase == "held":
            if not closing and self.closure() < rule.release_closure:
                d.eq_active[self.grip] = 0
                self.phase = "flight"
                self.t_release = self.time
                self.rel0 = self.relative_angle()
            return
        if self.phase == "flight":
            # self.flip() from the fist's pitch of this step (the same sums, computed once)
            flip = abs(float(d.qpos[self._s1 + 2]) - self._hs[2] - self.rel0)
            self.max_flip = max(self.max_flip, flip)
            back = float(d.sensordata[self._i_back])
            if back > self.back_peak:
                self.back_peak = back
            if closing and self.closure() >= rule.catch_closure:
                t = self._catch_point()
                if t is not None:
                    self._write_weld(t)
                    d.eq_active[self.grip] = 1
                    self.catch_point = t
                    self.t_catch = self.time
                    if flip < rule.min_flip or self.back_peak < rule.roll_contact:
                        self._fail("missed_catch")
                    else:
                        self.phase = "caught"
                    return
            if self._too_far():
                self._fail("dropped")
            elif self.time - self.t_release > rule.catch_window:
                self._fail("missed_catch")
            return
        if self.phase == "caught":
            if not closing and self.closure() < rule.release_closure:
                d.eq_active[self.grip] = 0
                self._fail("dropped")
            elif self.time - self.t_catch >= rule.hold_time:
                self.phase = "success"

    def _fail(self, why: str) -> None:
        self.phase = "failed"
        self.failure = why

    def _too_far(self) -> bool:
        hx, hz = self._hs[:2]
        sx, sz = self.data.qpos[self._s1 : self._s1 + 2].tolist()
        return math.hypot(sx - hx, sz - hz) > self.rule.drop_distance

    def capture_slack(
        self, hand: tuple[float, float, float, float, float, float] | None = None
    ) -> tuple[float, float]:
        """How well stick 1 sits for a catch now.

        Parameters
        ----------
        hand : tuple of 6 float, optional
            The fist's state (:meth:`_hand_state`) if already known; default computed.

        Returns
        -------
        slack : float
            The smallest normalised slack over the catch conditions (geometry and relative
            speed): non-negative when the closing fingers would catch the stick, 1 at best.
        t : float
            The stick's axis coordinate (from its centre) level with the fist centre.
        """
        rule, d = self.rule, self.data
        hx, hz, pitch, hvx, hvz, hw = self._hand_state() if hand is None else hand
        sx, sz, th = d.qpos[self._s1 : self._s1 + 3].tolist()
        svx, svz, sw = d.qvel[self._s1v : self._s1v + 3].tolist()
        ux, uz = math.sin(pitch), math.cos(pitch)  # the fist's tall axis
        nx, nz = uz, -ux  # the palm normal
        vx, vz = math.sin(th), math.cos(th)  # the stick's axis
        rx, rz = sx - hx, sz - hz
        cos_a = ux * vx + uz * vz
        ang = math.acos(max(-1.0, min(1.0, cos_a)))
        t = -(rx * ux + rz * uz) / max(cos_a, 1e-3)
        px, pz = rx + t * vx, rz + t * vz  # that point, relative to the fist centre
        depth = px * nx + pz * nz
        L, r = self.params.stick_length, self.params.stick_radius
        lo_d, hi_d = self.x_palm + r - 0.006, self.x_palm + r + rule.capture_depth
        half = L / 2 - rule.end_margin
        # velocities of that point on the stick and on the hand
        pvx, pvz = svx + t * sw * vz, svz - t * sw * vx
        qvx, qvz = hvx + hw * pz, hvz - hw * px
        dv = math.hypot(pvx - qvx, pvz - qvz)
        slack = min(
            1.0 - ang / rule.max_angle,
            min(depth - lo_d, hi_d - depth) / (0.5 * (hi_d - lo_d)),
            (half - abs(t)) / half,
            1.0 - dv / rule.max_rel_speed,
            1.0 - abs(sw - hw) / rule.max_rel_spin,
        )
        return float(slack), float(t)

    def _catch_point(self) -> float | None:
        slack, t = self.capture_slack(self._hs)
        return t if slack >= 0.0 else None

    def outcome(self) -> dict[str, object]:
        """Ground-truth judgement of the trial so far."""
        return {
            "phase": self.phase,
            "success": self.phase == "success",
            "failure": self.failure,
            "held": self.held,
            "flip": self.flip(),
            "max_flip": self.max_flip,
            "back_peak": self.back_peak,
            "t_release": self.t_release,
            "t_catch": self.t_catch,
            "catch_point": self.catch_point,
        }

    # ------------------------------------------------------------------ state copies
    def get_state(self) -> tuple:
        """A snapshot of the physics and of the grasp state (for searches on copies)."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        buf = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, buf, spec)
        fsm = (
            self.phase,
            self.t_release,
            self.t_catch,
            self.rel0,
            self.failure,
            self.catch_point,
            self.max_flip,
            self.back_peak,
            self._q_hold.copy(),
        )
        return buf, self.model.eq_data[self.grip].copy(), fsm

    def set_state(self, state: tuple) -> None:
        """Restore a snapshot from :meth:`get_state` (of this or an identical instance)."""
        buf, eq, fsm = state
        mujoco.mj_setState(self.model, self.data, buf, mujoco.mjtState.mjSTATE_INTEGRATION)
        self.model.eq_data[self.grip] = eq
        (
            self.phase,
            self.t_release,
            self.t_catch,
            self.rel0,
            self.failure,
            self.catch_point,
            self.max_flip,
            self.back_peak,
            q_hold,
        ) = fsm
        self._q_hold = q_hold.copy()
        self._bad0 = int(self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number)
        mujoco.mj_forward(self.model, self.data)
        self._hs = self._hand_state()
