"""A small scene for the camera tests: a capsule stick on slide and hinge joints, movable blockers.

The stick (``stick``, a ``fromto`` capsule from z = +0.2 to z = -0.2 m in its body) lies in the
plane y = 0, the camera 1.5 m away on the +y axis looks at the origin. ``knob`` is a geom of the
stick's own body around end 0; ``box`` (group 0) and ``link`` (group 3) are mocap bodies that the
tests move between the camera and a point. No gravity: the state is only what a test sets.
"""

import mujoco
import pytest

from compskill.sensing import PinholeCamera

XML = """
<mujoco>
  <option timestep="0.001" gravity="0 0 0"/>
  <worldbody>
    <body name="stick">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="angle" type="hinge" axis="0 1 0"/>
      <geom name="stick" type="capsule" fromto="0 0 0.2 0 0 -0.2" size="0.02"/>
      <geom name="knob" type="sphere" pos="0 0 0.2" size="0.04"/>
      <site name="tip" pos="0 0 0.2"/>
      <site name="butt" pos="0 0 -0.2"/>
    </body>
    <body name="box" mocap="true" pos="0 0 10">
      <geom name="box" type="box" size="0.05 0.05 0.05"/>
    </body>
    <body name="link" mocap="true" pos="0 0 -10">
      <geom name="link" type="capsule" size="0.01" fromto="-0.05 0 0 0.05 0 0" group="3"/>
    </body>
  </worldbody>
</mujoco>
"""

CAMERA_Y = 1.5


@pytest.fixture(scope="session")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(XML)


@pytest.fixture
def data(model) -> mujoco.MjData:
    return mujoco.MjData(model)


@pytest.fixture(scope="session")
def camera() -> PinholeCamera:
    return PinholeCamera.look_at([0.0, CAMERA_Y, 0.0], [0.0, 0.0, 0.0])
