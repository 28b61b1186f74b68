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
    theta_vp: -9.305731500198835e-06
    theta_td: 1.1732091332433587
    xdot_des: 5.0
    theta_des: 1.4303408374929705
    k_y: -0.07006908075490643
    k_xdot0: 0.11938524141290933
    k_xdot: -0.19675391339057438
    k_theta: -0.02112920884844324
    k_theta_bar: 0.06165553163603995
    k_r: 0.0660091259809878
    k_theta_vp: 0.03385553117447358
    r_vp_offset:
    - -0.09931031539157396
    - 0.12500686907090916
    - -0.05397970521535716
    theta_vp_offset:
    - -0.00036792225307968044
    - 0.0006248886993812877
    - -0.0003166440641269071
    theta_td_offset:
    - 0.09166726376181399
    - -0.0263253166686545
    - 0.006710774118562291
    leg_damping_offset:
    - 10495.076372581629
    - -9901.989862029344
    - 3371.422410036147
    slope_window: 3
    slope_estimate: consecutive
    theta_td_slope_offset:
    - 0.30880448467538885
    - -0.26124039306962965
    - 0.08995636584518801
    slope_gains:
    - -0.05287269186308984
    - -0.07082356931665906
    - -0.02609067463217651
    - 0.035380773777186354
    - 0.027055745439299086
    - 0.054723101156446484
    - -0.022883468673446403
    leg_damping_drop_offset:
    - 6757.293734660043
    - -7599.597134891449
    - 3183.798517836589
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
