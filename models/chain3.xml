<!--
  chain3: a small planar 3-DoF test chain with a skin pad on every link (aRNS-sim, MuJoCo 2.2.2).
  Planar: three hinges about world y at x = 0, 0.3, 0.6 m; at q = 0 the chain lies along +x at
  z = 0. Gravity off (option gravity="0 0 0"), so the motors need no torque to hold a pose.
  Links: 0.3 m, 1.0 kg, capsule r 60 mm (inertia of that solid cylinder); each carries a
  skin pad, the LWR4+ forearm pad's geometry and material (Ecoflex 00-30, 12 mm, capsule
  r 72 mm from 0.06 to 0.24 m along the link), calibrated like it (docs/calibration.md
  section 4; solref k scaled by each link's invweight0 at qpos0).
  Mocap probes (spheres r 20 mm, class skin_object) parked 0.3 m from their contact poses:
  probe1 above pad1, probe2 above pad2, probe3_top above and probe3_bottom below pad3.
  probe2_split: a mocap body with two identical such spheres at its origin (probe2_split_a,
  probe2_split_b), one contact split into two coincident halves; parked with probe2 (same park
  pose, so the same press script applies to either) and added to the home key's mpos (MuJoCo
  wants one position per mocap body). MuJoCo makes two contact points of it on pad2 and the
  skin sensor merges them into one contact (crates/harness/tests/chain3.rs).
  Bits as in models/README.md: 16 skin pads, 32 skin objects; the link geoms are visual only.
-->
<mujoco model="chain3">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 0"/>

  <default>
    <default class="chain3">
      <!-- damping/armature as the LWR4+ (numerical robustness only) -->
      <joint type="hinge" axis="0 1 0" range="-2.0944 2.0944" damping="0.2" armature="0.1"/>
      <default class="link_visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" rgba="0.6 0.6 0.65 1"/>
      </default>
      <default class="skin">
        <!-- as lwr4plus_arm_skin.xml's class skin, without the environment bit (no floor) -->
        <geom type="capsule" contype="16" conaffinity="32" group="1" priority="1" condim="4"
              friction="1 0.005 0.0001" solimp="0.3 0.5 0.0113 0.05 4"
              rgba="0.55 0.75 0.9 0.6"/>
      </default>
    </default>
    <default class="skin_object">
      <geom type="sphere" size="0.02" contype="32" conaffinity="16" condim="4"
            rgba="0.8 0.2 0.2 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0.45 -1 1.5" dir="0 0.6 -1" directional="true"/>
    <body name="chain_link1" childclass="chain3">
      <joint name="chain_joint1"/>
      <!-- solid cylinder r 0.06 m, h 0.3 m, 1 kg: I_axial = m r^2/2, I_trans = m (3 r^2 + h^2)/12 -->
      <inertial pos="0.15 0 0" mass="1.0" fullinertia="0.0018 0.00840 0.00840 0 0 0"/>
      <geom class="link_visual" fromto="0 0 0 0.3 0 0" size="0.06"/>
      <geom name="pad1" class="skin" fromto="0.06 0 0 0.24 0 0" size="0.072"
            solref="-14.48 -0.76"/>
      <body name="chain_link2" pos="0.3 0 0">
        <joint name="chain_joint2"/>
        <inertial pos="0.15 0 0" mass="1.0" fullinertia="0.0018 0.00840 0.00840 0 0 0"/>
        <geom class="link_visual" fromto="0 0 0 0.3 0 0" size="0.06"/>
        <geom name="pad2" class="skin" fromto="0.06 0 0 0.24 0 0" size="0.072"
              solref="-66.66 -1.63"/>
        <body name="chain_link3" pos="0.3 0 0">
          <joint name="chain_joint3"/>
          <inertial pos="0.15 0 0" mass="1.0" fullinertia="0.0018 0.00840 0.00840 0 0 0"/>
          <geom class="link_visual" fromto="0 0 0 0.3 0 0" size="0.06"/>
          <geom name="pad3" class="skin" fromto="0.06 0 0 0.24 0 0" size="0.072"
                solref="-174.0 -2.64"/>
        </body>
      </body>
    </body>

    <!-- probes: park poses 0.3 m beyond their contact poses (docs: models/README.md) -->
    <body name="probe1" mocap="true" pos="0.15 0 0.392">
      <geom name="probe1" class="skin_object"/>
    </body>
    <body name="probe2" mocap="true" pos="0.45 0 0.392">
      <geom name="probe2" class="skin_object"/>
    </body>
    <body name="probe3_top" mocap="true" pos="0.75 0 0.392">
      <geom name="probe3_top" class="skin_object"/>
    </body>
    <body name="probe3_bottom" mocap="true" pos="0.75 0 -0.392">
      <geom name="probe3_bottom" class="skin_object"/>
    </body>
    <body name="probe2_split" mocap="true" pos="0.45 0 0.392">
      <geom name="probe2_split_a" class="skin_object"/>
      <geom name="probe2_split_b" class="skin_object"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="chain_motor1" joint="chain_joint1" gear="1" ctrlrange="-20 20"/>
    <motor name="chain_motor2" joint="chain_joint2" gear="1" ctrlrange="-20 20"/>
    <motor name="chain_motor3" joint="chain_joint3" gear="1" ctrlrange="-20 20"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0"
         mpos="0.15 0 0.392  0.45 0 0.392  0.75 0 0.392  0.75 0 -0.392  0.45 0 0.392"/>
  </keyframe>
</mujoco>
