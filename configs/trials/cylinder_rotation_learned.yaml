# Learned cylinder rotation (handio learn cylinder_rotation, incremental PSO, 20 x 200 = 4,000
# trials, seed 1; benchmarks/learning.py): the best of three seeds, S_t 22.11 of 41.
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
  start: 0.6397226397806324
  delta:
    MFJ4: -0.1509068018610137
    MFJ3: 0.3519608078948077
    MFJ0: 0.8131345454534533
  contact: true
- finger: TH
  start: 0.6117942853113459
  delta:
    THJ5: -0.6489374679119281
    THJ4: 0.012078024294498975
    THJ3: 0.09560733237545244
    THJ2: 0.19069233462158958
    THJ1: 0.496933857224702
  contact: true
- finger: FF
  start: 0.4350580526666329
  delta:
    FFJ4: -0.19501549233834892
    FFJ3: 0.27817618198108635
    FFJ0: 0.9898794853986352
  contact: true
- finger: RF
  start: 0.7215252698792207
  delta:
    RFJ4: 0.20660939593108338
    RFJ3: 0.21180617579890781
    RFJ0: 1.1661802429352481
  contact: true
- finger: RF
  start: 0.7215252698792207
  delta: {}
  contact: true
- finger: RF
  start: 0.7215252698792207
  delta:
    RFJ4: 0.1531812564437417
    RFJ3: 0.2042037616443036
    RFJ0: -0.8545328897759791
  contact: true
- finger: TH
  start: 0.7252070130288756
  delta:
    THJ5: -0.5744307893646695
    THJ4: -0.24660490566833015
    THJ3: -0.27279122303622055
    THJ2: 0.05903626515502637
    THJ1: 0.4520445587181189
  contact: true
- finger: MF
  start: 0.6397226397806324
  delta:
    MFJ4: -0.14035239147841075
    MFJ3: 0.1288993308011973
    MFJ0: -0.5424186773288621
  contact: true
- finger: FF
  start: 0.5754488722475983
  delta:
    FFJ4: 0.28489469039134074
    FFJ3: 0.156596762240244
    FFJ0: 0.37361426755572613
  contact: true
