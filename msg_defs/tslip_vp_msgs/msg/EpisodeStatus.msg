# Status of the plant's episode. Published when the plant starts, when it begins ticking, while
# it waits for an overdue command, and once at the end (final = true). QoS: RELIABLE,
# TRANSIENT_LOCAL, depth 1, so a node that joins late still gets the latest status.

uint8 STARTING=0            # waiting for the controller (and any listed subscriber) to be discovered
uint8 RUNNING=1
uint8 WAITING=2             # lockstep: a command due for `ticks` is overdue (still within the timeout)
uint8 COMPLETED=3           # final: n_steps steps completed               (plant exit status 0)
uint8 FALL=4                # final: fall (see reason)                      (exit status 1)
uint8 DAMPING_LIMIT=5       # final: stance ended at the damping limit      (exit status 1)
uint8 ERROR=6               # final: command timeout, refused command never replaced, discovery
                            #   timeout, interrupted, ...                   (exit status 2)

std_msgs/Header header      # stamp = simulation time of the plant's current tick
uint8 code                  # one of the constants above
string status               # its name: starting, running, waiting, completed, fall, damping_limit, error
string reason               # human-readable reason (fall reason, what timed out, ...); may be empty
bool final                  # true on the last status of the episode
string mode                 # transport mode: lockstep | realtime
uint32 steps                # completed steps (apexes reached after the initial one)
uint64 ticks                # control ticks integrated so far
float64 sim_time            # simulation time [s]
float64 wall_time           # wall-clock time since tick 0 [s]
uint64 commands_received    # hip torque + touch-down commands received
uint64 commands_late        # arrived after the tick they answer had been integrated (realtime), or stale
uint64 commands_missing     # realtime: ticks integrated without the command due (last valid one held)
uint64 commands_refused     # NaN/inf, beyond sim.tau_max, or an invalid touch-down command
