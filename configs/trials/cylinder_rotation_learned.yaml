# Learned cylinder rotation (handio learn cylinder_rotation, incremental PSO, 20 x 200 = 4,000
# trials, seed 2; benchmarks/learning.py): the best of three seeds, S_t 22.29 of 41, on the
# pencil-roll scene (configs/models/scene_cylinder.xml: a 14 mm rod on a stand, rolled about its
# own axis under the fingertips). It passes stage 1 of Tab. 6.1 (within 5 cm, four fingers in
# contact until the ring finger starts meta motion 1) and fails stage 2. The scene can pass all
# three stages (a designed trial does, S_t 41: the middle and ring fingers' MCP flexion rolls
# the rod about 98 degrees while the thumb gives way a little and the first finger barely moves),
# but that region of the gist's box is narrow and 4,000 PSO trials did not find it.
# Replay: handio sim cylinder --play configs/trials/cylinder_rotation_learned.yaml
scene: cylinder
frames: 60
rate_hz: 20.0
adaptive: true
motions:
- finger: MF
  start: 0.5477936245351975
  delta:
    MFJ4: -0.05797910602177594
    MFJ3: 0.20162336335223408
    MFJ0: 0.5408420251083643
  contact: true
- finger: TH
  start: 0.7656942633611556
  delta:
    THJ5: -0.7205656916838998
    THJ4: 0.01160757618012001
    THJ3: 0.12464165786137338
    THJ2: 0.1658933809486084
    THJ1: 0.4393949172071696
  contact: true
- finger: FF
  start: 0.7314838935213529
  delta:
    FFJ4: -0.21821781076211527
    FFJ3: 0.18708766700174534
    FFJ0: 0.9237047767600479
  contact: true
- finger: RF
  start: 0.4846036752670711
  delta:
    RFJ4: 0.1678784530535084
    RFJ3: 0.23281622677595312
    RFJ0: 0.8349940149015196
  contact: true
- finger: RF
  start: 0.759280068915547
  delta: {}
  contact: true
- finger: RF
  start: 0.759280068915547
  delta:
    RFJ4: 0.1568941691340892
    RFJ3: 0.1415525387188101
    RFJ0: -0.867083463148611
  contact: true
- finger: TH
  start: 0.7656942633611556
  delta:
    THJ5: -0.5466342465398605
    THJ4: -0.6275858483490457
    THJ3: -0.1173877627854483
    THJ2: 0.07153140770515419
    THJ1: 0.2904994551714213
  contact: true
- finger: MF
  start: 0.7731617463139839
  delta:
    MFJ4: 0.011990296225737673
    MFJ3: 0.12705595994185384
    MFJ0: -0.648281928872969
  contact: true
- finger: FF
  start: 0.7314838935213529
  delta:
    FFJ4: 0.23959627068120448
    FFJ3: 0.13263132543098707
    FFJ0: 0.6978913210935179
  contact: true
