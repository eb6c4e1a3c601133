<?xml version="1.0"?>
<!-- Delta-type spatial parallel robot with R-U-S legs.
     Platform position chain from the base: prismatic x, y, z (a Delta platform translates).
     Leg i (at azimuth 0, 120, 240 deg, base radius 0.2): motor_i (revolute, actuated, axis tangent
     to the base circle) drives an upper arm of length 0.3; the elbow is a universal joint made of two
     revolutes (elbow_i_a parallel to the motor axis, elbow_i_b perpendicular); the forearm (0.8) ends
     at leg_i_tip, which meets platform_P_i (platform radius 0.05) at a spherical joint, i.e. the
     YAML loop "constrain: position".  (A third elbow revolute about the forearm axis would be an
     idle spin and make the mobility 6 with 3 actuators, so the elbow has two.) -->
<robot name="delta">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 0.8"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.02"/>
      <geometry><cylinder radius="0.2" length="0.02"/></geometry><material name="grey"/></visual>
  </link>
  <link name="platform_x"/>
  <link name="platform_y"/>
  <link name="platform">
    <visual><geometry><cylinder radius="0.05" length="0.02"/></geometry><material name="green"/></visual>
  </link>
  <joint name="x" type="prismatic">
    <parent link="base"/><child link="platform_x"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="platform_x"/><child link="platform_y"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <joint name="z" type="prismatic">
    <parent link="platform_y"/><child link="platform"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="-0.2" effort="100" velocity="1"/>
  </joint>
  <link name="platform_P1"/>
  <joint name="platform_P1_joint" type="fixed">
    <parent link="platform"/><child link="platform_P1"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
  <link name="leg1_arm">
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.3"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="leg1_cross"/>
  <link name="leg1_forearm">
    <visual><origin xyz="0 0 -0.4"/>
      <geometry><cylinder radius="0.008" length="0.8"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg1_tip"/>
  <joint name="motor1" type="revolute">
    <parent link="base"/><child link="leg1_arm"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.6" effort="100" velocity="1"/>
  </joint>
  <joint name="elbow1_a" type="revolute">
    <parent link="leg1_arm"/><child link="leg1_cross"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="100" velocity="1"/>
  </joint>
  <joint name="elbow1_b" type="revolute">
    <parent link="leg1_cross"/><child link="leg1_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="100" velocity="1"/>
  </joint>
  <joint name="leg1_tip_joint" type="fixed">
    <parent link="leg1_forearm"/><child link="leg1_tip"/>
    <origin xyz="0 0 -0.8" rpy="0 0 0"/>
  </joint>
  <link name="platform_P2"/>
  <joint name="platform_P2_joint" type="fixed">
    <parent link="platform"/><child link="platform_P2"/>
    <origin xyz="-0.025 0.0433012701892219 0" rpy="0 0 0"/>
  </joint>
  <link name="leg2_arm">
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.3"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="leg2_cross"/>
  <link name="leg2_forearm">
    <visual><origin xyz="0 0 -0.4"/>
      <geometry><cylinder radius="0.008" length="0.8"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg2_tip"/>
  <joint name="motor2" type="revolute">
    <parent link="base"/><child link="leg2_arm"/>
    <origin xyz="-0.1 0.173205080756888 0" rpy="0 0 2.0943951023932"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.6" effort="100" velocity="1"/>
  </joint>
  <joint name="elbow2_a" type="revolute">
    <parent link="leg2_arm"/><child link="leg2_cross"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="100" velocity="1"/>
  </joint>
  <joint name="elbow2_b" type="revolute">
    <parent link="leg2_cross"/><child link="leg2_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="100" velocity="1"/>
  </joint>
  <joint name="leg2_tip_joint" type="fixed">
    <parent link="leg2_forearm"/><child link="leg2_tip"/>
    <origin xyz="0 0 -0.8" rpy="0 0 0"/>
  </joint>
  <link name="platform_P3"/>
  <joint name="platform_P3_joint" type="fixed">
    <parent link="platform"/><child link="platform_P3"/>
    <origin xyz="-0.025 -0.0433012701892219 0" rpy="0 0 0"/>
  </joint>
  <link name="leg3_arm">
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.3"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="leg3_cross"/>
  <link name="leg3_forearm">
    <visual><origin xyz="0 0 -0.4"/>
      <geometry><cylinder radius="0.008" length="0.8"/></geometry><material name="orange"/></visual>
  </link>
  <link name="leg3_tip"/>
  <joint name="motor3" type="revolute">
    <parent link="base"/><child link="leg3_arm"/>
    <origin xyz="-0.1 -0.173205080756888 0" rpy="0 0 4.18879020478639"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.6" effort="100" velocity="1"/>
  </joint>
  <joint name="elbow3_a" type="revolute">
    <parent link="leg3_arm"/><child link="leg3_cross"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="100" velocity="1"/>
  </joint>
  <joint name="elbow3_b" type="revolute">
    <parent link="leg3_cross"/><child link="leg3_forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="100" velocity="1"/>
  </joint>
  <joint name="leg3_tip_joint" type="fixed">
    <parent link="leg3_forearm"/><child link="leg3_tip"/>
    <origin xyz="0 0 -0.8" rpy="0 0 0"/>
  </joint>
</robot>
