<!--
  Thinner cylinder (thesis chapter 6, the second learning task, Fig. 6.14: the same screw-cap
  gist on a thinner cylinder): the cylinder scene's arrangement (scene_cylinder.xml: a free rod
  lying across the fingers on a stand under the palm-down hand, rolled about its own axis) with
  a 12 mm rod (the cylinder's is 14 mm), 70 mm long, 7 g. A 90 degree roll takes about
  pi * r = 19 mm of fingertip travel over its top instead of 22 mm; the rod rolls off the
  fingertips more easily. The upright 36 mm cylinder held in the air that this scene replaces
  could not be turned 90 degrees with four fingertips (see scene_cylinder.xml).
  Keyframe "grasp": the settled grasp the trials start from, the cylinder's key ctrl
  (python -m backends.mujoco.keyframes configs/models/scene_thin_cylinder.xml --ctrl "...").
-->
<mujoco model="scene_thin_cylinder">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>
  <include file="table.xml"/>
  <include file="stand.xml"/>

  <worldbody>
    <!-- the rod's own axis (body z, the axis object.rotation is measured about) along world y -->
    <body name="object" pos="0.008 -0.005 0.159" quat="0.70710678 0.70710678 0 0">
      <freejoint name="object_joint"/>
      <geom name="object_geom" class="object" type="cylinder" size="0.006 0.035" mass="0.007"
            rgba="0.3 0.5 0.8 1"/>
    </body>
  </worldbody>
  <keyframe>
    <!-- settled four-fingertip grasp; ctrl squeezes past the contact pose (position control) -->
    <key name="grasp"
         qpos="0.0089017 -0.024374 0.00051075 1.0663 0.68336 0.71775 0.00027124 1.0903 0.68754 0.70921 -0.00022876 1.0665 0.67414 0.71432 -7.5901e-08 -1.2051e-07 -2.7797e-06 -2.4345e-08 -5.331e-09 0.27219 1.2095 0.0083976 0.28417 0.49889 0.0073986 -0.0055746 0.15884 0.70267 0.70489 -0.044145 -0.086216"
         ctrl="0 0 0.3 1.2 0 0.3 0.5 0 1.1 1.4 0 1.1 1.4 0 1.1 1.4 0 0 0 0"/>
  </keyframe>
</mujoco>
