# Learned thinner-cylinder rotation (the local PSO with ties broken by closeness, --algo
# pso-close, seed 2), started from the cylinder's learned plan: handio learn
# thin_cylinder_rotation --algo pso-close --seed 2 --start
# configs/trials/cylinder_rotation_learned.yaml --out RUN (python benchmarks/learning.py --task
# thin_cylinder_rotation --algos pso-close --seeds 2 --start ... --stop-when-passed gives the same
# run). Every stage of configs/tasks/thin_cylinder_rotation.yaml passed (S_t 41 of 41) after 846
# trials. Replayed on the thinner cylinder (a 12 mm rod), the rod turns 92.2 degrees by the
# second checkpoint (103.5 by the end), moves at most 0.8 cm, and the four fingertips' forces stay
# within 0.10..3.9 N at every frame (the task's window is 0.05..10 N).
# Replay: handio sim thin_cylinder --play configs/trials/thin_cylinder_rotation_learned.yaml
scene: thin_cylinder
frames: 60
rate_hz: 20.0
adaptive: true
motions:
- finger: MF
  start: 0.40002734341885743
  delta:
    MFJ4: 0.12811820640483124
    MFJ3: 0.12514756972963456
    MFJ0: 0.27509311667194775
  contact: true
- finger: TH
  start: 0.8863582967074869
  delta:
    THJ5: -0.13768341601880102
    THJ4: 0.01698319734231242
    THJ3: 0.1638532363006497
    THJ2: 0.24091385280492017
    THJ1: 0.04537679620010519
  contact: true
- finger: FF
  start: 0.4503517806303309
  delta:
    FFJ4: -0.08278035799455853
    FFJ3: 0.06782097922361209
    FFJ0: 0.0
  contact: true
- finger: RF
  start: 0.4791857043403913
  delta:
    RFJ4: 0.009444520935033073
    RFJ3: 0.19323082030521413
    RFJ0: 0.36886301155920675
  contact: true
- finger: RF
  start: 0.6484292928276633
  delta: {}
  contact: true
- finger: RF
  start: 0.6867669000663389
  delta:
    RFJ4: 0.032229594951857156
    RFJ3: 0.10263830713408494
    RFJ0: -0.0704086300798463
  contact: true
- finger: TH
  start: 0.9999999999999999
  delta:
    THJ5: -0.0048562394224025696
    THJ4: -0.32371185978249584
    THJ3: -0.040167544536941026
    THJ2: 0.02570864840116735
    THJ1: 0.0
  contact: true
- finger: MF
  start: 0.9946137841528452
  delta:
    MFJ4: 0.14285504163421864
    MFJ3: 0.004443442299862118
    MFJ0: 0.0
  contact: true
- finger: FF
  start: 0.9493738665614477
  delta:
    FFJ4: 0.031519069373616704
    FFJ3: 0.024699500380269482
    FFJ0: 0.013111353601488997
  contact: true
