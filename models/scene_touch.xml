<!--
  aRNS-sim touch scene: the LWR4+ with its soft fingertip, plus the three things that touch it
  (a scriptable human finger, a hot cup, a swinging impactor). MuJoCo 2.2.2.
  Park poses, approach directions and the contact bit plan: models/README.md.
  Bits (contype/conaffinity): 1 environment, 2 arm links, 4 fingertip, 8 touch objects.
  Touch objects are contype 8 / conaffinity 4: they collide with the fingertip only.
-->
<mujoco model="lwr4plus_scene_touch">
  <compiler angle="radian" autolimits="true"/>
  <include file="lwr4plus/lwr4plus_arm.xml"/>

  <statistic center="-0.4 0 0.5" extent="1.2"/>

  <asset>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5"
              reflectance="0.2"/>
  </asset>

  <default>
    <default class="touch_object">
      <geom contype="8" conaffinity="4" condim="4"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <!-- floor: environment bit 1 (collides with arm links and fingertip, not touch objects) -->
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" contype="1"
          conaffinity="1"/>

    <!-- Human finger: mocap capsule r 8 mm, 56 mm tip to tip, axis world +x; it collides only
         through its pad, the sphere r 8 mm at its front end (why: models/README.md). -->
    <body name="finger" mocap="true" pos="-1.0 -0.5 0.72463">
      <geom name="finger_visual" type="capsule" size="0.008 0.02" zaxis="1 0 0"
            contype="0" conaffinity="0" rgba="0.9 0.7 0.6 1"/>
      <geom name="finger" class="touch_object" type="sphere" size="0.008" pos="0.02 0 0"
            rgba="0.9 0.7 0.6 1"/>
    </body>

    <!-- Hot cup: mocap; plastic cup r 40 mm, 90 mm tall, axis vertical. The scenario marks
         its temperature; its side wall touches the fingertip tip. -->
    <body name="cup" mocap="true" pos="-1.0 0.5 0.72463">
      <geom name="cup" class="touch_object" type="cylinder" size="0.04 0.045"
            rgba="0.9 0.9 0.95 1"/>
    </body>

    <!-- Impactor: a 0.2 kg ball (r 20 mm) on a 0.25 m horizontal swing arm about a vertical
         hinge (no gravity torque, so it stays where it is put). At impactor_hinge = 0 it is
         parked; driven by impactor_motor toward negative angles it strikes the fingertip at
         about -1.047 rad moving along world +x; the hinge spring returns it to park. -->
    <body name="impactor_pivot" pos="-0.70708 -0.25 0.72463">
      <geom name="impactor_axle" type="cylinder" size="0.01 0.03" contype="0" conaffinity="0"
            rgba="0.3 0.3 0.3 1"/>
      <body name="impactor" euler="0 0 1.047198">
        <joint name="impactor_hinge" type="hinge" axis="0 0 1" range="-1.10 0.20"
               stiffness="0.1" springref="0" damping="0.02"/>
        <geom name="impactor_rod" type="capsule" fromto="0 0 0 0 0.23 0" size="0.004"
              mass="0.01" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
        <geom name="impactor" class="touch_object" type="sphere" size="0.02" pos="0 0.25 0"
              mass="0.2" rgba="0.8 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>

  <!-- Explicit fingertip-impactor pair with its own solref (why: models/README.md;
       calibration: docs/calibration.md, section 3). -->
  <contact>
    <pair name="fingertip_impactor" geom1="fingertip" geom2="impactor" condim="4"
          friction="1 1 0.005 0.0001 0.0001"
          solref="-44000 -4.2" solimp="0.3 0.5 0.008 0.05 4"/>
  </contact>

  <actuator>
    <motor name="impactor_motor" joint="impactor_hinge" gear="1" ctrlrange="-5 5"/>
  </actuator>

  <keyframe>
    <!-- robot at the paper's task pose, impactor parked; mocap objects at their park poses -->
    <key name="home" qpos="0 0.523599 0 -0.872665 0 0.174533 0 0"
         mpos="-1.0 -0.5 0.72463  -1.0 0.5 0.72463"/>
  </keyframe>
</mujoco>
