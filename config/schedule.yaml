# The gain schedule (tslip_vp.gait.schedule): one gain set per VP type and speed
# serving every ground drop; between the speeds the gains are interpolated.
# Made by ./tslip-vp schedule design --vp vp_a vp_b (gait/schedule_design.py); each
# VP section's provenance is tuning.<vp>, its solved tables results/schedule/<vp>_design.json.
# VP_A: deadbeat drop-step offsets (the damping one of them), law gains tuned on a
# training draw; between its speeds the offsets are designed again (offsets_between:
# design). VP_B: the damping and touch-down angle from the downhill gaits (slope laws),
# the drop-step offsets solved over the apexes after the drop.
# The default of NO scenario: results/README.md ("The gain schedule") says why,
# measured. Use: ./tslip-vp robustness --gains <this file>, ./tslip-vp schedule
# scenario, ./tslip-vp schedule validate.
format: tslip_vp gain schedule 3
vp_a:
  slope_window: 1
  slope_estimate: mean
  gains:
  - speed: 2.0
    k_y: -0.016571569997659855
    k_xdot0: 0.022658320251782316
    k_xdot: -0.367577269138017
    k_theta: -0.045715309892680064
    k_theta_bar: 0.11561589533952665
    k_r: 0.1534383984823482
    k_theta_vp: 0.11284296010566369
    r_vp_offset:
    - 0.13987650415106376
    - -0.19727650358719895
    - 0.08742901986657539
    theta_vp_offset:
    - 0.05703363518477906
    - -0.03716589400717871
    - 0.013715560045071644
    theta_td_offset:
    - 0.28367746216229817
    - -0.339858921370673
    - 0.14448716625107
    leg_damping_offset:
    - 28936.645982729668
    - -39045.03125621476
    - 17007.993718691978
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
  - speed: 3.0
    k_y: 0.11099995510342114
    k_xdot0: 0.036636454607016714
    k_xdot: -0.11187140411997851
    k_theta: 0.04033039984341975
    k_theta_bar: 0.009952798689918675
    k_r: 0.05580847049215069
    k_theta_vp: 0.09867608658159176
    r_vp_offset:
    - -0.0625116290866117
    - 0.08002004997159645
    - -0.03397047635275733
    theta_vp_offset:
    - 0.049717868553618455
    - -0.03062578899065284
    - 0.011101360434306254
    theta_td_offset:
    - 0.14877145088109953
    - -0.2092665317846785
    - 0.08518105500685919
    leg_damping_offset:
    - 18556.550572463053
    - -24165.449559047353
    - 10392.57028042368
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
  - speed: 4.0
    k_y: 0.05062934133163262
    k_xdot0: 0.12465193791363266
    k_xdot: -0.055113532593933375
    k_theta: -0.007988689350717587
    k_theta_bar: -0.001542871470753091
    k_r: 0.012475282892481818
    k_theta_vp: 0.17169715890745876
    r_vp_offset:
    - -0.2131821877007012
    - 0.2783524786947945
    - -0.12054663627692164
    theta_vp_offset:
    - 0.04332248543705339
    - -0.025919155001598755
    - 0.009372266141375662
    theta_td_offset:
    - 0.07092519634917356
    - -0.07004492866877654
    - 0.024619774411813344
    leg_damping_offset:
    - 11608.478692563309
    - -14360.680386310674
    - 6064.110770329409
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
  - speed: 5.0
    k_y: 0.04644144209803176
    k_xdot0: 0.01870507048326893
    k_xdot: -0.1207870728865838
    k_theta: -0.00387338730769755
    k_theta_bar: 0.025127862849726314
    k_r: 0.08977631990285467
    k_theta_vp: 0.09634098673414374
    r_vp_offset:
    - -0.29219867397406757
    - 0.3751566084189595
    - -0.1618919430779332
    theta_vp_offset:
    - 0.03917334410294006
    - -0.02288630508814101
    - 0.008259478910969648
    theta_td_offset:
    - -0.009497773292514375
    - 0.031479604583642476
    - -0.01810138676558989
    leg_damping_offset:
    - 7396.167218997985
    - -8657.825453772897
    - 3585.2449320933806
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
  offsets_between: design
