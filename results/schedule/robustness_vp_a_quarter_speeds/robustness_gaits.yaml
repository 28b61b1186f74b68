# level gaits the robustness runs start from (config/gaits.yaml's, or solved by ./tslip-vp robustness)
vp_a_2.2:
  open_loop_eigenvalues:
  - 1.8807127474314012
  - 0.9747735438571191
  - 0.9747735438571191
  - 0.9192512466135092
  vp_type: vp_a
  speed: 2.25
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0694204035741188
    x_dot: 2.25
    theta: 1.4582366948564711
    theta_dot: -0.23919239018249253
  theta_td: 1.2992853698789104
  r_vp: 0.3
  theta_vp: 0.11367305056417874
  c: 1401.6828271652432
  duty_factor: 0.3899999999999974
  mean_theta_step: 1.4576858888146111
  mean_theta_stance: 1.457758658645031
  peak_grf_y_bw: 2.086877264720974
  residual: 3.969047313034935e-15
  conditions:
    duty_factor: 0.39
    damping_fraction: 0.1
vp_a_2.8:
  open_loop_eigenvalues:
  - 1.4284607580121884
  - 0.9750315874550182
  - 0.9750315874550182
  - 0.888394650623928
  vp_type: vp_a
  speed: 2.75
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0632488419483326
    x_dot: 2.75
    theta: 1.4655726326281546
    theta_dot: -0.23929945168199043
  theta_td: 1.272506163942959
  r_vp: 0.3
  theta_vp: 0.1062482000926808
  c: 1213.0225091349832
  duty_factor: 0.369999999999999
  mean_theta_step: 1.4650918626107536
  mean_theta_stance: 1.4651543311932083
  peak_grf_y_bw: 2.1679031460735287
  residual: 1.5543122344752192e-15
  conditions:
    duty_factor: 0.37
    damping_fraction: 0.1
vp_a_3.2:
  open_loop_eigenvalues:
  - 1.1275202093942116
  - 0.9739531921962516
  - 0.9739531921962516
  - 0.7391290034742207
  vp_type: vp_a
  speed: 3.25
  drop: 0.0
  initial:
    x: 0.0
    y: 1.05789773788802
    x_dot: 3.25
    theta: 1.4691437568320977
    theta_dot: -0.2360448445157518
  theta_td: 1.249837690383802
  r_vp: 0.3
  theta_vp: 0.10261937312398786
  c: 1051.992625780487
  duty_factor: 0.3500000000000002
  mean_theta_step: 1.468715489017345
  mean_theta_stance: 1.4687691175701627
  peak_grf_y_bw: 2.2700865110776296
  residual: 2.248201624865942e-15
  conditions:
    duty_factor: 0.35000000000000003
    damping_fraction: 0.1
vp_a_3.8:
  open_loop_eigenvalues:
  - 1.0421492296356423
  - 0.9736003017229078
  - 0.9736003017229078
  - 0.45973947974095797
  vp_type: vp_a
  speed: 3.75
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0531800065174202
    x_dot: 3.75
    theta: 1.4705698897508515
    theta_dot: -0.23222097591052962
  theta_td: 1.2295850934565333
  r_vp: 0.3
  theta_vp: 0.10116455560882574
  c: 916.6016702117861
  duty_factor: 0.3300000000000003
  mean_theta_step: 1.4701802059472617
  mean_theta_stance: 1.4702261416929054
  peak_grf_y_bw: 2.3925362887364656
  residual: 1.3322676295501878e-15
  conditions:
    duty_factor: 0.33
    damping_fraction: 0.1
vp_a_4.2:
  open_loop_eigenvalues:
  - 1.0190650212874637
  - 0.9778412955834754
  - 0.9778412955834754
  - 0.21193174054284977
  vp_type: vp_a
  speed: 4.25
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0489676094554188
    x_dot: 4.25
    theta: 1.4706200845664685
    theta_dot: -0.22902540874754768
  theta_td: 1.210609628125793
  r_vp: 0.3
  theta_vp: 0.1011061101813809
  c: 802.6094726162212
  duty_factor: 0.3099999999999993
  mean_theta_step: 1.4702578569984286
  mean_theta_stance: 1.4702964957063027
  peak_grf_y_bw: 2.5362944207849805
  residual: 3.552713678800501e-15
  conditions:
    duty_factor: 0.31
    damping_fraction: 0.1
vp_a_4.8:
  open_loop_eigenvalues:
  - 1.0120460837922245
  - 0.981295160375687
  - 0.981295160375687
  - 0.03577154881388087
  vp_type: vp_a
  speed: 4.75
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0452083707003412
    x_dot: 4.75
    theta: 1.4696739035785484
    theta_dot: -0.22723417725035028
  theta_td: 1.1921068549083733
  r_vp: 0.3
  theta_vp: 0.10208047959458658
  c: 705.8831064499509
  duty_factor: 0.28999999999999815
  mean_theta_step: 1.4693325565140762
  mean_theta_stance: 1.4693656148322032
  peak_grf_y_bw: 2.704014980054625
  residual: 1.176836406102666e-14
  conditions:
    duty_factor: 0.29000000000000004
    damping_fraction: 0.1
