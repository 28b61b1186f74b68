# A command the plant refused (never integrated). Published on `command_refusals` (RELIABLE),
# rate-limited: `suppressed` counts the refusals not published since the previous one (every
# refusal is counted in EpisodeStatus either way).

uint8 HIP_TORQUE=0
uint8 TOUCHDOWN=1

# Why (cause)
uint8 INVALID=0             # NaN/inf, |torque| > sim.tau_max, theta_td outside (0, pi), r_vp = 0,
                            #   unknown frame, leg_damping < 0, ... (the core's reason)
uint8 STRANGER=1            # not from this run's bound controller (another run_id or controller_id)
uint8 NOT_DUE=2             # a touch-down command when none is due, or for the wrong step
uint8 TOO_LATE=3            # a touch-down command after the touch-down it was for, or one whose
                            #   angle would put the foot below the ground
uint8 TOO_FAR_AHEAD=4       # for a tick beyond the plant's tick + transport.max_ahead

std_msgs/Header header      # stamp = simulation time of the plant's current tick
uint64 run_id               # the plant's run
uint64 controller_id        # the controller_id the refused command carried
uint8 command               # HIP_TORQUE or TOUCHDOWN
uint8 cause                 # one of the causes above
uint64 tick                 # the tick the refused command said it answers
uint32 step                 # TOUCHDOWN: the step it was for; HIP_TORQUE: the plant's step
uint64 plant_tick           # the plant's tick when it refused the command
uint64 suppressed           # refusals not published since the previous CommandRefusal
string reason               # why, in a sentence (the core's reason for INVALID)
