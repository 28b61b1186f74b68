"""A writer killed with SIGKILL loses at most its last flush interval; the reader
recovers the rest and repair turns it into a bag rosbags reads completely."""

import math
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
import yaml

os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

from mcap.reader import make_reader  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag2 import Reader, ReaderError  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from tslip_vp.bag import BagError, BagWriter, default_qos, open_bag, repair  # noqa: E402

from record_harness import metadata_counts, stream_counts  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
MS = 1_000_000
INTERVAL_S = 0.5
PROVENANCE = {"version": "0.1.0", "git_revision": "deadbeef", "config": {"seed": 3}}

# The child records two topics at 1 kHz of simulation time and appends every
# message it has written to a log, so the parent knows what reached write().
CHILD = r"""
import math, os, sys, time
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray
from tslip_vp.bag import BagWriter, default_qos
bag, log, interval = sys.argv[1], sys.argv[2], float(sys.argv[3])
fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_APPEND)
w = BagWriter(bag, eval(sys.argv[4]), flush_interval_s=interval)
w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
w.add_topic("/tslip/state", "std_msgs/msg/Float64MultiArray", default_qos(10))
for i in range(120_000):
    t = i * 1_000_000
    c = Clock()
    c.clock.sec, c.clock.nanosec = divmod(t, 1_000_000_000)
    w.write("/clock", serialize_message(c), t)
    os.write(fd, b"/clock %d\n" % t)
    w.write("/tslip/state", serialize_message(Float64MultiArray(data=[float(i), math.sin(i * 1e-3)])), t)
    os.write(fd, b"/tslip/state %d\n" % t)
    if i % 4 == 0:
        time.sleep(0.001)  # about 4 s of simulation per second: the kill lands mid-run
time.sleep(3600)  # never close: only a kill ends this writer
"""


def read_log(path):
    lines = path.read_text().split("\n")[:-1]  # a line cut by the kill has no newline
    return [(topic, int(t)) for topic, t in (line.split() for line in lines)]


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """Run the child until it has written 3.6 s of simulation, then SIGKILL it."""
    tmp = tmp_path_factory.mktemp("killed")
    bag, log = tmp / "run", tmp / "written.log"
    paths = [str(REPO)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(paths))
    with open(tmp / "child.err", "wb") as err:
        proc = subprocess.Popen([sys.executable, "-c", CHILD, str(bag), str(log), str(INTERVAL_S),
                                 repr(PROVENANCE)], env=env, stderr=err)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if log.exists() and (w := read_log(log)) and w[-1][1] >= 3600 * MS:
                break
            time.sleep(0.005)
        assert proc.poll() is None, f"the child stopped early: {(tmp / 'child.err').read_text()}"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    return bag, read_log(log)


def test_the_killed_bag_has_a_preliminary_metadata_yaml_but_rosbags_refuses_it(killed):
    bag, _ = killed
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    names = {t["topic_metadata"]["name"] for t in info["topics_with_message_count"]}
    assert names == {"/clock", "/tslip/state"}
    with pytest.raises(ReaderError):  # no footer: the independent reader needs repair
        with Reader(bag) as reader:
            list(reader.messages())


def test_reader_recovers_all_but_the_last_flush_interval(killed):
    bag, written = killed
    last = written[-1][1]
    b = open_bag(bag)
    print(b.report, f"(last logged write at {last / 1e9:.3f} s)")
    assert b.recovered
    assert f"recovered {b.message_count} messages on 2 topics" in b.report
    assert "not closed properly" in b.report
    assert b.provenance == PROVENANCE
    got = Counter((topic, t) for topic, _, t, _ in b.messages())
    assert max(got.values()) == 1
    must = [(topic, t) for topic, t in written if t <= last - INTERVAL_S * 1e9]
    assert len(must) > 5000 and not [m for m in must if m not in got]
    # Nothing invented: everything recovered was written (the kill may have come
    # between a write and its log line, so allow the step after the last logged one).
    logged = set(written)
    assert not [m for m in got if m not in logged and m[1] > last + MS]
    assert b.topics["/clock"].count == sum(1 for topic, _ in got if topic == "/clock")
    assert b.end_ns >= last - INTERVAL_S * 1e9
    # The recovered bytes decode with the bag's own definitions to what was written.
    store = get_typestore(Stores.EMPTY)
    for t in b.topics.values():
        store.register(get_types_from_msg(t.definition, t.type))
    for topic, type_name, t, data in b.messages():
        m = store.deserialize_cdr(data, type_name)
        if topic == "/clock":
            assert m.clock.sec * 1_000_000_000 + m.clock.nanosec == t
        else:
            assert list(m.data) == pytest.approx([t / MS, math.sin(t / MS * 1e-3)])


