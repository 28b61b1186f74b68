# Apex command for the coming step, from the controller to the plant.
std_msgs/Header header      # stamp = simulation time of the apex tick it answers
uint64 run_id               # the plant run it answers (State.run_id)
uint64 controller_id        # the sending controller (random per controller process, never 0)
uint32 step                 # step index i this command is for (the step starting at apex i)
uint64 tick                 # the State.tick that reported apex i
float64 theta_td            # leg angle at touch-down theta_L^TD [rad] (CONVENTIONS.md)
float64 r_vp                # virtual point radius [m]: > 0 above the CoM (VP_A), < 0 below (VP_B)
float64 theta_vp            # virtual point angle [rad]
uint8 vp_frame              # VP_FRAME_BODY (VP_A) or VP_FRAME_WORLD (VP_B)
float64 leg_damping         # bilinear leg damping c for the stance of this step [N s/m^2] (>= 0)
uint8 VP_FRAME_BODY=0
uint8 VP_FRAME_WORLD=1
