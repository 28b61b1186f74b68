"""Topic names and QoS profiles of the node suite (msg_defs/tslip_vp_msgs/CONTRACT.md).

All names are relative: a namespace (`-r __ns:=/sim1`) puts a whole simulation
under /sim1/... . The plant publishes `clock` relative too; a controller with
use_sim_time subscribes the absolute /clock, so in a namespace it is started
with `-r /clock:=/sim1/clock` (bringup does this).
"""
import os

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

CLOCK = "clock"
STATE = "state"
CONTACT = "contact"
STEP_SUMMARY = "step_summary"
EPISODE_STATUS = "episode_status"
COMMAND_REFUSALS = "command_refusals"
HIP_TORQUE = "hip_torque"
TOUCHDOWN = "touchdown"

# Plant -> controller data, controller -> plant commands and the clock: RELIABLE,
# volatile, KEEP_ALL. A reader that falls behind (a recorder on a loaded machine)
# makes the writer wait instead of losing messages: its history fills, publish()
# blocks, and the nodes publish through takeloop.publish_waiting, which waits for
# the acknowledgements and retries. In lockstep nothing is ever far behind.
STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
COMMAND_QOS = STREAM_QOS
# /clock: RELIABLE writer (serves rclpy's BEST_EFFORT TimeSource reader too)
CLOCK_QOS = STREAM_QOS
# Latched: late joiners get the latest status.
STATUS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
# Step summaries are few; latched with a deep history so a late reader still
# gets every step of the episode.
SUMMARY_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
REFUSAL_QOS = COMMAND_QOS

# EpisodeStatus codes <-> names, and the plant's exit status for each final code
STATUS_NAMES = {0: "starting", 1: "running", 2: "waiting", 3: "completed", 4: "fall",
                5: "damping_limit", 6: "error"}
STATUS_CODES = {v: k for k, v in STATUS_NAMES.items()}
EXIT_CODES = {"completed": 0, "fall": 1, "damping_limit": 1, "error": 2}


def new_id() -> int:
    """A random non-zero 63-bit identity: run_id, controller_id (fits a ROS integer parameter)."""
    return int.from_bytes(os.urandom(8), "little") >> 1 or 1
