# Scripted grasp-and-turn on the screw-cap scene (handio demo): from the grasp keyframe the
# fingers re-tighten their grip (the controller starts from the measured pose, which sits short
# of the keyframe's squeezing targets), the wrist deviates (WRJ2) while the thumb rotates and
# the fingers roll the cap the same way. Turns the cap clockwise seen from above.
# Tuned in simulation (backends/mujoco); angles in rad, times normalised to the trial.
scene: screw_cap
frames: 60
rate_hz: 20
adaptive: false
motions:
  - finger: WR
    start: 0.0
    delta: {rh_WRJ2: -0.52}
  - finger: TH
    start: 0.0
    delta: {rh_THJ5: 0.5, rh_THJ4: -0.15, rh_THJ2: 0.16, rh_THJ1: 0.08}
    contact: true
  - finger: FF
    start: 0.0
    delta: {rh_FFJ3: -0.04, rh_FFJ0: 0.1}
    contact: true
  - finger: MF
    start: 0.0
    delta: {rh_MFJ3: 0.1, rh_MFJ0: 0.1}
    contact: true
  - finger: RF
    start: 0.0
    delta: {rh_RFJ3: 0.2, rh_RFJ0: 0.1}
    contact: true
  - finger: LF
    start: 0.0
    delta: {rh_LFJ3: 0.2, rh_LFJ0: 0.1}
    contact: true
