<!--
  Cylinder rotation (thesis chapter 6, Tab. 6.1): a free cylinder held upright below the palm by
  the four fingers and the thumb, over a table that catches it when dropped.
  Keyframe "grasp": the settled grasp the trials start from.
-->
<mujoco model="scene_cylinder">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>
  <include file="table.xml"/>

  <worldbody>
    <body name="object" pos="0 0 0.14">
      <freejoint name="object_joint"/>
      <geom name="object_geom" class="object" type="cylinder" size="0.025 0.05" mass="0.1"
            rgba="0.3 0.5 0.8 1"/>
    </body>
  </worldbody>
  <keyframe>
    <!-- settled five-fingertip grasp; ctrl squeezes past the contact pose (position control) -->
    <key name="grasp"
         qpos="-0.0017046 0.0072071 -0.0077799 0.95486 0.66573 0.71088 0.0024422 0.90984 0.652 0.70775 -0.010028 0.95556 0.66947 0.71171 0.15581 -0.014596 0.9913 0.69159 0.7066 0.10475 1.1836 -0.017309 0.12476 0.42754 -0.00063355 -0.00027521 0.13952 0.99992 0.0063798 -0.0075987 0.007968"
         ctrl="0 0 0.3 1.2 0 0.3 0.5 0 1 1.4 0 1 1.4 0 1 1.4 0.3 0 1 1.4"/>
  </keyframe>
</mujoco>
