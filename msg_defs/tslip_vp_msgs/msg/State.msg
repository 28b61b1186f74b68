# Plant state at one control tick: what a robot's state estimator reports.
# Frames: world frame, x forward, y up, origin on the initial ground level.
# Angles in radians; see tslip_vp/core/CONVENTIONS.md for every sign.

uint8 PHASE_FLIGHT=0
uint8 PHASE_STANCE=1

std_msgs/Header header      # stamp = simulation time = tick * control period; frame_id "world"
uint64 run_id               # the plant's run (CONTRACT.md, "Run identity"); never 0
uint64 tick                 # control tick index k (t = k * period)
uint32 step                 # step index i: increments at each apex (step i runs apex i -> apex i+1)
uint8 phase                 # PHASE_FLIGHT or PHASE_STANCE at the tick instant

float64 x                   # CoM position [m]
float64 y
float64 x_dot               # CoM velocity [m/s]
float64 y_dot
float64 theta               # trunk pitch [rad], from +x counter-clockwise; pi/2 = upright
float64 theta_dot           # trunk pitch rate [rad/s]

float64 foot_x              # foot point [m]: contact point in stance; in flight the foot of a
float64 foot_y              #   rest-length leg held at the commanded touch-down angle
float64 leg_length          # hip-to-foot distance l [m]
float64 leg_length_dot      # dl/dt [m/s] (0 in flight)
float64 leg_angle           # theta_L [rad]: angle at the hip from +x, measured downward (clockwise)
                            #   to the hip->foot vector; < pi/2 with the foot ahead of the hip
float64 leg_force           # axial leg force on the body along foot->hip [N]: (l0 - l)(k - c dl/dt); 0 in flight
float64 grf_x               # ground reaction force on the robot [N]; 0 in flight
float64 grf_y
float64 hip_torque          # torque of the trunk on the leg [N m], counter-clockwise positive, acting at this tick
float64 ground_height       # height of the ground under the robot (the ground of the current step) [m]
float64 time                # simulation time of this state [s], exact: tick * period at a tick, the
                            #   event instant inside a ContactEvent (header.stamp is rounded to ns)
