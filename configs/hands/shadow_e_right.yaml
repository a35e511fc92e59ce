# Shadow Dexterous Hand E series (E3M5/E4), right hand.
# Joint ranges, nominal efforts and velocities from Shadow's URDF (sr_description) as
# as in Shadow's sr_description URDF. Angles in radians (degrees in comments).
# The left hand is derived from this file by mirroring (shadow_e_left.yaml), never copied.
name: shadow_e_right
side: right
prefix: rh_
joints:
  - {name: WRJ2, finger: WR, lower: -0.5236, upper: 0.1745, effort: 10, max_velocity: 2.0}  # -30..10 deg
  - {name: WRJ1, finger: WR, lower: -0.6981, upper: 0.4887, effort: 30, max_velocity: 2.0}  # -40..28 deg
  - {name: FFJ4, finger: FF, lower: -0.3491, upper: 0.3491, effort: 2, max_velocity: 2.0}  # -20..20 deg
  - {name: FFJ3, finger: FF, lower: -0.2618, upper: 1.5708, effort: 2, max_velocity: 2.0}  # -15..90 deg
  - {name: FFJ2, finger: FF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: FFJ1, finger: FF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: MFJ4, finger: MF, lower: -0.3491, upper: 0.3491, effort: 2, max_velocity: 2.0}  # -20..20 deg
  - {name: MFJ3, finger: MF, lower: -0.2618, upper: 1.5708, effort: 2, max_velocity: 2.0}  # -15..90 deg
  - {name: MFJ2, finger: MF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: MFJ1, finger: MF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: RFJ4, finger: RF, lower: -0.3491, upper: 0.3491, effort: 2, max_velocity: 2.0}  # -20..20 deg
  - {name: RFJ3, finger: RF, lower: -0.2618, upper: 1.5708, effort: 2, max_velocity: 2.0}  # -15..90 deg
  - {name: RFJ2, finger: RF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: RFJ1, finger: RF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: LFJ5, finger: LF, lower: 0.0000, upper: 0.7854, effort: 2, max_velocity: 2.0}  # 0..45 deg
  - {name: LFJ4, finger: LF, lower: -0.3491, upper: 0.3491, effort: 2, max_velocity: 2.0}  # -20..20 deg
  - {name: LFJ3, finger: LF, lower: -0.2618, upper: 1.5708, effort: 2, max_velocity: 2.0}  # -15..90 deg
  - {name: LFJ2, finger: LF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: LFJ1, finger: LF, lower: 0.0000, upper: 1.5708, effort: 2, max_velocity: 2.0}  # 0..90 deg
  - {name: THJ5, finger: TH, lower: -1.0472, upper: 1.0472, effort: 5, max_velocity: 4.0}  # -60..60 deg
  - {name: THJ4, finger: TH, lower: 0.0000, upper: 1.2217, effort: 3, max_velocity: 4.0}  # 0..70 deg
  - {name: THJ3, finger: TH, lower: -0.2094, upper: 0.2094, effort: 2, max_velocity: 4.0}  # -12..12 deg
  - {name: THJ2, finger: TH, lower: -0.6981, upper: 0.6981, effort: 2, max_velocity: 2.0}  # -40..40 deg
  - {name: THJ1, finger: TH, lower: -0.2618, upper: 1.5708, effort: 1, max_velocity: 4.0}  # -15..90 deg
# 20 actuators. On FF/MF/RF/LF one motor drives J1+J2 through a tendon, exposed as J0 (0..pi).
# closing: +1 where a larger value flexes the finger towards the palm (used by the fingertip
# force ceiling and adaptive grasping), 0 for abduction/rotation joints.
actuators:
  - {name: WRJ2, joints: [WRJ2], closing: 0}
  - {name: WRJ1, joints: [WRJ1], closing: 0}
  - {name: THJ5, joints: [THJ5], closing: 0}
  - {name: THJ4, joints: [THJ4], closing: 1}
  - {name: THJ3, joints: [THJ3], closing: 0}
  - {name: THJ2, joints: [THJ2], closing: 1}
  - {name: THJ1, joints: [THJ1], closing: 1}
  - {name: FFJ4, joints: [FFJ4], closing: 0}
  - {name: FFJ3, joints: [FFJ3], closing: 1}
  - {name: FFJ0, joints: [FFJ1, FFJ2], closing: 1}
  - {name: MFJ4, joints: [MFJ4], closing: 0}
  - {name: MFJ3, joints: [MFJ3], closing: 1}
  - {name: MFJ0, joints: [MFJ1, MFJ2], closing: 1}
  - {name: RFJ4, joints: [RFJ4], closing: 0}
  - {name: RFJ3, joints: [RFJ3], closing: 1}
  - {name: RFJ0, joints: [RFJ1, RFJ2], closing: 1}
  - {name: LFJ5, joints: [LFJ5], closing: 1}
  - {name: LFJ4, joints: [LFJ4], closing: 0}
  - {name: LFJ3, joints: [LFJ3], closing: 1}
  - {name: LFJ0, joints: [LFJ1, LFJ2], closing: 1}
# Fingertip tactile sensors (BioTac on the thesis's hand), one per finger.
fingers:
  - {name: TH, tip: thdistal}
  - {name: FF, tip: ffdistal}
  - {name: MF, tip: mfdistal}
  - {name: RF, tip: rfdistal}
  - {name: LF, tip: lfdistal}
  - {name: WR, tip: null}
