# The gain schedule (tslip_vp.gait.schedule): one gain set per VP type and speed
# serving every ground drop; between the speeds the gains are interpolated.
# Made by ./tslip-vp schedule design --vp vp_a vp_b (gait/schedule_design.py); each
# VP section's provenance is tuning.<vp>, its solved tables results/schedule/<vp>_design.json.
# VP_A: deadbeat drop-step offsets (the damping one of them), law gains tuned on a
# training draw; between its speeds the offsets are designed again (offsets_between:
# design). VP_B: the same deadbeat drop steps with the drop's own damping; on a slope
# the damping and touch-down angle laws of the downhill gaits and slope_gains (slope laws).
# The default scenario (config/default.yaml, ./tslip-vp schedule default) is this file's
# run. Use: ./tslip-vp robustness --gains <this file>, ./tslip-vp schedule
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
    - 0.0
    - 0.0
    - 0.0
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
    leg_damping_drop_offset:
    - 28936.645982729668
    - -39045.03125621476
    - 17007.993718691978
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
    - 0.0
    - 0.0
    - 0.0
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
    leg_damping_drop_offset:
    - 18556.550572463053
    - -24165.449559047353
    - 10392.57028042368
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
    - 0.0
    - 0.0
    - 0.0
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
    leg_damping_drop_offset:
    - 11608.478692563309
    - -14360.680386310674
    - 6064.110770329409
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
    - 0.0
    - 0.0
    - 0.0
    theta_td_slope_offset:
    - 0.0
    - 0.0
    - 0.0
    leg_damping_drop_offset:
    - 7396.167218997985
    - -8657.825453772897
    - 3585.2449320933806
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
    - 0.10329516949241338
    - -0.10612975671643644
    - 0.044539353684750205
    theta_vp_offset:
    - -1.5928061490503692e-05
    - -4.934641739881381e-06
    - 6.022301355442362e-06
    theta_td_offset:
    - 0.19519273344368804
    - -0.2753762331839916
    - 0.11744853381382164
    leg_damping_offset:
    - 36433.57561241298
    - -51475.074083216925
    - 23457.3825092231
    theta_td_slope_offset:
    - 0.2025014068578056
    - -0.2294660642877134
    - 0.09831246935557136
    leg_damping_drop_offset:
    - 24507.330086947924
    - -31825.27888853268
    - 14028.20616031133
    slope_gains:
    - -0.09313610054403287
    - 0.023362446519612768
    - 0.15761615922588013
    - -3.783011139911715e-05
    - 0.002302875291449985
    - 0.051274116074852105
    - -0.021511540629143084
  - speed: 3.0
    k_y: 0.07842354594367253
    k_xdot0: 0.04833498323359668
    k_xdot: -0.19959255200848372
    k_theta: 1.4035959417879606e-06
    k_theta_bar: 0.014954911273588872
    k_r: 0.01762792529498335
    k_theta_vp: 0.06409264857343873
    r_vp_offset:
    - 0.015923779770123707
    - 0.0034345385922562523
    - -0.003413894186030112
    theta_vp_offset:
    - -9.527808870818598e-05
    - 0.00012901382943237912
    - -6.151122893897818e-05
    theta_td_offset:
    - 0.16709810810780681
    - -0.19696065284590034
    - 0.08037963689844148
    leg_damping_offset:
    - 37839.17550653394
    - -53271.236127109005
    - 24061.992139612245
    theta_td_slope_offset:
    - 0.27053874200819905
    - -0.29480877592781735
    - 0.11966112037581272
    leg_damping_drop_offset:
    - 16467.276400407925
    - -20678.02241436184
    - 9003.147945099183
  - speed: 4.0
    k_y: 0.05172959622874419
    k_xdot0: 0.05244372817201443
    k_xdot: -0.19103952414909944
    k_theta: -0.01426105139913614
    k_theta_bar: 0.041578494179303656
    k_r: 0.04321609855688043
    k_theta_vp: 0.04922777743889755
    r_vp_offset:
    - -0.055975078690649466
    - 0.08330467710275727
    - -0.03717127774175706
    theta_vp_offset:
    - -0.00020082959621828432
    - 0.0003215539088654262
    - -0.00016138340585229833
    theta_td_offset:
    - 0.10645281738574922
    - -0.10139143850513765
    - 0.03835955168441004
    leg_damping_offset:
    - 23565.135594360356
    - -23914.908720665633
    - 7223.548934989309
    theta_td_slope_offset:
    - 0.2397745134573567
    - -0.20699941338260996
    - 0.0607408700540249
    leg_damping_drop_offset:
    - 10589.700407142349
    - -12654.449741754466
    - 5416.239506041006
  - speed: 5.0
    k_y: -0.07006908075490643
    k_xdot0: 0.11938524141290933
    k_xdot: -0.19675391339057438
    k_theta: -0.02112920884844324
    k_theta_bar: 0.06165553163603995
    k_r: 0.0660091259809878
    k_theta_vp: 0.03385553117447358
    r_vp_offset:
    - -0.09931031539157396
    - 0.12500686907090916
    - -0.05397970521535716
    theta_vp_offset:
    - -0.00036792225307968044
    - 0.0006248886993812877
    - -0.0003166440641269071
    theta_td_offset:
    - 0.09166726376181399
    - -0.0263253166686545
    - 0.006710774118562291
    leg_damping_offset:
    - 10495.076372581629
    - -9901.989862029344
    - 3371.422410036147
    theta_td_slope_offset:
    - 0.30880448467538885
    - -0.26124039306962965
    - 0.08995636584518801
    leg_damping_drop_offset:
    - 6757.293734660043
    - -7599.597134891449
    - 3183.798517836589
    slope_gains:
    - -0.05287269186308984
    - -0.07082356931665906
    - -0.02609067463217651
    - 0.035380773777186354
    - 0.027055745439299086
    - 0.054723101156446484
    - -0.022883468673446403
  offsets_between: design
