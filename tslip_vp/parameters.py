"""What each parameter of the plant and controller nodes means: descriptions with units,
the closed ranges, the read-only ones, and the nodes' transport.* defaults.

ROS-free data. The nodes turn it into a ParameterDescriptor per parameter and a
--help text (tslip_vp/ros/common.py); the scenario-file checks use the names
(tslip_vp/config.py). Defaults of the physics parameters are the default scenario's
(config/default.yaml); the core (tslip_vp/core/params.py) validates every value.
A core field without an entry here is described by its comment in params.py.
Units: SI, angles in rad (tslip_vp/core/CONVENTIONS.md).
"""
from __future__ import annotations

import math

# -- transport: node settings the physics ignores (msg_defs/tslip_vp_msgs/CONTRACT.md) -------
PLANT_TRANSPORT = {
    "transport.mode": "lockstep",
    "transport.command_timeout": 5.0,
    "transport.wait_log": 1.0,
    "transport.hold_timeout": 0.005,
    "transport.discovery_timeout": 30.0,
    "transport.wait_for": ["state", "contact"],
    "transport.run_id": 0,
    "transport.max_ahead": 100,
    "transport.history_depth": 5000,       # topics.HISTORY_DEPTH (a test checks they agree)
    "transport.expect_recorder": False,
    "transport.recorder_window": 1000,
    "transport.recorder_timeout": 2.0,
    "transport.dds_filters": False,
    "transport.cpu_latency_us": 0,
    "transport.cpu": -1,
}
CONTROLLER_TRANSPORT = {
    # command topics that must have this many subscribers before the first answer is
    # sent ("name" or "name:count"; a recorder adds one)
    "transport.wait_for": ["hip_torque", "touchdown"],
    "transport.run_id": 0,
    "transport.discovery_timeout": 30.0,
    "transport.plant_timeout": 10.0,
    "transport.dds_filters": False,
    "transport.cpu_latency_us": 0,
    "transport.cpu": -1,
}

