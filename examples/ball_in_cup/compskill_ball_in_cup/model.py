"""DeepMind Control's ball-in-a-cup model, read from the installed ``dm-control`` package.

The model is ``dm_control.suite.ball_in_cup.get_model_and_assets()``: a planar cup on two slide
joints (``cup_x``, ``cup_z``, each with a spring of 20 N/m and damping of 3 N s/m towards its
rest position) driven by two motors (``x``, ``z``: gear 5, control range [-1, 1], so at most
5 N), and a ball of 25 mm radius on a tendon string of at most 0.3 m tied to the cup's bottom
(site ``cup``). Physics step 2 ms. The XML is not copied into this package: it is compiled with
plain :func:`mujoco.MjModel.from_xml_string` (dm-control's own ``suite.load`` needs an older
MuJoCo; its model does not).

Success is dm_control's ``catch`` task's: the ball's centre inside the cup's ``target`` box
shrunk by the ball's radius (:func:`in_cup`).
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np

__all__ = ["CupModel", "load_model"]


@functools.cache
def _xml_and_assets() -> tuple[str, dict[str, bytes]]:
    try:
        from dm_control.suite import ball_in_cup
    except ImportError as exc:  # pragma: no cover - dm-control is a dependency
        raise ImportError(
            "the ball-in-cup task reads its model from dm-control: pip install dm-control"
        ) from exc
    xml, assets = ball_in_cup.get_model_and_assets()
    return (xml.decode() if isinstance(xml, bytes) else xml), dict(assets)


def load_model() -> mujoco.MjModel:
    """A fresh compiled copy of dm_control's ball-in-a-cup model (its step, 2 ms, kept)."""
    xml, assets = _xml_and_assets()
    return mujoco.MjModel.from_xml_string(xml, assets)


class CupModel:
    """The model's numbers and named places that the task reads, looked up once.

    Parameters
    ----------
    model : mujoco.MjModel
        A model from :func:`load_model`.

    Attributes
    ----------
    qx, qz, qbx, qbz : int
        ``qpos`` addresses of ``cup_x``, ``cup_z``, ``ball_x``, ``ball_z`` (the same in ``qvel``:
        every joint is a slide).
    cup_height : float
        Height of the cup body's origin at ``cup_z = 0`` (m); the body's ``pos``.
    ball_height : float
        Height of the ball at ``ball_z = 0`` (m).
    anchor_offset : float
        Height of the string's anchor (site ``cup``) below the cup body's origin (m, negative).
    rim_offset : float
        Height of the cup's rim above the anchor (m): the top of the side walls.
    target_offset : float
        Height of the target box's centre above the anchor (m).
    string_length : float
        The tendon's upper limit (m).
    ball_radius : float
        The ball's radius (m).
    catch_half : numpy.ndarray
        Half sizes (x, z) of the box the ball's centre must be inside (the target's half size
        less the ball's radius), as dm_control's ``in_target`` computes it.
    stiffness, damping : float
        The cup joints' spring (N/m) and damping (N s/m).
    gear : float
        The motors' gear (N per control unit).
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        if not isinstance(model, mujoco.MjModel):
            raise TypeError(f"model: expected a mujoco.MjModel, got {type(model).__name__}")
        self.model = model

        def joint(name: str) -> int:
            return int(model.joint(name).qposadr[0])

        self.qx, self.qz, self.qbx, self.qbz = (
            joint(n) for n in ("cup_x", "cup_z", "ball_x", "ball_z")
        )
        self.cup_body = model.body("cup").id
        self.ball_body = model.body("ball").id
        self.anchor_site = model.site("cup").id
        self.ball_site = model.site("ball").id
        self.target_site = model.site("target").id
        self.cup_height = float(model.body_pos[self.cup_body][2])
        self.ball_height = float(model.body_pos[self.ball_body][2])
        self.anchor_offset = float(model.site_pos[self.anchor_site][2])
        # The top of the side walls: the highest capsule end plus its radius.
        rim = max(
            model.geom_pos[g][2] + model.geom_size[g][1] + model.geom_size[g][0]
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == self.cup_body
        )
        self.rim_offset = float(rim - self.anchor_offset)
        self.target_offset = float(model.site_pos[self.target_site][2] - self.anchor_offset)
        string = model.tendon("string").id
        self.string_length = float(model.tendon_range[string][1])
        self.ball_radius = float(model.geom_size[model.geom("ball").id][0])
        half = model.site_size[self.target_site][[0, 2]]
        self.catch_half = np.asarray(half - self.ball_radius, dtype=float)
        jx = model.joint("cup_x").id
        self.stiffness = float(model.jnt_stiffness[jx])
        self.damping = float(model.dof_damping[int(model.joint("cup_x").dofadr[0])])
        self.gear = float(model.actuator_gear[0][0])

    def in_cup(self, data: mujoco.MjData) -> bool:
        """dm_control's ``in_target``: the ball's centre inside the target box shrunk by the
        ball's radius, in x and z (needs the positions of ``mj_forward`` or a step)."""
        target = data.site_xpos[self.target_site]
        ball = data.xpos[self.ball_body]
        return bool(
            abs(target[0] - ball[0]) < self.catch_half[0]
            and abs(target[2] - ball[2]) < self.catch_half[1]
        )

    def anchor(self, qpos: np.ndarray) -> tuple[float, float]:
        """World x, z of the string's anchor for the joint positions ``qpos``."""
        return float(qpos[self.qx]), self.cup_height + float(qpos[self.qz]) + self.anchor_offset

    def ball(self, qpos: np.ndarray) -> tuple[float, float]:
        """World x, z of the ball's centre for ``qpos``."""
        return float(qpos[self.qbx]), self.ball_height + float(qpos[self.qbz])
