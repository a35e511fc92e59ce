# Star prism finger gaiting (thesis §6.4.2, Fig. 3.7-3.8, 4.16, 6.21, A.4-A.5): two cycles of the
# four-phase gait of the star prism demonstration (gist/synth.py star_prism): (1) thumb 7, first 5,
# middle 6, ring 5 grip and turn; (2) thumb 6, first 8, middle 2, ring 3 continue; (3) thumb 4,
# first 3, middle 7, ring 6 let go; (4) first 1, middle 4, ring 1 reach for the next indent.
# Written by hand in the manner of Tab. 6.1, with the "finger is going to touch / going to leave"
# criteria of the gait, and the gait's amounts: "each finger reaches the neighbour groove", so a
# cycle turns the five-pointed star by one indent, 72 degrees about its own axis (object.rotation
# is the twist about the prism's axis from its quaternions; a tipping prism does not count as
# turned). Every stage also asks what a person would: the prism stays upright (its axis within
# TILT of where it started), held (at least two fingertips on it at every sample: it hangs below
# the palm with nothing under it but the table) and no fingertip presses harder than the thesis's
# 10 N invalid-contact level (Fig. 6.13). The thesis's learning of this task failed (best S_t
# about 44 of 138).
#
# Amounts, in one place (the criteria below repeat them):
#   one indent per cycle: 72 deg clockwise (as Fig. A.4 says; the caption of Fig. 6.21 says
#     anticlockwise; the shipped plan and the learners have turned it clockwise), tolerance
#     +-12 deg (a sixth of an indent): by the end of cycle 1 the prism has turned 60..84 deg from
#     its start, by the end of cycle 2 132..156;
#   TILT: 20 deg (the shipped cylinder plans, which pass, wobble their rod's axis by up to 18.5);
#   held: at least 2 fingertips; forces: at most 10 N.
name: star_prism_gaiting
description: >-
  Spin a star prism clockwise by finger gaiting, one indent (72 +- 12 degrees about its axis) per
  cycle: the thumb holds through 7-6-4 while the other fingers release and re-touch the indents;
  the prism stays within 5 cm of its start, upright (tilt at most 20 degrees), held by at least
  two fingertips, and no fingertip force exceeds 10 N.
stages:
  - checkpoint: cycle 1, the thumb completes meta motion 7 (grip and turn)
    anchor: {finger: TH, label: 7, occurrence: 0, edge: end}
    end: 0.1637
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      # the trial starts from the grasp ("four fingers pinch the grooves", Fig. 3.7), so the
      # thumb already touches: "going to touch" could never hold here (S_a = 0 for every trial)
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
  - checkpoint: cycle 1, the thumb completes meta motion 6
    anchor: {finger: TH, label: 6, occurrence: 0, edge: end}
    end: 0.2655
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: clockwise}
  - checkpoint: cycle 1, the thumb completes meta motion 4 (fingers let go)
    anchor: {finger: TH, label: 4, occurrence: 0, edge: end}
    end: 0.4071
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact_change, sensor: mujoco, finger: MF, to: leave}
      - {kind: contact_change, sensor: mujoco, finger: RF, to: leave}
  - checkpoint: cycle 1, the ring finger completes meta motion 1 (reaching the next indent)
    anchor: {finger: RF, label: 1, occurrence: 0, edge: end}
    end: 0.4912
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      # cycle 1 done: one indent from the start
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: clockwise, min_angle_deg: 60, max_angle_deg: 84, reference: trial_start}
      - {kind: contact_change, sensor: mujoco, finger: TH, to: leave}
      - {kind: contact_change, sensor: mujoco, finger: MF, to: touch}
      - {kind: contact_change, sensor: mujoco, finger: RF, to: touch}
  - checkpoint: cycle 2, the thumb completes meta motion 7
    anchor: {finger: TH, label: 7, occurrence: 1, edge: end}
    end: 0.6018
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      - {kind: contact_change, sensor: mujoco, finger: TH, to: touch}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
  - checkpoint: cycle 2, the thumb completes meta motion 6
    anchor: {finger: TH, label: 6, occurrence: 1, edge: end}
    end: 0.6991
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: clockwise}
  - checkpoint: cycle 2, the thumb completes meta motion 4
    anchor: {finger: TH, label: 4, occurrence: 1, edge: end}
    end: 0.792
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact_change, sensor: mujoco, finger: MF, to: leave}
      - {kind: contact_change, sensor: mujoco, finger: RF, to: leave}
  - checkpoint: the end of the demonstration
    end: 1.0
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: tilt_within, sensor: mujoco, signal: object.tilt, max_deg: 20}
      - {kind: fingertips_holding, sensor: mujoco, min_fingertips: 2}
      - {kind: forces_within, sensor: mujoco, upper_n: 10}
      # cycle 2 done: two indents from the start
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: clockwise, min_angle_deg: 132, max_angle_deg: 156, reference: trial_start}
      # the middle finger has just let go (the stage before), and reaches the next indent as in
      # cycle 1's fourth stage: "keeps touching" would ask it to touch again within one frame
      - {kind: contact_change, sensor: mujoco, finger: MF, to: touch}
