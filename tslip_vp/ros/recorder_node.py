"""Recorder node: every topic of one simulation into a rosbag2-layout MCAP bag.

    ros2 run tslip_vp recorder --ros-args -r __ns:=/sim1 -p bag:=runs/sim1 \\
        -p config_file:=config/default.yaml

What it records: the contract topics of the namespace (clock, state, contact,
step_summary, episode_status, command_refusals, hip_torque, touchdown,
markers), subscribed at start, plus every other topic that appears under the
namespace (graph discovery, parameter `discover`). Names in `topics` are
relative to the node's namespace; absolute ones (`/clock`) are taken as they
are; `name=pkg/msg/Type` gives the type of a topic that is not in the contract.

How (tslip_vp.bag.BagWriter does the file):
- raw subscriptions: the CDR bytes exactly as received go into the bag;
- QoS RELIABLE + KEEP_ALL on every subscription, so the recorder never drops a
  sample it was sent: when it falls behind, DDS flow control makes the writers
  wait (a KEEP_ALL writer blocks; a KEEP_LAST writer keeps `depth` unacknowledged
  samples, which must cover the recorder's worst lag);
- a receive loop that takes every ready message at once (takeloop.TakeLoop):
  rclpy's executor would be the bottleneck of the lockstep loop;
- log time = the message's own simulation-time stamp (header.stamp,
  Clock.clock, the first marker's header.stamp of a MarkerArray); a message
  without a stamp gets the latest clock time recorded so far. Simulation time is
  what `play` and Foxglove order and pace by, and a stamp is exact, where the
  time of reception would depend on the order DDS delivers topics in;
  publish time = the DDS source timestamp (wall clock), as rosbag2 records its
  send time;
- each channel's offered QoS as rosbag2 records it (get_publishers_info_by_topic
  at the topic's first message);
- provenance: the configuration (parameter `config` as YAML text, or
  `config_file`, stored in full with every default filled in), tslip_vp's
  version, the git revision, the package versions, the recorder's settings;
- the open chunk is flushed every `flush_interval` seconds of simulation time
  (default 0.5) and every `wall_flush_interval` seconds of wall time while
  messages arrive (default 1.0): a kill -9 loses at most that.

It stops, closes the bag and exits 0
- at the end of the episode: after an EpisodeStatus with final = true, once every
  publisher of the recorded topics has left the graph (the nodes exit after their
  messages are acknowledged), or after `end_grace` seconds without a message
  (default 5: longer than Fast DDS's 3 s heartbeat period, after which a sample
  lost on a sparse topic is resent);
- when every publisher has left the graph (`stop_when_publishers_gone`);
- on SIGINT/SIGTERM: it keeps taking messages until none has come for 0.2 s (at
  most 2 s), so what the nodes published just before is not cut off.
Before closing it takes whatever is still queued.

Flow control (CONTRACT.md, "Flow control"): it publishes tslip_vp_msgs/RecorderProgress on
`recorder_progress` in its namespace (the highest State tick of its run written, messages
written and flushed) every 50 ticks written and at least every 0.1 s; a plant that
expects a recorder keeps within its window of that progress. Its run is parameter
`transport.run_id`, else the run of the first State it writes. It does not record that
topic (its own, nor another recorder's).

One run (`transport.run_id` given, as bringup does): of the topics whose messages carry a
`run_id` (the contract's but clock and markers) it records only that run's, by the
message's own field, so an earlier run's latched statuses and summaries, an orphan's or a
stranger's messages are not in the bag and another run's final status does not end the
recording. Topics without a run_id are recorded as they come (one plant per namespace:
CONTRACT.md). 0: every run. (Not a DDS content filter, ros/filters.py: the first filter
set on a subscription re-creates its reader, and a publisher that matched the first one
may send it what the second never gets.)

It checks its own work: gaps in each publisher's sequence numbers (a KEEP_LAST
writer that overwrote samples the recorder had not acknowledged, or samples
published before it matched) are counted, reported in its last line ("LOST n
messages ...") and stored in the bag's `tslip_vp_recorder` metadata record.
"""
from __future__ import annotations

import importlib
import struct
import sys
import time
from pathlib import Path
from typing import Dict, Optional

