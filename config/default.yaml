# Default scenario (the main job): VP_B at 5 m/s over a 20 cm step-down at step 3
# (only the plant's terrain knows where: the controller perceives the drop in the APEX event);
# 60 steps. The controller is the gain schedule's (schedule.yaml: one gain set per VP type and
# speed for every drop) on the level gait of config/gaits.yaml: written by
# `./tslip-vp schedule default`; rerun it after a change of the schedule (a test says so).
# Every scenario file is an overlay on this one. Gains tuned for one case are the exception:
# config/cases/<case>.yaml.
/**/plant:
  ros__parameters:
    n_steps: 60
    sim:
      mode: sampled
      control_rate: 1000.0
      h_max: 0.001
      h_cont: 0.02
      y_min: 0.5
      y_max: 5.0
      theta_min: 0.5235987755982988
      theta_max: 2.6179938779914944
      t_step_max: 5.0
      tau_max: 5000.0
      ground_sensing: true
    terrain:
      kind: step_down
      step_height: -0.2
      i_sd: 3
      drop_per_step: 0.0
      i_start: 1
      heights: []
    initial:
      x: 0.0
      y: 1.0540377216699421
      x_dot: 5.0
      theta: 1.4298387322060915
      theta_dot: 0.4185252572343212
/**/controller:
  ros__parameters:
    vp_type: vp_b
    r_vp: -0.3
    theta_vp: -6.4291523617131955e-06
    theta_td: 1.1732091332433587
    xdot_des: 5.0
    theta_des: 1.4303408374929705
    k_y: -0.11036158626339293
    k_xdot0: 0.1283606410280337
    k_xdot: -0.22981806487727302
    k_theta: -0.024227746068578197
    k_theta_bar: 0.06640385947823636
    k_r: 0.06033383642601848
    k_theta_vp: 0.023390140603430348
    r_vp_offset:
    - 0.21214069359540474
    - -0.7283184602242854
    - 0.3782664890417316
    theta_vp_offset:
    - -0.0009658552141629777
    - 0.008433951781530861
    - -0.010769332438399441
    theta_td_offset:
    - -0.00717322023740222
    - 0.04027848056385874
    - -0.012207107137431
    leg_damping_offset:
    - 11071.11338804797
    - -10445.474490898061
    - 3556.467666879366
    slope_window: 3
    slope_estimate: consecutive
    theta_td_slope_offset:
    - 0.39543897974665065
    - -0.33453087513499286
    - 0.11519344859557554
    slope_gains:
    - 0.2575446714550845
    - 0.0422123321279111
    - 0.09527607443356087
    - 0.0241453192101821
    - 0.07321560290303994
    - 0.01029518548239904
    - -0.0020479039064508517
    ky_reference: ground_next
    r_vp_law: magnitude
    theta_bar_window: step
    theta_vp_window: stance
    ground_input: apex
/**:
  ros__parameters:
    model:
      m: 80.0
      J: 4.58
      l0: 1.0
      k: 20000.0
      d_hip: 0.1
      g: 9.81
      c: 608.8975170504683
