<!--
  Shared by every scene: physics options, the object contact class and the table.
  Same 2 ms timestep as the gymnasium-robotics hand, so throughput compares like for like.
  Elliptic friction cones keep held objects from creeping; impratio stays 1 because higher ratios
  made a cylinder landing tilted on the table blow up (measured with MuJoCo 4.0).
-->
<mujoco>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="1"
          iterations="20" ls_iterations="8"/>

  <default>
    <default class="object">
      <geom contype="1" conaffinity="1" condim="4" friction="1.0 0.02 0.001" solref="0.004 1"
            solimp="0.95 0.99 0.001"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <!-- the table top is the plane z = 0 -->
    <geom name="table" type="box" size="0.4 0.4 0.02" pos="0 0 -0.02" contype="1" conaffinity="1"
          condim="3" friction="0.8 0.005 0.0001" rgba="0.55 0.45 0.35 1"/>
  </worldbody>
</mujoco>
