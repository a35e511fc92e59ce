<!--
  The table that catches a dropped free object: the plane z = 0 (80 x 80 cm drawn). A plane, not
  a box, because a plane's collision filter is its distance, while a box's bounding sphere
  (57 cm) passed every hand link to the narrow phase, 4 us a step for nothing.
-->
<mujoco>
  <worldbody>
    <geom name="table" type="plane" size="0.4 0.4 0.01" contype="1" conaffinity="1" condim="3"
          friction="0.8 0.005 0.0001" rgba="0.55 0.45 0.35 1"/>
  </worldbody>
</mujoco>
