# Per-step results of the core for step i (apex i -> apex i+1). SI units; BW = body weight m*g.
std_msgs/Header header
uint64 run_id               # the plant's run (CONTRACT.md, "Run identity")
uint32 step
bool valid                  # false if the step ended on a fall or at the damping limit
uint8 takeoff_reason        # ContactEvent.REASON_*
float64 t_apex              # time of apex i [s]
float64 step_time           # apex i -> apex i+1 [s]
float64 step_length         # CoM x travel apex to apex [m]
float64 stance_time         # [s]
float64 stance_start_pct    # touch-down time as % of the step time
float64 stance_end_pct      # take-off time as % of the step time
float64 duty_factor         # stance time / stride time, stride = two steps
float64 apex_x
float64 apex_y
float64 apex_height         # apex CoM height above the ground of step i [m]
float64 apex_x_dot
float64 apex_theta
float64 apex_theta_dot
float64 theta_td            # commands in force for this step
float64 r_vp
float64 theta_vp
float64 mean_theta_step     # [rad]
float64 mean_theta_stance   # [rad]
float64 peak_grf_y_bw
float64 peak_grf_x_bw       # max (propulsive) horizontal GRF [BW]
float64 min_grf_x_bw        # min (braking, negative) horizontal GRF [BW]
float64 mean_grf_y_bw       # over stance
float64 impulse_y           # [N s]
float64 impulse_braking     # integral of min(F_x, 0) [N s] (<= 0)
float64 impulse_propulsive  # integral of max(F_x, 0) [N s]
float64 work_spring_pos     # [J]
float64 work_spring_neg
float64 work_damper         # <= 0
float64 work_hip_pos
float64 work_hip_neg
float64 energy              # total mechanical energy at apex i+1 [J]
float64 ground_height       # ground of step i [m]
float64 leg_damping         # bilinear leg damping c in force for the stance of step i [N s/m^2]
