<!--
  Two-link planar arm with point masses: the arm of Example 3A.

  The book's assumptions, encoded:
    l1 = l2 = 1.0 m; m1 = 2.268 kg (5 lb) fixed to link 1 at joint 2;
    m2 = 4.535 kg (10 lb) at the end effector; massless links; gravity 9.8 m/s^2
    along -y (the book's value, not MuJoCo's default 9.81 along -z), so the arm
    moves in the x-y plane with both hinge axes along z.
  Everything the book does not have is switched off: contacts, joint limits,
  damping, armature, friction loss. Motors have gear 1 and no control limits,
  so ctrl is the joint torque in N*m.

  MuJoCo rejects a moving body with zero inertia, so each point mass carries a
  diagonal inertia of 1e-12 kg*m^2 about its own centre. It adds 1e-12 * alpha1
  to tau1 and 1e-12 * (alpha1 + alpha2) to tau2 (plus 2e-12 * alpha1 to tau1 for
  the two bodies it rides on): under 1e-10 N*m on Example 3A, whose |alpha| stays
  below 10 rad/s^2, and far under the harness's 1e-9 N*m cross-check.

  This file is the single source of the arm's parameters: the harness reads
  l1 (joint-2 offset), l2 (end-effector site offset), m1, m2 and g from the
  compiled model and audits them against the scenario.
-->
<mujoco model="twolink">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 -9.8 0" integrator="RK4">
    <flag contact="disable"/>
  </option>

  <default>
    <joint type="hinge" axis="0 0 1" limited="false" damping="0" armature="0" frictionloss="0" stiffness="0"/>
    <!-- Visual only: no mass, no collisions. -->
    <geom type="capsule" size="0.02" mass="0" contype="0" conaffinity="0"/>
    <motor gear="1" ctrllimited="false"/>
  </default>

  <worldbody>
    <body name="link1">
      <joint name="joint1"/>
      <!-- m1: a point mass at the tip of link 1, which is joint 2. -->
      <inertial pos="1.0 0 0" mass="2.268" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="link1_visual" fromto="0 0 0 1.0 0 0" rgba="0.25 0.45 0.75 1"/>
      <body name="link2" pos="1.0 0 0">
        <joint name="joint2"/>
        <!-- m2: a point mass at the end effector. -->
        <inertial pos="1.0 0 0" mass="4.535" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="link2_visual" fromto="0 0 0 1.0 0 0" rgba="0.85 0.5 0.2 1"/>
        <site name="end_effector" pos="1.0 0 0" size="0.03"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="tau1" joint="joint1"/>
    <motor name="tau2" joint="joint2"/>
  </actuator>
</mujoco>
