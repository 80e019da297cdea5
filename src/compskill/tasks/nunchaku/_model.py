"""MJCF of the nunchaku flipping challenge: an AUBO i5-like arm, a rounded fist and a nunchaku.

The model is written as an MJCF string from two parameter sets:

* :class:`NunchakuParams`, the object (stick length, mass and radius; chain length, link count
  and mass; friction);
* :class:`BodyLimits`, the robot's limits (joint speed limits, torque limits, a speed scale).

Geometry (world frame: x forward, y to the left, z up; the robot base at the origin)
-------------------------------------------------------------------------------------
* Arm: six revolute joints with the AUBO i5 link lengths d1 0.122, d2 0.1215, a2 0.408,
  a3 0.376, d5 0.1025, d6 0.094 m and link masses (URDF, ``aubo_description``). J1 turns about
  z, J2-J4 about y (the swing plane is x-z), J5 about the wrist link, J6 about the flange axis,
  which is parallel to J4 when J5 = 0 (UR/AUBO twists: 90, 0, 0, 90, -90, 0 deg).
* Hand (body ``hand``, 0.43 kg): a rounded fist on the flange, its centre in the swing plane
  ``y = Y_PLANE``. In the hand frame, z is the fist's tall axis (the held stick's axis, chain end
  towards +z), +x the palm normal, y the out-of-plane width. The fist is a flat palm face and a
  flat back joined by two cylinders of 3.5 cm radius along the top and bottom edges (7 cm deep,
  10 cm tall, 8 cm wide), so that the chain can roll over it. Five tendon-driven fingers (four
  stacked along z on the +y edge of the palm, a thumb on the -y edge) curl around the held
  stick; joint springs re-open them (the TPU joints of the real hand).
* Nunchaku: stick 1, a chain of capsule links on hinges, stick 2. Everything moves in the swing
  plane: stick 1 has two slides (x, z) and a hinge (y); the links and stick 2 hinge about y.

Simplifications, each for a measured reason (``docs/nunchaku.md``)
-----------------------------------------------------------------------------
* Planar nunchaku, J1 and J5 held: with ball joints and stick-stick contact, stick 2 left the
  plane by 11 cm within 2.5 s, and a hinge chain steps 2.5x faster.
* Stick-stick and chain-stick contacts are excluded; the arm links do not collide with the
  nunchaku (it hangs 16 cm beside them).
* ``implicit`` integrator, chain armature 1e-5, link radius 4 mm: stable in hard swings, where
  ``implicitfast`` with tiny armature blew up; contacts use condim 3 (no rolling friction).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from compskill._validation import as_float_array, check_int, check_real

__all__ = [
    "AUBO_SPEED_LIMITS",
    "AUBO_TORQUE_LIMITS",
    "BodyLimits",
    "HandGeometry",
    "NunchakuParams",
    "build_mjcf",
]

#: AUBO i5 link lengths (m) from the official URDF.
D1, D2, A2, A3, D5, D6 = 0.122, 0.1215, 0.408, 0.376, 0.1025, 0.094
#: Offset of the fist centre beyond the flange along the flange axis (m).
HAND_OFFSET = 0.065
#: The swing plane: the fist centre's y coordinate.
Y_PLANE = D2 + D6 + HAND_OFFSET

#: Joint speed limits of the AUBO i5 data sheet: 150 deg/s for J1-J3, 180 deg/s for J4-J6.
AUBO_SPEED_LIMITS = np.deg2rad([150.0, 150.0, 150.0, 180.0, 180.0, 180.0])
#: Torque limits chosen here (N m). The AUBO data sheet gives none; these are the peak joint
#: torques of the UR5, the arm of the same class (5 kg payload, 850 mm reach): 150 N m for the
#: large joint modules J1-J3, 28 N m for the small wrist modules J4-J6.
AUBO_TORQUE_LIMITS = np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0])


@dataclass(frozen=True)
class HandGeometry:
    """Dimensions of the fist (m), in the hand frame (see the module docstring)."""

    half_depth: float = 0.035  # radius of the edge cylinders = half the palm-to-back depth
    half_flat: float = 0.015  # half height of the flat part between the cylinders
    half_width: float = 0.04  # out-of-plane half width
    finger_distal: float = 0.05
    finger_radius: float = 0.007
    finger_z: tuple[float, ...] = (-0.036, -0.012, 0.012, 0.036)
    thumb_z: float = -0.052

    @property
    def half_height(self) -> float:
        return self.half_flat + self.half_depth


@dataclass(frozen=True)
class NunchakuParams:
    """Physical parameters of the nunchaku (defaults match a real one).

    Parameters
    ----------
    stick_length : float, default 0.30
        Length of each stick (m).
    stick_mass : float, default 0.2
        Mass of each stick (kg).
    stick_radius : float, default 0.014
        Radius of each stick (m).
    chain_length : float, default 0.10
        Length of the chain (m).
    n_links : int, default 8
        Number of chain links.
    chain_mass : float, default 0.06
        Mass of the whole chain (kg).
    link_radius : float, default 0.004
        Radius of a chain link (m); keep >= 3-4 mm at a 1 ms step (tunnelling).
    friction : float, default 0.6
        Sliding friction of nunchaku-hand contacts.
    grasp_offset : float, default 0.08
        Distance from stick 1's chain end to the point held at the fist centre (m).
    stick_contact : bool, default True
        Whether the two sticks collide (in the plane). Without it, stick 2 can come to rest
        inside stick 1 on the fingers.
    """

    stick_length: float = 0.30
    stick_mass: float = 0.2
    stick_radius: float = 0.014
    chain_length: float = 0.10
    n_links: int = 8
    chain_mass: float = 0.06
    link_radius: float = 0.004
    friction: float = 0.6
    grasp_offset: float = 0.08
    stick_contact: bool = True

    def __post_init__(self) -> None:
        check_real(self.stick_length, "stick_length", low=0.1, high=1.0)
        check_real(self.stick_mass, "stick_mass", low=0.0, low_open=True, high=5.0)
        check_real(self.stick_radius, "stick_radius", low=0.005, high=0.03)
        check_real(self.chain_length, "chain_length", low=0.02, high=0.5)
        check_int(self.n_links, "n_links", low=1, high=40)
        check_real(self.chain_mass, "chain_mass", low=0.0, low_open=True, high=1.0)
        check_real(self.link_radius, "link_radius", low=0.003, high=0.01)
        check_real(self.friction, "friction", low=0.0, high=3.0)
        check_real(self.grasp_offset, "grasp_offset", low=0.03, high=self.stick_length - 0.05)


@dataclass(frozen=True)
class BodyLimits:
    """The limits of the body that moves the arm (the robot, or a faster mentor).

    Parameters
    ----------
    speed_limits : array-like of shape (6,), default AUBO i5 data sheet
        Joint speed limits (rad/s) before scaling.
    torque_limits : array-like of shape (6,), default :data:`AUBO_TORQUE_LIMITS`
        Joint torque limits (N m).
    speed_scale : float, default 1.0
        Factor on the speed limits (about 3 for a human mentor's wrist).
    """

    speed_limits: tuple[float, ...] = field(default_factory=lambda: tuple(AUBO_SPEED_LIMITS))
    torque_limits: tuple[float, ...] = field(default_factory=lambda: tuple(AUBO_TORQUE_LIMITS))
    speed_scale: float = 1.0

    def __post_init__(self) -> None:
        sl = as_float_array(self.speed_limits, "speed_limits", shape=(6,))
        tl = as_float_array(self.torque_limits, "torque_limits", shape=(6,))
        if np.any(sl <= 0):
            raise ValueError(f"speed_limits: expected positive values, got {sl.tolist()}")
        if np.any(tl <= 0):
            raise ValueError(f"torque_limits: expected positive values, got {tl.tolist()}")
        check_real(self.speed_scale, "speed_scale", low=0.0, low_open=True, high=20.0)
        object.__setattr__(self, "speed_limits", tuple(float(v) for v in sl))
        object.__setattr__(self, "torque_limits", tuple(float(v) for v in tl))

    @property
    def velocity_caps(self) -> np.ndarray:
        """Scaled joint speed limits (rad/s), shape (6,)."""
        return np.asarray(self.speed_limits) * self.speed_scale


# Velocity-servo gains (N m s/rad) and reflected rotor inertias (kg m^2) of the joint modules.
_KV = (400.0, 400.0, 300.0, 60.0, 60.0, 60.0)
_ARMATURE = (0.1, 0.1, 0.08, 0.02, 0.02, 0.02)
_LINK_MASS = (1.58, 4.04, 2.27, 0.50, 0.50, 0.16)


def _finger_xml(name: str, z: float, side: float, hand: HandGeometry, stick_radius: float) -> str:
    """One two-segment finger at height ``z`` on the ``side`` (+1 or -1) edge of the palm.

    Both joints stop at 90 deg; the proximal segment is as long as the held stick is thick, so
    that the closed finger's distal segment lies on the stick's far side.
    """
    ld, r = hand.finger_distal, hand.finger_radius
    lp = 2 * stick_radius + 0.001 + r - 0.0005
    # Closing turns the finger from pointing along side*y towards +x (and the distal on to -side*y).
    axis = f"0 0 {-side:g}"
    sy = side
    return f"""
        <body name="{name}_prox" gravcomp="1"
              pos="{hand.half_depth:g} {sy * hand.half_width:g} {z:g}">
          <joint name="{name}_j1" class="finger" axis="{axis}"/>
          <geom name="{name}_g1" class="finger" fromto="0 0 0 0 {sy * lp:g} 0" size="{r:g}"/>
          <site name="{name}_s1" class="touch" type="capsule" fromto="0 0 0 0 {sy * lp:g} 0"
                size="{r + 0.003:g}"/>
          <body name="{name}_dist" gravcomp="1" pos="0 {sy * lp:g} 0">
            <joint name="{name}_j2" class="finger" axis="{axis}"/>
            <geom name="{name}_g2" class="finger" fromto="0 0 0 0 {sy * ld:g} 0" size="{r:g}"/>
            <site name="{name}_s2" class="touch" type="capsule" fromto="0 0 0 0 {sy * ld:g} 0"
                  size="{r + 0.003:g}"/>
          </body>
        </body>"""


def build_mjcf(
    params: NunchakuParams | None = None,
    limits: BodyLimits | None = None,
    hand: HandGeometry | None = None,
) -> str:
    """Return the MJCF text of the whole scene.

    Parameters
    ----------
    params : NunchakuParams, optional
    limits : BodyLimits, optional
    hand : HandGeometry, optional

    Returns
    -------
    str
        An MJCF document; load it with ``mujoco.MjModel.from_xml_string``.
    """
    p = params or NunchakuParams()
    lim = limits or BodyLimits()
    h = hand or HandGeometry()
    caps = lim.velocity_caps
    tl = lim.torque_limits
    link_len = p.chain_length / p.n_links
    link_mass = p.chain_mass / p.n_links
    L, rs = p.stick_length, p.stick_radius
    x_grasp = h.half_depth + rs + 0.001
    # stick 1's centre in the hand frame: its chain end lies grasp_offset above the fist centre
    z_c = p.grasp_offset - L / 2

    fingers = "".join(
        _finger_xml(f"f{i}", z, +1.0, h, rs) for i, z in enumerate(h.finger_z)
    ) + _finger_xml("th", h.thumb_z, -1.0, h, rs)

    chain = ""
    close = ""
    for i in range(p.n_links):
        pos = f"0 0 {L / 2:g}" if i == 0 else f"0 0 {link_len:g}"
        chain += f"""
          <body name="link{i}" pos="{pos}">
            <joint name="chain{i}" class="chain"/>
            <geom name="link{i}" class="link" fromto="0 0 0 0 0 {link_len:g}"
                  mass="{link_mass:g}"/>"""
        close += "\n          </body>"
    stick2 = f"""
            <body name="stick2" pos="0 0 {link_len:g}">
              <joint name="stick2_hinge" class="chain"/>
              <geom name="stick2" class="stick" fromto="0 0 0 0 0 {L:g}" mass="{p.stick_mass:g}"
                    conaffinity="{13 if p.stick_contact else 5}" rgba="0.55 0.3 0.1 1"/>
              <site name="stick2_end" pos="0 0 {L:g}" size="0.005"/>
            </body>"""

    actuators = "".join(
        f'\n    <velocity name="a{j + 1}" joint="q{j + 1}" kv="{_KV[j]:g}" '
        f'ctrlrange="{-caps[j]:.6g} {caps[j]:.6g}" forcerange="{-tl[j]:g} {tl[j]:g}"/>'
        for j in range(6)
    )
    finger_names = [f"f{i}" for i in range(len(h.finger_z))] + ["th"]
    tendons = "".join(
        f'\n    <fixed name="{n}_tendon"><joint joint="{n}_j1" coef="1"/>'
        f'<joint joint="{n}_j2" coef="1"/></fixed>'
        for n in finger_names
    )
    hand_act = "".join(
        f'\n    <position name="{n}_act" tendon="{n}_tendon" kp="0.4" ctrlrange="0 3.4" '
        f'forcerange="-0.4 0.4"/>'
        for n in finger_names
    )
    touch = "".join(
        f'\n    <touch name="{n}_t{k}" site="{n}_s{k}"/>' for n in finger_names for k in (1, 2)
    )
    hx, hf, hw = h.half_depth, h.half_flat, h.half_width
    return f"""<mujoco model="nunchaku_flip">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicit" cone="pyramidal" iterations="30"
          ls_iterations="10" tolerance="1e-6"/>
  <visual><quality offsamples="0" shadowsize="0"/><global offwidth="640" offheight="480"/>
    <rgba haze="0.9 0.92 0.95 1"/></visual>
  <asset><texture name="sky" type="skybox" builtin="flat" rgb1="0.92 0.94 0.97"
    rgb2="0.92 0.94 0.97" width="8" height="8"/></asset>
  <default>
    <geom contype="0" conaffinity="0" condim="3"/>
    <default class="arm"><geom type="capsule" rgba="0.75 0.75 0.78 1"/></default>
    <default class="fist"><geom contype="1" conaffinity="2" friction="{p.friction:g} 0.005 0.0001"
      rgba="0.9 0.75 0.6 1" mass="0"/></default>
    <default class="finger">
      <joint type="hinge" range="0 1.5708" solreflimit="0.004 1" stiffness="0.005" springref="0"
             damping="0.02" armature="0.0002"/>
      <geom type="capsule" contype="4" conaffinity="0" friction="{p.friction:g} 0.005 0.0001"
            mass="0.008" rgba="0.85 0.7 0.55 1"/>
    </default>
    <default class="touch"><site rgba="0 0 0 0" group="4"/></default>
    <default class="chain">
      <joint type="hinge" axis="0 1 0" armature="1e-5" damping="1e-5"/>
    </default>
    <default class="link"><geom type="capsule" size="{p.link_radius:g}" contype="2" conaffinity="1"
      priority="1" friction="{p.friction:g} 0.005 0.0001" rgba="0.35 0.35 0.4 1"/></default>
    <default class="stick"><geom type="capsule" size="{rs:g}" contype="2" conaffinity="5"
      priority="1" friction="{p.friction:g} 0.005 0.0001"/></default>
  </default>
  <worldbody>
    <light pos="0.4 1.5 2.0" dir="0 -0.6 -0.8" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.85 0.87 0.9 1"/>
    <camera name="side" pos="0.32 1.5 0.5" xyaxes="-1 0 0 0 -0.02 1" fovy="50"/>
    <body name="base">
      <geom class="arm" type="cylinder" size="0.07 0.03" pos="0 0 0.03" mass="0.83"/>
      <body name="shoulder" gravcomp="1" pos="0 0 {D1:g}">
        <joint name="q1" actuatorgravcomp="true" axis="0 0 1"
                 armature="{_ARMATURE[0]:g}" damping="0.5" range="-3.05 3.05"/>
        <geom class="arm" fromto="0 0 -0.06 0 0 0" size="0.06" mass="{_LINK_MASS[0]:g}"/>
        <body name="upper_arm" gravcomp="1" pos="0 {D2:g} 0">
          <joint name="q2" actuatorgravcomp="true" axis="0 1 0"
                 armature="{_ARMATURE[1]:g}" damping="0.5"
                 range="-3.05 3.05"/>
          <geom class="arm" fromto="0 0 0 0 0 {A2:g}" size="0.05" mass="{_LINK_MASS[1]:g}"/>
          <body name="forearm" gravcomp="1" pos="0 0 {A2:g}">
            <joint name="q3" actuatorgravcomp="true" axis="0 1 0"
                 armature="{_ARMATURE[2]:g}" damping="0.5"
                   range="-3.05 3.05"/>
            <geom class="arm" fromto="0 0 0 0 0 {A3:g}" size="0.04" mass="{_LINK_MASS[2]:g}"/>
            <body name="wrist1" gravcomp="1" pos="0 0 {A3:g}">
              <joint name="q4" actuatorgravcomp="true" axis="0 1 0"
                 armature="{_ARMATURE[3]:g}" damping="0.1"
                     range="-3.05 3.05"/>
              <geom class="arm" fromto="0 0 0 0 0 {D5:g}" size="0.035" mass="{_LINK_MASS[3]:g}"/>
              <body name="wrist2" gravcomp="1" pos="0 0 {D5:g}">
                <joint name="q5" actuatorgravcomp="true" axis="0 0 1"
                 armature="{_ARMATURE[4]:g}" damping="0.1"
                       range="-3.05 3.05"/>
                <geom class="arm" fromto="0 0 0 0 {D6:g} 0" size="0.035" mass="{_LINK_MASS[4]:g}"/>
                <body name="wrist3" gravcomp="1" pos="0 {D6:g} 0">
                  <joint name="q6" actuatorgravcomp="true" axis="0 1 0"
                 armature="{_ARMATURE[5]:g}" damping="0.1"
                         range="-3.05 3.05"/>
                  <geom class="arm" type="cylinder" fromto="0 0 0 0 0.02 0" size="0.032"
                        mass="{_LINK_MASS[5]:g}"/>
                  <body name="hand" gravcomp="1" pos="0 {HAND_OFFSET:g} 0">
                    <site name="wrist_ft" pos="0 {-HAND_OFFSET + 0.02:g} 0" size="0.01"/>
                    <geom name="mount" class="arm" type="box" size="0.02 {HAND_OFFSET / 2 - 0.02:g}
                          0.02" pos="0 {-HAND_OFFSET / 2 + 0.01:g} 0" mass="0.08"/>
                    <geom name="palm" class="fist" type="box" size="{hx:g} {hw:g} {hf:g}"
                          mass="0.25"/>
                    <geom name="fist_top" class="fist" type="capsule" size="{hx:g} {hw:g}"
                          pos="0 0 {hf:g}" zaxis="0 1 0" mass="0.05"/>
                    <geom name="fist_bottom" class="fist" type="capsule" size="{hx:g} {hw:g}"
                          pos="0 0 {-hf:g}" zaxis="0 1 0" mass="0.05"/>
                    <site name="grasp" pos="{x_grasp:g} 0 0" size="0.004" rgba="1 0 0 1"/>
                    <site name="palm_touch" class="touch" type="box"
                          pos="{(0.005 + hx + 0.012) / 2:g} 0 0"
                          size="{(hx + 0.007) / 2:g} {hw + 0.005:g} {hf + hx + 0.01:g}"/>
                    <site name="back_touch" class="touch" type="box"
                          pos="{(0.005 - hx - 0.012) / 2:g} 0 0"
                          size="{(hx + 0.017) / 2:g} {hw + 0.005:g} {hf + hx + 0.01:g}"/>
                    {fingers}
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="stick1" pos="0 {Y_PLANE:g} 0">
      <joint name="stick1_x" type="slide" axis="1 0 0"/>
      <joint name="stick1_z" type="slide" axis="0 0 1"/>
      <joint name="stick1_hinge" type="hinge" axis="0 1 0"/>
      <geom name="stick1" class="stick" fromto="0 0 {-L / 2:g} 0 0 {L / 2:g}"
            contype="{10 if p.stick_contact else 2}" mass="{p.stick_mass:g}"
            rgba="0.6 0.35 0.12 1"/>
      {chain}{stick2}{close}
    </body>
  </worldbody>
  <contact>
    <exclude body1="stick1" body2="link0"/>
  </contact>
  <equality>
    <weld name="grip" body1="hand" body2="stick1" relpose="{x_grasp:g} 0 {z_c:g} 1 0 0 0"
          solref="0.004 1" active="false"/>
  </equality>
  <tendon>{tendons}
  </tendon>
  <actuator>{actuators}{hand_act}
  </actuator>
  <sensor>{touch}
    <touch name="palm" site="palm_touch"/>
    <touch name="back" site="back_touch"/>
    <force name="wrist_force" site="wrist_ft"/>
    <torque name="wrist_torque" site="wrist_ft"/>
  </sensor>
</mujoco>
"""
