# level gaits the robustness runs start from (config/gaits.yaml's, or solved by ./tslip-vp robustness)
vp_b_2.04:
  open_loop_eigenvalues:
  - 1.2597094977730838
  - 1.220752980485618
  - 1.220752980485618
  - 0.9983506313528385
  vp_type: vp_b
  speed: 2.04
  drop: 0.0
  initial:
    x: 0.0
    y: 1.083789451775521
    x_dot: 2.04
    theta: 1.3830618550534022
    theta_dot: 0.36343462931090714
  theta_td: 1.3209722327014246
  r_vp: -0.3
  theta_vp: 0.0
  c: 1279.0445575295748
  duty_factor: 0.3486667096454067
  mean_theta_step: 1.3838674910660886
  mean_theta_stance: 1.38357098868188
  peak_grf_y_bw: 2.3420126934150782
  residual: 2.3022394932681323e-05
  conditions:
    duty_factor: 0.3486666666666666
    damping_fraction: 0.1
vp_b_2.53:
  open_loop_eigenvalues:
  - 1.1984864397656247
  - 1.1984864397656247
  - 1.058939242698205
  - 1.058939242698205
  vp_type: vp_b
  speed: 2.53
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0773274118477418
    x_dot: 2.53
    theta: 1.4058356934057898
    theta_dot: 0.3876856987577476
  theta_td: 1.289169556197851
  r_vp: -0.3
  theta_vp: 0.0
  c: 1129.1281461386047
  duty_factor: 0.3323326357328682
  mean_theta_step: 1.4065686002911242
  mean_theta_stance: 1.4062827930204425
  peak_grf_y_bw: 2.4295024013085444
  residual: 3.7127408261561357e-05
  conditions:
    duty_factor: 0.3323333333333333
    damping_fraction: 0.1
vp_b_3.09:
  open_loop_eigenvalues:
  - 1.1771029007969582
  - 1.1771029007969582
  - 0.9547864993702769
  - 0.9547864993702769
  vp_type: vp_b
  speed: 3.09
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0705390348470365
    x_dot: 3.09
    theta: 1.4199944138610068
    theta_dot: 0.4017864355413371
  theta_td: 1.258114392442305
  r_vp: -0.3
  theta_vp: 0.0
  c: 976.677625215301
  duty_factor: 0.31366605665047403
  mean_theta_step: 1.4206492727401145
  mean_theta_stance: 1.4203734662670098
  peak_grf_y_bw: 2.5534011397343392
  residual: 4.334839816255709e-05
  conditions:
    duty_factor: 0.31366666666666665
    damping_fraction: 0.1
vp_b_3.18:
  open_loop_eigenvalues:
  - 1.1717906843585335
  - 1.1717906843585335
  - 0.999765290547421
  - 0.881475001598698
  vp_type: vp_b
  speed: 3.18
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0695156962620196
    x_dot: 3.18
    theta: 1.4215514237267113
    theta_dot: 0.40319185652904044
  theta_td: 1.253532738841124
  r_vp: -0.3
  theta_vp: 0.0
  c: 954.3687839702798
  duty_factor: 0.31066663055848664
  mean_theta_step: 1.4221952070168662
  mean_theta_stance: 1.4219231029643995
  peak_grf_y_bw: 2.5753358689898036
  residual: 4.6318565357417185e-05
  conditions:
    duty_factor: 0.31066666666666665
    damping_fraction: 0.1
vp_b_3.67:
  open_loop_eigenvalues:
  - 1.1395368684147287
  - 1.1395368684147287
  - 0.9958601669631149
  - 0.7169514145883796
  vp_type: vp_b
  speed: 3.67
  drop: 0.0
  initial:
    x: 0.0
    y: 1.06440793959703
    x_dot: 3.67
    theta: 1.427436293518934
    theta_dot: 0.40865313863662783
  theta_td: 1.2300555811861988
  r_vp: -0.3
  theta_vp: 0.0
  c: 842.1728276646552
  duty_factor: 0.2943328882452926
  mean_theta_step: 1.4280273233988656
  mean_theta_stance: 1.427757200385368
  peak_grf_y_bw: 2.7085200959533395
  residual: 6.0891714122490725e-05
  conditions:
    duty_factor: 0.29433333333333334
    damping_fraction: 0.1
