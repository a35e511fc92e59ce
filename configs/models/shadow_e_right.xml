<!--
  Shadow Dexterous Hand E series (E3M5/E4), right hand, written for handio from primitive geoms.

  Kinematic chain, joint axes and joint limits follow Shadow's URDF (sr_description) as restated in
  Shadow's sr_description URDF and the MuJoCo Menagerie shadow_hand model; names follow MuJoCo Menagerie (bodies and joints rh_*).
  Collision geometry is capsules and boxes only (no meshes), which keeps collision detection cheap.

  Mount: the forearm is fixed to the world, palm facing down, fingers pointing along +x, tilted so
  that the fingertip grasp closes around a vertical axis through (0, 0) some 0.14-0.17 m above the
  table top (z = 0); every scene puts its object there. Hand bodies are gravity-compensated
  (gravcomp), as the arm and the position controllers of a mounted real hand make them.

  Actuation: 20 position actuators, named as HandSpec.actuator_names (rh_WRJ2 ... rh_LFJ0).
  FF/MF/RF/LF J1 and J2 are driven together through a fixed tendon rh_xxJ0 = J1 + J2 (as the real
  J0 motor and Menagerie); a soft joint equality J1 = J2 makes them share the motion in free space
  (Shadow's simulated J0 transmission gives each half) while letting a blocked joint give way to
  the other, as the real tendon-and-spring finger does when it wraps an object.

  Contact: hand geoms have contype 1, conaffinity 0, so hand links never collide with each other
  (a speed choice: the scripted and learned motions keep fingers apart); free objects and the
  table have conaffinity 1 and collide with every hand geom. A scene may instead list explicit
  <pair>s (the screw cap does: no broad phase, analytic capsule pairs). Fingertip geoms are named
  rh_xxtip_geom; the backend reads their contact normal forces with mj_contactForce.
-->
<mujoco model="shadow_e_right">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="rh_hand">
      <!-- no joint frictionloss (Menagerie has 0.01 N m): against kp 1.5-3 N m/rad servos it
           shifts a pose by a few mrad, and its 24 constraint rows doubled the solver's work -->
      <joint damping="0.1" armature="0.001"/>
      <geom type="capsule" contype="1" conaffinity="0" condim="4" friction="1.0 0.02 0.001"
            solref="0.004 1" solimp="0.95 0.99 0.001" rgba="0.2 0.2 0.22 1"/>
      <site type="sphere" size="0.004" rgba="0.9 0.3 0.3 1" group="3"/>
      <position kp="2" forcerange="-2 2"/>
      <default class="rh_tip">
        <geom rgba="0.85 0.75 0.35 1" friction="1.2 0.02 0.001"/>
      </default>
      <default class="rh_wrist">
        <joint damping="0.5" armature="0.005"/>
      </default>
      <default class="rh_coupled">
        <position kp="1.5" forcerange="-2 2"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- palm down: hand z -> world +x, hand y -> world +z, hand x -> world +y -->
    <body name="rh_forearm" gravcomp="1" childclass="rh_hand" pos="-0.3289 -0.0274 0.2489" quat="0.44969 0.54612 0.45194 0.54340">
      <geom name="rh_forearm_geom" type="box" size="0.04 0.03 0.09" pos="0 -0.01 0.09" mass="1.8"
            contype="0"/>
      <body name="rh_wrist" gravcomp="1" pos="0 -0.01 0.21301">
        <joint name="rh_WRJ2" class="rh_wrist" axis="0 1 0" range="-0.5236 0.1745"/>
        <geom name="rh_wrist_geom" size="0.018 0.012" quat="0.7071068 0 0.7071068 0" mass="0.1"
              contype="0"/>
        <body name="rh_palm" gravcomp="1" pos="0 0 0.034">
          <joint name="rh_WRJ1" class="rh_wrist" axis="1 0 0" range="-0.6981 0.4887"/>
          <geom name="rh_palm_geom" type="box" size="0.032 0.011 0.049" pos="0.011 0 0.038"
                mass="0.3"/>
          <geom name="rh_palm_ulnar_geom" type="box" size="0.011 0.011 0.025" pos="-0.032 0 0.014"
                mass="0.05"/>

          <body name="rh_ffknuckle" gravcomp="1" pos="0.033 0 0.095">
            <joint name="rh_FFJ4" axis="0 -1 0" range="-0.3491 0.3491"/>
            <inertial pos="0 0 0" mass="0.008" diaginertia="1e-6 1e-6 1e-6"/>
            <body name="rh_ffproximal" gravcomp="1">
              <joint name="rh_FFJ3" axis="1 0 0" range="-0.2618 1.5708"/>
              <geom name="rh_ffproximal_geom" fromto="0 0 0 0 0 0.045" size="0.0095" mass="0.03"/>
              <body name="rh_ffmiddle" gravcomp="1" pos="0 0 0.045">
                <joint name="rh_FFJ2" axis="1 0 0" range="0 1.5708"/>
                <geom name="rh_ffmiddle_geom" fromto="0 0 0 0 0 0.025" size="0.009" mass="0.017"/>
                <body name="rh_ffdistal" gravcomp="1" pos="0 0 0.025">
                  <joint name="rh_FFJ1" axis="1 0 0" range="0 1.5708"/>
                  <geom name="rh_fftip_geom" class="rh_tip" fromto="0 0 0 0 0 0.018" size="0.0085"
                        mass="0.012"/>
                  <site name="rh_fftip" pos="0 0 0.026"/>
                </body>
              </body>
            </body>
          </body>

          <body name="rh_mfknuckle" gravcomp="1" pos="0.011 0 0.099">
            <joint name="rh_MFJ4" axis="0 -1 0" range="-0.3491 0.3491"/>
            <inertial pos="0 0 0" mass="0.008" diaginertia="1e-6 1e-6 1e-6"/>
            <body name="rh_mfproximal" gravcomp="1">
              <joint name="rh_MFJ3" axis="1 0 0" range="-0.2618 1.5708"/>
              <geom name="rh_mfproximal_geom" fromto="0 0 0 0 0 0.045" size="0.0095" mass="0.03"/>
              <body name="rh_mfmiddle" gravcomp="1" pos="0 0 0.045">
                <joint name="rh_MFJ2" axis="1 0 0" range="0 1.5708"/>
                <geom name="rh_mfmiddle_geom" fromto="0 0 0 0 0 0.025" size="0.009" mass="0.017"/>
                <body name="rh_mfdistal" gravcomp="1" pos="0 0 0.025">
                  <joint name="rh_MFJ1" axis="1 0 0" range="0 1.5708"/>
                  <geom name="rh_mftip_geom" class="rh_tip" fromto="0 0 0 0 0 0.018" size="0.0085"
                        mass="0.012"/>
                  <site name="rh_mftip" pos="0 0 0.026"/>
                </body>
              </body>
            </body>
          </body>

          <body name="rh_rfknuckle" gravcomp="1" pos="-0.011 0 0.095">
            <joint name="rh_RFJ4" axis="0 1 0" range="-0.3491 0.3491"/>
            <inertial pos="0 0 0" mass="0.008" diaginertia="1e-6 1e-6 1e-6"/>
            <body name="rh_rfproximal" gravcomp="1">
              <joint name="rh_RFJ3" axis="1 0 0" range="-0.2618 1.5708"/>
              <geom name="rh_rfproximal_geom" fromto="0 0 0 0 0 0.045" size="0.0095" mass="0.03"/>
              <body name="rh_rfmiddle" gravcomp="1" pos="0 0 0.045">
                <joint name="rh_RFJ2" axis="1 0 0" range="0 1.5708"/>
                <geom name="rh_rfmiddle_geom" fromto="0 0 0 0 0 0.025" size="0.009" mass="0.017"/>
                <body name="rh_rfdistal" gravcomp="1" pos="0 0 0.025">
                  <joint name="rh_RFJ1" axis="1 0 0" range="0 1.5708"/>
                  <geom name="rh_rftip_geom" class="rh_tip" fromto="0 0 0 0 0 0.018" size="0.0085"
                        mass="0.012"/>
                  <site name="rh_rftip" pos="0 0 0.026"/>
                </body>
              </body>
            </body>
          </body>

          <body name="rh_lfmetacarpal" gravcomp="1" pos="-0.033 0 0.02071">
            <joint name="rh_LFJ5" axis="0.573576 0 0.819152" range="0 0.7854"/>
            <geom name="rh_lfmetacarpal_geom" type="box" size="0.011 0.011 0.025" pos="0 0 0.035"
                  mass="0.03"/>
            <body name="rh_lfknuckle" gravcomp="1" pos="0 0 0.06579">
              <joint name="rh_LFJ4" axis="0 1 0" range="-0.3491 0.3491"/>
              <inertial pos="0 0 0" mass="0.008" diaginertia="1e-6 1e-6 1e-6"/>
              <body name="rh_lfproximal" gravcomp="1">
                <joint name="rh_LFJ3" axis="1 0 0" range="-0.2618 1.5708"/>
                <geom name="rh_lfproximal_geom" fromto="0 0 0 0 0 0.045" size="0.0095" mass="0.03"/>
                <body name="rh_lfmiddle" gravcomp="1" pos="0 0 0.045">
                  <joint name="rh_LFJ2" axis="1 0 0" range="0 1.5708"/>
                  <geom name="rh_lfmiddle_geom" fromto="0 0 0 0 0 0.025" size="0.009" mass="0.017"/>
                  <body name="rh_lfdistal" gravcomp="1" pos="0 0 0.025">
                    <joint name="rh_LFJ1" axis="1 0 0" range="0 1.5708"/>
                    <geom name="rh_lftip_geom" class="rh_tip" fromto="0 0 0 0 0 0.018" size="0.0085"
                          mass="0.012"/>
                    <site name="rh_lftip" pos="0 0 0.026"/>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <body name="rh_thbase" gravcomp="1" pos="0.034 -0.00858 0.029" quat="0.92388 0 0.382683 0">
            <joint name="rh_THJ5" axis="0 0 -1" range="-1.0472 1.0472"/>
            <inertial pos="0 0 0" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/>
            <body name="rh_thproximal" gravcomp="1">
              <joint name="rh_THJ4" axis="1 0 0" range="0 1.2217"/>
              <geom name="rh_thproximal_geom" fromto="0 0 0 0 0 0.038" size="0.012" mass="0.04"/>
              <body name="rh_thhub" gravcomp="1" pos="0 0 0.038">
                <joint name="rh_THJ3" axis="1 0 0" range="-0.2094 0.2094"/>
                <inertial pos="0 0 0" mass="0.005" diaginertia="1e-6 1e-6 1e-6"/>
                <body name="rh_thmiddle" gravcomp="1">
                  <joint name="rh_THJ2" axis="0 -1 0" range="-0.6981 0.6981"/>
                  <geom name="rh_thmiddle_geom" fromto="0 0 0 0 0 0.032" size="0.011" mass="0.02"/>
                  <body name="rh_thdistal" gravcomp="1" pos="0 0 0.032" quat="0.707107 0 0 -0.707107">
                    <joint name="rh_THJ1" axis="1 0 0" range="-0.2618 1.5708"/>
                    <geom name="rh_thtip_geom" class="rh_tip" fromto="0 0 0 0 0 0.019" size="0.01"
                          mass="0.016"/>
                    <site name="rh_thtip" pos="0 0 0.0275"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="rh_FFJ0"><joint joint="rh_FFJ1" coef="1"/><joint joint="rh_FFJ2" coef="1"/></fixed>
    <fixed name="rh_MFJ0"><joint joint="rh_MFJ1" coef="1"/><joint joint="rh_MFJ2" coef="1"/></fixed>
    <fixed name="rh_RFJ0"><joint joint="rh_RFJ1" coef="1"/><joint joint="rh_RFJ2" coef="1"/></fixed>
    <fixed name="rh_LFJ0"><joint joint="rh_LFJ1" coef="1"/><joint joint="rh_LFJ2" coef="1"/></fixed>
  </tendon>

  <equality>
    <!-- soft (solref time constant 50 ms): J1 follows J2 in free motion, yields under contact -->
    <joint name="rh_FFJ1_J2" joint1="rh_FFJ1" joint2="rh_FFJ2" solref="0.05 1" solimp="0.5 0.9 0.1"/>
    <joint name="rh_MFJ1_J2" joint1="rh_MFJ1" joint2="rh_MFJ2" solref="0.05 1" solimp="0.5 0.9 0.1"/>
    <joint name="rh_RFJ1_J2" joint1="rh_RFJ1" joint2="rh_RFJ2" solref="0.05 1" solimp="0.5 0.9 0.1"/>
    <joint name="rh_LFJ1_J2" joint1="rh_LFJ1" joint2="rh_LFJ2" solref="0.05 1" solimp="0.5 0.9 0.1"/>
  </equality>

  <actuator>
    <position name="rh_WRJ2" class="rh_hand" joint="rh_WRJ2" kp="10" forcerange="-10 10"
              ctrlrange="-0.5236 0.1745"/>
    <position name="rh_WRJ1" class="rh_hand" joint="rh_WRJ1" kp="10" forcerange="-10 10"
              ctrlrange="-0.6981 0.4887"/>
    <position name="rh_THJ5" class="rh_hand" joint="rh_THJ5" kp="3" forcerange="-5 5"
              ctrlrange="-1.0472 1.0472"/>
    <position name="rh_THJ4" class="rh_hand" joint="rh_THJ4" kp="3" forcerange="-3 3"
              ctrlrange="0 1.2217"/>
    <position name="rh_THJ3" class="rh_hand" joint="rh_THJ3" ctrlrange="-0.2094 0.2094"/>
    <position name="rh_THJ2" class="rh_hand" joint="rh_THJ2" ctrlrange="-0.6981 0.6981"/>
    <position name="rh_THJ1" class="rh_hand" joint="rh_THJ1" kp="1.5" forcerange="-1 1"
              ctrlrange="-0.2618 1.5708"/>
    <position name="rh_FFJ4" class="rh_hand" joint="rh_FFJ4" ctrlrange="-0.3491 0.3491"/>
    <position name="rh_FFJ3" class="rh_hand" joint="rh_FFJ3" ctrlrange="-0.2618 1.5708"/>
    <position name="rh_FFJ0" class="rh_coupled" tendon="rh_FFJ0" ctrlrange="0 3.1416"/>
    <position name="rh_MFJ4" class="rh_hand" joint="rh_MFJ4" ctrlrange="-0.3491 0.3491"/>
    <position name="rh_MFJ3" class="rh_hand" joint="rh_MFJ3" ctrlrange="-0.2618 1.5708"/>
    <position name="rh_MFJ0" class="rh_coupled" tendon="rh_MFJ0" ctrlrange="0 3.1416"/>
    <position name="rh_RFJ4" class="rh_hand" joint="rh_RFJ4" ctrlrange="-0.3491 0.3491"/>
    <position name="rh_RFJ3" class="rh_hand" joint="rh_RFJ3" ctrlrange="-0.2618 1.5708"/>
    <position name="rh_RFJ0" class="rh_coupled" tendon="rh_RFJ0" ctrlrange="0 3.1416"/>
    <position name="rh_LFJ5" class="rh_hand" joint="rh_LFJ5" ctrlrange="0 0.7854"/>
    <position name="rh_LFJ4" class="rh_hand" joint="rh_LFJ4" ctrlrange="-0.3491 0.3491"/>
    <position name="rh_LFJ3" class="rh_hand" joint="rh_LFJ3" ctrlrange="-0.2618 1.5708"/>
    <position name="rh_LFJ0" class="rh_coupled" tendon="rh_LFJ0" ctrlrange="0 3.1416"/>
  </actuator>
</mujoco>
