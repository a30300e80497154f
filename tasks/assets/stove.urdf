<?xml version="1.0"?>
<!--
  A one-burner table-top stove with a turning knob, for tasks/turn_on_stove.json and
  tasks/stove_moka.json.

  Frame: the base link's origin lies at the centre of the stove's bottom face (it stands on the
  table top there); +z up; the control side (the knob) faces -x, toward the robot when the
  stove is placed with yaw 0 at x > 0.
  Body: 0.26 m deep (x), 0.22 m wide (y), 0.05 m tall (z), a box; on top, the burner plate, a
  dark disc of radius 0.075 m and 8 mm thickness centred at (+0.04, 0) (top at z = 0.058), and a
  `burner` frame at the centre of the plate's top face.
  knob_joint: revolute about +z at (-0.09, 0, 0.05), 0 (off) to 1.75 rad (about 100 degrees),
  counter-clockwise seen from above turns it on. The knob is a short shaft (radius 8 mm, 10 mm
  tall) carrying a lever bar 70 mm long along the knob's x, 16 mm across (y) and 30 mm tall, so
  a top-down gripper closing across y can straddle it. Joint friction (set by the task file's
  `joint_friction`) keeps it where it is left.
  handle: a frame at the middle of the lever bar, on the joint axis; its z axis is the joint
  axis, its y axis across the bar.
-->
<robot name="stove">
  <material name="enamel"><color rgba="0.85 0.85 0.82 1"/></material>
  <material name="burner"><color rgba="0.12 0.12 0.13 1"/></material>
  <material name="knob"><color rgba="0.80 0.12 0.10 1"/></material>

  <link name="body">
    <inertial><origin xyz="0 0 0.025"/><mass value="4.0"/>
      <inertia ixx="0.017" iyy="0.023" izz="0.039" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.025"/><geometry><box size="0.26 0.22 0.05"/></geometry>
      <material name="enamel"/></visual>
    <collision><origin xyz="0 0 0.025"/><geometry><box size="0.26 0.22 0.05"/></geometry></collision>
    <visual><origin xyz="0.04 0 0.054"/><geometry><cylinder radius="0.075" length="0.008"/></geometry>
      <material name="burner"/></visual>
    <collision><origin xyz="0.04 0 0.054"/><geometry><cylinder radius="0.075" length="0.008"/></geometry></collision>
  </link>

  <joint name="burner_joint" type="fixed">
    <parent link="body"/><child link="burner"/>
    <origin xyz="0.04 0 0.058" rpy="0 0 0"/>
  </joint>
  <link name="burner"/>

  <joint name="knob_joint" type="revolute">
    <parent link="body"/><child link="knob"/>
    <origin xyz="-0.09 0 0.05" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="1.75" effort="5" velocity="3.0"/>
  </joint>
  <link name="knob">
    <inertial><origin xyz="0 0 0.025"/><mass value="0.05"/>
      <inertia ixx="2e-5" iyy="2e-5" izz="2e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.008" length="0.01"/></geometry>
      <material name="knob"/></visual>
    <collision><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.008" length="0.01"/></geometry></collision>
    <visual><origin xyz="0 0 0.025"/><geometry><box size="0.07 0.016 0.03"/></geometry>
      <material name="knob"/></visual>
    <collision><origin xyz="0 0 0.025"/><geometry><box size="0.07 0.016 0.03"/></geometry></collision>
  </link>

  <joint name="handle_joint" type="fixed">
    <parent link="knob"/><child link="handle"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="handle"/>
</robot>
