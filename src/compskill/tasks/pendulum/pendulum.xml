<!--
  Cart-pole for the swing-up task (compskill/PendulumSwingUp-v0).

  A cart on a slider along x carries a uniform pole on a hinge about y. Pole angle 0 is upright
  (the pole geom points along +z in the pole body's frame); the episode starts near pi
  (hanging). The numbers below are the nominal body; PendulumSwingUpEnv edits them through
  mujoco.MjSpec (masses, pole length, damping, friction loss, rail range, actuator limit,
  timestep) before compiling, so this file stays the single description of the structure.

  Only joint limits act on the cart (the rail ends are soft limits of the slider); the rail
  and its end stops are visual, so contacts are disabled for speed.
-->
<mujoco model="pendulum_swingup">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0" offsamples="0"/>
  </visual>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".92 .92 .92" rgb2=".82 .82 .82"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
    <material name="rail" rgba=".45 .45 .5 1"/>
    <material name="stop" rgba=".75 .2 .2 1"/>
    <material name="cart" rgba=".2 .4 .75 1"/>
    <material name="pole" rgba=".95 .6 .1 1"/>
  </asset>

  <worldbody>
    <light name="key" pos="0 -2 3" dir="0 1 -1.2" directional="true"/>
    <geom name="floor" type="plane" size="3 1 .05" pos="0 0 -0.8" material="grid"/>
    <camera name="side" pos="0 -2.8 0.15" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <geom name="rail" type="capsule" fromto="-1 0 0 1 0 0" size="0.008" material="rail"/>
    <geom name="stop_left" type="box" pos="-1.03 0 0" size="0.02 0.04 0.04" material="stop"/>
    <geom name="stop_right" type="box" pos="1.03 0 0" size="0.02 0.04 0.04" material="stop"/>

    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" range="-1 1" damping="0.1"
             frictionloss="0" solreflimit="0.01 1" armature="0"/>
      <geom name="cart" type="box" size="0.08 0.05 0.03" mass="1.0" material="cart"/>
      <body name="pole" pos="0 -0.06 0">
        <joint name="hinge" type="hinge" axis="0 1 0" damping="0.0005" frictionloss="0"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.5" size="0.01" mass="0.15"
              material="pole"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="force" joint="slider" gear="1" ctrlrange="-12 12"/>
  </actuator>

  <sensor>
    <jointpos name="cart_pos" joint="slider"/>
    <jointvel name="cart_vel" joint="slider"/>
    <jointpos name="pole_angle" joint="hinge"/>
    <jointvel name="pole_vel" joint="hinge"/>
    <actuatorfrc name="effort" actuator="force"/>
  </sensor>
</mujoco>
