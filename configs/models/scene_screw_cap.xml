<!--
  Screw cap on a fixed bottle (the thesis's unscrewing demonstrations): the cap turns on a vertical
  hinge with dry friction (frictionloss, N m) and some damping, like a loose thread; it cannot come
  off, so WorldSample.object_angle is the hinge angle (rad, positive anticlockwise from above).
  Keyframe "grasp": all five fingertips on the cap.
-->
<mujoco model="scene_screw_cap">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>

  <worldbody>
    <body name="bottle" pos="0 0 0">
      <geom name="bottle_body" class="object" type="cylinder" size="0.035 0.045" pos="0 0 0.045"
            rgba="0.3 0.6 0.4 0.8"/>
      <geom name="bottle_neck" class="object" type="cylinder" size="0.018 0.0275" pos="0 0 0.1175"
            rgba="0.3 0.6 0.4 0.8"/>
      <body name="object" pos="0 0 0.16">
        <joint name="object_joint" type="hinge" axis="0 0 1" frictionloss="0.01" damping="0.002"
               armature="0.0001"/>
        <geom name="object_geom" class="object" type="cylinder" size="0.025 0.015" mass="0.02"
              rgba="0.85 0.3 0.25 1"/>
        <!-- a mark on the rim makes the turn visible in a viewer -->
        <geom name="object_mark" type="box" size="0.004 0.002 0.0152" pos="0.022 0 0" contype="0"
              conaffinity="0" mass="0" rgba="1 1 1 1"/>
      </body>
    </body>
  </worldbody>
  <keyframe>
    <!-- settled five-fingertip grasp of the cap; ctrl squeezes past the contact pose -->
    <key name="grasp"
         qpos="0.011141 0.0035671 -0.0057776 0.95345 0.66243 0.70401 0.0024885 0.90529 0.64097 0.69797 -0.011518 0.94182 0.65874 0.70543 0.17215 -0.023729 0.90698 0.64698 0.70189 0.14043 1.1365 -0.051064 0.13864 0.41846 0"
         ctrl="0 0 0.3 1.2 0 0.3 0.5 0 1 1.4 0 1 1.4 0 1 1.4 0.3 0 1 1.4"/>
  </keyframe>
</mujoco>