KNOWN_TYPES = {   # the contract topics (msg_defs/tslip_vp_msgs/CONTRACT.md), relative names
    "clock": "rosgraph_msgs/msg/Clock",
    "state": "tslip_vp_msgs/msg/State",
    "contact": "tslip_vp_msgs/msg/ContactEvent",
    "step_summary": "tslip_vp_msgs/msg/StepSummary",
    "episode_status": "tslip_vp_msgs/msg/EpisodeStatus",
    "command_refusals": "tslip_vp_msgs/msg/CommandRefusal",
    "hip_torque": "tslip_vp_msgs/msg/HipTorqueCommand",
    "touchdown": "tslip_vp_msgs/msg/TouchdownCommand",
    "markers": "visualization_msgs/msg/MarkerArray",
}
# Latched in the contract (TRANSIENT_LOCAL): subscribed so, to get what was published
# before the recorder matched; re-subscribed VOLATILE if a publisher offers only that.
LATCHED = ("step_summary", "episode_status")
IGNORED = ("/rosout", "/parameter_events")
EPISODE_STATUS_TYPE = "tslip_vp_msgs/msg/EpisodeStatus"
STATE_TYPE = "tslip_vp_msgs/msg/State"
PROGRESS_EVERY = 50        # ticks: progress is published at least this often while states come
PROGRESS_PERIOD = 0.1      # s: and at least this often (RecorderProgress.msg)
INFINITE_NS = 9223372036854775807


class RecorderError(Exception):
    pass


def import_type(type_name: str):
    """'pkg/msg/Type' -> the rclpy message class."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3:
        raise RecorderError(f"'{type_name}' is not a message type name (pkg/msg/Type)")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.{parts[1]}"), parts[2])
    except (ImportError, AttributeError):
        raise RecorderError(f"the message type {type_name} is not installed") from None


# -- log time from the serialized message ------------------------------------------
def stamp_reader(msg_type):
    """A function cdr bytes -> stamp in ns (or None) for messages of msg_type.

    Reads the stamp straight from the CDR, without deserializing: a message that
    starts with a std_msgs/Header or a builtin_interfaces/Time has it at byte 4
    (after the encapsulation header); a message that starts with a sequence of
    such messages (visualization_msgs/MarkerArray) has the first element's at 8.
    """
    fields = list(msg_type.get_fields_and_field_types().values())
    first = fields[0] if fields else ""
    if first in ("std_msgs/Header", "builtin_interfaces/Time"):
        return _stamp_at(4)
    if first.startswith("sequence<") and first.endswith(">"):
        try:
            elem = import_type(first[len("sequence<"):-1])
        except RecorderError:
            return lambda data: None
        efields = list(elem.get_fields_and_field_types().values())
        if efields and efields[0] in ("std_msgs/Header", "builtin_interfaces/Time"):
            return _stamp_in_sequence()
    return lambda data: None


_LE, _BE = struct.Struct("<iI"), struct.Struct(">iI")
_LE_U32, _BE_U32 = struct.Struct("<I"), struct.Struct(">I")


def _endian(data):
    return (_LE, _LE_U32) if data[1] & 1 else (_BE, _BE_U32)


def _stamp_at(offset):
    def read(data):
        if len(data) < offset + 8:
            return None
        sec, nsec = _endian(data)[0].unpack_from(data, offset)
        return sec * 1_000_000_000 + nsec if sec >= 0 else None
    return read


def _stamp_in_sequence():
    def read(data):
        if len(data) < 16:
            return None
        pair, u32 = _endian(data)
        if u32.unpack_from(data, 4)[0] == 0:
            return None
        sec, nsec = pair.unpack_from(data, 8)
        return sec * 1_000_000_000 + nsec if sec >= 0 else None
    return read


_LE_U64, _BE_U64 = struct.Struct("<Q"), struct.Struct(">Q")


def run_id_reader(msg_type):
    """A function CDR bytes -> the message's run_id, or None if the type has no run_id.

    The contract's messages that begin with a std_msgs/Header and then `uint64 run_id` have
    it right after the header's frame_id, aligned to 8 (read without deserializing: a
    recorder takes every tick's messages); any other layout is deserialized."""
    fields = list(msg_type.get_fields_and_field_types().items())
    if "run_id" not in dict(fields):
        return None
    if len(fields) > 1 and fields[0][1] == "std_msgs/Header" and fields[1] == ("run_id", "uint64"):
        def read(data):
            u32 = _endian(data)[1]
            o = 4 + ((12 + u32.unpack_from(data, 12)[0] + 7) & ~7)   # after frame_id
            return (_LE_U64 if data[1] & 1 else _BE_U64).unpack_from(data, o)[0]
        return read
    from rclpy.serialization import deserialize_message
    return lambda data: deserialize_message(bytes(data), msg_type).run_id


