# The gain schedule (tslip_vp.gait.schedule): one gain set per VP type and speed
# serving every ground drop; between the speeds the gains are interpolated.
# Each VP section's provenance is tuning.<vp> (VP_B: ./tslip-vp schedule design --vp
# vp_b --slope consecutive). The default of NO scenario: results/README.md ("The gain
# schedule") says why, measured. Use: ./tslip-vp robustness --gains <this file>,
# ./tslip-vp schedule scenario, ./tslip-vp schedule validate.
format: tslip_vp gain schedule 2
vp_b:
  slope_window: 5
  slope_estimate: consecutive
  gains:
  - speed: 2.0
    k_y: 0.1225638514440482
    k_xdot0: 0.01513234342023143
    k_xdot: -0.31734800145313175
    k_theta: -0.00879061793028508
    k_theta_bar: 0.020928431705440387
    k_r: 0.06509358649874349
    k_theta_vp: 0.06178954362880281
    r_vp_offset:
    - -0.6617148979770319
    - 1.8055462155018063
    - -1.1144625579375853
    theta_vp_offset:
    - 0.027219723901555238
    - -0.018473435166853097
    - -0.00601567351162776
    theta_td_offset:
    - 0.02412752688533514
    - -0.022541885230880753
    - -0.0002741628554264118
    leg_damping_offset:
    - 46816.834042242874
    - -66145.0313387596
    - 30142.5365350512
    theta_td_slope_offset:
    - 0.25554421648109127
    - -0.28957194183139157
    - 0.12406423906690198
  - speed: 3.0
    k_y: 0.07842354594367253
    k_xdot0: 0.04833498323359668
    k_xdot: -0.19959255200848372
    k_theta: 1.4035959417879606e-06
    k_theta_bar: 0.014954911273588872
    k_r: 0.01762792529498335
    k_theta_vp: 0.06409264857343873
    r_vp_offset:
    - -0.7525883923200433
    - 1.3237998328778555
    - -0.6205784749666284
    theta_vp_offset:
    - -0.019625013917294175
    - 0.044907674741431584
    - -0.021690725101494418
    theta_td_offset:
    - -0.026334799311538797
    - 0.058294265440649286
    - -0.03296903109930949
    leg_damping_offset:
    - 37839.17550653394
    - -53271.236127109005
    - 24061.992139612245
    theta_td_slope_offset:
    - 0.27053874200819905
    - -0.29480877592781735
    - 0.11966112037581272
  - speed: 4.0
    k_y: 0.05172959622874419
    k_xdot0: 0.05244372817201443
    k_xdot: -0.19103952414909944
    k_theta: -0.01426105139913614
    k_theta_bar: 0.041578494179303656
    k_r: 0.04321609855688043
    k_theta_vp: 0.04922777743889755
    r_vp_offset:
    - 0.37080959581505
    - -0.6529266852496778
    - 0.3197288521413156
    theta_vp_offset:
    - -0.028904010265344997
    - 0.05727584974277806
    - -0.030851500477257845
    theta_td_offset:
    - 0.022830229507875985
    - -0.056405563511536826
    - 0.02938125701716921
    leg_damping_offset:
    - 23565.135594360356
    - -23914.908720665633
    - 7223.548934989309
    theta_td_slope_offset:
    - 0.2397745134573567
    - -0.20699941338260996
    - 0.0607408700540249
  - speed: 5.0
    k_y: -0.11036158626339293
    k_xdot0: 0.1283606410280337
    k_xdot: -0.22981806487727302
    k_theta: -0.024227746068578197
    k_theta_bar: 0.06640385947823636
    k_r: 0.06033383642601848
    k_theta_vp: 0.023390140603430348
    r_vp_offset:
    - 0.21214069359540474
    - -0.7283184602242854
    - 0.3782664890417316
    theta_vp_offset:
    - -0.0009658552141629777
    - 0.008433951781530861
    - -0.010769332438399441
    theta_td_offset:
    - -0.00717322023740222
    - 0.04027848056385874
    - -0.012207107137431
    leg_damping_offset:
    - 13961.908185090877
    - -13172.907789840774
    - 4485.102201357648
    theta_td_slope_offset:
    - 0.19463928885643794
    - -0.16465966930855747
    - 0.05669944558811129
