# sd_vp_a_5ms_40cm: step-down of 40 cm at 5 m/s with VP_A; gains tuned by CMA-ES.
# Rerun: ./tslip-vp simulate config/cases/sd_vp_a_5ms_40cm.yaml   (over DDS: ./tslip-vp run <this file>)
# The 'tuning' section is provenance: no node reads it.
/**/plant:
  ros__parameters:
    n_steps: 553
    sim:
      mode: sampled
      control_rate: 1000.0
      h_max: 0.001
      h_cont: 0.01
      y_min: 0.5
      y_max: 5.0
      theta_min: 0.5235987755982988
      theta_max: 2.6179938779914944
      t_step_max: 5.0
      tau_max: 5000.0
    terrain:
      kind: step_down
      step_height: -0.4
      i_sd: 3
      drop_per_step: 0.0
      i_start: 1
    initial:
      x: 0.0
      y: 1.0435059020792476
      x_dot: 5.0
      theta: 1.4688939847835405
      theta_dot: -0.2269026236812108
/**/controller:
  ros__parameters:
    # set here, so that the case does not take them from config/default.yaml (the gain
    # schedule's run): the values it was tuned with
    slope_gains: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    leg_damping_offset: [0.0, 0.0, 0.0]
    leg_damping_drop_offset: [0.0, 0.0, 0.0]
    slope_window: 1
    slope_estimate: mean
    theta_td_slope_offset: [0.0, 0.0, 0.0]
    vp_type: vp_a
    r_vp: 0.3
    theta_vp: 0.10288821557695883
    theta_td: 1.1828358519986217
    xdot_des: 5.0
    theta_des: 1.4685608176881395
    k_y: 0.05514492051863826
    k_xdot0: 0.003374903954160835
    k_xdot: -0.1006376068197076
    k_theta: 0.011657050193666736
    k_theta_bar: 0.021102959085009403
    k_r: 0.08496995024555597
    k_theta_vp: 0.08506357888431178
    r_vp_offset:
    - -0.12050029614392857
    - 0.0
    - 0.0
    theta_vp_offset:
    - -0.030086998085487062
    - 0.0
    - 0.0
    theta_td_offset:
    - 0.0
    - 0.0
    - 0.0
    ky_reference: ground_next
    r_vp_law: magnitude
    theta_bar_window: step
    theta_vp_window: stance
/**:
  ros__parameters:
    model:
      m: 80.0
      J: 4.58
      l0: 1.0
      k: 20000.0
      d_hip: 0.1
      g: 9.81
      c: 662.8691188206469
tuning:
  ros__parameters:
    tool: tslip_vp.gait.tuner (CMA-ES)
    objective: 'cases.evaluate: fall -> 1e4 + 1e4 (1 - fraction of the run survived);
      else mean(min(e,100)^2 over the 50 steps after the drop)/100 + (not recovered:
      100 + worst error after step 50) + steps_to_recover/50, with e = max(|dxdot|/1
      %, |dtheta_mean|/1 deg); + 1e3 max(0, rho_linear - 0.99)'
    seed: 2050660811
    generations: 31
    evaluations: 372
    popsize: 12
    max_generations: 40
    cost: 0.9247894991167124
    recovered: true
    steps_to_recover: 38
    rho_linear: 0.980428402541174
    tslip_vp: 0.1.0
    git_revision: 2da109f87d244b960c7127846216959e2979cf26
    python: 3.11.7
    numpy: 2.4.6
    numba: 0.68.1
    scipy: 1.17.1
    cma: 4.6.0
    gaits: config/gaits.yaml
    offsets: 'tuned as r''_vp, theta''_vp at the case''s drop (apex 3 only); re-expressed
      as functions proportional to the perceived drop: a1 = offset * 0.4 m / drop'
