<?xml version="1.0"?>
<!-- Planar five-bar (5R): base joints A1 at (0,0) and A2 at (1,0) are actuated; elbows C1, C2;
     proximal links 1.0, distal links 1.2; the distal tips close the loop in x and y.
     Distal links lie in other planes (z offsets) than the proximal ones; the two proximal links share
     the plane z = 0.  The links' <collision> cylinders (as drawn) are checked only by a YAML with a
     'collisions:' section (fivebar_obstacle.yaml); fivebar.yaml ignores them. -->
<robot name="five_bar">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 0.8"/></material>
  <link name="base">
    <visual><origin xyz="0.5 0 -0.03" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1.0"/></geometry><material name="grey"/></visual>
  </link>
  <link name="leg1_link1">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1"/></geometry>
    </collision>
  </link>
  <link name="leg1_link2">
    <visual>
      <origin xyz="0.6 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1.2"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.6 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1.2"/></geometry>
    </collision>
  </link>
  <link name="leg1_tip"/>
  <joint name="A1" type="continuous">
    <parent link="base"/><child link="leg1_link1"/>
    <origin xyz="0.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="C1" type="continuous">
    <parent link="leg1_link1"/><child link="leg1_link2"/>
    <origin xyz="1.0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="leg1_tip_joint" type="fixed">
    <parent link="leg1_link2"/><child link="leg1_tip"/>
    <origin xyz="1.2 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg2_link1">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1"/></geometry>
    </collision>
  </link>
  <link name="leg2_link2">
    <visual>
      <origin xyz="0.6 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1.2"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.6 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="1.2"/></geometry>
    </collision>
  </link>
  <link name="leg2_tip"/>
  <joint name="A2" type="continuous">
    <parent link="base"/><child link="leg2_link1"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="C2" type="continuous">
    <parent link="leg2_link1"/><child link="leg2_link2"/>
    <origin xyz="1.0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="leg2_tip_joint" type="fixed">
    <parent link="leg2_link2"/><child link="leg2_tip"/>
    <origin xyz="1.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>