tuning:
  vp_b:
    tool: 'tslip_vp.gait.schedule_design (./tslip-vp schedule design: deadbeat drop-step offsets solved
      per drop height on the engine and fitted; law gains: the best case file''s on the training draw)'
    offsets: per drop height of the grid, theta'_td, r'_vp, theta'_vp and the drop step's damping c' (leg_damping_drop_offset)
      solved (scipy least_squares on the engine, the slope laws on) so that the next apex is the level
      gait's (height above ground, speed, pitch, pitch rate); fitted as a1 u + a2 u|u| + a3 u^3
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
    slope_window: 3
    generations: 0
    popsize: 8
    per_speed:
    - speed: 2.0
      laws_from: sd_vp_b_2ms_40cm
      cost: 2970.076745753402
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
        theta_td_offset: 0.004018664935724977
        r_vp_offset: 0.0014791054133432464
        theta_vp_offset: 1.7655483743273897e-06
        leg_damping_drop_offset: 508.4973413450316
      tuned: null
      candidates:
        sd_vp_b_2ms_10cm:
          cost: 3977.5845064538603
          recovered: 16
          fell: 4
          n: 20
        sd_vp_b_2ms_20cm:
          cost: 2970.0913698828344
          recovered: 17
          fell: 3
          n: 20
        sd_vp_b_2ms_30cm:
          cost: 3957.590219090884
          recovered: 16
          fell: 4
          n: 20
        sd_vp_b_2ms_40cm:
          cost: 2970.076745753402
          recovered: 17
          fell: 3
          n: 20
        dh_vp_b_2ms_10cm:
          cost: 3975.135053419678
          recovered: 16
          fell: 4
          n: 20
        dh_vp_b_2ms_20cm:
          cost: 4063.3948378371615
          recovered: 1
          fell: 4
          n: 20
        dh_vp_b_2ms_30cm:
          cost: 2053.8297351905367
          recovered: 3
          fell: 2
          n: 20
        dh_vp_b_2ms_40cm:
          cost: 16607.960071557598
          recovered: 0
          fell: 17
          n: 20
      wall_s: 10.9830322265625
    - speed: 3.0
      laws_from: sd_vp_b_3ms_40cm
      cost: 0.10351535740499351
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
        theta_td_offset: 0.002381775279710188
        r_vp_offset: 0.00032123084264974765
        theta_vp_offset: 8.21484522774562e-06
        leg_damping_drop_offset: 316.5869307417223
      tuned: null
      candidates:
        sd_vp_b_3ms_10cm:
          cost: 3967.509438156434
          recovered: 16
          fell: 4
          n: 20
        sd_vp_b_3ms_20cm:
          cost: 3962.5104248549746
          recovered: 16
          fell: 4
          n: 20
        sd_vp_b_3ms_30cm:
          cost: 19895.0
          recovered: 0
          fell: 20
          n: 20
        sd_vp_b_3ms_40cm:
          cost: 0.10351535740499351
          recovered: 20
          fell: 0
          n: 20
        dh_vp_b_3ms_10cm:
          cost: 2962.552559985264
          recovered: 17
          fell: 3
          n: 20
        dh_vp_b_3ms_20cm:
          cost: 2982.6739672982953
          recovered: 16
          fell: 3
          n: 20
        dh_vp_b_3ms_30cm:
          cost: 2858.2848166648255
          recovered: 0
          fell: 3
          n: 20
        dh_vp_b_3ms_40cm:
          cost: 14972.726788353955
          recovered: 3
          fell: 16
          n: 20
      wall_s: 8.022222518920898
    - speed: 4.0
      laws_from: dh_vp_b_4ms_20cm
      cost: 0.06574084061353642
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
        theta_td_offset: 0.0009474185713483976
        r_vp_offset: 0.0014339479727394533
        theta_vp_offset: 1.707515015023654e-05
        leg_damping_drop_offset: 183.03349992597748
      tuned: null
      candidates:
        sd_vp_b_4ms_10cm:
          cost: 1990.1461198643713
          recovered: 18
          fell: 2
          n: 20
        sd_vp_b_4ms_20cm:
          cost: 1980.1247687762545
          recovered: 18
          fell: 2
          n: 20
        sd_vp_b_4ms_30cm:
          cost: 1990.1075955790336
          recovered: 18
          fell: 2
          n: 20
        sd_vp_b_4ms_40cm:
          cost: 1990.1269978097357
          recovered: 18
          fell: 2
          n: 20
        dh_vp_b_4ms_10cm:
          cost: 1985.047481468228
          recovered: 18
          fell: 2
          n: 20
        dh_vp_b_4ms_20cm:
          cost: 0.06574084061353642
          recovered: 20
          fell: 0
          n: 20
        dh_vp_b_4ms_30cm:
          cost: 1821.6362880733654
          recovered: 4
          fell: 2
          n: 20
        dh_vp_b_4ms_40cm:
          cost: 12443.851489429424
          recovered: 2
          fell: 14
          n: 20
      wall_s: 9.147477626800537
    - speed: 5.0
      laws_from: sd_vp_b_5ms_30cm
      cost: 995.0745845121152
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
        theta_td_offset: 9.11312518368677e-05
        r_vp_offset: 0.0019151431050988743
        theta_vp_offset: 3.666662414880656e-05
        leg_damping_drop_offset: 99.93401583487815
      tuned: null
      candidates:
        sd_vp_b_5ms_10cm:
          cost: 995.0993344442004
          recovered: 19
          fell: 1
          n: 20
        sd_vp_b_5ms_20cm:
          cost: 995.086538776239
          recovered: 19
          fell: 1
          n: 20
        sd_vp_b_5ms_30cm:
          cost: 995.0745845121152
          recovered: 19
          fell: 1
          n: 20
        sd_vp_b_5ms_40cm:
          cost: 995.0834452628472
          recovered: 19
          fell: 1
          n: 20
        dh_vp_b_5ms_10cm:
          cost: 1062.044850709229
          recovered: 3
          fell: 1
          n: 20
        dh_vp_b_5ms_20cm:
          cost: 14555.061120546103
          recovered: 4
          fell: 16
          n: 20
        dh_vp_b_5ms_30cm:
          cost: 14910.113595594114
          recovered: 3
          fell: 16
          n: 20
        dh_vp_b_5ms_40cm:
          cost: 13673.285088605267
          recovered: 4
          fell: 15
          n: 20
      wall_s: 8.875979661941528
    tables: results/schedule/vp_b_design.json
    wall_s: 37.028712034225464
    workers: 2 local process(es) for CMA-ES, nice 19, shared 2-core machine
    tslip_vp: 0.1.0
    git_revision: 29f6ab05a2e4f8b995af9d57503f4c6a2259bda4-dirty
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
        c_scale: 0.7782152799896492
        td_scale: 0.7924319698809912
        cost: 0.42791015635837465
        recovered: 4
        n: 4
        start_cost: 19900.0
        start_recovered: 0
        generations: 26
        wall_s: 46.747506618499756
        rho_on_gaits:
          '0': 0.9576655052741854
          '10': 0.9120381817769444
          '20': 0.8497905808999995
          '30': 0.7840854900533735
          '40': 0.9285071939645696
      - speed: 3.0
        c_scale: 1.0
        td_scale: 1.0
        cost: 0.33992232876514705
        recovered: 4
        n: 4
        start_cost: 0.33992232876514705
        start_recovered: 4
        generations: 12
        wall_s: 12.130218744277954
        rho_on_gaits:
          '0': 0.9816419528945975
          '10': 0.8392363332441274
          '20': 0.799053363790032
          '30': 0.7662933168199256
          '40': 0.7318429263786327
      - speed: 4.0
        c_scale: 1.0
        td_scale: 1.0
        cost: 0.2350294812256655
        recovered: 4
        n: 4
        start_cost: 0.2350294812256655
        start_recovered: 4
        generations: 12
        wall_s: 12.541569948196411
        rho_on_gaits:
          '0': 0.9742163691402036
          '10': 0.8640497459974736
          '20': 0.7620003047131628
          '30': 0.69068104537314
          '40': 0.6395910126374641
      - speed: 5.0
        c_scale: 0.7516935531626486
        td_scale: 1.5865475387302554
        cost: 0.4414938897872994
        recovered: 4
        n: 4
        start_cost: 9971.585547913706
        start_recovered: 2
        generations: 12
        wall_s: 16.14606547355652
        rho_on_gaits:
          '0': 0.9583151130746771
          '10': 0.8334019527960743
          '20': 0.9086055689423631
          '30': 0.9540004131232096
          '40': 0.9785600625544951
      wall_s: 50.06813287734985
  vp_a:
    tool: 'tslip_vp.gait.schedule_design (./tslip-vp schedule design: deadbeat drop-step offsets solved
      per drop height on the engine and fitted; law gains: the best case file''s on the training draw,
      then CMA-ES with each member''s own designed offsets)'
    offsets: per drop height of the grid, theta'_td, r'_vp, theta'_vp and the drop step's damping c' (leg_damping_drop_offset)
      solved (scipy least_squares on the engine, the slope laws on) so that the next apex is the level
      gait's (height above ground, speed, pitch, pitch rate); fitted as a1 u + a2 u|u| + a3 u^3
    slope: no slope law (the level damping but on a drop's step)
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
        leg_damping_drop_offset: 936.0706359403305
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
      wall_s: 173.25736784934998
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
        leg_damping_drop_offset: 557.5588739903144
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
      wall_s: 135.32790064811707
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
        leg_damping_drop_offset: 309.139442956023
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
      wall_s: 252.53550720214844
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
        leg_damping_drop_offset: 170.20666892615725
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
      wall_s: 99.18056845664978
    tables: results/schedule/vp_a_design.json
    wall_s: 660.3013441562653
    workers: 2 local process(es) for CMA-ES, nice 19, shared 2-core machine
    tslip_vp: 0.1.0
    git_revision: 29f6ab05a2e4f8b995af9d57503f4c6a2259bda4-dirty
    python: 3.11.7
    numpy: 2.4.6
    scipy: 1.17.1
    numba: 0.68.1
