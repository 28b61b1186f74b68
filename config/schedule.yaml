# The gain schedule (tslip_vp.gait.schedule), a first part: VP_B at 3 and 4 m/s only
# (between them the gains are interpolated; outside 3-4 m/s and for VP_A it refuses).
# Tuned by `./tslip-vp schedule tune --vp vp_b --speeds 3,4 --generations 22 --popsize 10
# --terrains 8,3,3 --workers 2` in 17 min on 2 busy cores (the 'tuning' section is its
# provenance). NOT the default of any scenario: measured against the per-case gains in
# results/README.md ("The gain schedule, a first part"), it is better at 3.5 and 4 m/s and
# on random terrain, worse at 3 m/s, and no downhill run recovers with it. Use it with
# `./tslip-vp robustness --gains config/schedule.yaml` or `./tslip-vp schedule scenario`.
format: tslip_vp gain schedule 1
vp_b:
  slope_window: 5
  gains:
  - speed: 3.0
    k_y: 0.21515052110648825
    k_xdot0: 0.034179261126607324
    k_xdot: -0.18800093000562135
    k_theta: 0.0038465379344410954
    k_theta_bar: 0.006264682077326167
    k_r: 0.003791262119428561
    k_theta_vp: 0.0716233223590868
    r_vp_offset:
    - 0.07281436455341046
    - -0.24143853633572246
    - 0.0
    theta_vp_offset:
    - -0.074932614777253
    - 0.0913143358778773
    - 0.0
    theta_td_offset:
    - -0.022105667783604708
    - 0.0037892088014063107
    - 0.0
    leg_damping_offset:
    - 4941.935010685442
    - 262.3866515292571
    - 0.0
  - speed: 4.0
    k_y: -0.02474000284501736
    k_xdot0: 0.12077213969809833
    k_xdot: -0.28512565169032233
    k_theta: -0.03487007613170936
    k_theta_bar: 0.07060558345067124
    k_r: 0.0034318665719331896
    k_theta_vp: 0.08718529008543492
    r_vp_offset:
    - -0.18797293502933765
    - 0.10736884887487455
    - 0.0
    theta_vp_offset:
    - 0.013001098878879585
    - -0.015455370689611945
    - 0.0
    theta_td_offset:
    - 0.005325454227404042
    - 0.01376111464151506
    - 0.0
    leg_damping_offset:
    - 1591.001997950316
    - 187.4119080362201
    - 0.0
tuning:
  tool: tslip_vp.gait.schedule_tune (CMA-ES per VP type and speed)
  objective: mean over the training terrains of distribution.score_run (hold 150 steps after the recovery
    point)
  distribution:
    drops:
    - 0.0
    - 0.45
    steps:
    - 1
    - 30
    gaps:
    - 10
    - 40
    downhill:
    - 0.1
    - 0.4
    downhill_steps:
    - 1
    - 10
    counts:
    - - single
      - 8
    - - double
      - 3
    - - downhill
      - 3
  seed: 1
  max_generations: 22
  popsize: 10
  per_speed:
  - vp: vp_b
    speed: 3.0
    cost: 1484.7268505365796
    recovered: 4
    fell: 1
    n: 14
    start_cost: 14089.7738174936
    generations: 22
    wall_s: 576.1884644031525
  - vp: vp_b
    speed: 4.0
    cost: 4232.315087190852
    recovered: 11
    fell: 3
    n: 14
    start_cost: 9932.405429419969
    generations: 22
    wall_s: 458.9372477531433
  wall_s: 1035.9575123786926
  workers: 2 local processes
  tslip_vp: 0.1.0
  git_revision: 6a19100c4242f9e1bcf6d8ead3bc9a2318eaa567
  python: 3.11.7
  numpy: 2.4.6
  numba: 0.68.1
  cma: 4.6.0
