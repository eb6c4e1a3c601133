<?xml version="1.0"?>
<!-- A 6-UPS Gough-Stewart platform with real joints: the same geometry as stewart.urdf (base points on a circle of radius 0.5, platform points on radius 0.3, platform at height 0.6).  Leg i: a universal joint "u<i>" at B_i (written fixed here, turned into a universal joint about the x and y axes of its frame by the YAML; the frame's z points to the platform point at the reference pose), a prismatic joint "leg<i>" along z (actuated, its coordinate is the leg length), and a spherical joint "s<i>" at the leg tip (written fixed, turned into a ball joint by the YAML).  The platform hangs on leg 1's ball joint; legs 2-6 end in a small stub after their ball, closed on the platform by a pose loop.  At the reference configuration (universal angles 0, identity quaternions, legs 0.66347 m) every loop is closed.  Generated for sfplanner. -->
<robot name="stewart_ball">
  <material name="grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="green"><color rgba="0.2 0.7 0.3 1"/></material>
  <link name="base"><visual><geometry><cylinder radius="0.5" length="0.01"/></geometry><material name="grey"/></visual></link>
  <link name="leg1_cyl"><visual><origin xyz="0 0 0.175"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual></link>
  <link name="leg1_rod"><visual><origin xyz="0 0 -0.175"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual></link>
  <joint name="u1" type="fixed"><parent link="base"/><child link="leg1_cyl"/><origin xyz="0.4829629131 -0.1294095226 0" rpy="0.4409740301 0 -1.274356452"/></joint>
  <joint name="leg1" type="prismatic"><parent link="leg1_cyl"/><child link="leg1_rod"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <joint name="s1" type="fixed"><parent link="leg1_rod"/><child link="platform"/><origin xyz="0 0 0"/></joint>
  <link name="leg2_cyl"><visual><origin xyz="0 0 0.175"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual></link>
  <link name="leg2_rod"><visual><origin xyz="0 0 -0.175"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual></link>
  <joint name="u2" type="fixed"><parent link="base"/><child link="leg2_cyl"/><origin xyz="0.4829629131 0.1294095226 0" rpy="0.4409740301 0 -1.867236202"/></joint>
  <joint name="leg2" type="prismatic"><parent link="leg2_cyl"/><child link="leg2_rod"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg2_stub"><visual><geometry><sphere radius="0.02"/></geometry><material name="green"/></visual></link>
  <joint name="s2" type="fixed"><parent link="leg2_rod"/><child link="leg2_stub"/><origin xyz="0 0 0"/></joint>
  <link name="leg3_cyl"><visual><origin xyz="0 0 0.175"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual></link>
  <link name="leg3_rod"><visual><origin xyz="0 0 -0.175"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual></link>
  <joint name="u3" type="fixed"><parent link="base"/><child link="leg3_cyl"/><origin xyz="-0.1294095226 0.4829629131 0" rpy="0.4409740301 0 0.8200386507"/></joint>
  <joint name="leg3" type="prismatic"><parent link="leg3_cyl"/><child link="leg3_rod"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg3_stub"><visual><geometry><sphere radius="0.02"/></geometry><material name="green"/></visual></link>
  <joint name="s3" type="fixed"><parent link="leg3_rod"/><child link="leg3_stub"/><origin xyz="0 0 0"/></joint>
  <link name="leg4_cyl"><visual><origin xyz="0 0 0.175"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual></link>
  <link name="leg4_rod"><visual><origin xyz="0 0 -0.175"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual></link>
  <joint name="u4" type="fixed"><parent link="base"/><child link="leg4_cyl"/><origin xyz="-0.3535533906 0.3535533906 0" rpy="0.4409740301 0 0.2271589005"/></joint>
  <joint name="leg4" type="prismatic"><parent link="leg4_cyl"/><child link="leg4_rod"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg4_stub"><visual><geometry><sphere radius="0.02"/></geometry><material name="green"/></visual></link>
  <joint name="s4" type="fixed"><parent link="leg4_rod"/><child link="leg4_stub"/><origin xyz="0 0 0"/></joint>
  <link name="leg5_cyl"><visual><origin xyz="0 0 0.175"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual></link>
  <link name="leg5_rod"><visual><origin xyz="0 0 -0.175"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual></link>
  <joint name="u5" type="fixed"><parent link="base"/><child link="leg5_cyl"/><origin xyz="-0.3535533906 -0.3535533906 0" rpy="0.4409740301 -0 2.914433753"/></joint>
  <joint name="leg5" type="prismatic"><parent link="leg5_cyl"/><child link="leg5_rod"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg5_stub"><visual><geometry><sphere radius="0.02"/></geometry><material name="green"/></visual></link>
  <joint name="s5" type="fixed"><parent link="leg5_rod"/><child link="leg5_stub"/><origin xyz="0 0 0"/></joint>
  <link name="leg6_cyl"><visual><origin xyz="0 0 0.175"/><geometry><cylinder radius="0.02" length="0.35"/></geometry><material name="blue"/></visual></link>
  <link name="leg6_rod"><visual><origin xyz="0 0 -0.175"/><geometry><cylinder radius="0.012" length="0.35"/></geometry><material name="orange"/></visual></link>
  <joint name="u6" type="fixed"><parent link="base"/><child link="leg6_cyl"/><origin xyz="-0.1294095226 -0.4829629131 0" rpy="0.4409740301 -0 2.321554003"/></joint>
  <joint name="leg6" type="prismatic"><parent link="leg6_cyl"/><child link="leg6_rod"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="0.45" upper="1" effort="10" velocity="10"/></joint>
  <link name="leg6_stub"><visual><geometry><sphere radius="0.02"/></geometry><material name="green"/></visual></link>
  <joint name="s6" type="fixed"><parent link="leg6_rod"/><child link="leg6_stub"/><origin xyz="0 0 0"/></joint>
  <link name="platform"><visual><origin xyz="-0.2648467909 -0.1274317985 0.06014411108" rpy="-0.1370071159 0.4204854713 1.245075924"/><geometry><cylinder radius="0.3" length="0.01"/></geometry><material name="grey"/></visual></link>
  <link name="platform_center"/>
  <joint name="platform_center_joint" type="fixed"><parent link="platform"/><child link="platform_center"/><origin xyz="-0.2648467909 -0.1274317985 0.06014411108" rpy="-0.1370071159 0.4204854713 1.245075924"/></joint>
  <link name="platform_A2"/>
  <joint name="platform_A2_joint" type="fixed"><parent link="platform"/><child link="platform_A2"/><origin xyz="-0.4057587398 0.1120787833 -0.05289793345" rpy="0.06788421308 -0.2408072418 -0.5472169813"/></joint>
  <link name="platform_A3"/>
  <joint name="platform_A3_joint" type="fixed"><parent link="platform"/><child link="platform_A3"/><origin xyz="-0.5193035138 0.01627455061 -0.007681115637" rpy="0.6727197009 0.3786187647 2.138990855"/></joint>
  <link name="platform_A4"/>
  <joint name="platform_A4_joint" type="fixed"><parent link="platform"/><child link="platform_A4"/><origin xyz="-0.4237548654 -0.3575462641 0.1687514614" rpy="0.4083131907 0.4398420894 1.494213845"/></joint>
  <link name="platform_A5"/>
  <joint name="platform_A5_joint" type="fixed"><parent link="platform"/><child link="platform_A5"/><origin xyz="-0.2752368588 -0.3985699461 0.1881134489" rpy="0.6727197009 -0.3786187647 -2.138990855"/></joint>
  <link name="platform_A6"/>
  <joint name="platform_A6_joint" type="fixed"><parent link="platform"/><child link="platform_A6"/><origin xyz="0.03497323262 -0.1368279147 0.06457880526" rpy="0.8420774934 -0.1884228944 -2.725687311"/></joint>
</robot>
