<mujoco model="r">
  <!-- Joints with ref and range: MuJoCo q = ref is this pose; test model for sfplanner. -->
  <compiler angle="radian"/>
  <worldbody>
    <body name="a">
      <joint name="j" type="hinge" axis="0 0 1" range="-1 1.5" ref="0.5"/>
      <geom type="capsule" fromto="0 0 0 1 0 0" size="0.01"/>
      <body name="b" pos="1 0 0">
        <joint name="k" type="slide" axis="1 0 0" range="0 0.3" ref="0.1"/>
        <geom type="sphere" size="0.02"/>
      </body>
    </body>
  </worldbody>
</mujoco>
