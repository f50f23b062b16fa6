<!--
  The paper's 1-DoF collision rig (Kuehn & Haddadin 2017, Sec. IV-A), MuJoCo 2.2.2.
  robot: 4.5 kg, sphere shell r 0.1 m, slider along world x (q = Cartesian position, m).
  object: 4.5 kg, sphere shell r 0.1 m, slider along world x, placed at +x; the scenario gives
  it an initial velocity -v_c. Sliders are horizontal, so gravity has no effect along x.
  The shells' solref/solimp are calibrated to the Hertz impact of the paper's tissue
  (E = 50 MPa, nu = 0.25): docs/calibration.md.
  Timestep 1e-4 s: an impact lasts ~9 ms, so ~90 steps resolve its peak depth/force to < 1 %.
-->
<mujoco model="one_dof">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0001" integrator="Euler"/>

  <default>
    <default class="shell">
      <geom type="sphere" size="0.1" condim="1" priority="0"
            solref="-133000 -0" solimp="0.5 0.95 0.0015 0.5 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <body name="robot" pos="0 0 0.5">
      <joint name="robot_slider" type="slide" axis="1 0 0"/>
      <geom name="robot_shell" class="shell" mass="4.5" rgba="1 0.45 0 0.6"/>
    </body>
    <!-- object at x = 0.25 m: shells 0.05 m apart when both sliders are at 0 -->
    <body name="object" pos="0.25 0 0.5">
      <joint name="object_slider" type="slide" axis="1 0 0"/>
      <geom name="object_shell" class="shell" mass="4.5" rgba="0.2 0.4 0.9 0.6"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="robot_motor" joint="robot_slider" gear="1" ctrlrange="-1000 1000"/>
  </actuator>
</mujoco>
