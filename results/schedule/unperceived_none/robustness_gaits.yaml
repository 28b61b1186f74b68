# level gaits the robustness runs start from (config/gaits.yaml's, or solved by ./tslip-vp robustness)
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
