# Hip torque for one control tick, from the controller to the plant.
std_msgs/Header header      # stamp = simulation time of the state it answers
uint64 run_id               # the plant run it answers (State.run_id)
uint64 controller_id        # the sending controller (random per controller process, never 0)
uint64 tick                 # the State.tick this command answers; held for (tick, tick+1]
float64 torque              # torque of the trunk on the leg [N m], counter-clockwise positive