vp_b_3.89:
  open_loop_eigenvalues:
  - 1.1235357528119343
  - 1.1235357528119343
  - 0.9985732402709688
  - 0.6472007409988535
  vp_type: vp_b
  speed: 3.89
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0623262543080036
    x_dot: 3.89
    theta: 1.428960894229702
    theta_dot: 0.41032081927763786
  theta_td: 1.2201508016601905
  r_vp: -0.3
  theta_vp: 0.0
  c: 796.9815559765756
  duty_factor: 0.2869998385334788
  mean_theta_step: 1.4295312822937594
  mean_theta_stance: 1.429262226755339
  peak_grf_y_bw: 2.7747555083730835
  residual: 5.648389592893821e-05
  conditions:
    duty_factor: 0.287
    damping_fraction: 0.1
vp_b_4.35:
  open_loop_eigenvalues:
  - 1.0983552595909785
  - 1.0983552595909785
  - 0.9894459424751592
  - 0.5140435392247265
  vp_type: vp_b
  speed: 4.35
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0584383388972203
    x_dot: 4.35
    theta: 1.430620750154214
    theta_dot: 0.4133483279610728
  theta_td: 1.200277962946759
  r_vp: -0.3
  theta_vp: 0.0
  c: 711.5252108226682
  duty_factor: 0.27166241687499776
  mean_theta_step: 1.4311576326999949
  mean_theta_stance: 1.430887310586791
  peak_grf_y_bw: 2.9279552836548044
  residual: 7.976354220673443e-05
  conditions:
    duty_factor: 0.27166666666666667
    damping_fraction: 0.1
vp_b_4.77:
  open_loop_eigenvalues:
  - 1.0637285700538328
  - 1.0637285700538328
  - 1.0097251763483692
  - 0.4097533421931857
  vp_type: vp_b
  speed: 4.77
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0554245629296168
    x_dot: 4.77
    theta: 1.4304700903513945
    theta_dot: 0.4164412279884472
  theta_td: 1.1827285319063325
  r_vp: -0.3
  theta_vp: 0.0
  c: 643.1074843189899
  duty_factor: 0.25767259970742157
  mean_theta_step: 1.430982488601101
  mean_theta_stance: 1.4307117636594553
  peak_grf_y_bw: 3.08611088479131
  residual: 9.178508381868511e-05
  conditions:
    duty_factor: 0.25766666666666665
    damping_fraction: 0.1
vp_a_2.04:
  open_loop_eigenvalues:
  - 2.0623189746357475
  - 0.9729493319891253
  - 0.9729493319891253
  - 0.9227071983748065
  vp_type: vp_a
  speed: 2.04
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0723019084032936
    x_dot: 2.04
    theta: 1.453256143312451
    theta_dot: -0.23692649879932168
  theta_td: 1.3123283998733348
  r_vp: 0.3
  theta_vp: 0.11870189713617424
  c: 1488.1199162596638
  duty_factor: 0.39839999999999987
  mean_theta_step: 1.452671581870136
  mean_theta_stance: 1.4527495028249064
  peak_grf_y_bw: 2.059828407070762
  residual: 4.135580766728708e-15
  conditions:
    duty_factor: 0.39840000000000003
    damping_fraction: 0.1
vp_a_2.53:
  open_loop_eigenvalues:
  - 1.622920810447034
  - 0.9756334004106704
  - 0.9756334004106704
  - 0.9075048257353594
  vp_type: vp_a
  speed: 2.53
  drop: 0.0
  initial:
    x: 0.0
    y: 1.065851288835774
    x_dot: 2.53
    theta: 1.4629573453422717
    theta_dot: -0.239887696592248
  theta_td: 1.2836556709333347
  r_vp: 0.3
  theta_vp: 0.10889683153232287
  c: 1292.7249757906984
  duty_factor: 0.37880000000000036
  mean_theta_step: 1.4624475641948882
  mean_theta_stance: 1.4625141721723887
  peak_grf_y_bw: 2.129509950437106
  residual: 3.0808688933348094e-15
  conditions:
    duty_factor: 0.3788
    damping_fraction: 0.1
vp_a_3.09:
  open_loop_eigenvalues:
  - 1.1966723400757424
  - 0.9748441523669837
  - 0.9748441523669837
  - 0.8058188379435608
  vp_type: vp_a
  speed: 3.09
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0595331329487234
    x_dot: 3.09
    theta: 1.4682888601605228
    theta_dot: -0.23722197955422347
  theta_td: 1.2567613436970368
  r_vp: 0.3
  theta_vp: 0.1034851779833179
  c: 1100.562250683668
  duty_factor: 0.35640000000000105
  mean_theta_step: 1.4678445512780955
  mean_theta_stance: 1.4679004679880505
  peak_grf_y_bw: 2.2351250044429456
  residual: 7.993605777301127e-15
  conditions:
    duty_factor: 0.35640000000000005
    damping_fraction: 0.1
