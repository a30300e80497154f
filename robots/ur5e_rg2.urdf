<?xml version="1.0"?>
<!--
  UR5e arm with an RG2-like parallel gripper, for axisbench.

  Kinematics: Universal Robots' published DH parameters for the UR5e
    d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 (metres),
    alpha = [pi/2, 0, 0, pi/2, -pi/2, 0].
  Each link frame is the DH frame of the previous row rotated by its own joint angle, so
  joint i's origin is Trans(a_{i-1}, 0, d_{i-1}) Rot_x(alpha_{i-1}) and every axis is local z;
  the flange frame equals DH frame 6. Base frame = world frame (z up); at q = 0 the arm
  stretches along -x.
  Dynamics: published link masses and centres of mass (transformed into these link frames);
  inertia tensors approximated as solid cylinders of the link's size. Limits: +-2pi on every
  joint except the elbow (+-pi), 180 deg/s, 150 Nm (base, shoulder, elbow) and 28 Nm (wrists).
  Gripper: two prismatic fingers along the flange y axis, the right one a mimic of the left;
  each finger moves 0..55 mm (opening 0..110 mm) with 40 N. The tcp frame lies centred
  between the finger pads, 125 mm from the flange. wrist_camera follows the OpenCV optical
  convention (z forward, x right, y down), beside the gripper body, looking past the fingertips.
  Geometry: primitives only (collision = visual shapes).
-->
<robot name="ur5e_rg2">
  <material name="ur_grey"><color rgba="0.72 0.74 0.78 1"/></material>
  <material name="ur_blue"><color rgba="0.20 0.45 0.75 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="pad"><color rgba="0.35 0.35 0.38 1"/></material>

  <link name="base_link">
    <inertial><origin xyz="0 0 0.03"/><mass value="4.0"/>
      <inertia ixx="0.0061" iyy="0.0061" izz="0.0072" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.075" length="0.08"/></geometry>
      <material name="ur_grey"/></visual>
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.075" length="0.08"/></geometry></collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159"/>
  </joint>
  <link name="shoulder_link">
    <inertial><origin xyz="0 -0.00193 0.13689"/><mass value="3.761"/>
      <inertia ixx="0.0103" iyy="0.0103" izz="0.0067" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.115"/><geometry><cylinder radius="0.06" length="0.07"/></geometry>
      <material name="ur_blue"/></visual>
    <visual><origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry></collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14159"/>
  </joint>
  <link name="upper_arm_link">
    <inertial><origin xyz="-0.2125 0 0.11336"/><mass value="8.058"/>
      <inertia ixx="0.0133" iyy="0.1279" izz="0.1279" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.054" length="0.34"/></geometry><material name="ur_grey"/></visual>
    <visual><origin xyz="-0.425 0 0.07"/>
      <geometry><cylinder radius="0.055" length="0.13"/></geometry><material name="ur_blue"/></visual>
    <collision><origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.054" length="0.34"/></geometry></collision>
    <collision><origin xyz="-0.425 0 0.07"/>
      <geometry><cylinder radius="0.055" length="0.13"/></geometry></collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.14159"/>
  </joint>
  <link name="forearm_link">
    <inertial><origin xyz="-0.2422 0 0.0265"/><mass value="2.846"/>
      <inertia ixx="0.0031" iyy="0.0375" izz="0.0375" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.196 0 0.007" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.31"/></geometry><material name="ur_grey"/></visual>
    <visual><origin xyz="-0.3922 0 0.05"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry><material name="ur_blue"/></visual>
    <collision><origin xyz="-0.196 0 0.007" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.31"/></geometry></collision>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <link name="wrist_1_link">
    <inertial><origin xyz="0 -0.01634 0.1315"/><mass value="1.37"/>
      <inertia ixx="0.0020" iyy="0.0020" izz="0.0014" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry></collision>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <link name="wrist_2_link">
    <inertial><origin xyz="0 0.01634 0.0979"/><mass value="1.3"/>
      <inertia ixx="0.0019" iyy="0.0019" izz="0.0013" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry><material name="ur_blue"/></visual>
    <collision><origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry></collision>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14159"/>
  </joint>
  <link name="wrist_3_link">
    <inertial><origin xyz="0 0 0.098441"/><mass value="0.365"/>
      <inertia ixx="0.0002" iyy="0.0002" izz="0.0004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.08"/><geometry><cylinder radius="0.045" length="0.04"/></geometry>
      <material name="ur_grey"/></visual>
    <collision><origin xyz="0 0 0.08"/><geometry><cylinder radius="0.045" length="0.04"/></geometry></collision>
  </link>

  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="flange"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>

  <joint name="gripper_mount_joint" type="fixed">
    <parent link="flange"/><child link="gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_base">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.6"/>
      <inertia ixx="0.0011" iyy="0.0005" izz="0.0008" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.035" length="0.04"/></geometry>
      <material name="dark"/></visual>
    <visual><origin xyz="0 0 0.06"/><geometry><box size="0.05 0.13 0.04"/></geometry>
      <material name="dark"/></visual>
    <collision><origin xyz="0 0 0.04"/><geometry><box size="0.05 0.13 0.08"/></geometry></collision>
  </link>

  <joint name="left_finger_joint" type="prismatic">
    <parent link="gripper_base"/><child link="left_finger"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.055" effort="40" velocity="0.15"/>
  </joint>
  <link name="left_finger">
    <inertial><origin xyz="0 0.006 0.03"/><mass value="0.05"/>
      <inertia ixx="0.000016" iyy="0.000018" izz="0.000004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.007 0.03"/><geometry><box size="0.022 0.014 0.06"/></geometry>
      <material name="ur_grey"/></visual>
    <visual><origin xyz="0 0.001 0.045"/><geometry><box size="0.024 0.002 0.028"/></geometry>
      <material name="pad"/></visual>
    <collision><origin xyz="0 0.007 0.03"/><geometry><box size="0.024 0.014 0.06"/></geometry></collision>
  </link>

  <joint name="right_finger_joint" type="prismatic">
    <parent link="gripper_base"/><child link="right_finger"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.055" effort="40" velocity="0.15"/>
    <mimic joint="left_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="right_finger">
    <inertial><origin xyz="0 -0.006 0.03"/><mass value="0.05"/>
      <inertia ixx="0.000016" iyy="0.000018" izz="0.000004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 -0.007 0.03"/><geometry><box size="0.022 0.014 0.06"/></geometry>
      <material name="ur_grey"/></visual>
    <visual><origin xyz="0 -0.001 0.045"/><geometry><box size="0.024 0.002 0.028"/></geometry>
      <material name="pad"/></visual>
    <collision><origin xyz="0 -0.007 0.03"/><geometry><box size="0.024 0.014 0.06"/></geometry></collision>
  </link>

  <joint name="tcp_joint" type="fixed">
    <parent link="gripper_base"/><child link="tcp"/>
    <origin xyz="0 0 0.125" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>

  <joint name="wrist_camera_joint" type="fixed">
    <parent link="gripper_base"/><child link="wrist_camera"/>
    <origin xyz="0.075 0 0.065" rpy="-0.5070985043923368 0 1.5707963267948966"/>
  </joint>
  <link name="wrist_camera"/>
</robot>
