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
# volatile, KEEP_LAST with a deep history (transport.history_depth): a writer never
# blocks on a reader, so a reader that stops taking, dies or floods cannot stall the
# run (CONTRACT.md, "Flow control"). The run's own recorder stays lossless because the
# plant keeps within transport.recorder_window ticks of its RecorderProgress
# (takeloop.RecorderGate); any other reader that falls more than the depth behind loses
# the oldest samples. In lockstep the controller is never far behind.
HISTORY_DEPTH = 5000
RECORDER_PROGRESS = "recorder_progress"


def stream_qos(depth: int = HISTORY_DEPTH) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=int(depth),
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


STREAM_QOS = stream_qos()
COMMAND_QOS = STREAM_QOS
# /clock: RELIABLE writer (serves rclpy's BEST_EFFORT TimeSource reader too)
CLOCK_QOS = STREAM_QOS
# Latched: late joiners get the latest statuses (the last is the current one). Depth 50,
# not 1: a status lost in transport is resent on the writer's next heartbeat (3 s), and
# with depth 1 the next status (one per step) would have replaced it by then, lost to
# the recorder.
STATUS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
# Step summaries are few; latched with a deep history so a late reader still
# gets every step of the episode.
SUMMARY_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
REFUSAL_QOS = COMMAND_QOS
# The recorder's progress: only the latest counts.
PROGRESS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)

# EpisodeStatus codes <-> names, and the plant's exit status for each final code
STATUS_NAMES = {0: "starting", 1: "running", 2: "waiting", 3: "completed", 4: "fall",
                5: "damping_limit", 6: "error"}
STATUS_CODES = {v: k for k, v in STATUS_NAMES.items()}
EXIT_CODES = {"completed": 0, "fall": 1, "damping_limit": 1, "error": 2}


# EpisodeStatus.reason of the plant's first STARTING status, published before it loads (or,
# with a cold numba cache, compiles for minutes) its kernel: its controller does not count
# that against transport.discovery_timeout (CONTRACT.md, "Peers that die")
WARMING_UP = "warming up: loading (or compiling) the simulation kernel"


def new_id() -> int:
    """A random non-zero 63-bit identity: run_id, controller_id (fits a ROS integer parameter)."""
    return int.from_bytes(os.urandom(8), "little") >> 1 or 1
