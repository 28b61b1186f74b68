"""BagWriter output checked by independent readers (rosbags, mcap, mcap_ros2).

Messages are real CDR from rclpy; the checks compare decoded field values, not
bytes (Fast CDR leaves padding uninitialised).
"""

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

from geometry_msgs.msg import Point, PoseStamped  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_msgs.msg import ColorRGBA, Float64MultiArray, MultiArrayDimension  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from tslip_vp.bag import BagError, BagWriter, default_qos, open_bag, schema_text, type_hash  # noqa: E402
from tslip_vp.bag.metadata import decode_provenance  # noqa: E402

STEPS = 3000           # 3 s of simulation at 1 kHz
DT_NS = 1_000_000
FLUSH_S = 0.5
PROVENANCE = {"config": {"plant": {"mass": 80.0, "k": [20000, 25000]}, "rate_hz": 1000},
              "version": "0.1.0", "git_revision": "0123abc", "packages": {"mcap": "1.6.0"}}
TOPICS = {  # topic -> (type, qos, every n steps)
    "/clock": ("rosgraph_msgs/msg/Clock", default_qos(depth=1, reliability="best_effort"), 1),
    "/tslip/state": ("std_msgs/msg/Float64MultiArray", default_qos(depth=10), 1),
    "/tslip/pose": ("geometry_msgs/msg/PoseStamped", default_qos(depth=5), 10),
    "/tslip/markers": ("visualization_msgs/msg/MarkerArray",
                       default_qos(depth=1, durability="transient_local"), 100),
}


def stamp(msg, t_ns):
    msg.sec, msg.nanosec = divmod(t_ns, 1_000_000_000)


def state_values(i):
    return [float(i), math.sin(i * 1e-3), math.cos(i * 1e-3)] + [i * 0.5 + k for k in range(9)]


def make(topic, i):
    """The rclpy message written on topic at step i."""
    t = i * DT_NS
    if topic == "/clock":
        m = Clock()
        stamp(m.clock, t)
    elif topic == "/tslip/state":
        m = Float64MultiArray()
        m.layout.dim = [MultiArrayDimension(label="state", size=12, stride=12)]
        m.data = state_values(i)
    elif topic == "/tslip/pose":
        m = PoseStamped()
        stamp(m.header.stamp, t)
        m.header.frame_id = "world"
        m.pose.position.x, m.pose.position.z = i * 1e-3, 1.0 + 0.1 * math.sin(i * 1e-2)
        m.pose.orientation.z, m.pose.orientation.w = math.sin(i * 1e-4), math.cos(i * 1e-4)
    else:
        com = Marker(ns="com", id=i, type=Marker.SPHERE, action=Marker.ADD, text=f"step {i}")
        stamp(com.header.stamp, t)
        com.header.frame_id = "world"
        com.pose.position.x = i * 1e-3
        com.color = ColorRGBA(r=1.0, g=0.5, b=0.0, a=1.0)
        com.lifetime.sec = 2
        leg = Marker(ns="leg", id=i + 1, type=Marker.LINE_STRIP)
        leg.points = [Point(x=float(k), y=i * 1e-3, z=-float(k)) for k in range(i % 7 + 2)]
        leg.colors = [ColorRGBA(r=0.1 * k, a=1.0) for k in range(len(leg.points))]
        m = MarkerArray(markers=[com, leg])
    return m


def expected(topic):
    every = TOPICS[topic][2]
    return [i for i in range(STEPS) if i % every == 0]


