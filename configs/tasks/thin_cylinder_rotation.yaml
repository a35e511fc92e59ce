# Thinner cylinder rotation (thesis §6.4.1: "a thinner cylinder with 40 iterations also worked"):
# Tab. 6.1's stages and criteria, with the contact criteria redesigned as the thesis asks after
# Fig. 6.13 ("both higher than a value and lower than another value"): simulated contacts above
# 10 N are invalid on the real robot, so each fingertip's force must stay within 0.05..10 N.
# Checking moments as in cylinder_rotation.yaml (anchored to the screw-cap gist of Fig. 6.8).
name: thin_cylinder_rotation
description: >-
  Rotate a thinner cylinder by 90 degrees with four fingers, keeping it within 5 cm of its start
  and every fingertip force within 0.05..10 N.
stages:
  - checkpoint: the ring finger is about to start meta motion 1
    anchor: {finger: RF, label: 1, edge: start}
    end: 0.53   # resolved on the most popular synthetic screw-cap gist (handio learn)
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact_force, sensor: mujoco, finger: TH, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: FF, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: MF, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: RF, lower: 0.05, upper: 10.0}
  - checkpoint: the middle finger completes meta motion 2
    anchor: {finger: MF, label: 2, edge: end}
    end: 0.988  # likewise
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact_force, sensor: mujoco, finger: TH, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: FF, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: MF, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: RF, lower: 0.05, upper: 10.0}
      # turned as the demonstration turns the screw cap, anticlockwise (§6.4.1; cylinder_rotation.yaml)
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: anticlockwise, min_angle_deg: 90}
  - checkpoint: the thumb and the first finger complete meta motion 5 and 7
    # the later of the two ends
    anchor: [{finger: TH, label: 7, edge: end}, {finger: FF, label: 5, edge: end}]
    end: 1.0
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact_force, sensor: mujoco, finger: TH, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: FF, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: MF, lower: 0.05, upper: 10.0}
      - {kind: contact_force, sensor: mujoco, finger: RF, lower: 0.05, upper: 10.0}
