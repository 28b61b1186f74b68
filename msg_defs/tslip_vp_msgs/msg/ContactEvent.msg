# A hybrid event, located in continuous time inside a control tick (not rounded to the tick).

uint8 TOUCHDOWN=0
uint8 TAKEOFF=1
uint8 APEX=2
uint8 FALL=3
uint8 DAMPING_LIMIT=4       # stance ended with the CoM's vertical velocity back at zero after
                            #   mid-stance: no take-off-to-apex flight follows; the step is invalid

# Take-off conditions (reason for TAKEOFF)
uint8 REASON_NONE=0
uint8 REASON_LEG_LENGTH=1   # leg back at its rest length l0
uint8 REASON_GRF_ZERO=2     # vertical GRF reached zero before l0 (bilinear damper)
uint8 REASON_DAMPING=3      # vertical CoM velocity zero after mid-stance (see DAMPING_LIMIT)
uint8 REASON_COM_LOW=4      # FALL: CoM height above ground below the safe minimum
uint8 REASON_COM_HIGH=5     # FALL: CoM height above ground above the safe maximum
uint8 REASON_PITCH=6        # FALL: trunk pitch out of the safe range
uint8 REASON_TRIP=7         # FALL: foot below a raised ground already at the apex (step-up too high)
uint8 REASON_TIME=8         # FALL: no event within the configured maximum step time

std_msgs/Header header      # stamp = simulation time of the tick that reports the event
uint64 run_id               # the plant's run (CONTRACT.md, "Run identity")
uint8 type
uint8 reason
uint32 step                 # step index after the event (an APEX starts this step)
uint64 tick                 # tick k whose interval (k-1, k] contains the event
float64 time                # exact event time [s]
State state                 # the plant state at the event instant (its tick field = tick above);
                            #   at an APEX, state.ground_height is already the ground of the new step

# Filled for APEX events (what the apex laws need about the step just finished):
float64 mean_theta_step     # mean trunk pitch from the previous apex to this one [rad]
float64 mean_theta_stance   # mean trunk pitch over the last stance [rad]
float64 theta_dot_takeoff   # trunk pitch rate at the last take-off [rad/s]
