<?xml version="1.0"?>
<!-- A Delta robot with ball-jointed parallelograms: three motors at radius 0.2 turn upper arms of length 0.2 about the tangent of the base circle; each arm carries two ball points 0.06 apart, joined by two rods of length 0.45 (constant-distance loops in the YAML, so a rod's spin about its own axis does not appear as a coordinate) to two points of the platform (radius 0.05).  The platform is a 6-DoF chain: prismatic x, y, z and revolute roll, pitch, yaw (no gimbal lock for |pitch| < pi/2; the parallelograms keep the orientation at 0).  Generated for sfplanner. -->
<robot name="delta_rods">
  <material name="grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0.04999957586 0.0866022955 0" rpy="0 1.570796327 2.617996327"/><geometry><cylinder radius="0.01" length="0.3464106513"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.09999957585 -7.346379047e-07 0" rpy="0 1.570796327 -1.57078898"/><geometry><cylinder radius="0.01" length="0.3464106513"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0.05000084828 -0.08660156085 0" rpy="0 1.570796327 0.5236110196"/><geometry><cylinder radius="0.01" length="0.3464106513"/></geometry><material name="grey"/></visual>
  </link>
  <link name="arm1">
    <visual><origin xyz="0.1 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.008" length="0.2"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="0.2 0 0" rpy="0 1.570796327 1.570796327"/><geometry><cylinder radius="0.008" length="0.06"/></geometry><material name="blue"/></visual>
  </link>
  <link name="arm1_tip"/>
  <joint name="motor1" type="revolute"><parent link="base"/><child link="arm1"/><origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.6" effort="10" velocity="10"/></joint>
  <joint name="arm1_tip_joint" type="fixed"><parent link="arm1"/><child link="arm1_tip"/><origin xyz="0.2 0 0" rpy="0 0 0"/></joint>
  <link name="arm2">
    <visual><origin xyz="0.1 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.008" length="0.2"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="0.2 0 0" rpy="0 1.570796327 1.570796327"/><geometry><cylinder radius="0.008" length="0.06"/></geometry><material name="blue"/></visual>
  </link>
  <link name="arm2_tip"/>
  <joint name="motor2" type="revolute"><parent link="base"/><child link="arm2"/><origin xyz="-0.1 0.1732050808 0" rpy="0 0 2.094395102"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.6" effort="10" velocity="10"/></joint>
  <joint name="arm2_tip_joint" type="fixed"><parent link="arm2"/><child link="arm2_tip"/><origin xyz="0.2 0 0" rpy="0 0 0"/></joint>
  <link name="arm3">
    <visual><origin xyz="0.1 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.008" length="0.2"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="0.2 0 0" rpy="0 1.570796327 1.570796327"/><geometry><cylinder radius="0.008" length="0.06"/></geometry><material name="blue"/></visual>
  </link>
  <link name="arm3_tip"/>
  <joint name="motor3" type="revolute"><parent link="base"/><child link="arm3"/><origin xyz="-0.1 -0.1732050808 0" rpy="0 0 4.188790205"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.6" effort="10" velocity="10"/></joint>
  <joint name="arm3_tip_joint" type="fixed"><parent link="arm3"/><child link="arm3_tip"/><origin xyz="0.2 0 0" rpy="0 0 0"/></joint>
  <link name="px_link"/>
  <link name="py_link"/>
  <link name="pz_link"/>
  <link name="roll_link"/>
  <link name="pitch_link"/>
  <link name="platform">
    <visual><origin xyz="0.01249989396 0.02165057387 0" rpy="0 1.570796327 2.617996327"/><geometry><cylinder radius="0.008" length="0.08660266282"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="-0.02499989396 -1.836594762e-07 0" rpy="0 1.570796327 -1.57078898"/><geometry><cylinder radius="0.008" length="0.08660266282"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="0.01250021207 -0.02165039021 0" rpy="0 1.570796327 0.5236110196"/><geometry><cylinder radius="0.008" length="0.08660266282"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="x" type="prismatic"><parent link="base"/><child link="px_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.4" upper="0.4" effort="10" velocity="10"/></joint>
  <joint name="y" type="prismatic"><parent link="px_link"/><child link="py_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.4" upper="0.4" effort="10" velocity="10"/></joint>
  <joint name="z" type="prismatic"><parent link="py_link"/><child link="pz_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.9" upper="-0.1" effort="10" velocity="10"/></joint>
  <joint name="roll" type="revolute"><parent link="pz_link"/><child link="roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="10" velocity="10"/></joint>
  <joint name="pitch" type="revolute"><parent link="roll_link"/><child link="pitch_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="10"/></joint>
  <joint name="yaw" type="revolute"><parent link="pitch_link"/><child link="platform"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="10"/></joint>
  <link name="platform_P1"/>
  <joint name="platform_P1_joint" type="fixed"><parent link="platform"/><child link="platform_P1"/><origin xyz="0.05 0 0" rpy="0 0 0"/></joint>
  <link name="platform_P2"/>
  <joint name="platform_P2_joint" type="fixed"><parent link="platform"/><child link="platform_P2"/><origin xyz="-0.025 0.04330127019 0" rpy="0 0 2.094395102"/></joint>
  <link name="platform_P3"/>
  <joint name="platform_P3_joint" type="fixed"><parent link="platform"/><child link="platform_P3"/><origin xyz="-0.025 -0.04330127019 0" rpy="0 0 4.188790205"/></joint>
</robot>
