<mujoco model="c">
  <!-- Two hinges in one body (Pinocchio: one composite joint); test model for sfplanner. -->
  <compiler angle="radian"/>
  <worldbody>
    <body name="ground">
    <body name="a">
      <joint name="ja" type="hinge" axis="0 0 1" range="-1 1"/>
      <joint name="jb" type="hinge" axis="0 1 0" range="-2 2"/>
      <geom type="capsule" fromto="0 0 0 1 0 0" size="0.01"/>
    </body>
    </body>
  </worldbody>
</mujoco>
