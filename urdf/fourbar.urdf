<?xml version="1.0"?>
<!-- Planar four-bar (Grashof crank-rocker): ground pivots O = (0,0) (crank, actuated) and
     Q = (1,0) (rocker); crank 0.4, coupler 1.0, rocker 0.8.  The coupler tip closes on the rocker
     tip in x and y.  One actuated joint, mobility d = 1. -->
<robot name="four_bar">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 0.8"/></material>
  <link name="base">
    <visual><origin xyz="0.5 0 -0.03" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1.0"/></geometry><material name="grey"/></visual>
  </link>
  <link name="crank_link">
    <visual>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.4"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="coupler_link">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="rocker_link">
    <visual>
      <origin xyz="0.4 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.8"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <link name="coupler_tip"/>
  <link name="rocker_tip"/>
  <joint name="crank" type="continuous">
    <parent link="base"/><child link="crank_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="coupler" type="continuous">
    <parent link="crank_link"/><child link="coupler_link"/>
    <origin xyz="0.4 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="coupler_tip_joint" type="fixed">
    <parent link="coupler_link"/><child link="coupler_tip"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="rocker" type="continuous">
    <parent link="base"/><child link="rocker_link"/>
    <origin xyz="1.0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="rocker_tip_joint" type="fixed">
    <parent link="rocker_link"/><child link="rocker_tip"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
  </joint>
</robot>
