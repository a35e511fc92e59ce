<!--
  Shared by every scene: physics options and the object contact class (table.xml adds the table).
  Same 2 ms timestep as the gymnasium-robotics hand, so throughput compares like for like.
  Elliptic friction cones keep held objects from creeping; impratio stays 1 because higher ratios
  made a cylinder landing tilted on the table blow up (measured with MuJoCo 4.0).
  Constraint islands are off: hand and object form one island while in contact, so the island
  search (0.5-1 us a step) never pays off.
  Object geoms have priority 1, so their friction (not the larger of the two geoms') is the
  coefficient of every object contact: one number per scene to vary for a sim-to-real variant.
-->
<mujoco>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="1"
          iterations="20" ls_iterations="8">
    <flag island="disable"/>
  </option>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="1" condim="4" priority="1" friction="1.0 0.02 0.001"
            solref="0.004 1" solimp="0.95 0.99 0.001"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0 1.5" dir="0 0 -1" directional="true"/>
  </worldbody>
</mujoco>
