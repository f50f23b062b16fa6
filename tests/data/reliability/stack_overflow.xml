<!--
  Reliability test model (tests/reliability.rs): MuJoCo raises mju_error("Stack overflow") at
  step time. A 300-mjtNum stack is enough to compile (no contacts in the initial pose) but
  not once the two boxes land on the plane and their 8 contacts reach the constraint solver
  (docs/ffi.md). A 1-DoF slider "robot" with a motor and a tissue geom sits far away.
-->
<mujoco model="stack_overflow">
  <size nstack="300"/>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body pos="0 0 0.3"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="1"/></body>
    <body pos="0.5 0 0.3"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="1"/></body>
    <body name="robot" pos="0 3 0.5">
      <joint name="robot_slider" type="slide" axis="1 0 0"/>
      <geom name="robot_shell" type="sphere" size="0.1" mass="4.5" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="robot_motor" joint="robot_slider" gear="1"/>
  </actuator>
</mujoco>
