<mujoco model="sunk">
  <!-- A light link whose box sinks deep into the floor at every q, with a stiff contact:
       the contact forces are far beyond its weight (tests/test_crosscheck_cautions.py). -->
  <option timestep="0.0005"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="link" pos="0 0 0.1">
      <joint name="h" type="hinge" axis="0 1 0" range="-0.5 0.5"/>
      <geom type="box" size="0.3 0.3 0.3" mass="0.01" solref="0.001 1"/>
    </body>
  </worldbody>
</mujoco>
