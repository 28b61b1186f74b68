# Default scenario: VP_B (-0.3 m, world frame), 5 m/s, a 20 cm step-down at step 10.
# Gait: fixed point of the apex map (tslip_vp.gait.fixed_point); gains: untuned placeholders.
/**:
  ros__parameters:
    model:
      m: 80.0
      J: 4.58
      l0: 1.0
      k: 20000.0
      d_hip: 0.1
      g: 9.81
      c: 600.0
plant:
  ros__parameters:
    n_steps: 60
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
      i_sd: 10
      drop_per_step: 0.0
      i_start: 1
    initial:
      x: 0.0
      y: 1.0534060902980793
      x_dot: 5.0
      theta: 1.4333558311637133
      theta_dot: 0.4170895131822155
controller:
  ros__parameters:
    vp_type: vp_b
    r_vp: -0.3
    theta_vp: 0.0
    theta_td: 1.1737910536322367
    xdot_des: 5.0
    theta_des: 1.4333558311637133
    k_y: 0.0
    k_xdot0: 0.0
    k_xdot: 0.0
    k_theta: 0.0
    k_theta_bar: 0.0
    k_r: 0.0
    k_theta_vp: 0.0
    i_sd: 10
    r_vp_offset: 0.0
    theta_vp_offset: 0.0
    ky_reference: ground_next
    r_vp_law: magnitude
    theta_bar_window: step
    theta_vp_window: stance
