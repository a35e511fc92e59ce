# The learning methods of `handio learn --algo` (handio.learning.methods; unknown keys are refused):
# an optimiser registered in gist.learn (make_optimizer), its keyword settings, and a title line.
# `default` is the method `handio learn` uses without --algo: the one that passes the tasks
# (benchmarks/LEARNING.md has the figures of each method).
default: cma-close
methods:
  # The thesis's settings (§6.3.2, §6.4.1); LSRS uses the same particle count, so its line search
  # alone far exceeds a 4,000-trial budget, as it would have in the thesis. The PSO methods search
  # until the trial budget is spent: the thesis's 4,000 trials are 20 iterations of 200 particles
  # (80 of 50 for the local PSO), and a larger --budget runs more.
  pso:
    optimizer: pso
    title: PSO (the thesis's settings)
    settings: {n_particles: 200, n_iter: null}
  lsrs:
    optimizer: lsrs
    title: LSRS (the thesis's)
    settings: {n_particles: 200, n_iter: 20, n_iter_ls: 5}
  # The same 4,000 trials, searched locally: started around the demonstration and the null motion,
  # asynchronous as Alg. 5 (two particles at a time, one per worker of a 2-core machine),
  # constriction coefficients, and particles that lag a stage behind and stopped rising rejoin the
  # leaders (gist/learn/pso.py).
  pso-local:
    optimizer: pso
    title: PSO local (started at the demonstration, asynchronous, laggards rejoin)
    settings:
      n_particles: 50
      n_iter: null
      w: 0.7298
      phi_p: 1.4962
      phi_c: 1.4962
      cluster_size: 5
      demo_particles: 0
      start_spread: 0.05
      batch: 2
      rejoin: 0.05
  # The same, with trials of the same S_t ranked by how near their failed stage came (of two that
  # miss only the checkpoint's 90 degrees, the one that turned the rod further).
  pso-close:
    optimizer: pso
    title: PSO local, ties of S_t broken by how near the failed stage came
    settings:
      n_particles: 50
      n_iter: null
      w: 0.7298
      phi_p: 1.4962
      phi_c: 1.4962
      cluster_size: 5
      demo_particles: 0
      start_spread: 0.05
      batch: 2
      rejoin: 0.05
      tie_break: true
  cma:
    optimizer: cma
    title: CMA-ES (beyond the thesis)
    settings: {}
  # The same tie-break for CMA-ES's ranking: the method that passes the cylinder, the thinner
  # cylinder and the star prism's stages.
  cma-close:
    optimizer: cma
    title: CMA-ES, ties of S_t broken by how near the failed stage came
    settings: {tie_break: true}
  # cma-close until its best stalls, then BIPOP restarts from the best (gist/learn/restarts.py,
  # docs/learning.md).
  cma-restarts:
    optimizer: cma-restarts
    title: CMA-ES, BIPOP restarts at the best
    settings: {regime: bipop, tie_break: true}
