"""The node suite's DDS traffic stays off Fast DDS's shared-memory transport (fastdds_profile.xml:
user traffic on UDPv4 localhost; a SIGKILLed peer's shared-memory port held each survivor's
send ~1 s, CONTRACT.md "Peers that die"), and a reader with Fast DDS's defaults (as
`ros2 topic echo` would be: no profile, shared memory announced) still reads our topics."""
import os
import subprocess
import sys

from ros_harness import LEVEL, Sim, env, scenario
from tslip_vp.ros.common import PROFILE_ENVS


def shm_ports(pid: int) -> set:
    """The Fast DDS shared-memory ports (its own to listen on, or a peer's to send to) the
    process has open or mapped. Its own segment (/dev/shm/fastrtps_<id>) it has anyway: the
    transport, registered by rmw_fastrtps, makes it when it starts; nothing else writes it."""
    names = set()
    with open(f"/proc/{pid}/maps") as f:
        names |= {line.split(None, 5)[5].strip() for line in f if len(line.split(None, 5)) == 6}
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            names.add(os.readlink(f"/proc/{pid}/fd/{fd}"))
        except OSError:
            pass
    return {n for n in names if n.startswith("/dev/shm/fastrtps_port")}


# a third party: Fast DDS's defaults (no profile), the same localhost discovery range
READER = """
import sys, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from tslip_vp_msgs.msg import State
rclpy.init()
node = rclpy.create_node("third_party_reader")
got = []
node.create_subscription(State, sys.argv[1] + "/state", got.append,
                         QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
while len(got) < 100:
    rclpy.spin_once(node, timeout_sec=0.1)
ticks = [m.tick for m in got]
print("read", len(got), "in order", ticks == sorted(set(ticks)), flush=True)
shm = [l.split(None, 5)[5].strip() for l in open("/proc/self/maps") if "/dev/shm/fastrtps_port" in l]
print("shm", len(shm), flush=True)
"""


def test_the_nodes_use_no_shared_memory_and_a_default_reader_reads_them(tmp_path):
    path = scenario(tmp_path, "shm", n_steps=60, terrain=LEVEL)
    with Sim(tmp_path, path, "shm") as sim:
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) > 300, 60), sim.log("plant")
        # mid-run, every writer and reader of both matched and sending for hundreds of ticks
        for proc in (sim.plant, sim.controller):
            assert proc.poll() is None, sim.log(proc.name)
            assert shm_ports(proc.pid) == set(), proc.name
    # a third party: the plant waits for it (a third reader of its states) before tick 0
    reader_env = {k: v for k, v in env().items() if k not in PROFILE_ENVS}
    with Sim(tmp_path, path, "shm_reader", plant_params={
            "transport.wait_for": ["state:3", "contact:2", "step_summary:1"]}) as sim:
        out = subprocess.run([sys.executable, "-c", READER, sim.ns], env=reader_env,
                             capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        lines = dict(line.split(" ", 1) for line in out.stdout.splitlines())
        # 100 states in order (not necessarily consecutive: a KEEP_LAST reader that falls
        # behind loses the oldest, CONTRACT.md "Topics")
        assert lines["read"] == "100 in order True", out.stdout
        # it was a defaults participant: it listens on a shared-memory port
        assert int(lines["shm"]) > 0, out.stdout
        assert sim.wait_final().status == "completed", sim.log("plant")
