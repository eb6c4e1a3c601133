<?xml version="1.0"?>
<!-- A spatial RSSR four-bar: crank about z at the origin (radius 0.3), a coupler from the crank tip
     to the tip of a rocker about x at (1, 0, 0.4) (radius 0.5).  The crank-coupler joint "s1" is
     written fixed here: the YAML turns it into a ball or universal joint.  The coupler-rocker
     joint is a position loop.  Test model for sfplanner. -->
<robot name="rssr">
  <link name="ground"/>
  <link name="crank"><visual><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.01" length="0.3"/></geometry></visual></link>
  <link name="coupler"><visual><origin xyz="0.35 0.25 0.2" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></visual></link>
  <link name="coupler_tip"/>
  <link name="rocker"><visual><origin xyz="0 0.25 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.01" length="0.5"/></geometry></visual></link>
  <link name="rocker_tip"/>
  <joint name="crank" type="continuous"><parent link="ground"/><child link="crank"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="s1" type="fixed"><parent link="crank"/><child link="coupler"/><origin xyz="0.3 0 0"/></joint>
  <joint name="coupler_end" type="fixed"><parent link="coupler"/><child link="coupler_tip"/><origin xyz="0.7 0.5 0.4"/></joint>
  <joint name="rocker" type="continuous"><parent link="ground"/><child link="rocker"/><origin xyz="1 0 0.4"/><axis xyz="1 0 0"/></joint>
  <joint name="rocker_end" type="fixed"><parent link="rocker"/><child link="rocker_tip"/><origin xyz="0 0.5 0"/></joint>
</robot>
