<?xml version="1.0"?>
<!-- A 6-UPS Gough-Stewart platform: base points on a circle of radius 0.5 (pairs at -15/15, 105/135, 225/255 deg), platform points on radius 0.3 (-45/45, 75/165, 195/285 deg).  Leg i: a universal joint at B_i (revolute about x then y of a frame whose z points to the platform point at the reference pose, platform at height 0.6), a prismatic joint along z (actuated, its coordinate is the leg length) and a spherical joint at the platform, written as a position loop in the YAML.  The platform is a 6-DoF chain: prismatic x, y, z and revolute roll, pitch, yaw.  Generated for sfplanner. -->
<robot name="stewart_ups">
  <material name="grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0.4829629131 0 0" rpy="0 1.570796327 1.570796327"/><geometry><cylinder radius="0.01" length="0.2588190451"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0.1767766953 0.3061862178 0" rpy="0 1.570796327 2.617993878"/><geometry><cylinder radius="0.01" length="0.7071067812"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.2414814566 0.4182581519 0" rpy="0 1.570796327 -2.617993878"/><geometry><cylinder radius="0.01" length="0.2588190451"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.3535533906 2.775557562e-17 0" rpy="0 1.570796327 -1.570796327"/><geometry><cylinder radius="0.01" length="0.7071067812"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.2414814566 -0.4182581519 0" rpy="0 1.570796327 -0.5235987756"/><geometry><cylinder radius="0.01" length="0.2588190451"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0.1767766953 -0.3061862178 0" rpy="0 1.570796327 0.5235987756"/><geometry><cylinder radius="0.01" length="0.7071067812"/></geometry><material name="grey"/></visual>
  </link>
  <link name="leg1_u"/>
  <link name="leg1_cyl">
    <visual><origin xyz="0 0 0.175" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg1_tip">
    <visual><origin xyz="0 0 -0.175" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u1a" type="revolute"><parent link="base"/><child link="leg1_u"/><origin xyz="0.4829629131 -0.1294095226 0" rpy="0 0.4409740301 -2.845152779"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="u1b" type="revolute"><parent link="leg1_u"/><child link="leg1_cyl"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="leg1" type="prismatic"><parent link="leg1_cyl"/><child link="leg1_tip"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg2_u"/>
  <link name="leg2_cyl">
    <visual><origin xyz="0 0 0.175" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg2_tip">
    <visual><origin xyz="0 0 -0.175" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u2a" type="revolute"><parent link="base"/><child link="leg2_u"/><origin xyz="0.4829629131 0.1294095226 0" rpy="0 0.4409740301 2.845152779"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="u2b" type="revolute"><parent link="leg2_u"/><child link="leg2_cyl"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="leg2" type="prismatic"><parent link="leg2_cyl"/><child link="leg2_tip"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg3_u"/>
  <link name="leg3_cyl">
    <visual><origin xyz="0 0 0.175" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg3_tip">
    <visual><origin xyz="0 0 -0.175" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u3a" type="revolute"><parent link="base"/><child link="leg3_u"/><origin xyz="-0.1294095226 0.4829629131 0" rpy="0 0.4409740301 -0.7507576761"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="u3b" type="revolute"><parent link="leg3_u"/><child link="leg3_cyl"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="leg3" type="prismatic"><parent link="leg3_cyl"/><child link="leg3_tip"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg4_u"/>
  <link name="leg4_cyl">
    <visual><origin xyz="0 0 0.175" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg4_tip">
    <visual><origin xyz="0 0 -0.175" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u4a" type="revolute"><parent link="base"/><child link="leg4_u"/><origin xyz="-0.3535533906 0.3535533906 0" rpy="0 0.4409740301 -1.343637426"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="u4b" type="revolute"><parent link="leg4_u"/><child link="leg4_cyl"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="leg4" type="prismatic"><parent link="leg4_cyl"/><child link="leg4_tip"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg5_u"/>
  <link name="leg5_cyl">
    <visual><origin xyz="0 0 0.175" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg5_tip">
    <visual><origin xyz="0 0 -0.175" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u5a" type="revolute"><parent link="base"/><child link="leg5_u"/><origin xyz="-0.3535533906 -0.3535533906 0" rpy="0 0.4409740301 1.343637426"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="u5b" type="revolute"><parent link="leg5_u"/><child link="leg5_cyl"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="leg5" type="prismatic"><parent link="leg5_cyl"/><child link="leg5_tip"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg6_u"/>
  <link name="leg6_cyl">
    <visual><origin xyz="0 0 0.175" rpy="0 0 0"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual>
  </link>
  <link name="leg6_tip">
    <visual><origin xyz="0 0 -0.175" rpy="0 0 0"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="u6a" type="revolute"><parent link="base"/><child link="leg6_u"/><origin xyz="-0.1294095226 -0.4829629131 0" rpy="0 0.4409740301 0.7507576761"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="u6b" type="revolute"><parent link="leg6_u"/><child link="leg6_cyl"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="10" velocity="10"/></joint>
  <joint name="leg6" type="prismatic"><parent link="leg6_cyl"/><child link="leg6_tip"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="px_link"/>
  <link name="py_link"/>
  <link name="pz_link"/>
  <link name="roll_link"/>
  <link name="pitch_link"/>
  <link name="platform">
    <visual><origin xyz="0.2121320344 0 0" rpy="0 1.570796327 1.570796327"/><geometry><cylinder radius="0.01" length="0.4242640687"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="0.1448888739 0.2509548911 0" rpy="0 1.570796327 2.617993878"/><geometry><cylinder radius="0.01" length="0.1552914271"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="-0.1060660172 0.1837117307 0" rpy="0 1.570796327 -2.617993878"/><geometry><cylinder radius="0.01" length="0.4242640687"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="-0.2897777479 3.469446952e-17 0" rpy="0 1.570796327 -1.570796327"/><geometry><cylinder radius="0.01" length="0.1552914271"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="-0.1060660172 -0.1837117307 0" rpy="0 1.570796327 -0.5235987756"/><geometry><cylinder radius="0.01" length="0.4242640687"/></geometry><material name="orange"/></visual>
    <visual><origin xyz="0.1448888739 -0.2509548911 0" rpy="0 1.570796327 0.5235987756"/><geometry><cylinder radius="0.01" length="0.1552914271"/></geometry><material name="orange"/></visual>
  </link>
  <joint name="x" type="prismatic"><parent link="base"/><child link="px_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.3" upper="0.3" effort="10" velocity="10"/></joint>
  <joint name="y" type="prismatic"><parent link="px_link"/><child link="py_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.3" upper="0.3" effort="10" velocity="10"/></joint>
  <joint name="z" type="prismatic"><parent link="py_link"/><child link="pz_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.3" upper="1" effort="10" velocity="10"/></joint>
  <joint name="roll" type="revolute"><parent link="pz_link"/><child link="roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="10" velocity="10"/></joint>
  <joint name="pitch" type="revolute"><parent link="roll_link"/><child link="pitch_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.8" upper="0.8" effort="10" velocity="10"/></joint>
  <joint name="yaw" type="revolute"><parent link="pitch_link"/><child link="platform"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.8" upper="0.8" effort="10" velocity="10"/></joint>
  <link name="platform_A1"/>
  <joint name="platform_A1_joint" type="fixed"><parent link="platform"/><child link="platform_A1"/><origin xyz="0.2121320344 -0.2121320344 0" rpy="0 0 0"/></joint>
  <link name="platform_A2"/>
  <joint name="platform_A2_joint" type="fixed"><parent link="platform"/><child link="platform_A2"/><origin xyz="0.2121320344 0.2121320344 0" rpy="0 0 0"/></joint>
  <link name="platform_A3"/>
  <joint name="platform_A3_joint" type="fixed"><parent link="platform"/><child link="platform_A3"/><origin xyz="0.07764571353 0.2897777479 0" rpy="0 0 0"/></joint>
  <link name="platform_A4"/>
  <joint name="platform_A4_joint" type="fixed"><parent link="platform"/><child link="platform_A4"/><origin xyz="-0.2897777479 0.07764571353 0" rpy="0 0 0"/></joint>
  <link name="platform_A5"/>
  <joint name="platform_A5_joint" type="fixed"><parent link="platform"/><child link="platform_A5"/><origin xyz="-0.2897777479 -0.07764571353 0" rpy="0 0 0"/></joint>
  <link name="platform_A6"/>
  <joint name="platform_A6_joint" type="fixed"><parent link="platform"/><child link="platform_A6"/><origin xyz="0.07764571353 -0.2897777479 0" rpy="0 0 0"/></joint>
</robot>
