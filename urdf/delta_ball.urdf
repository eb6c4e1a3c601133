<?xml version="1.0"?>
<!-- A Delta robot with ball-jointed parallelograms and real joints: the geometry of delta_rods.urdf (three motors at radius 0.2 turn upper arms of length 0.2 about the tangent of the base circle; rods of length 0.45; platform points at radius 0.05).  Each arm tip carries two ball joints r<i>a, r<i>b, 0.06 apart along the tangent (written fixed here, turned into ball joints by the YAML); each rod ends in a frame rod<i>a_end closed on a platform point by a position loop (the lower ball).  The platform is free: a URDF floating joint "float" (x, y, z and a quaternion).  At the reference configuration (motors 0.5, identity quaternions, float z = -0.406592) every loop is closed.  A rod between two balls spins about its own axis: six idle freedoms, eliminated by the YAML (eliminate_idle).  Generated for sfplanner. -->
<robot name="delta_ball">
  <material name="grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <link name="base"><visual><geometry><cylinder radius="0.22" length="0.01"/></geometry><material name="grey"/></visual></link>
  <link name="arm1"><visual><origin xyz="0.1 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.012" length="0.2"/></geometry><material name="blue"/></visual></link>
  <link name="arm1_tip"><visual><origin xyz="0 0 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.008" length="0.06"/></geometry><material name="blue"/></visual></link>
  <joint name="motor1" type="revolute"><parent link="base"/><child link="arm1"/><origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.6" effort="10" velocity="10"/></joint>
  <joint name="arm1_tip_joint" type="fixed"><parent link="arm1"/><child link="arm1_tip"/><origin xyz="0.2 0 0"/></joint>
  <link name="rod1a"><visual><origin xyz="0 0 0.225"/><geometry><cylinder radius="0.006" length="0.45"/></geometry><material name="orange"/></visual></link>
  <link name="rod1a_end"/>
  <joint name="r1a" type="fixed"><parent link="arm1_tip"/><child link="rod1a"/><origin xyz="0 0.03 0" rpy="-3.141592654 -0.3086707624 3.141592654"/></joint>
  <joint name="rod1a_end_joint" type="fixed"><parent link="rod1a"/><child link="rod1a_end"/><origin xyz="0 0 0.45"/></joint>
  <link name="rod1b"><visual><origin xyz="0 0 0.225"/><geometry><cylinder radius="0.006" length="0.45"/></geometry><material name="orange"/></visual></link>
  <link name="rod1b_end"/>
  <joint name="r1b" type="fixed"><parent link="arm1_tip"/><child link="rod1b"/><origin xyz="0 -0.03 0" rpy="-3.141592654 -0.3086707624 3.141592654"/></joint>
  <joint name="rod1b_end_joint" type="fixed"><parent link="rod1b"/><child link="rod1b_end"/><origin xyz="0 0 0.45"/></joint>
  <link name="arm2"><visual><origin xyz="0.1 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.012" length="0.2"/></geometry><material name="blue"/></visual></link>
  <link name="arm2_tip"><visual><origin xyz="0 0 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.008" length="0.06"/></geometry><material name="blue"/></visual></link>
  <joint name="motor2" type="revolute"><parent link="base"/><child link="arm2"/><origin xyz="-0.1 0.1732050808 0" rpy="0 0 2.094395102"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.6" effort="10" velocity="10"/></joint>
  <joint name="arm2_tip_joint" type="fixed"><parent link="arm2"/><child link="arm2_tip"/><origin xyz="0.2 0 0"/></joint>
  <link name="rod2a"><visual><origin xyz="0 0 0.225"/><geometry><cylinder radius="0.006" length="0.45"/></geometry><material name="orange"/></visual></link>
  <link name="rod2a_end"/>
  <joint name="r2a" type="fixed"><parent link="arm2_tip"/><child link="rod2a"/><origin xyz="0 0.03 0" rpy="-3.141592654 -0.3086707624 3.141592654"/></joint>
  <joint name="rod2a_end_joint" type="fixed"><parent link="rod2a"/><child link="rod2a_end"/><origin xyz="0 0 0.45"/></joint>
  <link name="rod2b"><visual><origin xyz="0 0 0.225"/><geometry><cylinder radius="0.006" length="0.45"/></geometry><material name="orange"/></visual></link>
  <link name="rod2b_end"/>
  <joint name="r2b" type="fixed"><parent link="arm2_tip"/><child link="rod2b"/><origin xyz="0 -0.03 0" rpy="3.141592654 -0.3086707624 3.141592654"/></joint>
  <joint name="rod2b_end_joint" type="fixed"><parent link="rod2b"/><child link="rod2b_end"/><origin xyz="0 0 0.45"/></joint>
  <link name="arm3"><visual><origin xyz="0.1 0 0" rpy="0 1.570796327 0"/><geometry><cylinder radius="0.012" length="0.2"/></geometry><material name="blue"/></visual></link>
  <link name="arm3_tip"><visual><origin xyz="0 0 0" rpy="1.570796327 0 0"/><geometry><cylinder radius="0.008" length="0.06"/></geometry><material name="blue"/></visual></link>
  <joint name="motor3" type="revolute"><parent link="base"/><child link="arm3"/><origin xyz="-0.1 -0.1732050808 0" rpy="0 0 4.188790205"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.6" effort="10" velocity="10"/></joint>
  <joint name="arm3_tip_joint" type="fixed"><parent link="arm3"/><child link="arm3_tip"/><origin xyz="0.2 0 0"/></joint>
  <link name="rod3a"><visual><origin xyz="0 0 0.225"/><geometry><cylinder radius="0.006" length="0.45"/></geometry><material name="orange"/></visual></link>
  <link name="rod3a_end"/>
  <joint name="r3a" type="fixed"><parent link="arm3_tip"/><child link="rod3a"/><origin xyz="0 0.03 0" rpy="-3.141592654 -0.3086707624 3.141592654"/></joint>
  <joint name="rod3a_end_joint" type="fixed"><parent link="rod3a"/><child link="rod3a_end"/><origin xyz="0 0 0.45"/></joint>
  <link name="rod3b"><visual><origin xyz="0 0 0.225"/><geometry><cylinder radius="0.006" length="0.45"/></geometry><material name="orange"/></visual></link>
  <link name="rod3b_end"/>
  <joint name="r3b" type="fixed"><parent link="arm3_tip"/><child link="rod3b"/><origin xyz="0 -0.03 0" rpy="-3.141592654 -0.3086707624 3.141592654"/></joint>
  <joint name="rod3b_end_joint" type="fixed"><parent link="rod3b"/><child link="rod3b_end"/><origin xyz="0 0 0.45"/></joint>
  <link name="platform"><visual><geometry><cylinder radius="0.06" length="0.01"/></geometry><material name="grey"/></visual></link>
  <joint name="float" type="floating"><parent link="base"/><child link="platform"/><origin xyz="0 0 0"/></joint>
  <link name="platform_P1a"/>
  <joint name="platform_P1a_joint" type="fixed"><parent link="platform"/><child link="platform_P1a"/><origin xyz="0.05 0.03 0"/></joint>
  <link name="platform_P1b"/>
  <joint name="platform_P1b_joint" type="fixed"><parent link="platform"/><child link="platform_P1b"/><origin xyz="0.05 -0.03 0"/></joint>
  <link name="platform_P2a"/>
  <joint name="platform_P2a_joint" type="fixed"><parent link="platform"/><child link="platform_P2a"/><origin xyz="-0.05098076211 0.02830127019 0"/></joint>
  <link name="platform_P2b"/>
  <joint name="platform_P2b_joint" type="fixed"><parent link="platform"/><child link="platform_P2b"/><origin xyz="0.0009807621135 0.05830127019 0"/></joint>
  <link name="platform_P3a"/>
  <joint name="platform_P3a_joint" type="fixed"><parent link="platform"/><child link="platform_P3a"/><origin xyz="0.0009807621135 -0.05830127019 0"/></joint>
  <link name="platform_P3b"/>
  <joint name="platform_P3b_joint" type="fixed"><parent link="platform"/><child link="platform_P3b"/><origin xyz="-0.05098076211 -0.02830127019 0"/></joint>
</robot>
