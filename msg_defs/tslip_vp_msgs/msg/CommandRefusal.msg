# A command the plant refused (never integrated): NaN/inf or |torque| > sim.tau_max, or a
# touch-down command that is invalid (non-finite, theta_td outside (0, pi), r_vp = 0, unknown
# frame, wrong step, or none due). Published on `command_refusals` (RELIABLE, depth 100).

uint8 HIP_TORQUE=0
uint8 TOUCHDOWN=1

std_msgs/Header header      # stamp = simulation time of the plant's current tick
uint8 command               # HIP_TORQUE or TOUCHDOWN
uint64 tick                 # the tick the refused command said it answers
uint32 step                 # TOUCHDOWN: the step it was for; HIP_TORQUE: the plant's step
uint64 plant_tick           # the plant's tick when it refused the command
string reason               # why, as the core says it (CommandRefused message)
