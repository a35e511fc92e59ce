<!--
  Thinner cylinder (thesis chapter 6, the second learning task): a free cylinder of 36 mm
  diameter and 130 mm height (the cylinder scene's is 50 x 100 mm), held upright below the palm
  by the four fingers and the thumb, over a table that catches it when dropped.
  Keyframe "grasp": the settled grasp the trials start from (python -m backends.mujoco.keyframes).
-->
<mujoco model="scene_thin_cylinder">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>
  <include file="table.xml"/>

  <worldbody>
    <body name="object" pos="0 0 0.14">
      <freejoint name="object_joint"/>
      <geom name="object_geom" class="object" type="cylinder" size="0.018 0.065" mass="0.07"
            rgba="0.3 0.5 0.8 1"/>
    </body>
  </worldbody>
  <keyframe>
    <!-- settled five-fingertip grasp; ctrl squeezes past the contact pose (position control) -->
    <key name="grasp"
           qpos="-0.0014868 0.0054644 0.098212 1.1268 0.67833 0.713 -0.00059067 1.0165 0.65697 0.71115 -0.1492 1.0974 0.66592 0.71202 0.25416 -0.29744 1.112 0.71582 0.69031 0.16647 1.1826 -0.013905 0.17868 0.44514 -0.00087863 0.00022073 0.14004 0.99904 0.035279 -0.025713 -0.0040483"
           ctrl="0 0 0.3 1.2 0 0.3 0.5 0.1 1.15 1.4 0 1.1 1.4 -0.15 1.15 1.4 0.3 -0.3 1.1 1.4"/>
  </keyframe>
</mujoco>
