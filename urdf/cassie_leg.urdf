<?xml version="1.0"?>
<!-- A Cassie-like leg: hip roll (x), hip yaw (z), hip pitch (y), knee (y) and a foot crank (y) are the motors.  Two planar loops ride on the hip roll/yaw: the achilles rod (thigh -> heel of the tarsus) and the plantar rod (foot crank on the tarsus -> the foot), each closed at a pin, constrained in x, z of the thigh's / tarsus's axes (their y rows are identically zero).  Straight leg at q = 0.  Generated for sfplanner (an illustration, not Cassie's dimensions). -->
<robot name="cassie_like_leg">
  <material name="grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="pelvis">
    <visual><origin xyz="0 0 0.05" rpy="0 3.141592654 0"/><geometry><cylinder radius="0.01" length="0.1"/></geometry><material name="grey"/></visual>
  </link>
  <link name="hip_roll_link"/>
  <link name="hip_yaw_link"/>
  <link name="thigh">
    <visual><origin xyz="0 0 -0.225" rpy="0 3.141592654 0"/><geometry><cylinder radius="0.02" length="0.45"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="-0.04 0 -0.02" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.02" length="0.08"/></geometry><material name="blue"/></visual>
  </link>
  <link name="shin">
    <visual><origin xyz="0 0 -0.25" rpy="0 3.141592654 0"/><geometry><cylinder radius="0.018" length="0.5"/></geometry><material name="blue"/></visual>
  </link>
  <link name="tarsus">
    <visual><origin xyz="0 0 -0.25" rpy="0 3.141592654 0"/><geometry><cylinder radius="0.015" length="0.5"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="-0.03 0 0.025" rpy="0 0.8760580506 3.141592654"/><geometry><cylinder radius="0.015" length="0.07810249676"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="-0.03 0 -0.05" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.015" length="0.06"/></geometry><material name="orange"/></visual>
  </link>
  <link name="foot">
    <visual><origin xyz="0 0 -0.02" rpy="0 1.570796327 3.141592654"/><geometry><cylinder radius="0.012" length="0.16"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.03 0 0" rpy="0 1.570796327 3.141592654"/><geometry><cylinder radius="0.012" length="0.06"/></geometry><material name="grey"/></visual>
  </link>
  <link name="achilles_rod">
    <visual><origin xyz="0 0 -0.4401136217" rpy="0 3.141592654 0"/><geometry><cylinder radius="0.006" length="0.8802272434"/></geometry><material name="grey"/></visual>
  </link>
  <link name="foot_crank_link">
    <visual><origin xyz="-0.025 0 0" rpy="0 1.570796327 3.141592654"/><geometry><cylinder radius="0.008" length="0.05"/></geometry><material name="orange"/></visual>
  </link>
  <link name="plantar_rod">
    <visual><origin xyz="0 0 -0.2263846285" rpy="0 3.141592654 0"/><geometry><cylinder radius="0.005" length="0.4527692569"/></geometry><material name="grey"/></visual>
  </link>
  <link name="heel"/>
  <link name="foot_pin"/>
  <link name="achilles_end"/>
  <link name="plantar_end"/>
  <joint name="hip_roll" type="revolute"><parent link="pelvis"/><child link="hip_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.6" upper="0.6" effort="10" velocity="10"/></joint>
  <joint name="hip_yaw" type="revolute"><parent link="hip_roll_link"/><child link="hip_yaw_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="10" velocity="10"/></joint>
  <joint name="hip_pitch" type="revolute"><parent link="hip_yaw_link"/><child link="thigh"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="knee" type="revolute"><parent link="thigh"/><child link="shin"/><origin xyz="0 0 -0.45" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="0.5" effort="10" velocity="10"/></joint>
  <joint name="tarsus_joint" type="revolute"><parent link="shin"/><child link="tarsus"/><origin xyz="0 0 -0.5" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="10"/></joint>
  <joint name="foot_joint" type="revolute"><parent link="tarsus"/><child link="foot"/><origin xyz="0 0 -0.5" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="10"/></joint>
  <joint name="foot_crank" type="revolute"><parent link="tarsus"/><child link="foot_crank_link"/><origin xyz="-0.06 0 -0.05" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
  <joint name="plantar_joint" type="revolute"><parent link="foot_crank_link"/><child link="plantar_rod"/><origin xyz="-0.05 0 0" rpy="0 0.1106572212 -3.141592654"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
  <joint name="achilles_joint" type="revolute"><parent link="thigh"/><child link="achilles_rod"/><origin xyz="-0.08 0 -0.02" rpy="0 0.02272336084 -3.141592654"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="10"/></joint>
  <joint name="heel_joint" type="fixed"><parent link="tarsus"/><child link="heel"/><origin xyz="-0.06 0 0.05" rpy="0 0 0"/></joint>
  <joint name="foot_pin_joint" type="fixed"><parent link="foot"/><child link="foot_pin"/><origin xyz="-0.06 0 0" rpy="0 0 0"/></joint>
  <joint name="achilles_end_joint" type="fixed"><parent link="achilles_rod"/><child link="achilles_end"/><origin xyz="0 0 -0.8802272434" rpy="0 0 0"/></joint>
  <joint name="plantar_end_joint" type="fixed"><parent link="plantar_rod"/><child link="plantar_end"/><origin xyz="0 0 -0.4527692569" rpy="0 0 0"/></joint>
</robot>
