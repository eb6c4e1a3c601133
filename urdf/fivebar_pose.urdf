<?xml version="1.0"?>
<!-- Planar five-bar written with a pose loop: leg 2 ends in a revolute joint T2 at its tip, whose link must coincide in pose with the tip of leg 1 (z, rx, ry of the loop are identically zero and dropped; x, y, rz remain).  Base joints A1 at (0,0), A2 at (1,0); proximal links 1.0, distal 1.2; leg 2 lies 0.05 above leg 1 (the YAML offset brings the anchors together).  Generated for sfplanner. -->
<robot name="five_bar_pose">
  <material name="grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0.5 0 -0.02" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="1"/></geometry><material name="grey"/></visual>
  </link>
  <link name="leg1_link1">
    <visual><origin xyz="0.5 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="1"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg1_link2">
    <visual><origin xyz="0.6 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="1.2"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg1_tip"/>
  <joint name="A1" type="continuous"><parent link="base"/><child link="leg1_link1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="C1" type="continuous"><parent link="leg1_link1"/><child link="leg1_link2"/><origin xyz="1 0 0.05" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="leg1_tip_joint" type="fixed"><parent link="leg1_link2"/><child link="leg1_tip"/><origin xyz="1.2 0 0" rpy="0 0 0"/></joint>
  <link name="leg2_link1">
    <visual><origin xyz="0.5 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="1"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg2_link2">
    <visual><origin xyz="0.6 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="1.2"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg2_tip_link">
    <visual><origin xyz="0.05 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="0.1"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="A2" type="continuous"><parent link="base"/><child link="leg2_link1"/><origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="C2" type="continuous"><parent link="leg2_link1"/><child link="leg2_link2"/><origin xyz="1 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="T2" type="continuous"><parent link="leg2_link2"/><child link="leg2_tip_link"/><origin xyz="1.2 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
</robot>
