# The gain schedule (tslip_vp.gait.schedule): one gain set per VP type and speed
# serving every ground drop; between the speeds the gains are interpolated.
# Each VP section's provenance is tuning.<vp> (VP_B: ./tslip-vp schedule design --vp
# vp_b --no-damping). The default of NO scenario: results/README.md ("The gain
# schedule") says why, measured. Use: ./tslip-vp robustness --gains <this file>,
# ./tslip-vp schedule scenario, ./tslip-vp schedule validate.
format: tslip_vp gain schedule 1
vp_b:
  slope_window: 5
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
    - 0.0
    - 0.0
    - 0.0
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
    - 0.0
    - 0.0
    - 0.0
  - speed: 4.0
    k_y: -0.0711550519553479
    k_xdot0: 0.12261443950266393
    k_xdot: -0.30329040652401584
    k_theta: -0.01152402478953116
    k_theta_bar: 0.09609414612503979
    k_r: 0.01035861236101138
    k_theta_vp: 0.07617370789867896
    r_vp_offset:
    - -0.17258229395587996
    - -0.1289543374496362
    - 0.18065479833518444
    theta_vp_offset:
    - 0.00257253246463
    - -0.00032244223567347123
    - 6.855407182139716e-05
    theta_td_offset:
    - 0.0007435870731011496
    - 0.037457928425309095
    - -0.010978520965485511
    leg_damping_offset:
    - 0.0
    - 0.0
    - 0.0
  - speed: 5.0
    k_y: -0.1270796930474953
    k_xdot0: 0.1346378487185316
    k_xdot: -0.23035105478195625
    k_theta: -0.02667683149004594
    k_theta_bar: 0.06793385039800369
    k_r: 0.06691431986319862
    k_theta_vp: 0.01786613258592092
    r_vp_offset:
    - 0.16104617741432753
    - -0.693126223455644
    - 0.3826310101554009
    theta_vp_offset:
    - 0.001885785206137417
    - -0.0004128776563217555
    - -0.005871830910287599
    theta_td_offset:
    - -0.007032329914428363
    - 0.04806086615924118
    - -0.01532627111183045
    leg_damping_offset:
    - 0.0
    - 0.0
    - 0.0
tuning:
  vp_b:
    tool: tslip_vp.gait.schedule_design (offsets solved per drop on the engine, damping from the downhill
      gaits, laws chosen on the training draw)
    damping: none (level damping on every step)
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
      cost: 3972.8605180973354
      recovered: 16
      fell: 4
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
        - 7
        - 4
        - 20
        sd_vp_b_2ms_30cm:
        - 12
        - 8
        - 20
        sd_vp_b_2ms_40cm:
        - 16
        - 4
        - 20
      wall_s: 63.88537311553955
    - speed: 3.0
      laws_from: sd_vp_b_3ms_40cm
      cost: 2950.387971346368
      recovered: 16
      fell: 3
      n: 20
      fit_error:
        theta_td_offset: 0.0007794234453496959
        r_vp_offset: 0.012512396947281311
        theta_vp_offset: 0.002277806092465655
      candidates:
        sd_vp_b_3ms_10cm:
        - 14
        - 6
        - 20
        sd_vp_b_3ms_20cm:
        - 11
        - 9
        - 20
        sd_vp_b_3ms_30cm:
        - 1
        - 19
        - 20
        sd_vp_b_3ms_40cm:
        - 16
        - 3
        - 20
      wall_s: 47.254759073257446
    - speed: 4.0
      laws_from: sd_vp_b_4ms_10cm
      cost: 4940.06482831422
      recovered: 15
      fell: 5
      n: 20
      fit_error:
        theta_td_offset: 0.0015793878829791982
        r_vp_offset: 0.030718476239535275
        theta_vp_offset: 0.0020320134956894652
      candidates:
        sd_vp_b_4ms_10cm:
        - 15
        - 5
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
      wall_s: 21.112373113632202
    - speed: 5.0
      laws_from: sd_vp_b_5ms_10cm
      cost: 3962.5834590951404
      recovered: 16
      fell: 4
      n: 20
      fit_error:
        theta_td_offset: 0.001152603616127984
        r_vp_offset: 0.019805356377593467
        theta_vp_offset: 0.0018738287500623951
      candidates:
        sd_vp_b_5ms_10cm:
        - 16
        - 4
        - 20
        sd_vp_b_5ms_20cm:
        - 16
        - 4
        - 20
        sd_vp_b_5ms_30cm:
        - 16
        - 4
        - 20
        sd_vp_b_5ms_40cm:
        - 16
        - 4
        - 20
      wall_s: 20.97956871986389
    wall_s: 153.2320740222931
    workers: 2 local processes, nice 19, shared 2-core machine
    tslip_vp: 0.1.0
    git_revision: cb780337f3ad2f1296592c9d556f5dfcafcda868-dirty
    python: 3.11.7
    numpy: 2.4.6
    numba: 0.68.1
