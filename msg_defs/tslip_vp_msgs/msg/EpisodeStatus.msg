# Status of the plant's episode. Published when the plant starts, when it begins ticking, once
# per step while it runs, while it waits for an overdue command, and once at the end
# (final = true). QoS: RELIABLE, TRANSIENT_LOCAL, depth 1, so a node that joins late still gets
# the latest status; a status of another run_id is another run's (CONTRACT.md, "Run identity").

uint16 CONTRACT_VERSION=2   # the version of the transport contract (CONTRACT.md) this plant speaks

uint8 STARTING=0            # waiting for the controller (and any listed subscriber) to be discovered
uint8 RUNNING=1
uint8 WAITING=2             # lockstep: a command due for `ticks` is overdue (still within the timeout)
uint8 COMPLETED=3           # final: n_steps steps completed               (plant exit status 0)
uint8 FALL=4                # final: fall (see reason)                      (exit status 1)
uint8 DAMPING_LIMIT=5       # final: stance ended at the damping limit      (exit status 1)
uint8 ERROR=6               # final: see cause                              (exit status 2)

# Why the episode ended (cause); CAUSE_NONE while it runs
uint8 CAUSE_NONE=0
uint8 CAUSE_COMPLETED=1
uint8 CAUSE_FALL=2
uint8 CAUSE_DAMPING_LIMIT=3
uint8 CAUSE_COMMAND_TIMEOUT=4     # lockstep: no valid command within transport.command_timeout
uint8 CAUSE_CONTROLLER_LOST=5     # the bound controller left the graph
uint8 CAUSE_SIGINT=6
uint8 CAUSE_SIGTERM=7
uint8 CAUSE_STRANGER_FLOOD=8      # commands of strangers kept the bound controller's from the plant
uint8 CAUSE_DISCOVERY_TIMEOUT=9   # the controller (or a listed subscriber) never appeared
uint8 CAUSE_PLANT_CONFLICT=10     # another plant already runs in this namespace
uint8 CAUSE_RECORDER_LOST=11      # the run's recorder stopped (when the run is set to stop then)
uint8 CAUSE_ERROR=12              # anything else (see reason)

std_msgs/Header header      # stamp = simulation time of the plant's current tick
uint16 contract_version     # CONTRACT_VERSION
uint64 run_id               # the plant's run
uint64 controller_id        # the controller the plant is bound to (0 before tick 0 was answered)
float64 start_time          # wall-clock (Unix) time the plant started [s]: with run_id, the
                            #   tie-break between two plants of one namespace (CONTRACT.md)
uint8 code                  # one of the status constants above
string status               # its name: starting, running, waiting, completed, fall, damping_limit, error
uint8 cause                 # one of the CAUSE_ constants
string reason               # what happened, in a sentence; may be empty
bool final                  # true on the last status of the episode
string mode                 # transport mode: lockstep | realtime
uint32 steps                # completed steps (apexes reached after the initial one)
uint64 ticks                # control ticks integrated so far
float64 sim_time            # simulation time [s]
float64 wall_time           # wall-clock time since tick 0 [s]
uint64 commands_received    # hip torque + touch-down commands received from the bound controller
uint64 commands_refused     # invalid commands of the bound controller (NaN/inf, over a limit, ...)
uint64 commands_foreign     # commands not of this run's bound controller (refused, counted only)
uint64 hip_torques_late     # arrived after their tick had been integrated (realtime), or stale
uint64 hip_torques_missing  # realtime: ticks integrated without their own hip torque (hold rule)
uint64 touchdowns_too_late  # realtime: touch-down commands refused as too late to apply
uint64 touchdowns_missing   # realtime: touch-downs made with the previous step's command (held)
uint64 overruns             # realtime: ticks started more than one period after their deadline
float64 overrun_max         # realtime: the largest such delay [s]
float64 latency_p50         # realtime: state published -> its hip torque received [s]
float64 latency_p99
float64 latency_max