def check(topic, i, m):
    """Compare a decoded message (rosbags or mcap_ros2 object) with make(topic, i)."""
    t = i * DT_NS
    sec, nsec = divmod(t, 1_000_000_000)
    if topic == "/clock":
        assert (m.clock.sec, m.clock.nanosec) == (sec, nsec)
    elif topic == "/tslip/state":
        assert list(m.data) == pytest.approx(state_values(i))
        assert (m.layout.dim[0].label, m.layout.dim[0].size) == ("state", 12)
    elif topic == "/tslip/pose":
        assert (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) == (sec, nsec, "world")
        assert m.pose.position.x == pytest.approx(i * 1e-3)
        assert m.pose.position.z == pytest.approx(1.0 + 0.1 * math.sin(i * 1e-2))
        assert m.pose.orientation.w == pytest.approx(math.cos(i * 1e-4))
    else:
        com, leg = m.markers
        assert (com.ns, com.id, com.type, com.text) == ("com", i, Marker.SPHERE, f"step {i}")
        assert (com.color.g, com.lifetime.sec, com.header.frame_id) == (0.5, 2, "world")
        assert [(p.x, p.z) for p in leg.points] == [(float(k), -float(k)) for k in range(i % 7 + 2)]
        assert len(leg.colors) == len(leg.points) and leg.type == Marker.LINE_STRIP


SAMPLES = {}  # topic -> the CDR bytes written at step 70


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """A bag with four topics and 6,330 messages; returns its folder."""
    path = tmp_path_factory.mktemp("bags") / "run"
    with BagWriter(path, PROVENANCE, flush_interval_s=FLUSH_S) as w:
        for topic, (type_name, qos, _) in TOPICS.items():
            w.add_topic(topic, type_name, qos)
        for i in range(STEPS):
            for topic, (_, _, every) in TOPICS.items():
                if i % every == 0:
                    data = serialize_message(make(topic, i))
                    if i == 70:
                        SAMPLES[topic] = data
                    # publish time 0.25 ms after receive time: only to show it is kept apart
                    w.write(topic, data, i * DT_NS, i * DT_NS + 250_000)
    return path


def test_rosbags_reads_every_message_with_the_bags_own_schemas(bag):
    with Reader(bag) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert set(conns) == set(TOPICS)
        store = get_typestore(Stores.EMPTY)
        for topic, c in conns.items():
            assert c.msgtype == TOPICS[topic][0]
            assert c.msgcount == len(expected(topic))
            assert c.msgdef.data == schema_text(c.msgtype)
            store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        for c in conns.values():  # the stored texts reproduce the installed type hashes
            assert store.hash_rihs01(c.msgtype) == c.digest == type_hash(c.msgtype)
        seen = {topic: [] for topic in TOPICS}
        for c, t, raw in reader.messages():
            i = t // DT_NS
            check(c.topic, i, store.deserialize_cdr(raw, c.msgtype))
            seen[c.topic].append(i)
    for topic in TOPICS:
        assert seen[topic] == expected(topic)


def test_anyreader_accepts_the_bag_and_its_type_hashes(bag):
    with AnyReader([bag]) as reader:  # AnyReader refuses a hash that does not match the text
        assert reader.message_count == sum(len(expected(t)) for t in TOPICS)
        m = next(reader.deserialize(raw, c.msgtype) for c, _, raw in
                 reader.messages([c for c in reader.connections if c.topic == "/tslip/markers"]))
        check("/tslip/markers", 0, m)


