<!--
  The paper's 1-DoF collision rig turned vertical for Fig. 5's repeated impacts (Kuehn &
  Haddadin 2017, Sec. IV-A: "After a single contact event a repetitive decaying impact
  follows"), MuJoCo 2.2.2. Same bodies and contact calibration as one_dof.xml:
  robot: 4.5 kg, sphere shell r 0.1 m, slider along world z (q = vertical position, m), held
  by the controller, which compensates its weight (tau_G = m g = 44.1 N).
  object: 4.5 kg, sphere shell r 0.1 m, slider along world z, resting 0.2 m above the robot's
  centre (shells touching at q = 0). Gravity (-9.81 m/s^2 along z) brings it back after every
  rebound, so one launch gives a series of impacts that decays as the robot's damping and
  compliance take energy out of each one.
-->
<mujoco model="one_dof_vertical">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0001" integrator="Euler" gravity="0 0 -9.81"/>

  <default>
    <default class="shell">
      <geom type="sphere" size="0.1" condim="1" priority="0"
            solref="-133000 -0" solimp="0.5 0.95 0.0015 0.5 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <body name="robot" pos="0 0 0.5">
      <joint name="robot_slider" type="slide" axis="0 0 1"/>
      <geom name="robot_shell" class="shell" mass="4.5" rgba="1 0.45 0 0.6"/>
    </body>
    <!-- object centre 0.2 m above the robot's: the shells touch when both sliders are at 0 -->
    <body name="object" pos="0 0 0.7">
      <joint name="object_slider" type="slide" axis="0 0 1"/>
      <geom name="object_shell" class="shell" mass="4.5" rgba="0.2 0.4 0.9 0.6"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="robot_motor" joint="robot_slider" gear="1" ctrlrange="-1000 1000"/>
  </actuator>
</mujoco>
