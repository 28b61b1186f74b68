# Hip torque for one control tick, from the controller to the plant.
std_msgs/Header header      # stamp = simulation time of the state it answers
uint64 tick                 # the State.tick this command answers; held for (tick, tick+1]
float64 torque              # torque of the trunk on the leg [N m], counter-clockwise positive
