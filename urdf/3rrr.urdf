<?xml version="1.0"?>
<!-- Planar 3-RRR manipulator of Bohigas et al., IEEE T-RO 2013, Table I.
     Platform pose chain: prismatic x, prismatic y, continuous theta (the paper's p = [x, y], theta).
     Leg i: continuous A_i (actuated, absolute angle phi_i1 of the first link), continuous C_i (elbow,
     relative angle phi_i2 - phi_i1); leg_i_tip must coincide with platform_B_i in x and y.
     The two links of a leg lie in different planes (z = 0 and z = 0.1), the platform at z = 0.2. -->
<robot name="three_rrr">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 0.8"/></material>
  <link name="base">
    <visual>
      <origin xyz="0.0 0.0 -0.05"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="2.35 0.0 -0.05"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="1.175 2.035 -0.05"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="platform_x"/>
  <link name="platform_y"/>
  <link name="platform">
    <visual>
      <origin xyz="0.6 0 0.2" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="1.2"/></geometry>
      <material name="green"/>
    </visual>
    <visual>
      <origin xyz="0.9 0.519615 0.2" rpy="0 1.5707963267948966 2.09439510239"/>
      <geometry><cylinder radius="0.04" length="1.2"/></geometry>
      <material name="green"/>
    </visual>
    <visual>
      <origin xyz="0.3 0.519615 0.2" rpy="0 1.5707963267948966 -2.09439510239"/>
      <geometry><cylinder radius="0.04" length="1.2"/></geometry>
      <material name="green"/>
    </visual>
  </link>
  <joint name="x" type="prismatic">
    <parent link="base"/><child link="platform_x"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="4.5" effort="100" velocity="1"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="platform_x"/><child link="platform_y"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="4.5" effort="100" velocity="1"/>
  </joint>
  <joint name="theta" type="continuous">
    <parent link="platform_y"/><child link="platform"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="platform_B1"/>
  <joint name="platform_B1_joint" type="fixed">
    <parent link="platform"/><child link="platform_B1"/>
    <origin xyz="0 0 0.2"/>
  </joint>
  <link name="platform_B2"/>
  <joint name="platform_B2_joint" type="fixed">
    <parent link="platform"/><child link="platform_B2"/>
    <origin xyz="1.2 0 0.2"/>
  </joint>
  <link name="platform_B3"/>
  <joint name="platform_B3_joint" type="fixed">
    <parent link="platform"/><child link="platform_B3"/>
    <origin xyz="0.6 1.03923048454133 0.2"/>
  </joint>
  <link name="leg1_link1">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="leg1_link2">
    <visual>
      <origin xyz="0.675 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1.35"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="leg1_tip"/>
  <joint name="A1" type="continuous">
    <parent link="base"/><child link="leg1_link1"/>
    <origin xyz="0.0 0.0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="C1" type="continuous">
    <parent link="leg1_link1"/><child link="leg1_link2"/>
    <origin xyz="1.0 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="leg1_tip_joint" type="fixed">
    <parent link="leg1_link2"/><child link="leg1_tip"/>
    <origin xyz="1.35 0 0.1"/>
  </joint>
  <link name="leg2_link1">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="leg2_link2">
    <visual>
      <origin xyz="0.675 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1.35"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="leg2_tip"/>
  <joint name="A2" type="continuous">
    <parent link="base"/><child link="leg2_link1"/>
    <origin xyz="2.35 0.0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="C2" type="continuous">
    <parent link="leg2_link1"/><child link="leg2_link2"/>
    <origin xyz="1.0 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="leg2_tip_joint" type="fixed">
    <parent link="leg2_link2"/><child link="leg2_tip"/>
    <origin xyz="1.35 0 0.1"/>
  </joint>
  <link name="leg3_link1">
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="leg3_link2">
    <visual>
      <origin xyz="0.675 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="1.35"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="leg3_tip"/>
  <joint name="A3" type="continuous">
    <parent link="base"/><child link="leg3_link1"/>
    <origin xyz="1.175 2.035 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="C3" type="continuous">
    <parent link="leg3_link1"/><child link="leg3_link2"/>
    <origin xyz="1.0 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="leg3_tip_joint" type="fixed">
    <parent link="leg3_link2"/><child link="leg3_tip"/>
    <origin xyz="1.35 0 0.1"/>
  </joint>
</robot>