def test_metadata_yaml_is_rosbag2_version_9(bag):
    doc = yaml.safe_load((bag / "metadata.yaml").read_text())
    info = doc["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["run_0.mcap"] and (bag / "run_0.mcap").is_file()
    total = sum(len(expected(t)) for t in TOPICS)
    assert info["message_count"] == total == info["files"][0]["message_count"]
    assert info["starting_time"]["nanoseconds_since_epoch"] == 0
    assert info["duration"]["nanoseconds"] == (STEPS - 1) * DT_NS
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    for topic, (type_name, qos, _) in TOPICS.items():
        meta = topics[topic]["topic_metadata"]
        assert topics[topic]["message_count"] == len(expected(topic))
        assert meta["type"] == type_name and meta["serialization_format"] == "cdr"
        assert meta["offered_qos_profiles"] == [qos]  # a YAML list, words, infinite durations
        assert meta["type_description_hash"] == type_hash(type_name).strip() != ""
    markers_qos = topics["/tslip/markers"]["topic_metadata"]["offered_qos_profiles"]
    assert markers_qos[0]["durability"] == "transient_local"
    assert decode_provenance(info["custom_data"]) == PROVENANCE
    assert info["ros_distro"] == "jazzy"
    assert info["compression_format"] == "" and info["compression_mode"] == ""


def test_mcap_has_ros2_profile_schemas_channels_summary_and_indexes(bag):
    with open(bag / "run_0.mcap", "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary is not None
        stats = summary.statistics
        assert stats.message_count == sum(len(expected(t)) for t in TOPICS)
        assert {s.name for s in summary.schemas.values()} == {v[0] for v in TOPICS.values()}
        for s in summary.schemas.values():
            assert s.encoding == "ros2msg" and s.data.decode() == schema_text(s.name)
        for c in summary.channels.values():
            type_name, qos, _ = TOPICS[c.topic]
            assert c.message_encoding == "cdr"
            assert summary.schemas[c.schema_id].name == type_name
            assert yaml.safe_load(c.metadata["offered_qos_profiles"]) == [qos]
            assert c.metadata["topic_type_hash"] == type_hash(type_name)
            assert stats.channel_message_counts[c.id] == len(expected(c.topic))
        chunks = summary.chunk_indexes
        # closed on the flush interval of log time: 3 s / 0.5 s
        assert len(chunks) >= STEPS * DT_NS / (FLUSH_S * 1e9) - 1
        assert stats.chunk_count == len(chunks)
        for ci in chunks:
            assert ci.compression == "zstd" and ci.compressed_size < ci.uncompressed_size
            assert ci.message_end_time - ci.message_start_time <= FLUSH_S * 1e9
            assert ci.message_index_offsets and ci.message_index_length > 0
        assert set().union(*(ci.message_index_offsets for ci in chunks)) == set(summary.channels)
        meta = list(reader.iter_metadata())
        rosbag2 = [m for m in meta if m.name == "rosbag2"]
        assert len(rosbag2) == 2  # at open and at close; readers use the last
        last = yaml.safe_load(rosbag2[-1].metadata["serialized_metadata"])
        assert last["version"] == 9 and last["message_count"] == stats.message_count
        assert "rosbag2_bagfile_information" not in last
        mine = [m for m in meta if m.name == "tslip_vp"]
        assert len(mine) == 1 and decode_provenance(mine[0].metadata) == PROVENANCE
        first = next(reader.iter_messages())
        assert first[2].sequence == 0 and first[2].publish_time == first[2].log_time + 250_000
        assert first[2].data[:4] == b"\x00\x01\x00\x00"  # CDR little-endian encapsulation


def test_mcap_ros2_decoder_decodes_every_message(bag):
    counts = {topic: 0 for topic in TOPICS}
    with open(bag / "run_0.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            check(channel.topic, message.log_time // DT_NS, decoded)
            counts[channel.topic] += 1
    assert counts == {topic: len(expected(topic)) for topic in TOPICS}


def test_product_reader_reads_the_complete_bag(bag):
    b = open_bag(bag)
    assert not b.recovered and "a complete bag" in b.report
    assert b.provenance == PROVENANCE
    assert (b.start_ns, b.end_ns) == (0, (STEPS - 1) * DT_NS)
    for topic, (type_name, qos, _) in TOPICS.items():
        t = b.topics[topic]
        assert (t.type, t.count, t.qos, t.type_hash) == (type_name, len(expected(topic)), [qos],
                                                         type_hash(type_name))
    times = [t for _, _, t, _ in b.messages()]
    assert times == sorted(times) and len(times) == b.message_count
    pose = list(b.messages(topics=["/tslip/pose"]))
    assert [t // DT_NS for _, _, t, _ in pose] == expected("/tslip/pose")
    # Bytes come back exactly as written (re-serialising would differ in padding).
    assert pose[7][3] == SAMPLES["/tslip/pose"]
    assert open_bag(bag / "run_0.mcap").message_count == b.message_count  # the file alone


def test_chunks_reach_the_disk_within_the_flush_interval(tmp_path):
    """While the writer is open, a reader already sees everything but the last interval."""
    w = BagWriter(tmp_path / "open", {"version": "0.1.0"}, flush_interval_s=0.5)
    w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
    last = 2600
    for i in range(last + 1):
        w.write("/clock", serialize_message(make("/clock", i)), i * DT_NS)
    seen = open_bag(tmp_path / "open")
    assert seen.recovered and seen.provenance == {"version": "0.1.0"}
    times = [t for _, _, t, _ in seen.messages()]
    assert times == [i * DT_NS for i in range(len(times))]
    assert times[-1] >= (last - 500) * DT_NS
    w.close()
    done = open_bag(tmp_path / "open")
    assert not done.recovered and done.message_count == last + 1


@pytest.mark.parametrize("compression", ["lz4", "none"])
def test_other_compressions_are_readable(tmp_path, compression):
    with BagWriter(tmp_path / compression, {}, compression=compression) as w:
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
        for i in range(100):
            w.write("/clock", serialize_message(make("/clock", i)), i * DT_NS)
    with AnyReader([tmp_path / compression]) as reader:
        got = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert len(got) == 100
    check("/clock", 99, got[-1])


def test_fsync_flag_syncs_every_flush(tmp_path, monkeypatch):
    synced = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real(fd)))
    with BagWriter(tmp_path / "sync", {}, flush_interval_s=0.1, fsync=True) as w:
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
        opened = len(synced)
        for i in range(1000):  # 1 s of log time: ten flushes
            w.write("/clock", serialize_message(make("/clock", i)), i * DT_NS)
        assert len(synced) - opened >= 9
    assert open_bag(tmp_path / "sync").message_count == 1000


def test_the_bag_layer_does_not_import_rclpy():
    code = "import sys, tslip_vp.bag; assert 'rclpy' not in sys.modules, 'rclpy imported'"
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    subprocess.run([sys.executable, "-c", code], env=env, check=True)


def test_writer_refuses_mistakes_with_a_sentence(tmp_path):
    w = BagWriter(tmp_path / "w", {})
    w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
    # each refusal names its cause (words of its own sentence) and the thing refused
    bad = [
        (lambda: w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1)),
         ["/clock", "already added"]),
        (lambda: w.add_topic("clock2", "rosgraph_msgs/msg/Clock", default_qos(1)),
         ["clock2", "fully qualified"]),
        (lambda: w.add_topic("/x", "no_such_msgs/msg/Thing", default_qos(1)),
         ["no_such_msgs", "ament index"]),
        (lambda: w.add_topic("/x", "std_msgs/msg/NoSuchType", default_qos(1)),
         ["std_msgs/msg/NoSuchType", "not installed"]),
        (lambda: w.add_topic("/x", "not a type", default_qos(1)),
         ["'not a type'", "pkg/msg/Type"]),
        (lambda: w.add_topic("/x", "std_msgs/msg/Header", {"depth": 1}),
         ["QoS profile", "reliability", "got ['depth']"]),
        (lambda: w.add_topic("/x", "std_msgs/msg/Header", dict(default_qos(), reliability="RELIABLE")),
         ["reliability 'RELIABLE'", "'reliable'"]),
        (lambda: w.write("/nope", b"\x00\x01\x00\x00", 0), ["/nope", "not added"]),
        (lambda: w.write("/clock", b"\x00\x01\x00\x00", -1), ["negative", "-1 ns"]),
        (lambda: BagWriter(tmp_path / "w", {}), ["holds a bag", "never overwritten"]),
        (lambda: BagWriter(tmp_path / "p", {"bad": object()}), ["provenance", "JSON"]),
        (lambda: BagWriter(tmp_path / "w" / "w_0.mcap" / "x", {}),   # a file in the way
         ["w_0.mcap", "Not a directory"]),
    ]
    for call, words in bad:
        with pytest.raises(BagError) as e:
            call()
        msg = str(e.value)
        assert msg.endswith(".") and all(word in msg for word in words), (msg, words)
    w.close()
    with pytest.raises(BagError, match="closed"):
        w.write("/clock", b"\x00\x01\x00\x00", 0)
    assert open_bag(tmp_path / "w").message_count == 0
    assert not (tmp_path / "p").exists()  # refused before creating anything