vp_b:
  slope_window: 3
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
    - 43240.14862390126
    - -61091.721478643376
    - 27839.724456825883
    theta_td_slope_offset:
    - 0.14147339993096106
    - -0.1603116975199818
    - 0.06868396378652113
    slope_gains:
    - -0.11637836511006697
    - 0.009275795363934556
    - 0.13075072381373604
    - 0.03096776311350997
    - 0.04162199596822624
    - 0.11529369472691148
    - -0.052587805472692525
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
    - 30764.21247084057
    - -43310.87041036899
    - 19563.01184540618
    theta_td_slope_offset:
    - 0.1857542535039951
    - -0.20241826990249934
    - 0.08216036610456019
    slope_gains:
    - 0.06963864368507916
    - -0.011799920206791598
    - 0.02417022801421938
    - -0.00586842315996156
    - -0.005927686346890061
    - -0.0076664119617079925
    - 0.007553417022137843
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
    - 18557.123701182158
    - -18832.563795562502
    - 5688.415863824687
    theta_td_slope_offset:
    - 0.32224603032483107
    - -0.27819778791451094
    - 0.08163296411762724
    slope_gains:
    - -0.02600752965447119
    - -0.013801360506242966
    - 0.003452618079478707
    - -0.011380543283483781
    - 0.011401017406309333
    - 0.005520078760272555
    - 0.0042091653558816765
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
    - 11071.11338804797
    - -10445.474490898061
    - 3556.467666879366
    theta_td_slope_offset:
    - 0.39543897974665065
    - -0.33453087513499286
    - 0.11519344859557554
    slope_gains:
    - 0.2575446714550845
    - 0.0422123321279111
    - 0.09527607443356087
    - 0.0241453192101821
    - 0.07321560290303994
    - 0.01029518548239904
    - -0.0020479039064508517
