<!--
  Tea caddy (thesis chapter 6, a learning task): a free box 70 x 70 mm across and 100 mm tall,
  100 g (a part-filled tin), held upright below the palm by the fingertips, over a table that
  catches it when dropped. The box is turned 16 degrees about the vertical so that the thumb
  and the ring and little fingers press on opposite faces and the first and middle fingers on
  a third.
  Keyframe "grasp": the settled grasp the trials start from (python -m backends.mujoco.keyframes).
-->
<mujoco model="scene_tea_caddy">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>
  <include file="table.xml"/>

  <worldbody>
    <body name="object" pos="0 0 0.14" euler="0 0 0.28">
      <freejoint name="object_joint"/>
      <geom name="object_geom" class="object" type="box" size="0.035 0.035 0.05" mass="0.1"
            rgba="0.7 0.55 0.2 1"/>
    </body>
  </worldbody>
  <keyframe>
    <!-- settled five-fingertip grasp; ctrl squeezes past the contact pose (position control) -->
    <key name="grasp"
           qpos="-0.0020945 0.0076752 -0.00028764 0.8657 0.67626 0.71752 -0.00051707 0.81757 0.67428 0.71529 0.0084346 0.6716 0.65199 0.70662 0.10425 -0.090525 0.62225 0.65492 0.7072 0.096321 1.1216 0.016378 0.11426 0.41348 -0.0022475 -0.0079013 0.13777 0.98554 0.028024 -0.050951 0.15916"
           ctrl="0 0 0.3 1.1 0 0.3 0.5 0 0.9 1.4 0 0.85 1.4 0 0.75 1.4 0.3 0 0.7 1.4"/>
  </keyframe>
</mujoco>
