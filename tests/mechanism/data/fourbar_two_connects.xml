<mujoco model="fourbar">
  <!-- A four-bar closed at the coupler-rocker hinge by two <connect> on one body pair, at two points
       of the hinge axis (the standard two-connect hinge closure); test model for sfplanner. -->
  <worldbody>
  <body name="ground">
    <body name="crank" pos="0 0 0">
      <joint name="crank_j" type="hinge" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.01"/>
      <body name="coupler" pos="0.4 0 0" euler="0 0 1.0">
        <joint name="coupler_j" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 1 0 0" size="0.01"/>
      </body>
    </body>
    <body name="rocker" pos="1 0 0" euler="0 0 1.5">
      <joint name="rocker_j" type="hinge" axis="0 0 1" range="-3 3"/>
      <geom type="capsule" fromto="0 0 0 0.8 0 0" size="0.01"/>
    </body>
  </body>
  </worldbody>
  <equality>
    <connect name="pinA" body1="coupler" body2="rocker" anchor="1 0 0.05"/>
    <connect name="pinB" body1="coupler" body2="rocker" anchor="1 0 -0.05"/>
  </equality>
</mujoco>
