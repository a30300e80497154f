<?xml version="1.0"?>
<!--
  A small cabinet with one drawer, for tasks/open_drawer.json.

  Frame: the base link's origin lies at the centre of the cabinet's bottom face (it stands on
  the table top there); +z up; the open front faces -x, so the drawer slides out along -x.
  Placed with yaw 0 at x > 0 in the world, the drawer opens toward the robot.
  Body: 0.30 m deep (x), 0.36 m wide (y), 0.20 m tall (z), panels 15 mm thick, all boxes.
  drawer_joint: prismatic along -x, 0 (closed) to 0.22 m. The drawer carries a front plate and
  a tray, and a handle bar that sticks 80 mm out of the front plate toward -x (20 x 20 mm
  section), so a top-down gripper closing sideways (across y) can straddle it.
  handle: a frame at the grasp point on the bar, 10 mm outside the bar's middle; its +x axis
  points out of the drawer (the pull direction), its y axis across the bar.
-->
<robot name="cabinet">
  <material name="wood"><color rgba="0.55 0.38 0.24 1"/></material>
  <material name="front"><color rgba="0.78 0.66 0.48 1"/></material>
  <material name="metal"><color rgba="0.55 0.57 0.60 1"/></material>

  <link name="body">
    <inertial><origin xyz="0 0 0.1"/><mass value="5.0"/>
      <inertia ixx="0.07" iyy="0.05" izz="0.09" ixy="0" ixz="0" iyz="0"/></inertial>
    <!-- bottom, top, sides, back -->
    <visual><origin xyz="0 0 0.0075"/><geometry><box size="0.30 0.36 0.015"/></geometry>
      <material name="wood"/></visual>
    <collision><origin xyz="0 0 0.0075"/><geometry><box size="0.30 0.36 0.015"/></geometry></collision>
    <visual><origin xyz="0 0 0.1925"/><geometry><box size="0.30 0.36 0.015"/></geometry>
      <material name="wood"/></visual>
    <collision><origin xyz="0 0 0.1925"/><geometry><box size="0.30 0.36 0.015"/></geometry></collision>
    <visual><origin xyz="0 0.1725 0.1"/><geometry><box size="0.30 0.015 0.17"/></geometry>
      <material name="wood"/></visual>
    <collision><origin xyz="0 0.1725 0.1"/><geometry><box size="0.30 0.015 0.17"/></geometry></collision>
    <visual><origin xyz="0 -0.1725 0.1"/><geometry><box size="0.30 0.015 0.17"/></geometry>
      <material name="wood"/></visual>
    <collision><origin xyz="0 -0.1725 0.1"/><geometry><box size="0.30 0.015 0.17"/></geometry></collision>
    <visual><origin xyz="0.1425 0 0.1"/><geometry><box size="0.015 0.33 0.17"/></geometry>
      <material name="wood"/></visual>
    <collision><origin xyz="0.1425 0 0.1"/><geometry><box size="0.015 0.33 0.17"/></geometry></collision>
  </link>

  <!-- The drawer frame sits on the opening's front plane (x = -0.15), at the inner bottom. -->
  <joint name="drawer_joint" type="prismatic">
    <parent link="body"/><child link="drawer"/>
    <origin xyz="-0.15 0 0.015" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.22" effort="200" velocity="1.0"/>
  </joint>
  <link name="drawer">
    <inertial><origin xyz="0.1 0 0.05"/><mass value="0.6"/>
      <inertia ixx="0.006" iyy="0.005" izz="0.009" ixy="0" ixz="0" iyz="0"/></inertial>
    <!-- front plate, just outside the opening -->
    <visual><origin xyz="-0.01 0 0.085"/><geometry><box size="0.02 0.34 0.16"/></geometry>
      <material name="front"/></visual>
    <collision><origin xyz="-0.01 0 0.085"/><geometry><box size="0.02 0.34 0.16"/></geometry></collision>
    <!-- tray: bottom, sides, back -->
    <visual><origin xyz="0.13 0 0.005"/><geometry><box size="0.26 0.31 0.01"/></geometry>
      <material name="front"/></visual>
    <collision><origin xyz="0.13 0 0.005"/><geometry><box size="0.26 0.31 0.01"/></geometry></collision>
    <visual><origin xyz="0.13 0.15 0.05"/><geometry><box size="0.26 0.01 0.09"/></geometry>
      <material name="front"/></visual>
    <collision><origin xyz="0.13 0.15 0.05"/><geometry><box size="0.26 0.01 0.09"/></geometry></collision>
    <visual><origin xyz="0.13 -0.15 0.05"/><geometry><box size="0.26 0.01 0.09"/></geometry>
      <material name="front"/></visual>
    <collision><origin xyz="0.13 -0.15 0.05"/><geometry><box size="0.26 0.01 0.09"/></geometry></collision>
    <visual><origin xyz="0.255 0 0.05"/><geometry><box size="0.01 0.31 0.09"/></geometry>
      <material name="front"/></visual>
    <collision><origin xyz="0.255 0 0.05"/><geometry><box size="0.01 0.31 0.09"/></geometry></collision>
    <!-- handle bar: 80 mm out of the front plate (x from -0.10 to -0.02), at the plate's mid-height -->
    <visual><origin xyz="-0.06 0 0.085"/><geometry><box size="0.08 0.02 0.02"/></geometry>
      <material name="metal"/></visual>
    <collision><origin xyz="-0.06 0 0.085"/><geometry><box size="0.08 0.02 0.02"/></geometry></collision>
  </link>

  <joint name="handle_joint" type="fixed">
    <parent link="drawer"/><child link="handle"/>
    <origin xyz="-0.07 0 0.085" rpy="0 0 3.141592653589793"/>
  </joint>
  <link name="handle"/>
</robot>
