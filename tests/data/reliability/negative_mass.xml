<mujoco model="negative_mass">
  <worldbody>
    <body name="robot" pos="0 0 0.5">
      <joint name="robot_slider" type="slide" axis="1 0 0"/>
      <geom name="robot_shell" type="sphere" size="0.1" mass="-4.5"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="robot_motor" joint="robot_slider" gear="1"/>
  </actuator>
</mujoco>
