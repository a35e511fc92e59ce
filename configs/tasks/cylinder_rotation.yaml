# Cylinder rotation: the state gist of thesis Tab. 6.1 ("Action gist paired state gist definition
# to rotate a cylinder"), written by hand as the thesis did ("we manually define the state gist").
# The action gist is the popular screw-cap demonstration (Fig. 6.8); the three checking moments are
# anchored to its meta motions, and `end` holds their normalised times on the synthetic screw-cap
# timeline (grasp, twist, release) until `StateActionGist.resolve(action_gist)` places them on the
# chosen gist. Signals: see handio/recording/trials.py (object pose and fingertip forces from the simulator).
name: cylinder_rotation
description: >-
  Rotate a cylinder held by the thumb, first, middle and ring fingers by 90 degrees without
  letting it move more than 5 cm from where it started (Tab. 6.1).
stages:
  - checkpoint: the ring finger is about to start meta motion 1
    anchor: {finger: RF, label: 1, edge: start}
    end: 0.53   # resolved on the most popular synthetic screw-cap gist (handio learn)
    criteria:
      # "The cylinder does not move more than 5 cm away from the original position"
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      # "4 fingers keep contact to the cylinder" (Fig. 6.13: any force above 0 counts)
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact, sensor: mujoco, finger: FF, touching: true}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
      - {kind: contact, sensor: mujoco, finger: RF, touching: true}
  - checkpoint: the middle finger completes meta motion 2
    anchor: {finger: MF, label: 2, edge: end}
    end: 0.988  # likewise
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact, sensor: mujoco, finger: FF, touching: true}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
      - {kind: contact, sensor: mujoco, finger: RF, touching: true}
      # "the cylinder is rotated by 90 degrees": Tab. 6.1 names no direction; §6.4.1 turns it as the
      # demonstration turns the screw cap, anticlockwise (Fig. 6.10-6.11; screw_cap.yaml)
      - {kind: rotation, sensor: mujoco, signal: object.rotation, direction: anticlockwise, min_angle_deg: 90}
  - checkpoint: the thumb and the first finger complete meta motion 5 and 7
    # the later of the two ends
    anchor: [{finger: TH, label: 7, edge: end}, {finger: FF, label: 5, edge: end}]
    end: 1.0
    criteria:
      - {kind: position_within, sensor: mujoco, signal: object.position, radius: 0.05, reference: trial_start}
      - {kind: contact, sensor: mujoco, finger: TH, touching: true}
      - {kind: contact, sensor: mujoco, finger: FF, touching: true}
      - {kind: contact, sensor: mujoco, finger: MF, touching: true}
      - {kind: contact, sensor: mujoco, finger: RF, touching: true}
