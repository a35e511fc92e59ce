# Learned cylinder rotation (handio learn cylinder_rotation --algo cma, incremental CMA-ES,
# seed 0; benchmarks/learning.py): every stage of Tab. 6.1 passed (S_t 41 of 41) after 3,124
# trials. On the pencil-roll scene (configs/models/scene_cylinder.xml: a 14 mm rod on a stand,
# rolled about its own axis under the fingertips) the rod turns steadily to 97 degrees by the
# second checkpoint, stays within 5 cm, and all four fingertips touch it at every frame. The
# later stages' joint changes grew from the null motion (gist/learn/cmaes.py, grow_from). It was
# learned before CMA-ES kept its strategy across a passed stage that adds no dimension; with that
# rule seed 0 passed after 2,676 trials with a plan that turns 91.6 degrees by the checkpoint, and
# after 1,340 under the MuJoCo, cma and NumPy of 2026-12-18 (benchmarks/LEARNING.md). This file
# keeps the earlier plan for its wider margin over the 90 degrees.
# Replay: handio sim cylinder --play configs/trials/cylinder_rotation_learned.yaml
scene: cylinder
frames: 60
rate_hz: 20.0
adaptive: true
motions:
- finger: MF
  start: 0.4600056473452319
  delta:
    MFJ4: 0.13534024632319697
    MFJ3: 0.1605138523114873
    MFJ0: 0.30502139023987745
  contact: true
- finger: TH
  start: 0.9404013747505435
  delta:
    THJ5: -0.12008032168348981
    THJ4: 0.018980797909751428
    THJ3: 0.16111488216078035
    THJ2: 0.2292763204904701
    THJ1: 0.08909874432610285
  contact: true
- finger: FF
  start: 0.45144096869012007
  delta:
    FFJ4: -0.09480314747746615
    FFJ3: 0.06900904349259773
    FFJ0: 0.033141623906851
  contact: true
- finger: RF
  start: 0.5071424104594876
  delta:
    RFJ4: 0.03021213868761612
    RFJ3: 0.20441918119414343
    RFJ0: 0.3632363786121769
  contact: true
- finger: RF
  start: 0.7056184295629037
  delta: {}
  contact: true
- finger: RF
  start: 0.7056184295629037
  delta:
    RFJ4: 0.026483098806425347
    RFJ3: 0.09896368518818525
    RFJ0: -0.00010185525093886483
  contact: true
- finger: TH
  start: 0.9830337068633592
  delta:
    THJ5: -0.03754590347972009
    THJ4: -0.3968600747046056
    THJ3: -0.024192719238609772
    THJ2: 0.02279335984244194
    THJ1: 0.014495873603585232
  contact: true
- finger: MF
  start: 0.9968523636884351
  delta:
    MFJ4: 0.10625311866355208
    MFJ3: 0.00030575236469596094
    MFJ0: -0.020594827903241075
  contact: true
- finger: FF
  start: 0.966317845118984
  delta:
    FFJ4: 0.0427373891601915
    FFJ3: 0.035916282413445286
    FFJ0: 0.036262237184148026
  contact: true
