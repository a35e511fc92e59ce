# Scripted unscrewing turn on the screw-cap scene (handio demo): from the grasp keyframe the five
# fingertips turn the cap anticlockwise seen from above (unscrewing) and then hold still.
# The joint deltas are inverse kinematics of a rigid 60 degree turn of each fingertip's contact
# point about the cap axis (tangential motion weighted 1, radial 0.3, vertical 0.1, so that joint
# limits cost squeeze and height before they cost travel), with the wrist sharing the motion,
# cut into four straight pieces (Eq. 6.1) over the first 80 % of the trial; the last 20 % (1 s)
# commands nothing new (no contact wanted either, so adaptive grasping rests too), so a controlled
# turn shows as a still cap. While turning, adaptive grasping keeps every finger touching and
# backs a finger off above level 4 (5 N). The fingers slip some: the cap
# turns about 50 degrees (tests/backends/test_mujoco.py checks the figures).
# Angles in rad, times normalised to the trial.
scene: screw_cap
frames: 100
rate_hz: 20
adaptive: true
motions:
- finger: WR
  start: 0.0
  delta: {rh_WRJ2: 0.038, rh_WRJ1: 0.008}
- finger: WR
  start: 0.2
  delta: {rh_WRJ2: 0.031, rh_WRJ1: 0.011}
- finger: WR
  start: 0.4
  delta: {rh_WRJ2: 0.035, rh_WRJ1: 0.019}
- finger: WR
  start: 0.6
  delta: {rh_WRJ2: 0.029, rh_WRJ1: 0.046}
- finger: WR
  start: 0.8
  delta: {}
- finger: TH
  start: 0.0
  delta: {rh_THJ5: -0.018, rh_THJ4: 0.061, rh_THJ3: 0.047, rh_THJ2: 0.049, rh_THJ1: 0.075}
  contact: true
- finger: TH
  start: 0.2
  delta: {rh_THJ5: -0.019, rh_THJ4: 0.024, rh_THJ3: 0.104, rh_THJ2: 0.068, rh_THJ1: 0.096}
  contact: true
- finger: TH
  start: 0.4
  delta: {rh_THJ5: 0.016, rh_THJ3: 0.11, rh_THJ2: 0.083, rh_THJ1: 0.065}
  contact: true
- finger: TH
  start: 0.6
  delta: {rh_THJ5: 0.002, rh_THJ2: 0.232, rh_THJ1: 0.069}
  contact: true
- finger: TH
  start: 0.8
  delta: {}
- finger: FF
  start: 0.0
  delta: {rh_FFJ4: 0.047, rh_FFJ3: 0.026, rh_FFJ0: 0.035}
  contact: true
- finger: FF
  start: 0.2
  delta: {rh_FFJ4: -0.067, rh_FFJ3: 0.038, rh_FFJ0: 0.069}
  contact: true
- finger: FF
  start: 0.4
  delta: {rh_FFJ4: -0.324, rh_FFJ3: 0.074, rh_FFJ0: 0.057}
  contact: true
- finger: FF
  start: 0.6
  delta: {rh_FFJ3: 0.002, rh_FFJ0: 0.181}
  contact: true
- finger: FF
  start: 0.8
  delta: {}
- finger: MF
  start: 0.0
  delta: {rh_MFJ4: -0.105, rh_MFJ3: 0.01, rh_MFJ0: -0.033}
  contact: true
- finger: MF
  start: 0.2
  delta: {rh_MFJ4: -0.183, rh_MFJ3: 0.028, rh_MFJ0: -0.037}
  contact: true
- finger: MF
  start: 0.4
  delta: {rh_MFJ4: -0.063, rh_MFJ3: 0.029, rh_MFJ0: -0.01}
  contact: true
- finger: MF
  start: 0.6
  delta: {rh_MFJ4: 0.273, rh_MFJ3: 0.01, rh_MFJ0: 0.048}
  contact: true
- finger: MF
  start: 0.8
  delta: {}
- finger: RF
  start: 0.0
  delta: {rh_RFJ4: 0.021, rh_RFJ3: -0.043, rh_RFJ0: -0.031}
  contact: true
- finger: RF
  start: 0.2
  delta: {rh_RFJ4: 0.116, rh_RFJ3: -0.032, rh_RFJ0: -0.04}
  contact: true
- finger: RF
  start: 0.4
  delta: {rh_RFJ4: 0.064, rh_RFJ3: -0.034, rh_RFJ0: -0.002}
  contact: true
- finger: RF
  start: 0.6
  delta: {rh_RFJ4: 0.07, rh_RFJ3: -0.076, rh_RFJ0: 0.072}
  contact: true
- finger: RF
  start: 0.8
  delta: {}
- finger: LF
  start: 0.0
  delta: {rh_LFJ5: -0.02, rh_LFJ4: -0.011, rh_LFJ3: -0.049, rh_LFJ0: -0.032}
  contact: true
- finger: LF
  start: 0.2
  delta: {rh_LFJ5: 0.008, rh_LFJ4: -0.005, rh_LFJ3: -0.058, rh_LFJ0: -0.035}
  contact: true
- finger: LF
  start: 0.4
  delta: {rh_LFJ5: 0.007, rh_LFJ4: 0.009, rh_LFJ3: -0.059, rh_LFJ0: -0.019}
  contact: true
- finger: LF
  start: 0.6
  delta: {rh_LFJ5: -0.003, rh_LFJ4: 0.07, rh_LFJ3: -0.088, rh_LFJ0: 0.015}
  contact: true
- finger: LF
  start: 0.8
  delta: {}
