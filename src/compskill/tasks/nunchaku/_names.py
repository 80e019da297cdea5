"""The names of the nunchaku robot's sensed observation and of its action, apart from the
environment so that the task's spec reads them without loading MuJoCo."""

__all__ = ["ACTION_NAMES", "CAMERA_OBSERVATION_NAMES", "OBSERVATION_NAMES"]

OBSERVATION_NAMES: tuple[str, ...] = (
    *(f"q{j}" for j in range(1, 7)),
    *(f"dq{j}" for j in range(1, 7)),
    *(f"tau{j}" for j in range(1, 7)),
    "hand_closure",
    "touch_fingers",
    "touch_palm",
    "touch_back",
    "wrist_fx",
    "wrist_fy",
    "wrist_fz",
    "wrist_tx",
    "wrist_ty",
    "wrist_tz",
    "wrist_force",
)
ACTION_NAMES: tuple[str, ...] = (*(f"dq{j}_cmd" for j in range(1, 7)), "hand_cmd")
#: What ``compskill/NunchakuFlip-v1`` adds after :data:`OBSERVATION_NAMES`: the camera's view
#: (:mod:`compskill.tasks.nunchaku.vision`).
CAMERA_OBSERVATION_NAMES: tuple[str, ...] = (
    *(f"stick{s}_{k}" for s in (1, 2) for k in ("x", "z", "angle", "vx", "vz", "rate", "std")),
    "cam_age",
    "cam_ready",
)
