# Learned cylinder rotation (handio learn cylinder_rotation, incremental PSO, 20 x 200 = 4,000
# trials, seed 2; benchmarks/learning.py): the best of three seeds, S_t 22.14 of 41.
# It passes stage 1 of Tab. 6.1 (within 5 cm, four fingers in contact until the ring finger
# starts meta motion 1) and fails stage 2: the cylinder does not turn 90 degrees while all four
# fingertips stay on it. In this grasp (cylinder upright under the palm, FF/MF/RF on one side)
# only FF/MF/RF J4 move those tips tangentially (0 -> 0.349 rad, about 3 cm), and designed
# one-stroke turns reach about 30 degrees with four contacts; random trials inside the gist
# bounds, 17 degrees. Replay: handio sim cylinder --play configs/trials/cylinder_rotation_learned.yaml
scene: cylinder
frames: 60
rate_hz: 20.0
adaptive: true
motions:
- finger: MF
  start: 0.6381451848043781
  delta:
    MFJ4: -0.12758208343154628
    MFJ3: 0.21080388121894011
    MFJ0: 1.0360341822243757
  contact: true
- finger: TH
  start: 0.6999320735219547
  delta:
    THJ5: -0.43552605297468305
    THJ4: 0.010145155640458588
    THJ3: 0.1254826662502803
    THJ2: 0.3133967782518415
    THJ1: 0.54590127592288
  contact: true
- finger: FF
  start: 0.48857714578394607
  delta:
    FFJ4: -0.26351792280525727
    FFJ3: 0.17160223403783514
    FFJ0: 0.8034883006246581
  contact: true
- finger: RF
  start: 0.7068248195163327
  delta:
    RFJ4: 0.18652336179694473
    RFJ3: 0.3960249359946079
    RFJ0: 0.9660127737614197
  contact: true
- finger: RF
  start: 0.7068248195163327
  delta: {}
  contact: true
- finger: RF
  start: 0.7068248195163327
  delta:
    RFJ4: 0.11170546313066454
    RFJ3: 0.09001455036929756
    RFJ0: -0.5302416410993828
  contact: true
- finger: TH
  start: 0.6999320735219547
  delta:
    THJ5: -0.9241916277099971
    THJ4: -0.3921175913974522
    THJ3: -0.11017161249726297
    THJ2: 0.09210817771117018
    THJ1: 0.2774698435492782
  contact: true
- finger: MF
  start: 0.6381451848043781
  delta:
    MFJ4: -0.080753942505294
    MFJ3: 0.13262438446360356
    MFJ0: -0.7305400929943653
  contact: true
- finger: FF
  start: 0.48857714578394607
  delta:
    FFJ4: 0.19116673885659813
    FFJ3: 0.15320238613296677
    FFJ0: 0.5224101735055607
  contact: true