def test_repair_gives_a_bag_rosbags_reads_completely(killed, tmp_path):
    bag, _ = killed
    recovered = open_bag(bag)
    sentence = repair(bag, tmp_path / "fixed")
    assert sentence.startswith(recovered.report) and f"{recovered.message_count} messages" in sentence
    with Reader(tmp_path / "fixed") as reader:
        assert reader.message_count == recovered.message_count
        assert {c.topic: c.msgcount for c in reader.connections} == {
            name: t.count for name, t in recovered.topics.items()}
        assert sum(1 for _ in reader.messages()) == recovered.message_count
    with AnyReader([tmp_path / "fixed"]) as reader:  # also checks the type hashes
        last = None
        for c, t, raw in reader.messages():
            last = reader.deserialize(raw, c.msgtype), t
        assert last[1] == recovered.end_ns
    fixed = open_bag(tmp_path / "fixed")
    assert not fixed.recovered and fixed.provenance == PROVENANCE
    assert [(n, t.count, t.qos, t.type_hash) for n, t in sorted(fixed.topics.items())] == \
        [(n, t.count, t.qos, t.type_hash) for n, t in sorted(recovered.topics.items())]
    assert list(fixed.messages()) == list(recovered.messages())
    info = yaml.safe_load((tmp_path / "fixed/metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == recovered.message_count


@pytest.fixture(scope="module")
def complete(tmp_path_factory):
    path = tmp_path_factory.mktemp("complete") / "run"
    with BagWriter(path, PROVENANCE, flush_interval_s=INTERVAL_S) as w:
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
        for i in range(3000):
            c = Clock()
            c.clock.sec, c.clock.nanosec = divmod(i * MS, 1_000_000_000)
            w.write("/clock", serialize_message(c), i * MS)
    with open(path / "run_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    return path, (path / "run_0.mcap").read_bytes(), summary


def test_cuts_anywhere_recover_exactly_the_complete_chunks(complete, tmp_path):
    path, data, summary = complete
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 5
    sizes = []
    with open(path / "run_0.mcap", "rb") as f:
        reader = make_reader(f)
        for c in chunks:
            sizes.append(sum(1 for _ in reader.iter_messages(starting_at=c.message_start_time,
                                                              ending_at=c.message_end_time)))
    cuts = []  # (offset, messages that must survive)
    for k, c in enumerate(chunks[1:], 1):
        cuts += [(c.chunk_start_offset, sum(sizes[:k])),                      # on a boundary
                 (c.chunk_start_offset + c.chunk_length // 2, sum(sizes[:k]))]  # inside a chunk
    end = chunks[-1].chunk_start_offset + chunks[-1].chunk_length + chunks[-1].message_index_length
    cuts += [(end + 20, sum(sizes)), (len(data) - 3, sum(sizes))]  # in the summary / footer
    for n, (offset, survivors) in enumerate(cuts):
        cut = tmp_path / f"cut{n}.mcap"
        cut.write_bytes(data[:offset])
        b = open_bag(cut)
        assert b.recovered and b.message_count == survivors, (offset, b.report)
        assert [t for _, _, t, _ in b.messages()] == [i * MS for i in range(survivors)]
        assert b.provenance == PROVENANCE
    # cut inside the first chunk: nothing left to recover
    cut = tmp_path / "first.mcap"
    cut.write_bytes(data[:chunks[0].chunk_start_offset + 10])
    with pytest.raises(BagError, match="no messages can be recovered"):
        open_bag(cut)


def test_repair_of_a_complete_bag_copies_it_and_refuses_to_overwrite(complete, tmp_path):
    path, _, _ = complete
    assert "Wrote a complete bag with 3000 messages" in repair(path, tmp_path / "copy")
    assert open_bag(tmp_path / "copy").message_count == 3000
    with pytest.raises(BagError, match="new destination"):
        repair(path, path)
    with pytest.raises(BagError, match="already exists"):
        repair(path, tmp_path / "copy")


def test_a_killed_bags_metadata_yaml_claims_what_was_flushed(killed):
    """metadata.yaml of the killed bag: never more than an independent reader gets out of the
    .mcap, topic by topic, and at most one flush interval less (it follows the flushes)."""
    bag, _ = killed
    claimed, readable = metadata_counts(bag), stream_counts(bag / "run_0.mcap")
    assert set(claimed) == set(readable) == {"/clock", "/tslip/state"}
    per_interval = int(INTERVAL_S * 1000) + 1      # each topic: 1 kHz of simulation time
    for topic in claimed:
        assert readable[topic] - per_interval <= claimed[topic] <= readable[topic], \
            (topic, claimed[topic], readable[topic])


def test_metadata_yaml_never_counts_messages_not_yet_flushed(tmp_path):
    """A topic added while the open chunk holds unflushed messages: metadata.yaml, as a crash
    would leave it then (the files as the OS has them), claims no more than is readable."""
    import shutil
    w = BagWriter(tmp_path / "run", PROVENANCE, flush_interval_s=INTERVAL_S)
    w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))

    def clock(t):
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(t, 1_000_000_000)
        w.write("/clock", serialize_message(c), t)

    crashes = []
    for i in range(1200):                     # 1.2 s at 1 kHz: flushes at 0.5 s and 1.0 s
        clock(i * MS)
        if i == 300:                          # a topic appears mid-chunk (a late publisher)
            w.add_topic("/late", "rosgraph_msgs/msg/Clock", default_qos(1))
        if i in (300, 700, 1199):             # crash-left copies: what a kill -9 leaves
            shutil.copytree(tmp_path / "run", tmp_path / f"crash_{i}")
            crashes.append(tmp_path / f"crash_{i}")
    w.close()
    for bag in crashes:
        claimed, readable = metadata_counts(bag), stream_counts(bag / "run_0.mcap")
        assert all(n <= readable[t] for t, n in claimed.items()), (bag.name, claimed, readable)
        assert sum(claimed.values()) == sum(readable.values()), (bag.name, claimed, readable)
    assert metadata_counts(tmp_path / "run") == {"/clock": 1200, "/late": 0}


def test_a_message_written_late_is_flushed_once_an_interval_older_than_the_newest(tmp_path):
    """A recorder takes a sparse topic after newer states (take order is per topic): such a
    message must still be durable once it is flush_interval older than the newest message,
    as a kill -9 is promised to lose only the last interval."""
    import shutil
    from mcap.records import Channel, Message
    from mcap.stream_reader import StreamReader
    w = BagWriter(tmp_path / "run", PROVENANCE, flush_interval_s=INTERVAL_S)
    w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
    w.add_topic("/late", "rosgraph_msgs/msg/Clock", default_qos(1))
    late = 600 * MS
    for i in range(1201):                 # 1.2 s of clock at 1 kHz
        w.write("/clock", b"\x00\x01\x00\x00" + bytes(8), i * MS)
        if i == 1002:                     # taken late: after the clock up to 1.002 s
            w.write("/late", b"\x00\x01\x00\x00" + bytes(8), late)
    shutil.copytree(tmp_path / "run", tmp_path / "crash")    # what a kill -9 leaves now
    w.close()
    channels, times = {}, []
    with open(tmp_path / "crash" / "run_0.mcap", "rb") as f:
        try:
            for rec in StreamReader(f).records:
                if isinstance(rec, Channel):
                    channels[rec.id] = rec.topic
                elif isinstance(rec, Message):
                    times.append((channels[rec.channel_id], rec.log_time))
        except Exception:
            pass                          # the cut
    durable = [(t, n) for t, n in [("/clock", i * MS) for i in range(1201)] + [("/late", late)]
               if n <= 1200 * MS - INTERVAL_S * 1e9]
    assert not [m for m in durable if m not in times], "older than an interval, not flushed"
