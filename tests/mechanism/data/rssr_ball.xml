<mujoco model="rssr_ball">
  <!-- The spatial RSSR four-bar of rssr.urdf with a MuJoCo ball joint at the crank tip, the rocker
       on a body with two joints (a hinge and a slide, one Pinocchio composite joint; the slide is
       locked in the tests), and the coupler-rocker ball as a <connect>.  The whole mechanism
       rides on a free joint ("base", fixed in the YAML).  Test model for sfplanner. -->
  <compiler angle="radian"/>
  <worldbody>
    <body name="ground">
      <freejoint name="base"/>
      <body name="crank">
        <joint name="crank_j" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.01"/>
        <body name="coupler" pos="0.3 0 0">
          <joint name="s1" type="ball"/>
          <geom type="capsule" fromto="0 0 0 0.7 0.5 0.4" size="0.01"/>
          <site name="coupler_tip" pos="0.7 0.5 0.4"/>
        </body>
      </body>
      <body name="rocker" pos="1 0 0.4">
        <joint name="rocker_j" type="hinge" axis="1 0 0"/>
        <joint name="rocker_slide" type="slide" axis="1 0 0" range="-0.1 0.1"/>
        <geom type="capsule" fromto="0 0 0 0 0.5 0" size="0.01"/>
        <body name="rocker_tip" pos="0 0.5 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="s2" body1="coupler" body2="rocker_tip" anchor="0.7 0.5 0.4"/>
  </equality>
</mujoco>
