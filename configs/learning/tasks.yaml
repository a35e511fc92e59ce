# The learning tasks of thesis §6.4 (handio learn TASK, benchmarks/learning.py, the Gymnasium ids):
# cylinder rotation from the screw-cap gist (Tab. 6.1), the thinner cylinder with the same gist
# (Fig. 6.14), star prism gaiting with all fingers (Fig. 6.21).
# Each task: the MuJoCo scene (configs/models/scenes.yaml), its state-action gist script under
# configs/tasks/, the fingers whose meta motions become parameters (Eq. 6.2), the synthetic
# demonstration scenario (gist.synth) that gives the most popular action gist when no recording or
# gist is given, and the trial's N_frame. Read by handio.learning.tasks (unknown keys are refused).
tasks:
  cylinder_rotation:
    scene: cylinder
    script: cylinder_rotation.yaml
    fingers: [TH, FF, MF, RF]
    demo: screw_cap
  thin_cylinder_rotation:
    scene: thin_cylinder
    script: thin_cylinder_rotation.yaml
    fingers: [TH, FF, MF, RF]
    demo: screw_cap
  star_prism_gaiting:
    scene: star_prism
    script: star_prism_gaiting.yaml
    fingers: [TH, FF, MF, RF, LF]
    demo: star_prism
    frames: 120
