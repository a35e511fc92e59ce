# Learned star prism gaiting (incremental CMA-ES with ties broken by closeness, --algo cma-close,
# seed 0; python benchmarks/learning.py --task star_prism_gaiting --algos cma-close --seeds 0
# --budget 24000 --stop-when-passed, 1,842 s on 2 workers): every stage
# of configs/tasks/star_prism_gaiting.yaml passed (S_t 200 of 200, d_m = 199) after 23,357
# trials. Over the two gait cycles the thumb holds while the middle and ring fingers let go,
# then they touch the prism while the thumb lets go, and the thumb touches again. Replayed, the
# prism turns 17 degrees clockwise in the first cycle, turns back 13 while the fingers change
# their grip (the task checks the direction only in the two turning stages), and ends 38.6
# degrees clockwise of its start, never more than 3.9 cm from where it started.
# Replay: handio sim star_prism --play configs/trials/star_prism_gaiting_learned.yaml
scene: star_prism
frames: 120
rate_hz: 20.0
adaptive: true
motions:
- finger: LF
  start: 0.1923372922473977
  delta:
    LFJ5: 0.0
    LFJ4: -0.08231557337705392
    LFJ3: -0.14591151508933908
    LFJ0: 0.2785236615938612
  contact: null
- finger: LF
  start: 0.1923372922473977
  delta: {}
  contact: null
- finger: TH
  start: 0.45392006692177517
  delta:
    THJ5: -0.179935231541833
    THJ4: -0.10104121041897995
    THJ3: -0.07882331804217499
    THJ2: 0.13809902928222495
    THJ1: 0.00040484332337348077
  contact: null
- finger: FF
  start: 0.16862634203210738
  delta:
    FFJ4: 0.1709911383090545
    FFJ3: 0.14722789965824584
    FFJ0: 1.2629300265496635
  contact: null
- finger: MF
  start: 0.6220461111779442
  delta:
    MFJ4: 0.13444142923268992
    MFJ3: 0.00015339026470660998
    MFJ0: 0.7069742856567653
  contact: null
- finger: RF
  start: 0.33143241275978425
  delta:
    RFJ4: 0.030385545737878664
    RFJ3: 0.08709521507681074
    RFJ0: 0.023524358837888625
  contact: null
- finger: MF
  start: 0.7499890592967228
  delta:
    MFJ4: -0.08302315224327306
    MFJ3: 0.2807880807816904
    MFJ0: -0.19107757156634708
  contact: null
- finger: RF
  start: 0.33143241275978425
  delta:
    RFJ4: -0.19890132638403224
    RFJ3: -0.3478380420169873
    RFJ0: -1.069765362411356
  contact: null
- finger: TH
  start: 0.45392006692177517
  delta:
    THJ5: -0.5089331498815203
    THJ4: 0.1274326882417019
    THJ3: 0.19823145872797915
    THJ2: 0.006736855791309769
    THJ1: 0.22151466894379013
  contact: null
- finger: FF
  start: 0.16862634203210738
  delta:
    FFJ4: 0.06763844863861644
    FFJ3: -0.6243320010960194
    FFJ0: 0.13536274782369548
  contact: null
- finger: LF
  start: 0.1923372922473977
  delta:
    LFJ5: 0.0
    LFJ4: 0.15521073753204037
    LFJ3: 0.4066101609141613
    LFJ0: 0.20077863985450978
  contact: null
- finger: LF
  start: 0.40374514629208097
  delta:
    LFJ5: 0.0
    LFJ4: 0.2686913784814681
    LFJ3: -0.6473496707005403
    LFJ0: -0.047140053156339956
  contact: null
- finger: TH
  start: 0.45392006692177517
  delta:
    THJ5: 0.5789817015536742
    THJ4: -0.14915828070260195
    THJ3: -1.0882765541786465e-05
    THJ2: -0.3687866609772352
    THJ1: -0.2528812701820705
  contact: null
- finger: FF
  start: 0.5323626193480279
  delta:
    FFJ4: -0.01541518900600769
    FFJ3: -1.1838949759935442
    FFJ0: -0.003157406968528065
  contact: null
- finger: MF
  start: 0.7499890592967228
  delta:
    MFJ4: -0.34881612872937573
    MFJ3: -1.2856228546918038
    MFJ0: 1.8809388234610283
  contact: null
- finger: RF
  start: 0.33143241275978425
  delta:
    RFJ4: -0.13203333948830026
    RFJ3: 0.054770063105102386
    RFJ0: 1.4863000225473846
  contact: null
- finger: LF
  start: 0.40374514629208097
  delta: {}
  contact: null
- finger: FF
  start: 0.9545536419835631
  delta:
    FFJ4: -0.6060792168131071
    FFJ3: 0.2910167587040234
    FFJ0: -0.10344117693875854
  contact: null