tuning:
  vp_b:
    tool: 'tslip_vp.gait.schedule_design (./tslip-vp schedule design; recipe settle: offsets solved per
      drop height on the engine and fitted as a1 u + a2 u|u| + a3 u^3; law gains: the best case file''s
      on the training draw)'
    offsets: per drop height of the grid, theta'_td, r'_vp, theta'_vp solved (Levenberg-Marquardt on the
      engine) so that the 14 apexes after the drop have the level gait's speed and mean pitch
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
        - 12
      - - double
        - 4
      - - downhill
        - 4
    seed: 1
    speeds:
    - 2.0
    - 3.0
    - 4.0
    - 5.0
    slope_window: 5
    generations: 0
    popsize: 8
    per_speed:
    - speed: 2.0
      laws_from: sd_vp_b_2ms_40cm
      cost: 2975.3770868587403
      recovered: 17
      fell: 3
      n: 20
      kinds:
        single:
        - 12
        - 0
        - 12
        double:
        - 4
        - 0
        - 4
        downhill:
        - 1
        - 3
        - 4
      recovered_by_error:
        '0.0': 17
      fit_error:
        theta_td_offset: 0.0019028177390480257
        r_vp_offset: 0.10250323072497781
        theta_vp_offset: 0.005182580593926322
      tuned: null
      candidates:
        sd_vp_b_2ms_10cm:
          cost: 12940.098299476009
          recovered: 7
          fell: 13
          n: 20
        sd_vp_b_2ms_20cm:
          cost: 3021.187204987118
          recovered: 8
          fell: 3
          n: 20
        sd_vp_b_2ms_30cm:
          cost: 6932.64072197692
          recovered: 13
          fell: 7
          n: 20
        sd_vp_b_2ms_40cm:
          cost: 2975.3770868587403
          recovered: 17
          fell: 3
          n: 20
        dh_vp_b_2ms_10cm:
          cost: 15972.81866939441
          recovered: 1
          fell: 16
          n: 20
        dh_vp_b_2ms_20cm:
          cost: 9030.191636515121
          recovered: 1
          fell: 9
          n: 20
        dh_vp_b_2ms_30cm:
          cost: 5046.057069389404
          recovered: 2
          fell: 5
          n: 20
        dh_vp_b_2ms_40cm:
          cost: 18375.27098175283
          recovered: 0
          fell: 19
          n: 20
      wall_s: 15.622568368911743
    - speed: 3.0
      laws_from: sd_vp_b_3ms_40cm
      cost: 0.30597356571298173
      recovered: 20
      fell: 0
      n: 20
      kinds:
        single:
        - 12
        - 0
        - 12
        double:
        - 4
        - 0
        - 4
        downhill:
        - 4
        - 0
        - 4
      recovered_by_error:
        '0.0': 20
      fit_error:
        theta_td_offset: 0.0007794234453496942
        r_vp_offset: 0.0125123969472812
        theta_vp_offset: 0.002277806092465655
      tuned: null
      candidates:
        sd_vp_b_3ms_10cm:
          cost: 4945.11981351343
          recovered: 15
          fell: 5
          n: 20
        sd_vp_b_3ms_20cm:
          cost: 7780.168401440673
          recovered: 12
          fell: 8
          n: 20
        sd_vp_b_3ms_30cm:
          cost: 18857.53513782773
          recovered: 1
          fell: 19
          n: 20
        sd_vp_b_3ms_40cm:
          cost: 0.30597356571298173
          recovered: 20
          fell: 0
          n: 20
        dh_vp_b_3ms_10cm:
          cost: 9872.548056248837
          recovered: 10
          fell: 10
          n: 20
        dh_vp_b_3ms_20cm:
          cost: 3970.334642523657
          recovered: 13
          fell: 4
          n: 20
        dh_vp_b_3ms_30cm:
          cost: 5652.251159262454
          recovered: 0
          fell: 6
          n: 20
        dh_vp_b_3ms_40cm:
          cost: 15710.240747681743
          recovered: 2
          fell: 17
          n: 20
      wall_s: 12.780415058135986
    - speed: 4.0
      laws_from: dh_vp_b_4ms_20cm
      cost: 987.6843245351629
      recovered: 19
      fell: 1
      n: 20
      kinds:
        single:
        - 12
        - 0
        - 12
        double:
        - 4
        - 0
        - 4
        downhill:
        - 3
        - 1
        - 4
      recovered_by_error:
        '0.0': 19
      fit_error:
        theta_td_offset: 0.0003227765653834535
        r_vp_offset: 0.005953426185952397
        theta_vp_offset: 0.0006825488826146503
      tuned: null
      candidates:
        sd_vp_b_4ms_10cm:
          cost: 3970.184970040401
          recovered: 15
          fell: 4
          n: 20
        sd_vp_b_4ms_20cm:
          cost: 4942.53294462913
          recovered: 15
          fell: 5
          n: 20
        sd_vp_b_4ms_30cm:
          cost: 4940.037233444768
          recovered: 15
          fell: 5
          n: 20
        sd_vp_b_4ms_40cm:
          cost: 4932.529703743456
          recovered: 15
          fell: 5
          n: 20
        dh_vp_b_4ms_10cm:
          cost: 3955.043913285533
          recovered: 16
          fell: 4
          n: 20
        dh_vp_b_4ms_20cm:
          cost: 987.6843245351629
          recovered: 19
          fell: 1
          n: 20
        dh_vp_b_4ms_30cm:
          cost: 7621.670727229425
          recovered: 2
          fell: 8
          n: 20
        dh_vp_b_4ms_40cm:
          cost: 13212.409841687026
          recovered: 2
          fell: 14
          n: 20
      wall_s: 13.042057514190674
    - speed: 5.0
      laws_from: sd_vp_b_5ms_20cm
      cost: 2987.622539504481
      recovered: 17
      fell: 3
      n: 20
      kinds:
        single:
        - 12
        - 0
        - 12
        double:
        - 4
        - 0
        - 4
        downhill:
        - 1
        - 3
        - 4
      recovered_by_error:
        '0.0': 17
      fit_error:
        theta_td_offset: 0.000707819913311581
        r_vp_offset: 0.023146008476469637
        theta_vp_offset: 0.0009952390536583497
      tuned: null
      candidates:
        sd_vp_b_5ms_10cm:
          cost: 2987.629174801572
          recovered: 17
          fell: 3
          n: 20
        sd_vp_b_5ms_20cm:
          cost: 2987.622539504481
          recovered: 17
          fell: 3
          n: 20
        sd_vp_b_5ms_30cm:
          cost: 2987.6257679430246
          recovered: 17
          fell: 3
          n: 20
        sd_vp_b_5ms_40cm:
          cost: 2987.628231576301
          recovered: 17
          fell: 3
          n: 20
        dh_vp_b_5ms_10cm:
          cost: 4036.142417349499
          recovered: 1
          fell: 4
          n: 20
        dh_vp_b_5ms_20cm:
          cost: 15288.903109270084
          recovered: 1
          fell: 17
          n: 20
        dh_vp_b_5ms_30cm:
          cost: 16796.008775025155
          recovered: 0
          fell: 18
          n: 20
        dh_vp_b_5ms_40cm:
          cost: 14413.058799595568
          recovered: 1
          fell: 16
          n: 20
      wall_s: 9.518154859542847
    tables: results/schedule/vp_b_design.json
    wall_s: 50.96319580078125
    workers: 2 local process(es) for CMA-ES, nice 19, shared 2-core machine
    tslip_vp: 0.1.0
    git_revision: 88bd59a94348eda2e56853d649f48b188fa0b131-dirty
    python: 3.11.7
    numpy: 2.4.6
    scipy: 1.17.1
    numba: 0.68.1
    slope_laws:
      tool: 'tslip_vp.gait.slope_design (./tslip-vp schedule slope): slope_gains and the scales of the
        downhill gaits'' damping and touch-down-angle laws, CMA-ES on training downhill runs; every other
        part of the sets kept'
      training:
        grades_m:
        - 0.15
        - 0.25
        - 0.35
        - 0.425
        start: 3
        hold: 300
      slope_window: 3
      seed: 1
      popsize: 10
      generations: 30
      per_speed:
      - speed: 2.0
        c_scale: 0.9236025781855652
        td_scale: 0.553616129056199
        cost: 0.2651139498666984
        recovered: 4
        n: 4
        start_cost: 19921.428571428572
        start_recovered: 0
        generations: 23
        wall_s: 21.486085891723633
        rho_on_gaits:
          '0': 0.9576655052741854
          '10': 0.9511601549066211
          '20': 0.9580394116901934
          '30': 0.9699319305321586
          '40': 0.9865337078836118
      - speed: 3.0
        c_scale: 0.8130254441069498
        td_scale: 0.6866086983518448
        cost: 0.2744746353163568
        recovered: 4
        n: 4
        start_cost: 0.3300026737912027
        start_recovered: 4
        generations: 12
        wall_s: 13.655752420425415
        rho_on_gaits:
          '0': 0.9816419528945975
          '10': 0.8614350282017345
          '20': 0.8354974116219979
          '30': 0.8266858979760747
          '40': 0.8223637876095686
      - speed: 4.0
        c_scale: 0.7874821524737281
        td_scale: 1.343954474886847
        cost: 0.4005146401764462
        recovered: 4
        n: 4
        start_cost: 14928.688508011659
        start_recovered: 1
        generations: 12
        wall_s: 15.586078405380249
        rho_on_gaits:
          '0': 0.9742163691402036
          '10': 0.8796460273127424
          '20': 0.801415905190488
          '30': 0.7706233435131434
          '40': 0.8016396689631761
      - speed: 5.0
        c_scale: 0.7929513101848198
        td_scale: 2.0316503521461104
        cost: 0.39613051756121276
        recovered: 4
        n: 4
        start_cost: 14971.63927170847
        start_recovered: 1
        generations: 30
        wall_s: 25.242814779281616
        rho_on_gaits:
          '0': 0.9630869739465882
          '10': 0.7735824536533025
          '20': 0.8491203577020775
          '30': 0.8740106385384627
          '40': 0.96355367853128
      wall_s: 1.181016445159912
  vp_a:
    tool: 'tslip_vp.gait.schedule_design (./tslip-vp schedule design; recipe deadbeat: offsets solved
      per drop height on the engine and fitted as a1 u + a2 u|u| + a3 u^3; law gains: the best case file''s
      on the training draw, then CMA-ES with each member''s own designed offsets)'
    offsets: per drop height of the grid, theta'_td, r'_vp, theta'_vp and c' of the drop step solved (scipy
      least_squares on the engine) so that the next apex is the level gait's (height above ground, speed,
      pitch, pitch rate)
    slope: no slope law; leg_damping_offset one of the drop step's offsets (slope_window 1)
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
    - 0.475
    objective: mean over the training terrains, each with its first drop perceived off by [0.0, -0.02,
      0.02] m, of distribution.score_run (hold 150 steps after the recovery point)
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
        - 0
    seed: 1
    speeds:
    - 2.0
    - 3.0
    - 4.0
    - 5.0
    slope_window: 1
    generations: 12
    popsize: 8
    per_speed:
    - speed: 2.0
      laws_from: sd_vp_a_2ms_20cm, tuned
      cost: 2.2656818448900005
      recovered: 47
      fell: 0
      n: 48
      kinds:
        single:
        - 35
        - 0
        - 36
        double:
        - 12
        - 0
        - 12
      recovered_by_error:
        '0.0': 16
        '-0.02': 15
        '0.02': 16
      fit_error:
        theta_td_offset: 0.007610860447933181
        r_vp_offset: 0.00539297026967747
        theta_vp_offset: 0.000491497124941437
        leg_damping_offset: 936.0706359403305
      tuned:
        generations: 12
        popsize: 8
        history:
        - 1245.9578458210192
        - 8.58549941203325
        - 424.5596072076193
        - 34.345530820381185
        - 2.2895537436290634
        - 2.2656818448900005
        - 447.8858283771896
        - 426.00694061911435
        - 2.2858478791017087
        - 27.86974920518638
        - 6.562090360927172
        - 2.2677525397767635
        start_cost: 1661.5593537518926
      candidates:
        sd_vp_a_2ms_10cm:
          cost: 5342.033929323862
          recovered: 29
          fell: 13
          n: 48
        sd_vp_a_2ms_20cm:
          cost: 1661.5593537518926
          recovered: 44
          fell: 4
          n: 48
        sd_vp_a_2ms_30cm:
          cost: 1661.5887255982752
          recovered: 44
          fell: 4
          n: 48
        sd_vp_a_2ms_40cm:
          cost: 2467.8844284019256
          recovered: 42
          fell: 6
          n: 48
      wall_s: 92.18222618103027
    - speed: 3.0
      laws_from: sd_vp_a_3ms_10cm, tuned
      cost: 0.005487954695730074
      recovered: 48
      fell: 0
      n: 48
      kinds:
        single:
        - 36
        - 0
        - 36
        double:
        - 12
        - 0
        - 12
      recovered_by_error:
        '0.0': 16
        '-0.02': 16
        '0.02': 16
      fit_error:
        theta_td_offset: 0.003829497501956665
        r_vp_offset: 0.0016724763987667553
        theta_vp_offset: 0.0003876118464201648
        leg_damping_offset: 557.5588739903144
      tuned:
        generations: 5
        popsize: 8
        history:
        - 0.05376023447289261
        - 0.054817427990838864
        - 0.0398546578420448
        - 0.005487954695730074
        - 0.005497599013687835
        start_cost: 2900.083540110394
      candidates:
        sd_vp_a_3ms_10cm:
          cost: 2900.083540110394
          recovered: 41
          fell: 7
          n: 48
        sd_vp_a_3ms_20cm:
          cost: 3310.580967398116
          recovered: 40
          fell: 8
          n: 48
        sd_vp_a_3ms_30cm:
          cost: 3313.7583170992643
          recovered: 40
          fell: 8
          n: 48
        sd_vp_a_3ms_40cm:
          cost: 5803.496644668286
          recovered: 32
          fell: 14
          n: 48
      wall_s: 76.01596879959106
    - speed: 4.0
      laws_from: sd_vp_a_4ms_10cm, tuned
      cost: 0.003953146186435486
      recovered: 48
      fell: 0
      n: 48
      kinds:
        single:
        - 36
        - 0
        - 36
        double:
        - 12
        - 0
        - 12
      recovered_by_error:
        '0.0': 16
        '-0.02': 16
        '0.02': 16
      fit_error:
        theta_td_offset: 0.0005932262922492826
        r_vp_offset: 0.007053202738469332
        theta_vp_offset: 0.00033986227109447263
        leg_damping_offset: 309.139442956023
      tuned:
        generations: 5
        popsize: 8
        history:
        - 0.004009022729147611
        - 0.003989698156327382
        - 0.003982372790093115
        - 0.003963065062208663
        - 0.003953146186435486
        start_cost: 0.004038761639265386
      candidates:
        sd_vp_a_4ms_10cm:
          cost: 0.004038761639265386
          recovered: 48
          fell: 0
          n: 48
        sd_vp_a_4ms_20cm:
          cost: 0.004090178261506999
          recovered: 48
          fell: 0
          n: 48
        sd_vp_a_4ms_30cm:
          cost: 0.008422000668642373
          recovered: 48
          fell: 0
          n: 48
        sd_vp_a_4ms_40cm:
          cost: 0.011559299260188673
          recovered: 48
          fell: 0
          n: 48
      wall_s: 65.84026265144348
    - speed: 5.0
      laws_from: sd_vp_a_5ms_40cm, tuned
      cost: 0.00499595089174934
      recovered: 48
      fell: 0
      n: 48
      kinds:
        single:
        - 36
        - 0
        - 36
        double:
        - 12
        - 0
        - 12
      recovered_by_error:
        '0.0': 16
        '-0.02': 16
        '0.02': 16
      fit_error:
        theta_td_offset: 0.0017454559724368105
        r_vp_offset: 0.009560346281541385
        theta_vp_offset: 0.0002991190654147262
        leg_damping_offset: 170.20666892615725
      tuned:
        generations: 5
        popsize: 8
        history:
        - 0.005936138040126892
        - 0.005597086784737967
        - 0.005823809244069514
        - 0.005016587283610696
        - 0.00499595089174934
        start_cost: 0.007322751444910785
      candidates:
        sd_vp_a_5ms_10cm:
          cost: 0.041527998848803344
          recovered: 48
          fell: 0
          n: 48
        sd_vp_a_5ms_20cm:
          cost: 4.253701284326701
          recovered: 46
          fell: 0
          n: 48
        sd_vp_a_5ms_30cm:
          cost: 0.008242283632325379
          recovered: 48
          fell: 0
          n: 48
        sd_vp_a_5ms_40cm:
          cost: 0.007322751444910785
          recovered: 48
          fell: 0
          n: 48
      wall_s: 53.3036322593689
    tables: results/schedule/vp_a_design.json
    wall_s: 287.3420898914337
    workers: 2 local process(es) for CMA-ES, nice 19, shared 2-core machine
    tslip_vp: 0.1.0
    git_revision: 88bd59a94348eda2e56853d649f48b188fa0b131-dirty
    python: 3.11.7
    numpy: 2.4.6
    scipy: 1.17.1
    numba: 0.68.1
