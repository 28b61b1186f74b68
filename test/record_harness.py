"""Shared by the test_record_*, test_play_* and test_figures_* tests.

One private ROS_DOMAIN_ID per test run (held under an OS lock, shared with
test/ros_harness.py: tslip_vp.ros.launch.process_domain), discovery on localhost only, ROS logs in a temporary folder, a
namespace per test. Node processes (recorder, player, markers) run in their
own session and are stopped by their PID. Test publishers are an in-process
rclpy node with its own context, publishing real tslip_vp_msgs messages of an
engine run on the contract topics. Waits are on matched counts, acknowledgements,
files and exit codes, each with a deadline; nothing sleeps and then asserts.
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tslip_vp.ros.launch import process_domain

from ros_harness import unique_ns  # noqa: E402,F401  (one namespace rule for both harnesses)

DOMAIN_ID = process_domain().domain_id
os.environ["ROS_DOMAIN_ID"] = str(DOMAIN_ID)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_LOG_DIR", tempfile.mkdtemp(prefix="tslip_vp_test_rec_log_"))
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

REPO = Path(__file__).resolve().parents[1]
DEFAULT = REPO / "config" / "default.yaml"

# The node suite's own Fast DDS settings (tslip_vp/ros/fastdds_profile.xml: 2 s participant
# lease, 100 ms writer heartbeat; Fast DDS's defaults are 20 s and 3 s, and every wait for
# acknowledgements would take up to 3 s) for every process of these tests: the nodes, and
# this process's own participants (test publishers), so the recordings are made with the
# settings the product ships (this process's: conftest.py; the nodes we start: dds_env).
from tslip_vp.ros.common import DDS_PROFILE  # noqa: E402


def dds_env() -> dict:
    return dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=str(DDS_PROFILE))


def child_env() -> dict:
    """dds_env() for a node process that dies with this one (common.die_with_parent)."""
    from tslip_vp.ros.common import PARENT_ENV
    return dict(dds_env(), **{PARENT_ENV: str(os.getpid())})


def short_scenario(n_steps=4, **terrain):
    """config/default.yaml cut to n_steps (a step-down at terrain['i_sd'] if given: the
    controller perceives it there)."""
    import dataclasses
    from tslip_vp.config import load_scenario
    sc = load_scenario(DEFAULT)
    t = dataclasses.replace(sc.terrain, **terrain) if terrain else sc.terrain
    return dataclasses.replace(sc, n_steps=n_steps, terrain=t)


# -- node processes ------------------------------------------------------------------------
def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_value(x) for x in v) + "]"
    return str(v)


class NodeProc:
    """`python -m module --ros-args -r __ns:=ns -p k:=v ...` in its own session."""

    def __init__(self, module, tmp, name, namespace="", params=None, args=()):
        cmd = [sys.executable, "-m", module, *args, "--ros-args"]
        if namespace:
            cmd += ["-r", f"__ns:={namespace}"]
        for k, v in (params or {}).items():
            cmd += ["-p", f"{k}:={_value(v)}"]
        self.out_path, self.err_path = Path(tmp) / f"{name}.out", Path(tmp) / f"{name}.err"
        with open(self.out_path, "wb") as out, open(self.err_path, "wb") as err:
            self.popen = subprocess.Popen(cmd, stdout=out, stderr=err, cwd=tmp,
                                          start_new_session=True, env=child_env())
        self.pid = self.popen.pid

    def signal(self, sig):
        if self.popen.poll() is None:
            os.kill(self.pid, sig)

    def wait(self, timeout=30.0) -> int:
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError(f"{self.out_path.stem} did not exit within {timeout} s: "
                                 f"{self.output()}") from None

    def kill(self):
        if self.popen.poll() is None:
            os.kill(self.pid, signal.SIGKILL)
            self.popen.wait()

    def output(self) -> str:
        return (self.out_path.read_text(errors="replace") + self.err_path.read_text(
            errors="replace"))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.kill()


def recorder(tmp, bag, namespace, name="recorder", **params):
    params = {"bag": str(bag), **params}
    return NodeProc("tslip_vp.ros.recorder_node", tmp, name, namespace, params)


def player(tmp, bag, name="player", **params):
    return NodeProc("tslip_vp.ros.player_node", tmp, name, "", {"bag": str(bag), **params})


# -- test publishers -------------------------------------------------------------------------
CONTRACT_TOPICS = ("clock", "state", "contact", "step_summary", "episode_status", "hip_torque",
                   "touchdown", "markers")


class Publishers:
    """The contract topics of one namespace, published from this process.

    keep_all: KEEP_ALL writers (DDS flow control makes publish() wait for the
    slowest reliable reader), else the contract's KEEP_LAST depths.
    """

    def __init__(self, namespace, keep_all=True, topics=CONTRACT_TOPICS, name="test_plant"):
        import rclpy
        from rclpy.context import Context
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from tslip_vp.ros.engine_bag import QOS
        from tslip_vp.ros.recorder_node import KNOWN_TYPES, import_type
        self.context = Context()
        rclpy.init(context=self.context)      # the suite's profile: conftest.py
        self.node = rclpy.create_node(name, namespace=namespace, context=self.context)
        self.pubs = {}
        for t in topics:
            q = QOS[t]
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
                depth=q["depth"], reliability=ReliabilityPolicy.RELIABLE,
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if q["durability"] == "transient_local"
                            else DurabilityPolicy.VOLATILE))
            self.pubs[t] = self.node.create_publisher(import_type(KNOWN_TYPES[t]), t, qos)
        self.published = {t: [] for t in topics}

    def wait_matched(self, n=1, timeout=30.0, topics=None):
        deadline = time.monotonic() + timeout
        names = topics or list(self.pubs)
        while True:
            low = [t for t in names if self.pubs[t].get_subscription_count() < n]
            if not low:
                return
            assert time.monotonic() < deadline, f"no {n} subscriber(s) on {low} after {timeout} s"
            time.sleep(0.01)

    def publish(self, name, msg):
        from tslip_vp.ros.takeloop import publish_waiting
        publish_waiting(self.pubs[name], msg, timeout=30.0)   # a full KEEP_ALL writer waits
        self.published[name].append(msg)

    def publish_run(self, messages, stop_before=None, burst=50):
        """Publish (name, msg, stamp) items; stop_before: a name, e.g. 'episode_status'.

        A breath every `burst` messages: an unpaced burst can overflow the reader's receive
        queue (Fast DDS's shared-memory port queue when this was measured; our readers are on
        UDP since, a socket buffer), and a sample dropped there on a sparse topic is resent
        only at the next periodic heartbeat (3 s), which would make wait_acked slow (nothing
        is lost either way).
        """
        n = 0
        for name, msg, _ in messages:
            if name == stop_before:
                break
            if name in self.pubs:
                self.publish(name, msg)
                n += 1
                if burst and n % burst == 0:
                    time.sleep(0.0005)
        return n

    def wait_acked(self, timeout=30.0):
        """Until every reliable reader has acknowledged every message (all writers at once)."""
        from rclpy.duration import Duration
        deadline = time.monotonic() + timeout
        todo = dict(self.pubs)
        while todo:
            todo = {t: p for t, p in todo.items() if not p.wait_for_all_acked(Duration(seconds=0))}
            assert time.monotonic() < deadline, f"{sorted(todo)} not acknowledged in {timeout} s"
            if todo:
                time.sleep(0.01)

    def close(self):
        self.node.destroy_node()
        self.context.try_shutdown()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def wait_until(cond, timeout, what):
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, f"timed out after {timeout} s waiting for {what}"
        time.sleep(0.02)


def stream_counts(mcap_file):
    """{topic: messages} an independent reader (mcap's own stream reader, front to back,
    chunk CRCs checked) gets out of a file that may be cut short: up to the first
    record it cannot read."""
    from collections import Counter
    from mcap.records import Channel, Message
    from mcap.stream_reader import StreamReader
    channels, counts = {}, Counter()
    with open(mcap_file, "rb") as f:
        try:
            for rec in StreamReader(f, validate_crcs=True).records:
                if isinstance(rec, Channel):
                    channels[rec.id] = rec.topic
                elif isinstance(rec, Message):
                    counts[channels[rec.channel_id]] += 1
        except Exception:   # the cut: whatever came before it is what can be read
            pass
    return counts


def metadata_counts(bag):
    """{topic: message count} of a bag's metadata.yaml."""
    import yaml
    info = yaml.safe_load((Path(bag) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    per_topic = {t["topic_metadata"]["name"]: t["message_count"]
                 for t in info["topics_with_message_count"]}
    assert info["message_count"] == sum(per_topic.values())
    return per_topic


def flushed_count(bag_dir, topic) -> int:
    """Messages on topic that a recording bag's metadata.yaml says are flushed (0 if none)."""
    import yaml
    try:
        info = yaml.safe_load((Path(bag_dir) / "metadata.yaml").read_text())
    except (OSError, yaml.YAMLError):
        return 0
    topics = (info or {}).get("rosbag2_bagfile_information", {}).get("topics_with_message_count")
    return sum(t["message_count"] for t in topics or [] if t["topic_metadata"]["name"] == topic)


def subscribers_ready(node_name, namespace, topics, timeout=30.0, context_node=None):
    """Wait until node `node_name` subscribes every topic (graph), for processes we do not own."""
    def ok():
        for t in topics:
            infos = context_node.get_subscriptions_info_by_topic(f"{namespace}/{t}")
            if not any(i.node_name == node_name for i in infos):
                return False
        return True
    wait_until(ok, timeout, f"{node_name} subscribing {topics}")


# -- reading bags independently -------------------------------------------------------------
def read_rosbags(bag_dir):
    """{topic: [(log_time, message)]} read and deserialized by rosbags (every message)."""
    from rosbags.highlevel import AnyReader
    out = {}
    with AnyReader([Path(bag_dir)]) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
        types = {c.topic: c.msgtype for c in reader.connections}
    return out, types


def without_tick0_repeats(commands):
    """Commands in bag order without the binding handshake's repeats of the answers to
    State 0 (CONTRACT.md): each repeat must equal the first tick-0 command exactly."""
    first = next((c for c in commands if c.tick == 0), None)
    out = []
    for c in commands:
        if c.tick == 0 and c is not first:
            assert values(c) == values(first), ("a tick-0 command that is not a repeat",
                                                values(first), values(c))
            continue
        out.append(c)
    return out


def values(msg):
    """A message's field values as nested tuples, for rclpy and rosbags messages alike
    (field names from rclpy's or rosbags' definitions; NaN compares equal)."""
    import numpy as np
    if hasattr(msg, "get_fields_and_field_types"):
        names = list(msg.get_fields_and_field_types())
    elif hasattr(msg, "__dataclass_fields__"):   # rosbags: constants are ClassVars, not fields
        import dataclasses
        names = [f.name for f in dataclasses.fields(msg) if f.name != "__msgtype__"
                 and not str(f.type).startswith(("ClassVar", "typing.ClassVar"))]
    else:
        if isinstance(msg, float) and math.isnan(msg):
            return "nan"
        if isinstance(msg, (bytes, bytearray)):
            return tuple(msg)
        if isinstance(msg, (list, tuple)) or type(msg).__name__ in ("ndarray", "array"):
            return tuple(values(v) for v in (msg.tolist() if hasattr(msg, "tolist") else msg))
        if isinstance(msg, np.generic):
            return values(msg.item())
        return msg
    return tuple((n, values(getattr(msg, n))) for n in names)


def wire(msg):
    """msg as a subscriber gets it (float32 fields rounded): serialized and read back."""
    from rclpy.serialization import deserialize_message, serialize_message
    return deserialize_message(serialize_message(msg), type(msg))


def stamp_ns(msg):
    for path in ("header.stamp", "clock"):
        obj = msg
        try:
            for p in path.split("."):
                obj = getattr(obj, p)
            return obj.sec * 1_000_000_000 + obj.nanosec
        except AttributeError:
            continue
    if hasattr(msg, "markers") and len(msg.markers):
        s = msg.markers[0].header.stamp
        return s.sec * 1_000_000_000 + s.nanosec
    return None
