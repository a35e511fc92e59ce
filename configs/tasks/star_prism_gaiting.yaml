# Star prism finger gaiting (thesis §6.4, Fig. 3.7-3.8, 4.16, A.5): two cycles of the four-phase
# gait of the star prism demonstration (gist/synth.py star_prism): (1) thumb 7, first 5, middle 6,
# ring 5 grip and turn; (2) thumb 6, first 8, middle 2, ring 3 continue; (3) thumb 4, first 3,
# middle 7, ring 6 let go; (4) first 1, middle 4, ring 1 reach for the next indent. Written by
# hand in the manner of Tab. 6.1, with the "finger is going to touch / going to leave" criteria
# of the gait. The thesis's learning of this task failed (best S_t about 44 of 138).
name: star_prism_gaiting
description: >-
  Spin a star prism clockwise by finger gaiting: the thumb holds through 7-6-4 while the other
  fingers release and re-touch the indents; the prism stays within 5 cm of its start.
stages:
  - checkpoint: cycle 1, the thumb completes meta motion 7 (grip and turn)
    anchor: {finger: TH, label: 7, occurrence: 0, edge: end}
    end: 0.1637
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      # the trial starts from the grasp ("four fingers pinch the grooves", Fig. 3.7), so the
      # thumb already touches: "going to touch" could never hold here (S_a = 0 for every trial)
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
  - checkpoint: cycle 1, the thumb completes meta motion 6
    anchor: {finger: TH, label: 6, occurrence: 0, edge: end}
    end: 0.2655
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: clockwise}
  - checkpoint: cycle 1, the thumb completes meta motion 4 (fingers let go)
    anchor: {finger: TH, label: 4, occurrence: 0, edge: end}
    end: 0.4071
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact_change, sensor: mujoco, finger: MF, to: leave}
      - {kind: contact_change, sensor: mujoco, finger: RF, to: leave}
  - checkpoint: cycle 1, the ring finger completes meta motion 1 (reaching the next indent)
    anchor: {finger: RF, label: 1, occurrence: 0, edge: end}
    end: 0.4912
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact_change, sensor: mujoco, finger: TH, to: leave}
      - {kind: contact_change, sensor: mujoco, finger: MF, to: touch}
      - {kind: contact_change, sensor: mujoco, finger: RF, to: touch}
  - checkpoint: cycle 2, the thumb completes meta motion 7
    anchor: {finger: TH, label: 7, occurrence: 1, edge: end}
    end: 0.6018
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact_change, sensor: mujoco, finger: TH, to: touch}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
  - checkpoint: cycle 2, the thumb completes meta motion 6
    anchor: {finger: TH, label: 6, occurrence: 1, edge: end}
    end: 0.6991
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: clockwise}
  - checkpoint: cycle 2, the thumb completes meta motion 4
    anchor: {finger: TH, label: 4, occurrence: 1, edge: end}
    end: 0.792
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact_change, sensor: mujoco, finger: MF, to: leave}
      - {kind: contact_change, sensor: mujoco, finger: RF, to: leave}
  - checkpoint: the end of the demonstration
    end: 1.0
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      # the middle finger has just let go (the stage before), and reaches the next indent as in
      # cycle 1's fourth stage: "keeps touching" would ask it to touch again within one frame
      - {kind: contact_change, sensor: mujoco, finger: MF, to: touch}
