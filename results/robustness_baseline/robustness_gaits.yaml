# level gaits the robustness runs start from (config/gaits.yaml's, or solved by ./tslip-vp robustness)
vp_a_2.0:
  open_loop_eigenvalues:
  - 2.0938090214944696
  - 0.9727015867583642
  - 0.9727015867583642
  - 0.9225042530737969
  vp_type: vp_a
  speed: 2.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0728712222236902
    x_dot: 2.0
    theta: 1.4521275735837975
    theta_dot: -0.2362867589330947
  theta_td: 1.3149625979766872
  r_vp: 0.3
  theta_vp: 0.11984064150921211
  c: 1504.9007434172659
  duty_factor: 0.4000000000000012
  mean_theta_step: 1.4515364900566095
  mean_theta_stance: 1.4516154919162976
  peak_grf_y_bw: 2.0551628957316277
  residual: 1.3322676295501878e-15
  conditions:
    duty_factor: 0.4
    damping_fraction: 0.1
vp_a_2.5:
  open_loop_eigenvalues:
  - 1.6501120598114103
  - 0.9750498441711068
  - 0.9750498441711068
  - 0.9111385700846172
  vp_type: vp_a
  speed: 2.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0662194190772347
    x_dot: 2.5
    theta: 1.4625336807348974
    theta_dot: -0.23991477606444125
  theta_td: 1.2852468943662603
  r_vp: 0.3
  theta_vp: 0.10932669205321802
  c: 1304.0167753905296
  duty_factor: 0.37999999999999984
  mean_theta_step: 1.462019979493022
  mean_theta_stance: 1.4620872937939453
  peak_grf_y_bw: 2.1246091732812804
  residual: 3.9968028886505635e-15
  conditions:
    duty_factor: 0.38
    damping_fraction: 0.1
vp_a_3.0:
  open_loop_eigenvalues:
  - 1.2467545537538185
  - 0.975036586842903
  - 0.975036586842903
  - 0.8359924472143017
  vp_type: vp_a
  speed: 3.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0604833619421787
    x_dot: 3.0
    theta: 1.4676987390865877
    theta_dot: -0.2378834876947102
  theta_td: 1.2607800964171754
  r_vp: 0.3
  theta_vp: 0.10408814948311793
  c: 1129.086442520821
  duty_factor: 0.3600000000000003
  mean_theta_step: 1.4672458310065288
  mean_theta_stance: 1.4673035870529212
  peak_grf_y_bw: 2.2164257190477112
  residual: 4.9960036108132044e-15
  conditions:
    duty_factor: 0.36000000000000004
    damping_fraction: 0.1
vp_a_3.5:
  open_loop_eigenvalues:
  - 1.0714819161203952
  - 0.9741041988964986
  - 0.9741041988964986
  - 0.6019066091194213
  vp_type: vp_a
  speed: 3.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0554694215449854
    x_dot: 3.5
    theta: 1.4700651192010141
    theta_dot: -0.23409637916438178
  theta_td: 1.239490663919775
  r_vp: 0.3
  theta_vp: 0.10168019000611772
  c: 981.3389640719232
  duty_factor: 0.3400000000000005
  mean_theta_step: 1.4696576578887772
  mean_theta_stance: 1.4697073128270037
  peak_grf_y_bw: 2.3287342730467673
  residual: 1.3322676295501878e-15
  conditions:
    duty_factor: 0.34
    damping_fraction: 0.1
vp_a_4.0:
  open_loop_eigenvalues:
  - 1.0292134830825415
  - 0.9756908517578214
  - 0.9756908517578214
  - 0.32737318596826787
  vp_type: vp_a
  speed: 4.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0510157399158608
    x_dot: 4.0
    theta: 1.47073311077025
    theta_dot: -0.23049666027784838
  theta_td: 1.2199937377022148
  r_vp: 0.3
  theta_vp: 0.10100195867438214
  c: 857.205658887813
  duty_factor: 0.3199999999999992
  mean_theta_step: 1.4703595172886377
  mean_theta_stance: 1.4704024379774647
  peak_grf_y_bw: 2.4616397075897285
  residual: 5.10702591327572e-15
  conditions:
    duty_factor: 0.32
    damping_fraction: 0.1
vp_a_4.5:
  open_loop_eigenvalues:
  - 1.0146634460825854
  - 0.9794393775487782
  - 0.9794393775487782
  - 0.11464043184222489
  vp_type: vp_a
  speed: 4.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.047031298216249
    x_dot: 4.5
    theta: 1.4702559530407473
    theta_dot: -0.2279739809159802
  theta_td: 1.2013406916493383
  r_vp: 0.3
  theta_vp: 0.10148337816710201
  c: 752.3186737519012
  duty_factor: 0.3000000000000015
  mean_theta_step: 1.4699053028466293
  mean_theta_stance: 1.4699412592662018
  peak_grf_y_bw: 2.6169643398477422
  residual: 4.440892098500626e-15
  conditions:
    duty_factor: 0.30000000000000004
    damping_fraction: 0.1
vp_a_5.0:
  open_loop_eigenvalues:
  - 1.0106807821919153
  - 0.9833493964879668
  - 0.9833493964879668
  - 0.026192532262148766
  vp_type: vp_a
  speed: 5.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0435059020792476
    x_dot: 5.0
    theta: 1.4688939847835405
    theta_dot: -0.2269026236812108
  theta_td: 1.1828358519986217
  r_vp: 0.3
  theta_vp: 0.102885605739302
  c: 662.8691188206469
  duty_factor: 0.27999999999999997
  mean_theta_step: 1.4685608176881395
  mean_theta_stance: 1.46859149871157
  peak_grf_y_bw: 2.798100423067666
  residual: 4.440892098500626e-15
  conditions:
    duty_factor: 0.28
    damping_fraction: 0.1
