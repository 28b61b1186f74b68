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
  - 1.6501120601175427
  - 0.9750498468547276
  - 0.9750498468547276
  - 0.91113856978502
  vp_type: vp_a
  speed: 2.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.066219419077235
    x_dot: 2.5
    theta: 1.4625336807349032
    theta_dot: -0.23991477606444087
  theta_td: 1.2852468943662603
  r_vp: 0.3
  theta_vp: 0.10932669205321272
  c: 1304.0167753905494
  duty_factor: 0.37999999999999967
  mean_theta_step: 1.462019979493027
  mean_theta_stance: 1.4620872937939509
  peak_grf_y_bw: 2.1246091732812906
  residual: 3.552713678800501e-15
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
  - 1.0714819158509004
  - 0.974104195888686
  - 0.974104195888686
  - 0.601906610720078
  vp_type: vp_a
  speed: 3.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0554694215449856
    x_dot: 3.5
    theta: 1.4700651192010181
    theta_dot: -0.2340963791643532
  theta_td: 1.2394906639197747
  r_vp: 0.3
  theta_vp: 0.10168019000611056
  c: 981.3389640719204
  duty_factor: 0.3399999999999995
  mean_theta_step: 1.4696576578887843
  mean_theta_stance: 1.4697073128270106
  peak_grf_y_bw: 2.328734273046772
  residual: 6.8833827526759706e-15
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
  - 1.0146634468302989
  - 0.9794393833586403
  - 0.9794393833586403
  - 0.11464043683002029
  vp_type: vp_a
  speed: 4.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0470312982162484
    x_dot: 4.5
    theta: 1.4702559530407335
    theta_dot: -0.22797398091599572
  theta_td: 1.2013406916493363
  r_vp: 0.3
  theta_vp: 0.10148337816711617
  c: 752.3186737518996
  duty_factor: 0.29999999999999905
  mean_theta_step: 1.4699053028466136
  mean_theta_stance: 1.4699412592661867
  peak_grf_y_bw: 2.6169643398477676
  residual: 5.9396931817445875e-15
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
