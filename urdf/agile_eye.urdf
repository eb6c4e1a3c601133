<?xml version="1.0"?>
<!-- A 3-RRR spherical parallel manipulator (Agile-Eye-like): every joint axis passes through the centre O.  Leg i: base joint u_i (actuated) along e_i, then w_i along e_(i+1), then v_i along e_(i+2) on the platform (orthogonal links at q = 0).  Leg 1 carries the platform (joint v1); legs 2 and 3 end in frames whose z axis is v_i, closed on the platform's v_i axis by a point at R along it, constrained in x, y of the leg tip's axes (a revolute closure).  Generated for sfplanner. -->
<robot name="agile_eye">
  <material name="grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0.05 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.01" length="0.1"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0 0.05 0" rpy="0 1.570796327 1.570796327"/><geometry><cylinder radius="0.01" length="0.1"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.1"/></geometry><material name="grey"/></visual>
  </link>
  <link name="prox1">
    <visual><origin xyz="0.08535533906 0.03535533906 0" rpy="0 1.570796327 1.963495408"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="0.03535533906 0.08535533906 0" rpy="0 1.570796327 2.748893572"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="blue"/></visual>
  </link>
  <link name="dist1">
    <visual><origin xyz="0 0.08535533906 0.03535533906" rpy="0 0.3926990817 -1.570796327"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="0 0.03535533906 0.08535533906" rpy="0 1.178097245 -1.570796327"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u1" type="continuous"><parent link="base"/><child link="prox1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/></joint>
  <joint name="w1" type="continuous"><parent link="prox1"/><child link="dist1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <link name="platform">
    <visual><origin xyz="0.05 0 0.05" rpy="0 2.35619449 0"/><geometry><cylinder radius="0.006" length="0.1414213562"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0.05 0.05 0" rpy="0 1.570796327 2.35619449"/><geometry><cylinder radius="0.006" length="0.1414213562"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0 0.05 0.05" rpy="0 0.7853981634 -1.570796327"/><geometry><cylinder radius="0.006" length="0.1414213562"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="v1" type="continuous"><parent link="dist1"/><child link="platform"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="prox2">
    <visual><origin xyz="0 0.08535533906 0.03535533906" rpy="0 0.3926990817 -1.570796327"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="0 0.03535533906 0.08535533906" rpy="0 1.178097245 -1.570796327"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="blue"/></visual>
  </link>
  <link name="dist2">
    <visual><origin xyz="0.03535533906 0 0.08535533906" rpy="0 1.963495408 0"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="0.08535533906 0 0.03535533906" rpy="0 2.748893572 0"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u2" type="continuous"><parent link="base"/><child link="prox2"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="w2" type="continuous"><parent link="prox2"/><child link="dist2"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="leg2_tip"/>
  <link name="platform_v2"/>
  <joint name="leg2_tip_joint" type="fixed"><parent link="dist2"/><child link="leg2_tip"/><origin xyz="0 0 0" rpy="0 1.570796327 0"/></joint>
  <joint name="platform_v2_joint" type="fixed"><parent link="platform"/><child link="platform_v2"/><origin xyz="0 0 0" rpy="0 1.570796327 0"/></joint>
  <link name="prox3">
    <visual><origin xyz="0.03535533906 0 0.08535533906" rpy="0 1.963495408 0"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="0.08535533906 0 0.03535533906" rpy="0 2.748893572 0"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="blue"/></visual>
  </link>
  <link name="dist3">
    <visual><origin xyz="0.08535533906 0.03535533906 0" rpy="0 1.570796327 1.963495408"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="0.03535533906 0.08535533906 0" rpy="0 1.570796327 2.748893572"/><geometry><cylinder radius="0.004" length="0.07653668647"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u3" type="continuous"><parent link="base"/><child link="prox3"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="w3" type="continuous"><parent link="prox3"/><child link="dist3"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/></joint>
  <link name="leg3_tip"/>
  <link name="platform_v3"/>
  <joint name="leg3_tip_joint" type="fixed"><parent link="dist3"/><child link="leg3_tip"/><origin xyz="0 0 0" rpy="-1.570796327 0 0"/></joint>
  <joint name="platform_v3_joint" type="fixed"><parent link="platform"/><child link="platform_v3"/><origin xyz="0 0 0" rpy="-1.570796327 0 0"/></joint>
</robot>