vp_a_3.18:
  open_loop_eigenvalues:
  - 1.151598260228682
  - 0.9739414486359617
  - 0.9739414486359617
  - 0.7735671529729333
  vp_type: vp_a
  speed: 3.18
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0586049555576342
    x_dot: 3.18
    theta: 1.4687974031753346
    theta_dot: -0.23658248796629908
  theta_td: 1.2528341568708774
  r_vp: 0.3
  theta_vp: 0.10297288348234539
  c: 1072.9052301631284
  duty_factor: 0.352800000000001
  mean_theta_step: 1.468362909186218
  mean_theta_stance: 1.4684177881604839
  peak_grf_y_bw: 2.2545261701493198
  residual: 1.3877787807814457e-15
  conditions:
    duty_factor: 0.3528
    damping_fraction: 0.1
vp_a_3.67:
  open_loop_eigenvalues:
  - 1.0490144730553739
  - 0.9739981372273038
  - 0.9739981372273038
  - 0.5052934083764373
  vp_type: vp_a
  speed: 3.67
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0538984589336562
    x_dot: 3.67
    theta: 1.4704479858858674
    theta_dot: -0.23279821256683647
  theta_td: 1.2327150896980865
  r_vp: 0.3
  theta_vp: 0.10129279529701629
  c: 936.6953268556533
  duty_factor: 0.33319999999999983
  mean_theta_step: 1.4700536098103194
  mean_theta_stance: 1.470101051910851
  peak_grf_y_bw: 2.371533727902257
  residual: 2.4424906541753444e-15
  conditions:
    duty_factor: 0.33320000000000005
    damping_fraction: 0.1
vp_a_3.89:
  open_loop_eigenvalues:
  - 1.0347737028327353
  - 0.975213877536037
  - 0.975213877536037
  - 0.38366216624629423
  vp_type: vp_a
  speed: 3.89
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0519533191716413
    x_dot: 3.89
    theta: 1.470701233401869
    theta_dot: -0.23122656927826818
  theta_td: 1.224182549212706
  r_vp: 0.3
  theta_vp: 0.10103364359468399
  c: 882.6944230797615
  duty_factor: 0.3243999999999999
  mean_theta_step: 1.470321036244838
  mean_theta_stance: 1.4703653393656284
  peak_grf_y_bw: 2.4305097859048157
  residual: 8.881784197001252e-16
  conditions:
    duty_factor: 0.3244
    damping_fraction: 0.1
vp_a_4.35:
  open_loop_eigenvalues:
  - 1.017488255543709
  - 0.9791022590751204
  - 0.9791022590751204
  - 0.17137623235195693
  vp_type: vp_a
  speed: 4.35
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0481797663887071
    x_dot: 4.35
    theta: 1.4705022974643236
    theta_dot: -0.22852438869958416
  theta_td: 1.206892984704541
  r_vp: 0.3
  theta_vp: 0.10122784344824277
  c: 781.997258738692
  duty_factor: 0.30599999999999966
  mean_theta_step: 1.470144956305093
  mean_theta_stance: 1.4701824668414631
  peak_grf_y_bw: 2.567810588787245
  residual: 1.304512053934559e-14
  conditions:
    duty_factor: 0.30600000000000005
    damping_fraction: 0.1
vp_a_4.77:
  open_loop_eigenvalues:
  - 1.0116696322257266
  - 0.9821241361243324
  - 0.9821241361243324
  - 0.03053256552395014
  vp_type: vp_a
  speed: 4.77
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0450676042393399
    x_dot: 4.77
    theta: 1.4696164630044448
    theta_dot: -0.22718213674793103
  theta_td: 1.191367431658341
  r_vp: 0.3
  theta_vp: 0.1021425265050376
  c: 702.3235414808673
  duty_factor: 0.2892000000000004
  mean_theta_step: 1.4692762216600586
  mean_theta_stance: 1.4693093634942476
  peak_grf_y_bw: 2.7112514938032217
  residual: 6.938893903907228e-16
  conditions:
    duty_factor: 0.28920000000000007
    damping_fraction: 0.1