- finger: MF
  start: 0.7499890592967228
  delta:
    MFJ4: -0.1927974800652992
    MFJ3: -0.4136055625902716
    MFJ0: -0.3473691015929199
  contact: null
- finger: RF
  start: 0.37455259308133415
  delta:
    RFJ4: -0.08000216232112756
    RFJ3: 0.0696265308621331
    RFJ0: -0.5423094391249748
  contact: null
- finger: TH
  start: 0.45392006692177517
  delta:
    THJ5: 0.5762757184135601
    THJ4: 0.11480326260716303
    THJ3: 0.06598864509770841
    THJ2: -0.22499104843330803
    THJ1: -0.14911021165838007
  contact: null
- finger: TH
  start: 0.5790299627188419
  delta: {}
  contact: null
- finger: RF
  start: 0.37455259308133415
  delta:
    RFJ4: 0.33170207923739203
    RFJ3: 0.016703329811707825
    RFJ0: -0.011498879539305507
  contact: null
- finger: FF
  start: 0.9545536419835631
  delta:
    FFJ4: 0.0024686963579663504
    FFJ3: 0.11537522122070372
    FFJ0: 0.45710129740505295
  contact: null
- finger: MF
  start: 0.7499890592967228
  delta:
    MFJ4: 0.05052969615989933
    MFJ3: 1.231203358296374
    MFJ0: 0.022309032882218766
  contact: null
- finger: RF
  start: 0.37455259308133415
  delta:
    RFJ4: 0.08173100767227914
    RFJ3: 0.04285604608599067
    RFJ0: 1.723615495349899
  contact: null
- finger: TH
  start: 0.5790299627188419
  delta:
    THJ5: -0.11498034099066134
    THJ4: -0.14967436713342708
    THJ3: -0.022796150401239074
    THJ2: 0.1348557733838007
    THJ1: 0.4436823507591829
  contact: null
- finger: RF
  start: 0.873709882051579
  delta:
    RFJ4: -0.16007178789472193
    RFJ3: -0.0006694134052172007
    RFJ0: -0.0352900172545223
  contact: null
- finger: TH
  start: 0.874636329296295
  delta:
    THJ5: -0.7157928478661645
    THJ4: 0.18659528116138818
    THJ3: 0.019404026904401475
    THJ2: 0.0
    THJ1: 0.6139273243980027
  contact: null
- finger: FF
  start: 0.9545536419835631
  delta:
    FFJ4: 0.019616703155214202
    FFJ3: -0.13333996391617164
    FFJ0: 0.5018068565724211
  contact: null
- finger: MF
  start: 0.9780513697231888
  delta:
    MFJ4: -0.09194787875584476
    MFJ3: 0.022261733834826866
    MFJ0: -1.0838862219493004
  contact: null
- finger: TH
  start: 0.874636329296295
  delta:
    THJ5: 0.31883762852940684
    THJ4: -0.2872764696093567
    THJ3: -0.133352393955143
    THJ2: -0.006751978000739012
    THJ1: -0.0026572551235064523
  contact: null
- finger: MF
  start: 0.9780513697231888
  delta:
    MFJ4: 0.3432565889079215
    MFJ3: -1.6518920145971479
    MFJ0: 0.7375582048903145
  contact: null
- finger: RF
  start: 0.873709882051579
  delta:
    RFJ4: -0.22784164670291096
    RFJ3: 0.04881454844649749
    RFJ0: 0.07721833237124337
  contact: null
- finger: FF
  start: 0.9545536419835631
  delta:
    FFJ4: -0.018031508256233897
    FFJ3: -0.046072685568156246
    FFJ0: -1.5507848040707553
  contact: null
- finger: TH
  start: 0.874636329296295
  delta: {}
  contact: null
- finger: MF
  start: 0.9780513697231888
  delta:
    MFJ4: -0.18422066112153532
    MFJ3: -0.18935071576265983
    MFJ0: -0.6299198214326942
  contact: null
- finger: RF
  start: 0.9820272640248772
  delta:
    RFJ4: -0.15424094306289904
    RFJ3: 2.4039777391403747e-05
    RFJ0: -0.08886113953722474
  contact: null
- finger: FF
  start: 0.9545536419835631
  delta:
    FFJ4: -0.13165895453477333
    FFJ3: 0.011986012098829763
    FFJ0: -0.444864004218853
  contact: null
- finger: TH
  start: 0.8955551310398655
  delta:
    THJ5: 0.3149328028017169
    THJ4: -0.29435398432683946
    THJ3: -0.08046259937828018
    THJ2: 0.25498203503403244
    THJ1: 0.00487769416668224
  contact: null
- finger: FF
  start: 0.9545536419835631
  delta: {}
  contact: null
- finger: TH
  start: 0.9584141551349545
  delta: {}
  contact: null
- finger: RF
  start: 0.9820272640248772
  delta: {}
  contact: null
