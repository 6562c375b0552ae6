<?xml version="1.0"?>
<!--
  Planar 2-DOF space robot of Huang, Xu and Liang (2006), Table 1, with the geometry
  jerkplan fixes in docs/method.md section 9:
  - base: 40 kg, a 1 m square plate, izz 6.67 kg m^2, centroid at the base frame origin;
  - link1: 4 kg, 1 m, izz = iyy = 0.33 kg m^2 about its centre, joint1 about z at (0.5, 0, 0);
  - link2: 3 kg, 1 m, izz = iyy = 0.25 kg m^2 about its centre, joint2 about z at link1's tip;
  - end_effector: a frame at link2's tip.
  The links are slender rods, so their inertia about the rod axis (ixx) is taken as 1e-3 kg m^2;
  it never enters planar motion.
  The paper prints no limits, so the joints carry only position limits of +-2 pi; effort and
  velocity 0 mean "none" to jerkplan. configs/planar2dof.yaml states the task's limits itself,
  and a problem file that leaves out tau or v is kinematic-only on this robot.
-->
<robot name="planar2dof">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="40.0"/>
      <inertia ixx="3.335" ixy="0" ixz="0" iyy="3.335" iyz="0" izz="6.67"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0" velocity="0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.33" iyz="0" izz="0.33"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="0" velocity="0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.25"/>
    </inertial>
  </link>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link2"/>
    <child link="end_effector"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="end_effector"/>
</robot>
