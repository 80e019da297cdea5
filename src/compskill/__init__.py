"""compskill: robot composite skill learning from definition, demonstration and evaluation.

The method follows "Robot Composite Learning and the Nunchaku Flipping Challenge" (Section II):

* learning from **definition**: the mentor's skill as an adaptive Petri net
  (:mod:`compskill.petri`);
* learning from **demonstration**: Gaussian-process policies on RRQR-conditioned data
  (:mod:`compskill.gp`);
* learning from **evaluation**: criteria learned from the mentor's labels, used by the robot to
  grade and improve its own trials (:mod:`compskill.evaluation`, :mod:`compskill.learning`).
"""

import os as _os
import sys as _sys

from compskill._gym_ids import register_when_gymnasium_loads

__version__ = "0.1.0"

__all__ = ["__version__"]

register_when_gymnasium_loads()

# Offscreen rendering (videos, check_env's render) on a machine without a display: MuJoCo
# picks its OpenGL platform from MUJOCO_GL when it is first imported, and without a display
# its default (GLFW) cannot make a context. EGL renders headless; a user's choice stands.
if (
    _sys.platform.startswith("linux")
    and "mujoco" not in _sys.modules
    and not _os.environ.get("MUJOCO_GL")
    and not (_os.environ.get("DISPLAY") or _os.environ.get("WAYLAND_DISPLAY"))
):
    _os.environ["MUJOCO_GL"] = "egl"
    _os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
del _os, _sys
