# Cylinder rotation (Tab. 6.1) designed by hand, not learned: the middle and ring fingers' MCP
# flexion rolls the rod towards the thumb, which gives way; the first finger flexes a little.
# Every change stays inside the one-sided bounds of the screw-cap gist's meta motions. It shows
# that the task is physically feasible in this scene: it passes all three stages (98 deg with
# TH, FF, MF, RF in contact). benchmarks/task_feasibility.py measures how narrow the passing set
# around it is (README, "Benchmarks").
scene: cylinder
frames: 60
rate_hz: 20.0
adaptive: true
motions:
- finger: MF
  start: 0.5464115205864171
  delta:
    MFJ4: 0.0
    MFJ3: 0.07446029740291044
    MFJ0: 0.08217172452288311
  contact: true
- finger: TH
  start: 0.53
  delta:
    THJ5: -0.1
    THJ4: 0.0
    THJ3: 0.01909299522980061
    THJ2: 0.013373201718060444
    THJ1: 0.03239662003018535
  contact: true
- finger: FF
  start: 0.44224504808652976
  delta:
    FFJ4: 0.0
    FFJ3: 0.046434515053378665
    FFJ0: 0.01030163606630895
  contact: true
- finger: RF
  start: 0.5113177430615737
  delta:
    RFJ4: 0.0
    RFJ3: 0.1879113690313604
    RFJ0: 0.28766830166047075
  contact: true
- finger: RF
  start: 0.9033539404185383
  delta: {}
  contact: true
- finger: RF
  start: 0.9033539404185383
  delta:
    RFJ4: 0.0
    RFJ3: 0.2805834101679643
    RFJ0: -0.05280166491692232
  contact: true
- finger: TH
  start: 0.8017844416721972
  delta:
    THJ5: -0.07432953568576026
    THJ4: 0.0
    THJ3: 0.0
    THJ2: 0.0
    THJ1: 0.0697756292195079
  contact: true
- finger: MF
  start: 0.7726686407941841
  delta:
    MFJ4: 0.03887274883164901
    MFJ3: 0.23
    MFJ0: 0.0
  contact: true
- finger: FF
  start: 0.8474263328748578
  delta:
    FFJ4: 0.0
    FFJ3: 0.021135332720927883
    FFJ0: 0.0
  contact: true
