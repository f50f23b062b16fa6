<!-- 1-link pendulum used by the file-loading tests. -->
<mujoco model="pendulum">
  <worldbody>
    <body name="pend">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <geom name="bob" type="sphere" size="0.05" pos="0 0 -0.5" mass="2" contype="1" conaffinity="0" rgba="1 0 0 1"/>
    </body>
  </worldbody>
</mujoco>