DESCRIPTIONS = {
    # model (the `/**` section: both nodes)
    "model.m": "trunk mass [kg], > 0",
    "model.J": "trunk moment of inertia about the CoM [kg m^2], > 0",
    "model.l0": "leg rest length [m], > 0",
    "model.k": "leg stiffness [N/m], > 0",
    "model.d_hip": "hip below the CoM along the trunk axis [m], >= 0 and < model.l0",
    "model.g": "gravity [m/s^2], > 0",
    "model.c": "bilinear leg damping [N s/m^2], >= 0: F_damper = c * l_dot * (l - l0)",
    # plant
    "n_steps": "steps to run: the episode completes at apex n_steps [1], integer >= 1",
    "sim.mode": "hip law sampling: 'sampled' (torque held per tick; the only mode the plant "
                "node runs) | 'continuous' (in-process only)",
    "sim.control_rate": "controller rate = plant tick rate [Hz], > 0",
    "sim.h_max": "sampled mode: largest RK4 substep [s], > 0",
    "sim.h_cont": "continuous mode: step of the extrapolation integrator [s], > 0",
    "sim.y_min": "fall: CoM height above the ground below this [m], >= 0 and < sim.y_max",
    "sim.y_max": "fall: CoM height above the ground above this [m], > 0",
    "sim.theta_min": "fall: trunk pitch below this [rad], in [0, pi], < sim.theta_max",
    "sim.theta_max": "fall: trunk pitch above this [rad], in [0, pi]",
    "sim.t_step_max": "fall: a step longer than this [s], > 0",
    "sim.tau_max": "hip torque limit [N m], > 0: a larger command is refused",
    "sim.ground_sensing": "the plant reports the ground height (State, ContactEvent, APEX's "
                          "ground) [true/false]; false: NaN there, unperceived drops "
                          "(CONVENTIONS.md)",
    "terrain.kind": "'level' | 'step_down' | 'downhill' | 'sequence'",
    "terrain.step_height": "step_down: signed ground change at step terrain.i_sd [m] "
                           "(-0.2: 20 cm down)",
    "terrain.i_sd": "step_down: first step on the new ground [1], integer >= 0",
    "terrain.drop_per_step": "downhill: signed ground change at every apex from "
                             "terrain.i_start [m]",
    "terrain.i_start": "downhill: first lowered step [1], integer >= 0",
    "terrain.heights": "sequence: ground height of steps 0, 1, ... (the last holds) [m], "
                       "list of numbers; unset (null): none",
    "initial.x": "initial apex: CoM x [m]",
    "initial.y": "initial apex: CoM height, world frame [m]",
    "initial.x_dot": "initial apex: forward speed [m/s]",
    "initial.theta": "initial apex: trunk pitch from +x, counter-clockwise [rad] (pi/2 upright)",
    "initial.theta_dot": "initial apex: trunk pitch rate [rad/s]",
    # controller
    "vp_type": "'vp_a' (VP in the body frame) | 'vp_b' (VP in the world frame)",
    "r_vp": "desired VP radius r_vp^DES [m], != 0: > 0 above, < 0 below the CoM",
    "theta_vp": "desired VP angle theta_vp^DES [rad]",
    "theta_td": "leg angle at touch-down of step 0, measured down from +x [rad], in [0, pi]",
    "xdot_des": "target apex forward speed [m/s]",
    "theta_des": "target trunk pitch [rad] (the gait's own mean)",
    "k_y": "leg-angle law (eq. 3) gain on the apex height change [rad/m]",
    "k_xdot0": "leg-angle law gain on the speed error xdot_des - xdot [rad s/m]",
    "k_xdot": "leg-angle law gain on the speed change between apexes [rad s/m]",
    "k_theta": "leg-angle law gain on |theta_des - theta| at apex [1]",
    "k_theta_bar": "leg-angle law gain on theta_des - mean pitch over the last step [1]",
    "k_r": "VP radius law (eq. 4a) gain k_rVP [m s/rad]",
    "k_theta_vp": "VP angle law (eq. 4b) gain [1]",
    "r_vp_offset": "step offset r'_vp added to |r_vp| at an apex that perceives a ground "
                   "change dy: coefficients [a1, a2, a3] of a1 u + a2 u|u| + a3 u^3, "
                   "u = -dy / 0.4 m [m]",
    "theta_vp_offset": "step offset theta'_vp added to theta_vp, the same function of dy "
                       "[rad]",
    "theta_td_offset": "extension (0: off): step offset of theta_td, the same function of dy "
                       "[rad]",
    "leg_damping_offset": "leg damping the controller commands for a step: "
                          "max(0, model.c + f(s)), f with coefficients [a1, a2, a3] of the "
                          "offsets' form at s, the mean ground change over the last "
                          "slope_window apexes [N s/m^2]",
    "slope_window": "apexes whose perceived ground changes are averaged for the leg "
                    "damping law [1], integer >= 1",
    "slope_estimate": "what the slope estimate averages: 'mean' (every perceived change) | "
                      "'consecutive' (the part a change repeats of the one before: a slope, "
                      "not a single drop; the step offsets act on the rest)",
    "theta_td_slope_offset": "touch-down angle added for a slope: coefficients [a1, a2, a3] "
                             "of the offsets' form at the slope estimate [rad]",
    "slope_gains": "the apex laws' gains on a downhill: [k_y, k_xdot0, k_xdot, k_theta, "
                   "k_theta_bar, k_r, k_theta_vp] each plus this entry times u = -s / 0.4 m "
                   "(0 level or uphill) at the slope estimate s (k_r kept >= 0)",
    "leg_damping_drop_offset": "leg damping added on a drop's own step: coefficients [a1, a2, "
                               "a3] of the offsets' form at the change the step offsets answer "
                               "(dy less a slope's repeated part) [N s/m^2]",
    "ky_reference": "height change k_y acts on: 'ground_next' | 'ground_last' | 'world' | "
                    "'signed' (CONVENTIONS.md, Readings)",
    "r_vp_law": "VP radius law reading: 'magnitude' (sign kept) | 'literal'",
    "theta_bar_window": "k_theta_bar mean pitch over: 'step' (apex to apex) | 'stance'",
    "theta_vp_window": "VP angle law mean pitch over: 'stance' | 'step'",
    "ground_input": "where the controller's ground comes from: 'apex' (the APEX event's) | "
                    "'touchdown' (the foot height at the last touch-down, a drop seen one "
                    "step late) | 'none' (CONVENTIONS.md, Unperceived drops)",
    # transport
    "transport.mode": "'lockstep' (each tick waits for its commands) | 'realtime' "
                      "(ticks on the wall clock, the hold rule)",
    "transport.command_timeout": "lockstep: end with an error after waiting this long for a "
                                 "valid command; realtime: log that the controller is silent "
                                 "[s], > 0",
    "transport.wait_log": "lockstep: log and publish a WAITING status after waiting this long "
                          "for a command [s], > 0",
    "transport.hold_timeout": "realtime: a missing hip torque is replaced by the newest valid "
                              "one while it is at most this old in simulation time, by zero "
                              "torque after that [s], > 0",
    "transport.max_ahead": "a command for a tick beyond the plant's tick + this is refused "
                           "[ticks], integer >= 0",
    "transport.history_depth": "samples the stream writers (state, contact, clock, refusals) "
                               "keep for a reader that is behind (KEEP_LAST) [1], integer "
                               ">= 1; fixed at start",
    "transport.expect_recorder": "lockstep: keep within transport.recorder_window ticks of the "
                                 "run's recorder's progress (bringup --record sets it) "
                                 "[true/false]; fixed at start",
    "transport.recorder_window": "how far State may run ahead of the recorder's progress "
                                 "[ticks], integer >= 1, at most half of "
                                 "transport.history_depth; fixed at start",
    "transport.recorder_timeout": "no recorder progress this long: the recorder is lost (log, "
                                  "status) and the run goes on unrecorded [s], > 0; fixed at "
                                  "start",
    "transport.dds_filters": "true: strangers' commands are also kept off the readers inside "
                             "DDS (content filters), at a CPU cost per tick on both sides "
                             "(false: refused by the node's own checks) [true/false]; fixed at "
                             "start",
    "transport.cpu": "run this process (every thread) on this CPU only (sched_setaffinity); "
                     "the same CPU for the plant and its controller makes a lockstep tick's "
                     "wake-ups local (CONTRACT.md, Performance) [1], integer, < 0: wherever "
                     "the scheduler puts it; fixed at start",
    "use_sim_time": "rclpy's: follow /clock (the controller defaults to true)",
}
# the same name means different topics in the two nodes
ROLE_DESCRIPTIONS = {
    ("plant", "transport.wait_for"):
        "topics of the plant that must have subscribers before tick 0, 'name' or "
        "'name:count' [list of strings]",
    ("controller", "transport.wait_for"):
        "command topics that must have this many subscribers before the first answer, "
        "'name' or 'name:count' [list of strings]; fixed at start",
    ("plant", "transport.run_id"):
        "this run's identity in every message (CONTRACT.md, Run identity) [1], integer >= 0 "
        "(0: a random one)",
    ("controller", "transport.run_id"):
        "the plant run to answer [1], integer >= 0 (0: the run of the first State of tick 0 "
        "that arrives); fixed at start",
    ("plant", "transport.discovery_timeout"):
        "give up if the controller is not discovered within this [s], > 0; fixed at start",
    ("controller", "transport.discovery_timeout"):
        "give up (exit 2) if no State of its run arrives within this [s], > 0, counted from "
        "its plant's latest starting status, if any, and not while that plant warms up "
        "(loads or compiles its kernel) and is in the graph; fixed at start",
    ("controller", "transport.dds_filters"):
        "true: other runs' states and contact events are also kept off their readers inside "
        "DDS (content filters), at a CPU cost per sample (false: dropped by the controller's "
        "own checks) "
        "[true/false]; fixed at start",
    ("plant", "transport.cpu_latency_us"):
        "realtime: hold a PM QoS CPU latency request of this many microseconds for the run "
        "(/dev/cpu_dma_latency: idle CPUs wake within it; needs root; refused: logged, the run "
        "goes on) [us], integer, < 0: none; fixed at start",
    ("controller", "transport.cpu_latency_us"):
        "in a realtime run (its plant's status says so): hold a PM QoS CPU latency request "
        "of this many microseconds until exit (/dev/cpu_dma_latency; needs root; refused: "
        "logged) [us], integer, < 0: none; fixed at start",
    ("controller", "transport.plant_timeout"):
        "give up (exit 2) when its plant has been silent this long [s], > 0 (a plant that "
        "leaves the graph ends the controller sooner); fixed at start",
}

