# sd_vp_b_4ms_20cm: step-down of 20 cm at 4 m/s with VP_B; gains tuned by CMA-ES.
# Rerun: ./tslip-vp simulate config/cases/sd_vp_b_4ms_20cm.yaml   (over DDS: ./tslip-vp run <this file>)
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
      step_height: -0.2
      i_sd: 3
      drop_per_step: 0.0
      i_start: 1
    initial:
      x: 0.0
      y: 1.0613320441763685
      x_dot: 4.0
      theta: 1.429532414320896
      theta_dot: 0.41106510924356493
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
    vp_type: vp_b
    r_vp: -0.3
    theta_vp: -2.4191593916457345e-05
    theta_td: 1.2153112127226062
    xdot_des: 4.0
    theta_des: 1.4300935081832826
    k_y: 0.005491461769737891
    k_xdot0: 0.12864547885866928
    k_xdot: -0.2786617516905931
    k_theta: -0.01052105016875349
    k_theta_bar: 0.08786643871989905
    k_r: 0.01208093011320446
    k_theta_vp: 0.09048157202126705
    r_vp_offset:
    - -0.10273446482186277
    - 0.0
    - 0.0
    theta_vp_offset:
    - 0.0005574370101300202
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
      c: 775.5211743629246
tuning:
  ros__parameters:
    tool: tslip_vp.gait.tuner (CMA-ES)
    objective: 'cases.evaluate: fall -> 1e4 + 1e4 (1 - fraction of the run survived);
      else mean(min(e,100)^2 over the 50 steps after the drop)/100 + (not recovered:
      100 + worst error after step 50) + steps_to_recover/50, with e = max(|dxdot|/1
      %, |dtheta_mean|/1 deg); + 1e3 max(0, rho_linear - 0.99)'
    seed: 2008617131
    generations: 5
    evaluations: 60
    popsize: 12
    max_generations: 40
    cost: 0.10151273193760711
    recovered: true
    steps_to_recover: 5
    rho_linear: 0.9591922937852444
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
