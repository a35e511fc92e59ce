<!--
  Screw cap on a fixed bottle (the thesis's unscrewing demonstrations): the cap turns on a vertical
  hinge with dry friction (frictionloss 0.03 N m, a loosened cap's thread: enough that a cap the
  fingers let go of stops at once, 1.2 N of tangential push at the rim) and some damping; it cannot
  come off, so WorldSample.object_angle is the hinge angle (rad, positive anticlockwise from above).
  Keyframe "grasp": all five fingertips on the cap.

  Collision (a speed choice, this is the default scene): the cap collides as a capsule whose
  cylindrical part is the visible cap's side (radius 25 mm, 30 mm high), where the fingertips
  hold it; its domes reach 25 mm above and below, into the bottle neck and short of the palm, so
  the cap takes part in contact only through the explicit pairs below, with the fingertips and
  the middle phalanges. Capsule-capsule pairs are analytic (a cylinder needs the general convex
  solver) and explicit pairs skip the broad phase; the bottle and the table are scenery (a
  colliding table cost 1 us a step in the broad phase, and nothing can reach it here).
  Gravity is off: the hand is gravity-compensated anyway and the cap turns about the vertical,
  where gravity does no work (its thread friction is a fixed torque, not load-dependent), so
  this changes no motion and saves the compensation's 1.7 us a step.
-->
<mujoco model="scene_screw_cap">
  <include file="shadow_e_right.xml"/>
  <include file="common.xml"/>

  <option>
    <flag gravity="disable"/>
  </option>

  <default>
    <default class="cap">
      <geom contype="0" conaffinity="0"/>
      <pair condim="3" friction="1.0 1.0 0.02 0.001 0.001" solref="0.004 1"
            solimp="0.95 0.99 0.001"/>
    </default>
  </default>

  <worldbody>
    <geom name="table" class="cap" type="plane" size="0.4 0.4 0.01" rgba="0.55 0.45 0.35 1"/>
    <body name="bottle" pos="0 0 0">
      <geom name="bottle_body" class="cap" type="cylinder" size="0.035 0.045" pos="0 0 0.045"
            rgba="0.3 0.6 0.4 0.8"/>
      <geom name="bottle_neck" class="cap" type="cylinder" size="0.018 0.0275" pos="0 0 0.1175"
            rgba="0.3 0.6 0.4 0.8"/>
      <body name="object" pos="0 0 0.16">
        <joint name="object_joint" type="hinge" axis="0 0 1" frictionloss="0.03" damping="0.002"
               armature="0.0001"/>
        <!-- a solid cylinder's inertia, not the capsule's -->
        <inertial pos="0 0 0" mass="0.02" diaginertia="4.625e-6 4.625e-6 6.25e-6"/>
        <geom name="object_geom" class="cap" type="capsule" size="0.025 0.015" group="3"
              rgba="0.85 0.3 0.25 0.3"/>
        <geom name="object_visual" class="cap" type="cylinder" size="0.025 0.015"
              rgba="0.85 0.3 0.25 1"/>
        <!-- a mark on the rim makes the turn visible in a viewer -->
        <geom name="object_mark" class="cap" type="box" size="0.004 0.002 0.0152" pos="0.022 0 0"
              rgba="1 1 1 1"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <pair class="cap" geom1="object_geom" geom2="rh_thtip_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_fftip_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_mftip_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_rftip_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_lftip_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_thmiddle_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_ffmiddle_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_mfmiddle_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_rfmiddle_geom"/>
    <pair class="cap" geom1="object_geom" geom2="rh_lfmiddle_geom"/>
  </contact>

  <keyframe>
    <!-- settled five-fingertip grasp of the cap; ctrl squeezes past the contact pose -->
    <key name="grasp"
         qpos="0.011141 0.0035671 -0.0057776 0.95345 0.66243 0.70401 0.0024885 0.90529 0.64097 0.69797 -0.011518 0.94182 0.65874 0.70543 0.17215 -0.023729 0.90698 0.64698 0.70189 0.14043 1.1365 -0.051064 0.13864 0.41846 0"
         ctrl="0 0 0.3 1.2 0 0.3 0.5 0 1 1.4 0 1 1.4 0 1 1.4 0.3 0 1 1.4"/>
  </keyframe>
</mujoco>
