<mujoco model="siblings">
  <!-- Two sibling links whose spheres overlap at every q: the robot collides with itself
       in every state (tests/test_crosscheck_cautions.py). -->
  <worldbody>
    <body name="base" pos="0 0 1">
      <joint name="h1" type="hinge" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02" mass="1"/>
      <body name="left" pos="0.2 0 0">
        <joint name="h2" type="hinge" axis="0 0 1" range="-1 1"/>
        <geom type="sphere" size="0.1" pos="0.05 0 0" mass="0.5"/>
      </body>
      <body name="right" pos="0.2 0 0">
        <joint name="h3" type="hinge" axis="0 0 1" range="-1 1"/>
        <geom type="sphere" size="0.1" pos="0.05 0 0" mass="0.5"/>
      </body>
    </body>
  </worldbody>
</mujoco>
