"""Bags that are missing, empty, foreign or cut short give a BagError sentence."""

import os
import sys

import pytest

os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

from mcap.reader import make_reader  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from tslip_vp.bag import BagError, BagWriter, default_qos, open_bag, repair  # noqa: E402

MAGIC = b"\x89MCAP0\r\n"


def refused(path, *words):
    with pytest.raises(BagError) as e:
        open_bag(path)
    text = str(e.value)
    assert text.endswith(".") and "Traceback" not in text, text
    for w in words:
        assert w in text, text
    return text


@pytest.fixture()
def good(tmp_path):
    with BagWriter(tmp_path / "good", {"version": "0.1.0"}, flush_interval_s=0.1) as w:
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock", default_qos(1))
        for i in range(1000):
            w.write("/clock", serialize_message(Clock()), i * 1_000_000)
    return tmp_path / "good"


def test_missing_path(tmp_path):
    refused(tmp_path / "nope", str(tmp_path / "nope"), "does not exist")


def test_empty_file(tmp_path):
    (tmp_path / "empty.mcap").write_bytes(b"")
    refused(tmp_path / "empty.mcap", "empty.mcap", "is empty")


def test_empty_folder(tmp_path):
    refused(tmp_path, "holds no .mcap file")


def test_random_bytes(tmp_path):
    (tmp_path / "noise.mcap").write_bytes(os.urandom(4096))
    refused(tmp_path / "noise.mcap", "is not an MCAP file")
    (tmp_path / "dir").mkdir()
    (tmp_path / "dir/x.mcap").write_bytes(b"hello, this is text")
    refused(tmp_path / "dir", "is not an MCAP file")


def test_truncated_header(tmp_path, good):
    data = (good / "good_0.mcap").read_bytes()
    for n, size in enumerate([3, len(MAGIC), len(MAGIC) + 5, len(MAGIC) + 20]):
        (tmp_path / f"h{n}.mcap").write_bytes(data[:size])
        text = refused(tmp_path / f"h{n}.mcap")
        assert ("header" in text) or ("not an MCAP file" in text and size < len(MAGIC)), text


def test_cut_before_any_chunk(tmp_path, good):
    data = (good / "good_0.mcap").read_bytes()
    with open(good / "good_0.mcap", "rb") as f:
        first = min(c.chunk_start_offset for c in make_reader(f).get_summary().chunk_indexes)
    # Header and metadata records survive, the first chunk does not.
    for cut in (first, first + 30):
        (tmp_path / "c.mcap").write_bytes(data[:cut])
        refused(tmp_path / "c.mcap", "no messages can be recovered")


def test_metadata_yaml_naming_a_missing_file(good):
    (good / "good_0.mcap").rename(good / "elsewhere.mcap")
    refused(good, "good_0.mcap", "missing")


def test_unreadable_metadata_yaml_falls_back_to_the_mcap_file(good):
    (good / "metadata.yaml").write_text("{{{ not yaml")
    assert open_bag(good).message_count == 1000


def test_damage_inside_a_chunk_is_reported_when_reading(good):
    path = good / "good_0.mcap"
    data = bytearray(path.read_bytes())
    with open(path, "rb") as f:
        chunk = make_reader(f).get_summary().chunk_indexes[3]
    # Past the chunk's fixed fields (53 bytes) lies its compressed data: zero some of it.
    at = chunk.chunk_start_offset + 60
    data[at:at + 16] = bytes(16)
    path.write_bytes(bytes(data))
    b = open_bag(good)  # the summary is intact ...
    with pytest.raises(BagError, match="damaged"):
        list(b.messages())  # ... the chunk is not


def test_repair_of_garbage_is_refused_too(tmp_path):
    (tmp_path / "noise.mcap").write_bytes(os.urandom(100))
    with pytest.raises(BagError, match="not an MCAP file"):
        repair(tmp_path / "noise.mcap", tmp_path / "out")
    assert not (tmp_path / "out").exists()