def state_ids_reader():
    """A function State CDR bytes -> (run_id, tick)."""
    from .cdr import codec
    c = codec(STATE_TYPE)
    i_run, i_tick = c.index("run_id"), c.index("tick")

    def read(data):
        v = c.unpack(data)
        return v[i_run], v[i_tick]
    return read


# -- QoS as rosbag2 records it --------------------------------------------------------
def _duration(d) -> dict:
    ns = d.nanoseconds
    if ns >= INFINITE_NS or ns < 0:
        return {"sec": 9223372036, "nsec": 854775807}
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def qos_to_rosbag2(q) -> dict:
    """An rclpy QoSProfile (an offered one from the graph) in rosbag2's metadata form."""
    return {"history": q.history.short_key, "depth": int(q.depth),
            "reliability": q.reliability.short_key, "durability": q.durability.short_key,
            "deadline": _duration(q.deadline), "lifespan": _duration(q.lifespan),
            "liveliness": q.liveliness.short_key,
            "liveliness_lease_duration": _duration(q.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": bool(q.avoid_ros_namespace_conventions)}


# -- configuration for the provenance --------------------------------------------------
def load_config(config_text: str, config_file: str):
    """(config, error) for the provenance: the full scenario document when it loads.

    config_text (YAML of a parameter file) wins over config_file. A scenario
    file is stored in full (scenario_to_doc of load_scenario: every default
    filled in) together with the file's own text; anything else is stored as parsed.
    """
    import yaml
    if not config_text and not config_file:
        return None, ""
    raw_text = config_text
    if not raw_text:
        try:
            raw_text = Path(config_file).read_text()
        except OSError as e:
            raise RecorderError(f"cannot read the configuration file {config_file}: "
                                f"{e.strerror}") from None
    try:
        doc = yaml.safe_load(raw_text)
    except yaml.YAMLError as e:
        raise RecorderError(f"the configuration is not valid YAML: {e}") from None
    out = {"document": doc, "text": raw_text}
    try:
        import tempfile
        from ..config import load_scenario, scenario_to_doc
        with tempfile.NamedTemporaryFile("w", suffix=".yaml") as f:
            f.write(raw_text)
            f.flush()
            sc = load_scenario(f.name)
        full = scenario_to_doc(sc)
        # keep transport sections and settings the scenario does not model
        for section, body in (doc or {}).items():
            if section not in full:
                full[section] = body
        out["scenario"] = full
        return out, ""
    except Exception as e:  # not a scenario file: keep it as it is
        return out, f"the configuration is not a loadable scenario ({e}); stored as given"


class Recorder:
    """The recording logic of the node; `run()` until a stop condition."""

    def __init__(self, node, bag_path: str, topics, namespace: str, discover: bool = True,
                 flush_interval: float = 0.5, wall_flush_interval: float = 1.0,
                 compression: str = "zstd", provenance: Optional[dict] = None,
                 stop_at_episode_end: bool = True, stop_when_publishers_gone: bool = True,
                 end_grace: float = 5.0, fsync: bool = False, run_id: int = 0):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from ..bag import BagWriter
        from .takeloop import TakeLoop
        self.node, self.log = node, node.get_logger()
        self._qos = lambda durability=DurabilityPolicy.VOLATILE: QoSProfile(
            history=HistoryPolicy.KEEP_ALL, depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=durability)
        self._transient = DurabilityPolicy.TRANSIENT_LOCAL
        self._volatile = DurabilityPolicy.VOLATILE
        self.namespace = namespace.rstrip("/") or ""
        self.discover = discover
        self.stop_at_episode_end = stop_at_episode_end
        self.stop_when_publishers_gone = stop_when_publishers_gone
        self.end_grace = end_grace
        self.wall_flush_interval = wall_flush_interval
        self.loop = TakeLoop(node)
        self.writer = BagWriter(bag_path, provenance or {}, flush_interval_s=flush_interval,
                                compression=compression, fsync=fsync)
        self.bag_path = bag_path
        self._subs: Dict[str, dict] = {}    # topic -> {type, sub, stamp, added}
        self._last_clock_ns = 0
        self._written_since_flush = 0
        self._episode_ended = False
        self._last_message_wall = time.monotonic()
        self.stop_reason = ""
        # flow control: the progress of this run's states, published for the plant
        from tslip_vp_msgs.msg import RecorderProgress
        from .topics import PROGRESS_QOS, RECORDER_PROGRESS
        self.run_id = int(run_id)
        self.n_foreign = 0                   # messages of other runs not recorded
        self.tick = -1                       # highest State tick of the run written
        self._progress_topic = self._resolve(RECORDER_PROGRESS)
        self._progress = RecorderProgress()
        self._progress_pub = node.create_publisher(RecorderProgress, self._progress_topic,
                                                   PROGRESS_QOS)
        self._progress_tick, self._progress_wall = -1, 0.0
        self._state_ids = state_ids_reader()
        for entry in topics:
            name, _, type_name = entry.partition("=")
            name = self._resolve(name.strip())
            type_name = type_name.strip() or KNOWN_TYPES.get(name.rsplit("/", 1)[-1], "")
            if not type_name:
                if not discover:
                    raise RecorderError(f"topic {name}: no type given (write {name}=pkg/msg/Type)")
                continue  # its type comes from the graph
            self._subscribe(name, type_name, late=False)

    # -- topics ---------------------------------------------------------------------
    def _resolve(self, name: str) -> str:
        if name.startswith("/"):
            return name
        return f"{self.namespace}/{name}"

    def _in_namespace(self, name: str) -> bool:
        if name in IGNORED or "/_" in name or name == self._progress_topic:
            return False
        return name.startswith(self.namespace + "/")

    def _subscribe(self, topic: str, type_name: str, late: bool):
        msg_type = import_type(type_name)
        latched = not late and topic.rsplit("/", 1)[-1] in LATCHED
        if late:
            # joined after the publishers: take their history if they all keep one
            infos = self.node.get_publishers_info_by_topic(topic)
            latched = bool(infos) and all(i.qos_profile.durability == self._transient
                                          for i in infos)
        qos = self._qos(self._transient if latched else self._volatile)
        entry = {"type": type_name, "stamp": stamp_reader(msg_type), "added": False,
                 "is_status": type_name == EPISODE_STATUS_TYPE, "msg_type": msg_type,
                 "latched": latched,
                 "is_state": type_name == STATE_TYPE and topic == self._resolve("state")}
        # one run: its run_id read from each message (None: every run, or a type without one)
        entry["run_of"] = run_id_reader(msg_type) if self.run_id else None
        self._subs[topic] = entry
        self._make_sub(topic, entry, qos)

    def _make_sub(self, topic: str, entry: dict, qos):
        entry["sub"] = self.loop.subscribe(entry["msg_type"], topic, qos,
                                           lambda data, info, t=topic: self._on_message(t, data, info))

    def discover_topics(self):
        """Subscribe every new topic under the namespace (its first type, if it has several)."""
        for name, types in self.node.get_topic_names_and_types():
            if not types or not self._in_namespace(name):
                continue
            entry = self._subs.get(name)
            if entry is None:
                try:
                    self._subscribe(name, types[0], late=True)
                except RecorderError as e:
                    self.log.warning(f"not recording {name}: {e}")
                    self._subs[name] = {"type": types[0], "sub": None, "added": False,
                                        "warned": True}
            elif entry.get("latched") and entry.get("sub") is not None and not entry["added"]:
                self._relax_durability(name, entry)
            if entry is not None and entry["type"] not in types and not entry.get("warned"):
                entry["warned"] = True
                self.log.warning(f"{name} is published as {', '.join(types)}; the bag records "
                                 f"it as {entry['type']} only")

    def _relax_durability(self, name, entry):
        """A TRANSIENT_LOCAL reader matches no VOLATILE writer: subscribe VOLATILE instead
        while nothing has been received on the topic (so nothing can arrive twice)."""
        infos = self.node.get_publishers_info_by_topic(name)
        if any(i.qos_profile.durability != self._transient for i in infos):
            if self.loop.take(entry["sub"]):
                return   # it matched a latched publisher after all: keep it
            self.loop.unsubscribe(entry["sub"])
            entry["latched"] = False
            self._make_sub(name, entry, self._qos(self._volatile))

    # -- messages ---------------------------------------------------------------------
    def _on_message(self, topic, data, info):
        t = self._subs[topic]
        if t["run_of"] is not None and t["run_of"](data) != self.run_id:
            self.n_foreign += 1             # another run's
            return
        stamp = t["stamp"](data)
        if stamp is None:
            stamp = self._last_clock_ns
        elif t["type"] == "rosgraph_msgs/msg/Clock":
            self._last_clock_ns = max(self._last_clock_ns, stamp)
        if not t["added"]:
            self.writer.add_topic(topic, t["type"], self._channel_qos(topic, t))
            t["added"] = True
        self.writer.write(topic, data, stamp, info.get("source_timestamp") or stamp)
        self._check_sequence(t, info.get("publication_sequence_number"))
        self._written_since_flush += 1
        self._last_message_wall = time.monotonic()
        if t["is_state"]:
            self._on_state(data)
        if t["is_status"] and self.stop_at_episode_end and not self._episode_ended:
            if self._deserialize(data, t).final:
                self._episode_ended = True
                self.log.info(f"episode ended ({topic}); recording what is still in flight")

    @staticmethod
    def _deserialize(data, t):
        from rclpy.serialization import deserialize_message
        return deserialize_message(bytes(data), t["msg_type"])

    def _on_state(self, data):
        try:
            run_id, tick = self._state_ids(data)
        except Exception:      # not this contract's State layout: no progress from it
            return
        if not self.run_id:
            self.run_id = run_id
        if run_id == self.run_id and tick > self.tick:
            self.tick = tick
            if tick - self._progress_tick >= PROGRESS_EVERY:
                self.publish_progress()

    def publish_progress(self, final: bool = False):
        """RecorderProgress: what is written (and flushed) of this run."""
        m = self._progress
        m.header.stamp = self.node.get_clock().now().to_msg()
        m.run_id, m.tick = self.run_id, max(self.tick, 0)
        m.messages, m.messages_flushed = self.writer.message_count, self.writer.flushed_count
        m.final = final
        self._progress_pub.publish(m)
        self._progress_tick, self._progress_wall = self.tick, time.monotonic()

    @staticmethod
    def _check_sequence(t, seq):
        """Count messages the recorder never got, from gaps in the writer's sequence numbers
        (a KEEP_LAST writer overwrites samples the recorder has not acknowledged yet). Only
        for a topic with a single publisher: the numbers are per writer."""
        if seq is None or len(t.get("offered", ())) > 1:
            t["unchecked"] = True
            return
        last = t.get("seq")
        if last is None:
            t["missed_before_first"] = seq - 1      # published before the recorder matched
        elif seq > last + 1:
            t["lost"] = t.get("lost", 0) + seq - last - 1
        t["seq"] = seq if last is None else max(seq, last)

    def losses(self) -> dict:
        """{topic: messages its publisher sent that are not in the bag} (nonzero only)."""
        out = {}
        for name, t in self._subs.items():
            n = t.get("lost", 0) + t.get("missed_before_first", 0)
            if n:
                out[name] = n
        return out

    def _offered_qos(self, topic) -> list:
        """The offered QoS of the topic's publishers now, or as last seen: a publisher may
        have left by the time its (last) message is taken, e.g. a latched final status."""
        t = self._subs[topic]
        infos = self.node.get_publishers_info_by_topic(topic)
        profiles = [qos_to_rosbag2(i.qos_profile) for i in infos if i.topic_type == t["type"]]
        if profiles:
            t["offered"] = profiles
        return t.get("offered", [])

    def _channel_qos(self, topic, t) -> list:
        """The offered QoS written into the topic's channel, at its first message."""
        qos = self._offered_qos(topic)
        deadline = time.monotonic() + 1.0
        while not qos and t["sub"].get_publisher_count() > 0 and time.monotonic() < deadline:
            # matched, but the data came before the graph knew its publisher (a loaded
            # machine): the channel's QoS is written once, so give discovery a moment
            time.sleep(0.005)
            qos = self._offered_qos(topic)
        if qos:
            return qos
        # The publisher came and left before the graph was looked at (a late loop). What
        # the reader matched says what it offered: RELIABLE, and TRANSIENT_LOCAL if the
        # reader is (a VOLATILE writer never matches such a reader); the rest unknown.
        t["qos_inferred"] = True
        from ..bag import default_qos
        return [default_qos(depth=0, history="unknown",
                            durability="transient_local" if t["latched"] else "volatile")]

    def refresh_offered(self):
        """Remember the publishers' QoS of topics that have had no message yet."""
        for name, t in self._subs.items():
            if t.get("sub") is not None and not t["added"]:
                self._offered_qos(name)

    def publisher_count(self) -> int:
        """Publishers of the recorded topics: matched with a reader (DDS discovery, which
        data never overtakes) or in the graph (which may lag it, but also shows publishers
        whose QoS the reader does not match)."""
        return sum(max(t["sub"].get_publisher_count(), self.node.count_publishers(name))
                   for name, t in self._subs.items() if t.get("sub") is not None)

    # -- the loop -----------------------------------------------------------------------
    def run(self, stop_flag, poll_s: float = 0.05, drain_quiet: float = 0.2,
            drain_max: float = 2.0) -> str:
        """Record until a stop condition. After a signal it keeps taking messages until
        none has come for drain_quiet seconds (at most drain_max): the last ones the
        nodes published may still be in flight."""
        last_graph = last_flush = time.monotonic()
        drain_until = None
        while True:
            if drain_until is None and stop_flag():
                self.stop_reason = "signal"
                drain_until = time.monotonic() + drain_max
            if drain_until is not None:
                now = time.monotonic()
                if now >= drain_until or now - self._last_message_wall >= drain_quiet:
                    break
            # budget: the graph polls and flushes below keep their pace under a steady stream
            self.loop.spin_once(poll_s, budget_s=0.1)
            now = time.monotonic()
            if now - self._progress_wall >= PROGRESS_PERIOD:
                self.publish_progress()
            if self.wall_flush_interval and now - last_flush >= self.wall_flush_interval:
                last_flush = now
                if self._written_since_flush:
                    self.writer.flush()
                    self._written_since_flush = 0
            if (self._episode_ended and now - self._last_message_wall >= self.end_grace
                    and not self.loop.take_all()):
                self.stop_reason = "end of episode"
                break
            if now - last_graph >= 0.2:
                last_graph = now
                if self.discover:
                    self.discover_topics()
                self.refresh_offered()
                if self.stop_when_publishers_gone or self._episode_ended:
                    # a message received means a publisher was there, even if the recorder
                    # never saw it in the graph (e.g. it was stopped while they came and went)
                    if self.publisher_count() == 0 and self._settled():
                        self.stop_reason = ("end of episode" if self._episode_ended
                                            else "every publisher left")
                        break
        return self.stop_reason

    def _settled(self) -> bool:
        """Before the graph may stop the recording: take every message already received.
        A publisher that has left the graph had its last messages acknowledged, so they
        are in the readers, but the loop may not have taken them yet (a busy machine):
        the final EpisodeStatus among them decides why the recording stops."""
        self.loop.take_all()
        return self.writer.message_count > 0

    def close(self) -> str:
        """Take what is still queued, close the bag; returns a one-line summary."""
        try:
            self.loop.take_all()
        except Exception as e:  # the context may be shutting down: keep what we have
            self.log.warning(f"could not take the last queued messages: {e}")
        n = self.writer.message_count
        topics = sum(1 for t in self._subs.values() if t.get("added"))
        lost = self.losses()
        unchecked = sorted(k for k, t in self._subs.items() if t.get("unchecked"))
        inferred = sorted(k for k, t in self._subs.items() if t.get("qos_inferred"))
        import json
        self.writer.add_metadata("tslip_vp_recorder", {
            "lost": json.dumps(lost, sort_keys=True), "unchecked": json.dumps(unchecked),
            "qos_inferred": json.dumps(inferred), "stop_reason": self.stop_reason,
            "run_id": str(self.run_id), "other_runs_ignored": str(self.n_foreign)})
        self.writer.close()
        try:
            self.publish_progress(final=True)
        except Exception:  # the context may be shutting down
            pass
        self.loop.destroy()
        line = (f"recorded {n} messages on {topics} topics to {self.bag_path}"
                + (f" (stopped: {self.stop_reason})" if self.stop_reason else "")
                + (f"; {self.n_foreign} messages of other runs ignored" if self.n_foreign else ""))
        if lost:
            line += (f"; LOST {sum(lost.values())} messages the publishers sent ("
                     + ", ".join(f"{k}: {v}" for k, v in sorted(lost.items()))
                     + "): KEEP_LAST writers overwrote them before the recorder took them, "
                     "or they were published before it matched")
        return line


def main(args=None) -> int:
    """As the plant and the controller: once the bag is closed and the node shut down, the
    process ends without the interpreter's teardown (common.exit_now). With sys.exit a
    recorder that had printed its last line ("recorded N messages ... (stopped: end of
    episode)") was still alive 16 s later and bringup killed it, once in a suite on a loaded
    machine (rt7, 2026-12-15): the run's result said the recording was cut short."""
    from .common import exit_now
    exit_now(_main(args))


def _main(args=None) -> int:
    import rclpy
    from .. import provenance as prov
    from ..bag import BagError

    from ..core.params import ParameterError
    from ..parameters import RECORDER
    from .common import StopFlag, declare_table, init_rclpy, shutdown_rclpy
    init_rclpy(args)
    stop = StopFlag()          # SIGINT/SIGTERM: finish cleanly (close the bag, ack)
    node = rclpy.create_node("recorder")
    rec = None
    try:
        p = declare_table(node, RECORDER, {"topics": list(KNOWN_TYPES)}).__getitem__
        bag = p("bag") or p("output") or time.strftime("tslip_vp_%Y%m%d_%H%M%S")
        namespace = p("namespace") or node.get_namespace()
        config, note = load_config(p("config"), p("config_file"))
        if note:
            node.get_logger().warning(note)
        settings = {k: p(k) for k in ("topics", "discover", "flush_interval",
                                      "wall_flush_interval", "compression", "fsync",
                                      "stop_at_episode_end", "stop_when_publishers_gone",
                                      "end_grace")}
        settings.update(namespace=namespace, time_base="simulation time from message stamps")
        provenance = prov.provenance(config=config, config_file=p("config_file") or None,
                                     extra={"recorder": settings})
        rec = Recorder(node, bag, p("topics"), namespace, discover=p("discover"),
                       flush_interval=p("flush_interval"),
                       wall_flush_interval=p("wall_flush_interval"),
                       compression=p("compression"), provenance=provenance,
                       stop_at_episode_end=p("stop_at_episode_end"),
                       stop_when_publishers_gone=p("stop_when_publishers_gone"),
                       end_grace=p("end_grace"), fsync=p("fsync"),
                       run_id=p("transport.run_id"))
        node.get_logger().info(f"recording {namespace.rstrip('/')}/* to {bag}")
        rec.run(lambda: bool(stop) or not rclpy.ok())
        print(f"recorder: {rec.close()}", flush=True)
        return 0
    except (BagError, RecorderError, ParameterError) as e:
        print(f"recorder: {e}", file=sys.stderr, flush=True)
        if rec is not None:
            try:
                rec.writer.close()
            except Exception:
                pass
        return 2
    finally:
        node.destroy_node()
        shutdown_rclpy()


if __name__ == "__main__":
    from .entry import run as _run
    sys.exit(_run("recorder"))