tuning:
  vp_b:
    tool: tslip_vp.gait.design_vp_b (offsets solved per drop on the engine, damping from the downhill
      gaits, laws chosen on the training draw)
    slope: slope_estimate consecutive; leg_damping_offset and theta_td_slope_offset fitted through config/gaits.yaml's
      downhill gaits
    drop_grid_m:
    - 0.025
    - 0.05
    - 0.075
    - 0.1
    - 0.125
    - 0.15
    - 0.175
    - 0.2
    - 0.225
    - 0.25
    - 0.275
    - 0.3
    - 0.325
    - 0.35
    - 0.375
    - 0.4
    - 0.425
    - 0.45
    solve_steps: 14
    objective: laws chosen by the mean over the training terrains of distribution.score_run (hold 150
      steps)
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
        - 12
      - - double
        - 4
      - - downhill
        - 4
    seed: 1
    per_speed:
    - speed: 2.0
      laws_from: sd_vp_b_2ms_40cm
      cost: 2975.3770868587403
      recovered: 17
      fell: 3
      n: 20
      fit_error:
        theta_td_offset: 0.0019028177390480214
        r_vp_offset: 0.10250323072497781
        theta_vp_offset: 0.005182580593926322
      candidates:
        sd_vp_b_2ms_10cm:
        - 7
        - 13
        - 20
        sd_vp_b_2ms_20cm:
        - 8
        - 3
        - 20
        sd_vp_b_2ms_30cm:
        - 13
        - 7
        - 20
        sd_vp_b_2ms_40cm:
        - 17
        - 3
        - 20
        dh_vp_b_2ms_10cm:
        - 1
        - 16
        - 20
        dh_vp_b_2ms_20cm:
        - 1
        - 9
        - 20
        dh_vp_b_2ms_30cm:
        - 2
        - 5
        - 20
        dh_vp_b_2ms_40cm:
        - 0
        - 19
        - 20
      wall_s: 172.92012548446655
    - speed: 3.0
      laws_from: sd_vp_b_3ms_40cm
      cost: 0.30597356571298173
      recovered: 20
      fell: 0
      n: 20
      fit_error:
        theta_td_offset: 0.0007794234453496959
        r_vp_offset: 0.012512396947281311
        theta_vp_offset: 0.002277806092465655
      candidates:
        sd_vp_b_3ms_10cm:
        - 15
        - 5
        - 20
        sd_vp_b_3ms_20cm:
        - 12
        - 8
        - 20
        sd_vp_b_3ms_30cm:
        - 1
        - 19
        - 20
        sd_vp_b_3ms_40cm:
        - 20
        - 0
        - 20
        dh_vp_b_3ms_10cm:
        - 10
        - 10
        - 20
        dh_vp_b_3ms_20cm:
        - 13
        - 4
        - 20
        dh_vp_b_3ms_30cm:
        - 0
        - 6
        - 20
        dh_vp_b_3ms_40cm:
        - 2
        - 17
        - 20
      wall_s: 58.49062538146973
    - speed: 4.0
      laws_from: dh_vp_b_4ms_20cm
      cost: 987.6843245351629
      recovered: 19
      fell: 1
      n: 20
      fit_error:
        theta_td_offset: 0.0003227765653834539
        r_vp_offset: 0.005953426185952397
        theta_vp_offset: 0.0006825488826146503
      candidates:
        sd_vp_b_4ms_10cm:
        - 15
        - 4
        - 20
        sd_vp_b_4ms_20cm:
        - 15
        - 5
        - 20
        sd_vp_b_4ms_30cm:
        - 15
        - 5
        - 20
        sd_vp_b_4ms_40cm:
        - 15
        - 5
        - 20
        dh_vp_b_4ms_10cm:
        - 16
        - 4
        - 20
        dh_vp_b_4ms_20cm:
        - 19
        - 1
        - 20
        dh_vp_b_4ms_30cm:
        - 2
        - 8
        - 20
        dh_vp_b_4ms_40cm:
        - 2
        - 14
        - 20
      wall_s: 53.95094609260559
    - speed: 5.0
      laws_from: sd_vp_b_5ms_20cm
      cost: 2987.622539504481
      recovered: 17
      fell: 3
      n: 20
      fit_error:
        theta_td_offset: 0.000707819913311581
        r_vp_offset: 0.02314600847646947
        theta_vp_offset: 0.000995239053658348
      candidates:
        sd_vp_b_5ms_10cm:
        - 17
        - 3
        - 20
        sd_vp_b_5ms_20cm:
        - 17
        - 3
        - 20
        sd_vp_b_5ms_30cm:
        - 17
        - 3
        - 20
        sd_vp_b_5ms_40cm:
        - 17
        - 3
        - 20
        dh_vp_b_5ms_10cm:
        - 1
        - 4
        - 20
        dh_vp_b_5ms_20cm:
        - 1
        - 17
        - 20
        dh_vp_b_5ms_30cm:
        - 0
        - 18
        - 20
        dh_vp_b_5ms_40cm:
        - 1
        - 16
        - 20
      wall_s: 44.1479811668396
    wall_s: 329.50967812538147
    workers: 2 local processes, nice 19, shared 2-core machine
    tslip_vp: 0.1.0
    git_revision: a5fa4b767050e71e635b062851522328f77e8cc5-dirty
    python: 3.11.7
    numpy: 2.4.6
    numba: 0.68.1
