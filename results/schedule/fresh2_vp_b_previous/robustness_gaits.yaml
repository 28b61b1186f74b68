# level gaits the robustness runs start from (config/gaits.yaml's, or solved by ./tslip-vp robustness)
vp_b_2.2:
  open_loop_eigenvalues:
  - 1.2160229158744755
  - 1.210754306853733
  - 1.210754306853733
  - 1.008008133277775
  vp_type: vp_b
  speed: 2.2
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0816499998746725
    x_dot: 2.2
    theta: 1.3920019037037297
    theta_dot: 0.37301026067115695
  theta_td: 1.3100314014085064
  r_vp: -0.3
  theta_vp: 0.0
  c: 1228.7360577472623
  duty_factor: 0.343333124649822
  mean_theta_step: 1.392784205881321
  mean_theta_stance: 1.392490876167347
  peak_grf_y_bw: 2.368411032440115
  residual: 2.7179948631772533e-05
  conditions:
    duty_factor: 0.3433333333333333
    damping_fraction: 0.1
vp_b_2.39:
  open_loop_eigenvalues:
  - 1.2025764272212869
  - 1.2025764272212869
  - 1.1500718914111263
  - 1.0178420520523213
  vp_type: vp_b
  speed: 2.39
  drop: 0.0
  initial:
    x: 0.0
    y: 1.079139839158205
    x_dot: 2.39
    theta: 1.4006110687695708
    theta_dot: 0.3822072573178203
  theta_td: 1.2977549223125957
  r_vp: -0.3
  theta_vp: 0.0
  c: 1170.5901537468824
  duty_factor: 0.3369995793817933
  mean_theta_step: 1.4013649201941851
  mean_theta_stance: 1.401075822618098
  peak_grf_y_bw: 2.402531046502904
  residual: 3.305614204807128e-05
  conditions:
    duty_factor: 0.33699999999999997
    damping_fraction: 0.1
vp_b_3.12:
  open_loop_eigenvalues:
  - 1.173905712330787
  - 1.173905712330787
  - 1.002046431773145
  - 0.9015667014106769
  vp_type: vp_b
  speed: 3.12
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0701951099390992
    x_dot: 3.12
    theta: 1.4205183671058148
    theta_dot: 0.40226502724521535
  theta_td: 1.2565757827962296
  r_vp: -0.3
  theta_vp: 0.0
  c: 969.1672258609907
  duty_factor: 0.3126667350487207
  mean_theta_step: 1.4211691408791391
  mean_theta_stance: 1.420894342263721
  peak_grf_y_bw: 2.560669555113061
  residual: 4.120513149485916e-05
  conditions:
    duty_factor: 0.31266666666666665
    damping_fraction: 0.1
vp_b_3.34:
  open_loop_eigenvalues:
  - 1.1610809558501862
  - 1.1610809558501862
  - 1.009996607130175
  - 0.8188732833062049
  vp_type: vp_b
  speed: 3.34
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0677668008131722
    x_dot: 3.34
    theta: 1.4239090120903557
    theta_dot: 0.4053531660642223
  theta_td: 1.245614272687699
  r_vp: -0.3
  theta_vp: 0.0
  c: 915.9747491044011
  duty_factor: 0.3053339547641402
  mean_theta_step: 1.424534247208026
  mean_theta_stance: 1.424264932512719
  peak_grf_y_bw: 2.616456181532364
  residual: 5.147188313436857e-05
  conditions:
    duty_factor: 0.30533333333333335
    damping_fraction: 0.1
vp_b_3.58:
  open_loop_eigenvalues:
  - 1.1466535089359535
  - 1.1466535089359535
  - 1.0001071815956846
  - 0.7443354156900327
  vp_type: vp_b
  speed: 3.58
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0652847608531517
    x_dot: 3.58
    theta: 1.4266461312512486
    theta_dot: 0.40784761683957144
  theta_td: 1.234209663274446
  r_vp: -0.3
  theta_vp: 0.0
  c: 861.6480296884433
  duty_factor: 0.29733324579546566
  mean_theta_step: 1.427245888137732
  mean_theta_stance: 1.4269785058594828
  peak_grf_y_bw: 2.6822809907108405
  residual: 5.795907214967144e-05
  conditions:
    duty_factor: 0.29733333333333334
    damping_fraction: 0.1
vp_b_4.12:
  open_loop_eigenvalues:
  - 1.101930269059537
  - 1.101930269059537
  - 1.0136638733394026
  - 0.5780542395396566
  vp_type: vp_b
  speed: 4.12
  drop: 0.0
  initial:
    x: 0.0
    y: 1.060287101957646
    x_dot: 4.12
    theta: 1.4300705987615359
    theta_dot: 0.41186063573275533
  theta_td: 1.2101036768132216
  r_vp: -0.3
  theta_vp: 0.0
  c: 752.8841813127085
  duty_factor: 0.2793373406989909
  mean_theta_step: 1.4306231382304948
  mean_theta_stance: 1.4303583289423991
  peak_grf_y_bw: 2.8483228086664494
  residual: 7.372638116542873e-05
  conditions:
    duty_factor: 0.2793333333333333
    damping_fraction: 0.1
vp_b_4.41:
  open_loop_eigenvalues:
  - 1.085869414222977
  - 1.085869414222977
  - 1.0055407481055723
  - 0.49876273702676055
  vp_type: vp_b
  speed: 4.41
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0579629878350711
    x_dot: 4.41
    theta: 1.4306362037087628
    theta_dot: 0.41375636194802723
  theta_td: 1.1977488076862775
  r_vp: -0.3
  theta_vp: 0.0
  c: 701.2777586776942
  duty_factor: 0.2696686820748715
  mean_theta_step: 1.4311681571743726
  mean_theta_stance: 1.4308993187792705
  peak_grf_y_bw: 2.949149166311657
  residual: 6.95853277203895e-05
  conditions:
    duty_factor: 0.26966666666666667
    damping_fraction: 0.1
vp_b_4.99:
  open_loop_eigenvalues:
  - 1.056451898379251
  - 1.056451898379251
  - 1.0067626545282338
  - 0.3603248547307453
  vp_type: vp_b
  speed: 4.99
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0540939271753373
    x_dot: 4.99
    theta: 1.429886731040944
    theta_dot: 0.41842844121433337
  theta_td: 1.1736235732347764
  r_vp: -0.3
  theta_vp: 0.0
  c: 610.3439636666709
  duty_factor: 0.25033821801157097
  mean_theta_step: 1.4303894475346584
  mean_theta_stance: 1.4301152128228471
  peak_grf_y_bw: 3.177327346677554
  residual: 0.00010181431533151653
  conditions:
    duty_factor: 0.25033333333333335
    damping_fraction: 0.1
