# level gaits the robustness runs start from (config/gaits.yaml's, or solved by ./tslip-vp robustness)
vp_b_2.25:
  open_loop_eigenvalues:
  - 1.211383862761093
  - 1.2076968806578134
  - 1.2076968806578134
  - 1.0020507242485062
  vp_type: vp_b
  speed: 2.25
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0809834820444806
    x_dot: 2.25
    theta: 1.3944526923059695
    theta_dot: 0.3756429298328675
  theta_td: 1.3067268775965686
  r_vp: -0.3
  theta_vp: 0.0
  c: 1213.2617756573482
  duty_factor: 0.34166660747540456
  mean_theta_step: 1.3952272848256713
  mean_theta_stance: 1.3949351677572024
  peak_grf_y_bw: 2.3770956470613425
  residual: 2.6625102399702172e-05
  conditions:
    duty_factor: 0.3416666666666667
    damping_fraction: 0.1
vp_b_2.75:
  open_loop_eigenvalues:
  - 1.1893225789678723
  - 1.1893225789678723
  - 1.0677266805336114
  - 0.9775007396410474
  vp_type: vp_b
  speed: 2.75
  drop: 0.0
  initial:
    x: 0.0
    y: 1.074555723228554
    x_dot: 2.75
    theta: 1.4125042088269604
    theta_dot: 0.3945211378576028
  theta_td: 1.27638843068178
  r_vp: -0.3
  theta_vp: 0.0
  c: 1066.6947406642157
  duty_factor: 0.3250003158470091
  mean_theta_step: 1.4132046012814492
  mean_theta_stance: 1.4129251797978821
  peak_grf_y_bw: 2.4749632975771174
  residual: 3.711483998625198e-05
  conditions:
    duty_factor: 0.32499999999999996
    damping_fraction: 0.1
vp_b_3.25:
  open_loop_eigenvalues:
  - 1.1682710823461595
  - 1.1682710823461595
  - 0.98394068522369
  - 0.8679659360061471
  vp_type: vp_b
  speed: 3.25
  drop: 0.0
  initial:
    x: 0.0
    y: 1.068754032498283
    x_dot: 3.25
    theta: 1.422622599340323
    theta_dot: 0.40420854078121493
  theta_td: 1.2500337535218706
  r_vp: -0.3
  theta_vp: 0.0
  c: 937.2331482781134
  duty_factor: 0.30833266249719854
  mean_theta_step: 1.423258190435987
  mean_theta_stance: 1.4229844202766997
  peak_grf_y_bw: 2.5934472844154244
  residual: 4.861669530287216e-05
  conditions:
    duty_factor: 0.30833333333333335
    damping_fraction: 0.1
vp_b_3.75:
  open_loop_eigenvalues:
  - 1.1330001607837188
  - 1.1330001607837188
  - 1.0031644268845732
  - 0.6891731667762174
  vp_type: vp_b
  speed: 3.75
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0636256158832065
    x_dot: 3.75
    theta: 1.4280420019983031
    theta_dot: 0.40928409106569924
  theta_td: 1.226418480136593
  r_vp: -0.3
  theta_vp: 0.0
  c: 825.4327486228749
  duty_factor: 0.2916670619578718
  mean_theta_step: 1.428624552696608
  mean_theta_stance: 1.4283567626634641
  peak_grf_y_bw: 2.731789511287766
  residual: 5.065770401158076e-05
  conditions:
    duty_factor: 0.29166666666666663
    damping_fraction: 0.1
vp_b_4.25:
  open_loop_eigenvalues:
  - 1.1037508911844451
  - 1.1037508911844451
  - 0.9907953303287613
  - 0.5421268699900852
  vp_type: vp_b
  speed: 4.25
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0592285021268122
    x_dot: 4.25
    theta: 1.4304364351851289
    theta_dot: 0.4126822055111156
  theta_td: 1.204524864818877
  r_vp: -0.3
  theta_vp: 0.0
  c: 729.1318000258755
  duty_factor: 0.2749967392331067
  mean_theta_step: 1.4309798622228511
  mean_theta_stance: 1.4307107999077295
  peak_grf_y_bw: 2.892820757810463
  residual: 7.52849471661321e-05
  conditions:
    duty_factor: 0.275
    damping_fraction: 0.1
vp_b_4.75:
  open_loop_eigenvalues:
  - 1.075608143617662
  - 1.075608143617662
  - 0.9916479165246982
  - 0.41025233446646203
  vp_type: vp_b
  speed: 4.75
  drop: 0.0
  initial:
    x: 0.0
    y: 1.0555845532121457
    x_dot: 4.75
    theta: 1.4304965197280788
    theta_dot: 0.4163313591391454
  theta_td: 1.1835428178143113
  r_vp: -0.3
  theta_vp: 0.0
  c: 646.0539556693478
  duty_factor: 0.2583285963233022
  mean_theta_step: 1.431010550782279
  mean_theta_stance: 1.4307330956344002
  peak_grf_y_bw: 3.078920223364025
  residual: 9.130288361713923e-05
  conditions:
    duty_factor: 0.25833333333333336
    damping_fraction: 0.1
