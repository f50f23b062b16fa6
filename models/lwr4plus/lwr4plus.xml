<!--
  KUKA LWR4+ with a BioTac-sized soft fingertip, standalone (aRNS-sim, MuJoCo 2.2.2).
  The arm itself is in lwr4plus_arm.xml; this file adds the home keyframe.
  Sources and approximations: README.md in this folder.
-->
<mujoco model="lwr4plus">
  <compiler angle="radian" autolimits="true"/>
  <include file="lwr4plus_arm.xml"/>

  <keyframe>
    <!-- the paper's task pose q_d = [0, 30, 0, -50, 0, 10, 0] deg -->
    <key name="home" qpos="0 0.523599 0 -0.872665 0 0.174533 0"/>
  </keyframe>
</mujoco>
