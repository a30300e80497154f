<?xml version="1.0"?>
<!-- A small cabinet for sim tests: a mesh-collision body (0.2 x 0.3 x 0.2 m) and a drawer
     sliding along +x. -->
<robot name="test_cabinet">
  <link name="body">
    <inertial><mass value="5"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><mesh filename="unit_cube.obj" scale="0.2 0.3 0.2"/></geometry></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><mesh filename="unit_cube.obj" scale="0.2 0.3 0.2"/></geometry></collision>
  </link>
  <joint name="drawer_joint" type="prismatic">
    <parent link="body"/><child link="drawer"/>
    <origin xyz="-0.11 0 0.1"/><axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.15" effort="100" velocity="1"/>
  </joint>
  <link name="drawer">
    <inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.02 0.1 0.03"/></geometry></visual>
    <collision><geometry><box size="0.02 0.1 0.03"/></geometry></collision>
  </link>
</robot>
