# level gaits the robustness runs start from (config/gaits.yaml's, or solved by ./tslip-vp robustness)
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
  - 1.1974775695907454
  - 1.1974775695907454
  - 1.1389052789785694
  - 0.9968695316181474
  vp_type: vp_b
  speed: 2.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0777115277780605
    x_dot: 2.5
    theta: 1.4047836705242354
    theta_dot: 0.3865880088717517
  theta_td: 1.2909773159898907
  r_vp: -0.3
  theta_vp: 0.0
  c: 1137.9234053013904
  duty_factor: 0.33333339244433025
  mean_theta_step: 1.4055210312928457
  mean_theta_stance: 1.405234662193612
  peak_grf_y_bw: 2.423610484293616
  residual: 3.681650812481507e-05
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
  - 1.151721231055444
  - 1.151721231055444
  - 0.9977188839216959
  - 0.7718866742850093
  vp_type: vp_b
  speed: 3.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0661002127554613
    x_dot: 3.5
    theta: 1.425776572361572
    theta_dot: 0.40709877990534216
  theta_td: 1.2379520265726187
  r_vp: -0.3
  theta_vp: 0.0
  c: 879.2677445044328
  duty_factor: 0.2999998274568589
  mean_theta_step: 1.4263836410947346
  mean_theta_stance: 1.426113361935679
  peak_grf_y_bw: 2.659919234781658
  residual: 4.4789453006011115e-05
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
  - 1.0794498238374466
  - 1.0794498238374466
  - 1.0079680521800856
  - 0.4756702094394586
  vp_type: vp_b
  speed: 4.5
  drop: 0.0
  initial:
    x: 0.0
    y: 1.057286882486621
    x_dot: 4.5
    theta: 1.4306997669696078
    theta_dot: 0.41438320629002395
  theta_td: 1.193971191483849
  r_vp: -0.3
  theta_vp: 0.0
  c: 686.1821886288785
  duty_factor: 0.26667000077248904
  mean_theta_step: 1.4312264993241093
  mean_theta_stance: 1.430958301351605
  peak_grf_y_bw: 2.9820005520268715
  residual: 7.705749046671428e-05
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
