<!--
  Star prism (thesis chapter 6, the finger-gaiting task): a free five-pointed star, 70 mm across
  its points and 40 mm thick, 40 g, held below the palm with its axis vertical, over a table that
  catches it when dropped. One body of five box arms (35 x 12 mm in plan) radiating from the
  centre at 72 degree steps; where they overlap they make the star's core, whose valleys lie
  about 12 mm from the axis (a regular star's: 13 mm). Boxes keep every fingertip contact an
  analytic capsule-box test.
  Keyframe "grasp": the settled grasp the trials start from (python -m backends.mujoco.keyframes).
-->
<mujoco model="scene_star_prism">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>
  <include file="table.xml"/>

  <worldbody>
    <body name="object" pos="0 0 0.158" euler="0 0 -0.17453">
      <freejoint name="object_joint"/>
      <geom name="object_arm0" class="object" type="box" size="0.0175 0.006 0.02" pos="0.00000 0.01750 0" euler="0 0 1.57080" mass="0.008" rgba="0.9 0.75 0.2 1"/>
      <geom name="object_arm1" class="object" type="box" size="0.0175 0.006 0.02" pos="-0.01664 0.00541 0" euler="0 0 2.82743" mass="0.008" rgba="0.9 0.75 0.2 1"/>
      <geom name="object_arm2" class="object" type="box" size="0.0175 0.006 0.02" pos="-0.01029 -0.01416 0" euler="0 0 4.08407" mass="0.008" rgba="0.9 0.75 0.2 1"/>
      <geom name="object_arm3" class="object" type="box" size="0.0175 0.006 0.02" pos="0.01029 -0.01416 0" euler="0 0 5.34071" mass="0.008" rgba="0.9 0.75 0.2 1"/>
      <geom name="object_arm4" class="object" type="box" size="0.0175 0.006 0.02" pos="0.01664 0.00541 0" euler="0 0 6.59734" mass="0.008" rgba="0.9 0.75 0.2 1"/>
    </body>
  </worldbody>
  <keyframe>
    <!-- settled five-fingertip grasp; ctrl squeezes past the contact pose (position control) -->
    <key name="grasp"
           qpos="-0.00081291 0.0029421 8.6105e-05 1.0353 0.68405 0.7104 -0.0079369 0.86517 0.63773 0.70013 -0.025135 0.89754 0.70666 0.69675 0.2865 0.0022159 0.86712 0.57089 0.61116 0.16324 1.2228 0.037619 0.18719 0.45518 -0.0055963 -0.0081982 0.15158 0.98688 0.023191 -0.030711 -0.15678"
           ctrl="0 0 0.3 1.2 0 0.3 0.5 0 1.05 1.4 0 1 1.4 0 0.9 1.4 0.3 0 0.9 1.2"/>
  </keyframe>
</mujoco>
