<!--
  The stand the cylinder scenes' rods lie on, under the palm-down hand: an 8 x 10 cm block on the
  table, its top at z = 0.153 (the rod's underside). It carries the rod's weight, so the fingers
  may roll the rod without having to lift it.
-->
<mujoco>
  <worldbody>
    <geom name="stand" type="box" size="0.04 0.05 0.0765" pos="0.02 0 0.0765" contype="1"
          conaffinity="1" condim="3" friction="0.8 0.005 0.0001" rgba="0.5 0.4 0.3 1"/>
  </worldbody>
</mujoco>