# Closed ranges of the core's valid set (inclusive at both ends, as FloatingPointRange is).
# Only these: a half-open or open set (k > 0, theta in (0, pi)) stays the core's to check.
RANGES = {
    "sim.theta_min": (0.0, math.pi),
    "sim.theta_max": (0.0, math.pi),
    "theta_td": (0.0, math.pi),
}
# Values read once at start: a change could never take effect.
READ_ONLY = {("plant", n) for n in ("transport.discovery_timeout", "transport.history_depth",
                                    "transport.expect_recorder", "transport.recorder_window",
                                    "transport.recorder_timeout", "transport.dds_filters",
                                    "transport.cpu_latency_us", "transport.cpu")} | {
    ("controller", n) for n in CONTROLLER_TRANSPORT}

# -- the recorder, player and markers nodes: {name: (default, description)} ------------------
# (the recorder's `topics` default is the contract's topic list, recorder_node.KNOWN_TYPES)
RECORDER = {
    "bag": ("", "bag folder to write; empty: `output`, else tslip_vp_<date>_<time> here"),
    "output": ("", "the bag folder, by rosbag2's name for it (ros2 bag record -o)"),
    "topics": (None, "topics to record, relative to the namespace (absolute ones as given); "
                     "'name=pkg/msg/Type' for a topic not in the contract [list of strings]"),
    "discover": (True, "also record every other topic that appears under the namespace"),
    "namespace": ("", "the simulation to record (empty: the node's own namespace)"),
    "flush_interval": (0.5, "flush the open chunk every this much simulation time [s]"),
    "wall_flush_interval": (1.0, "and every this much wall time while messages arrive [s]"),
    "compression": ("zstd", "chunk compression: 'zstd' | 'lz4' | 'none'"),
    "config": ("", "the scenario as YAML text, stored in the bag's provenance (wins over "
                   "config_file)"),
    "config_file": ("", "the scenario file, stored in full in the bag's provenance"),
    "stop_at_episode_end": (True, "stop after the plant's final episode status"),
    "stop_when_publishers_gone": (True, "stop once every publisher of the recorded topics "
                                        "has left the graph"),
    "end_grace": (5.0, "after the final status, stop after this long without a message [s]"),
    "fsync": (False, "fsync the bag file at every flush"),
    "transport.run_id": (0, "record only this plant run, and report its progress on "
                            "recorder_progress (the plant's flow control) [1], integer >= 0 "
                            "(0: the run of the first State it writes)"),
}
PLAYER = {
    "bag": ("", "the bag (folder or .mcap file) to play"),
    "rate": (1.0, "playback speed: log-time gaps are divided by this [1], > 0"),
    "fast": (False, "as fast as the subscribers take the messages (flow control paces it)"),
    "publish_clock": (False, "publish rosgraph_msgs/Clock on clock_topic at each new log time "
                             "(and skip the bag's own clock topics)"),
    "clock_topic": ("/clock", "where publish_clock publishes"),
    "topics": ([""], "play only these (fully qualified names; [''] : all) [list of strings]"),
    "remap": ([""], "'from_prefix:to_prefix' entries that move topics, e.g. '/sim1:/replay' "
                    "[list of strings]"),
    "wait_for_subscribers": (0, "before the first message, wait until every topic has this "
                                "many subscribers [1]"),
    "wait_timeout": (30.0, "the longest wait for subscribers and for acknowledgements [s]"),
}
MARKERS = {
    "rate": (30.0, "marker arrays per second of simulation time [Hz], > 0"),
    "grf_scale": (0.25, "GRF arrow length per body weight [m]"),
    "head": (0.4, "trunk drawn from the hip to this far above the CoM [m]"),
    "model.m": (80.0, "trunk mass, for the body weight [kg], > 0 (the scenario's '/**' "
                      "section sets it)"),
    "model.g": (9.81, "gravity, for the body weight [m/s^2], > 0"),
    "stop_when_publishers_gone": (True, "exit once the state publisher has left"),
    "wait_for_subscribers": (0, "take no state before `markers` has this many subscribers "
                                "(1 for a recorder) [1]"),
    "wait_timeout": (30.0, "the longest wait for those subscribers [s]"),
    "transport.run_id": (0, "draw only this plant run [1], integer >= 0 (0: the run of the "
                            "first State it sees)"),
}
OTHER_NODES = {"recorder": RECORDER, "player": PLAYER, "markers": MARKERS}