vp_b_2.0:
  open_loop_eigenvalues:
  - 1.2547363433597012
  - 1.2249030449681555
  - 1.2249030449681555
  - 1.0049826212126234
  vp_type: vp_b
  speed: 2.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0843288335062298
    x_dot: 2.0
    theta: 1.3805320679772324
    theta_dot: 0.3607400885121817
  theta_td: 1.3237996228621753
  r_vp: -0.3
  theta_vp: 0.0
  c: 1291.729054365656
  duty_factor: 0.3499998734605339
  mean_theta_step: 1.3813435360728565
  mean_theta_stance: 1.3810457072635034
  peak_grf_y_bw: 2.335787885794289
  residual: 2.3824229544500142e-05
  conditions:
    duty_factor: 0.35
    damping_fraction: 0.1
vp_b_2.5:
  open_loop_eigenvalues:
  - 1.1974775673060125
  - 1.1974775673060125
  - 1.1389052844240921
  - 0.9968695294170763
  vp_type: vp_b
  speed: 2.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0777115277609048
    x_dot: 2.5
    theta: 1.404783670182162
    theta_dot: 0.38658800866193854
  theta_td: 1.290977315957782
  r_vp: -0.3
  theta_vp: 0.0
  c: 1137.923405839755
  duty_factor: 0.33333339244843246
  mean_theta_step: 1.4055210309119504
  mean_theta_stance: 1.4052346618115932
  peak_grf_y_bw: 2.4236104842745676
  residual: 3.681650582931795e-05
  conditions:
    duty_factor: 0.3333333333333333
    damping_fraction: 0.1
vp_b_3.0:
  open_loop_eigenvalues:
  - 1.1782537740222827
  - 1.1782537740222827
  - 1.0327937342441609
  - 0.9201219636660878
  vp_type: vp_b
  speed: 3.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0715681215713455
    x_dot: 3.0
    theta: 1.4182958707084612
    theta_dot: 0.4001490375651565
  theta_td: 1.2627956745347133
  r_vp: -0.3
  theta_vp: 0.0
  c: 999.7121828191758
  duty_factor: 0.3166673613793067
  mean_theta_step: 1.418962132592951
  mean_theta_stance: 1.4186863802192804
  peak_grf_y_bw: 2.5316451173611036
  residual: 4.229969466562622e-05
  conditions:
    duty_factor: 0.31666666666666665
    damping_fraction: 0.1
vp_b_3.5:
  open_loop_eigenvalues:
  - 1.1517212322822659
  - 1.1517212322822659
  - 0.9977188836043479
  - 0.7718866789122174
  vp_type: vp_b
  speed: 3.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.066100212704771
    x_dot: 3.5
    theta: 1.4257765715681474
    theta_dot: 0.4070987796022346
  theta_td: 1.2379520264715558
  r_vp: -0.3
  theta_vp: 0.0
  c: 879.2677424265428
  duty_factor: 0.2999998274101776
  mean_theta_step: 1.4263836402340957
  mean_theta_stance: 1.4261133610743328
  peak_grf_y_bw: 2.659919235177155
  residual: 4.478944923613781e-05
  conditions:
    duty_factor: 0.3
    damping_fraction: 0.1
vp_b_4.0:
  open_loop_eigenvalues:
  - 1.1136639100170787
  - 1.1136639100170787
  - 1.0053751127944057
  - 0.6132076550896061
  vp_type: vp_b
  speed: 4.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0613320441763685
    x_dot: 4.0
    theta: 1.429532414320896
    theta_dot: 0.41106510924356493
  theta_td: 1.2153112127226062
  r_vp: -0.3
  theta_vp: 0.0
  c: 775.5211743629246
  duty_factor: 0.2833344394714962
  mean_theta_step: 1.4300935081832826
  mean_theta_stance: 1.429826143311342
  peak_grf_y_bw: 2.809349952131014
  residual: 5.739575553320719e-05
  conditions:
    duty_factor: 0.2833333333333333
    damping_fraction: 0.1
vp_b_4.5:
  open_loop_eigenvalues:
  - 1.0794498262967587
  - 1.0794498262967587
  - 1.0079680476599415
  - 0.4756702015035395
  vp_type: vp_b
  speed: 4.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.057286882387935
    x_dot: 4.5
    theta: 1.4306997667429713
    theta_dot: 0.41438320652829286
  theta_td: 1.1939711914677542
  r_vp: -0.3
  theta_vp: 0.0
  c: 686.1821872388944
  duty_factor: 0.26667000092333076
  mean_theta_step: 1.431226499136771
  mean_theta_stance: 1.4309583011650664
  peak_grf_y_bw: 2.9820005503641336
  residual: 7.70574859467743e-05
  conditions:
    duty_factor: 0.26666666666666666
    damping_fraction: 0.1
vp_b_5.0:
  open_loop_eigenvalues:
  - 1.0549826396556399
  - 1.0549826396556399
  - 1.007854391503985
  - 0.35829672700202375
  vp_type: vp_b
  speed: 5.0
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0540377216699421
    x_dot: 5.0
    theta: 1.4298387322060915
    theta_dot: 0.4185252572343212
  theta_td: 1.1732091332433587
  r_vp: -0.3
  theta_vp: 0.0
  c: 608.8975170504683
  duty_factor: 0.25000584227015893
  mean_theta_step: 1.4303408374929705
  mean_theta_stance: 1.430065971579562
  peak_grf_y_bw: 3.1816419623318453
  residual: 9.967821241119168e-05
  conditions:
    duty_factor: 0.25
    damping_fraction: 0.1
