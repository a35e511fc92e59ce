# Screw-cap unscrewing (thesis Fig. 3.9-3.10, the demonstration behind Tab. 6.1): grasp, twist with
# the common motions thumb 7, first 5, middle 2, ring 1 while all four touch the cap, release.
# Written by hand in the manner of Tab. 6.1. The cap turns on a hinge, so object.rotation is its
# joint angle (handio/recording/trials.py); unscrewing is anticlockwise seen from above the cap (+z).
name: screw_cap
description: >-
  Unscrew a bottle cap by at least 45 degrees with the thumb, first, middle and ring fingers,
  then let go of it.
stages:
  - checkpoint: the fingers have closed on the cap (ring finger about to start meta motion 1)
    anchor: {finger: RF, label: 1, edge: start}
    end: 0.35
    criteria:
      - {kind: contact_change, sensor: mujoco, finger: TH, to: touch}
      - {kind: contact_change, sensor: mujoco, finger: FF, to: touch}
      - {kind: contact_change, sensor: mujoco, finger: MF, to: touch}
      - {kind: contact_change, sensor: mujoco, finger: RF, to: touch}
  - checkpoint: the thumb completes meta motion 7 (the twist)
    anchor: {finger: TH, label: 7, edge: end}
    end: 0.7
    criteria:
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact, sensor: mujoco, finger: FF, touching: true}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
      - {kind: contact, sensor: mujoco, finger: RF, touching: true}
      - {kind: contact_force, sensor: mujoco, finger: TH, lower: 0.0, upper: 10.0}
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: anticlockwise, min_angle_deg: 45}
  - checkpoint: the end of the release
    end: 1.0
    criteria:
      - {kind: orientation_kept, sensor: mujoco, signal: object.rotation, threshold_deg: 10}
      - {kind: contact_change, sensor: mujoco, finger: TH, to: leave}
      - {kind: contact_change, sensor: mujoco, finger: FF, to: leave}
