<!--
  Reliability test model (tests/reliability.rs): a 1-DoF slider robot alone, 1 g (so that a
  torque below MuJoCo's 1e10 ctrl bound still gives an acceleration beyond its 1e10 qacc
  bound), with an unlimited motor. An absurd stiffness and time step (K* = 1e9 N/m,
  T_s = 0.05 s, explicit Euler) make the closed loop blow up: diverge.json limits the torque
  to 1e9 N (mjWARN_BADQACC); bad_ctrl.json lets it reach 1e300 (mjWARN_BADCTRL).
-->
<mujoco model="diverge">
  <compiler autolimits="true"/>
  <option timestep="0.05" integrator="Euler" gravity="0 0 0"/>
  <worldbody>
    <body name="robot" pos="0 0 0.5">
      <joint name="robot_slider" type="slide" axis="1 0 0"/>
      <geom name="robot_shell" type="sphere" size="0.1" mass="0.001"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="robot_motor" joint="robot_slider" gear="1"/>
  </actuator>
</mujoco>
