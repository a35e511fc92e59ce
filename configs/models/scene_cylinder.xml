<!--
  Cylinder rotation (thesis chapter 6, Tab. 6.1): a free rod (a dowel, 14 mm diameter, 70 mm
  long, 10 g) lying across the fingers on a stand (a block on the table, its top 15.3 cm up),
  under the palm-down hand: FF/MF/RF fingertips on its top, the thumb against its side. Gravity
  acts on it as on any free object; the stand carries its weight, so the fingers may roll it
  about its own axis (pencil roll) without having to lift it, as the thesis's Gazebo cylinder
  stood on its table (Fig. 6.11). The upright 50 mm cylinder held in the air that this scene
  replaces could not be turned 90 degrees with four fingertips on it: the fingertips move along
  a vertical cylinder's surface only through J4 (a few cm), while flexion moves them along a
  horizontal rod's surface, and a 90 degree roll of a 7 mm radius needs about pi * r = 22 mm of
  fingertip travel over the rod's top. Friction is the object class's 1.0 on every contact
  (object priority; the stand's own value is not used). The table still catches a dropped rod.
  Keyframe "grasp": the settled grasp the trials start from (python -m backends.mujoco.keyframes
  with the key's ctrl below); the little finger is open.
-->
<mujoco model="scene_cylinder">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>
  <include file="table.xml"/>
  <include file="stand.xml"/>

  <worldbody>
    <!-- the rod's own axis (body z, the axis object.rotation is measured about) along world y -->
    <body name="object" pos="0.008 -0.005 0.16" quat="0.70710678 0.70710678 0 0">
      <freejoint name="object_joint"/>
      <geom name="object_geom" class="object" type="cylinder" size="0.007 0.035" mass="0.01"
            rgba="0.3 0.5 0.8 1"/>
    </body>
  </worldbody>
  <keyframe>
    <!-- settled four-fingertip grasp; ctrl squeezes past the contact pose (position control) -->
    <key name="grasp"
     qpos="0.010731 -0.026576 0.00066251 1.032 0.67174 0.71922 0.00028056 1.0765 0.67923 0.71295 -0.00031184 1.0565 0.66945 0.71375 -2.1691e-08 4.1883e-07 -1.269e-06 -8.8939e-09 -2.2831e-09 0.2354 1.2223 0.027417 0.25539 0.48815 0.0072414 -0.0043721 0.15986 0.70494 0.70376 -0.060456 -0.064238"
     ctrl="0 0 0.3 1.2 0 0.3 0.5 0 1.1 1.4 0 1.1 1.4 0 1.1 1.4 0 0 0 0"/>
  </keyframe>
</mujoco>
