"""The recorder node over real DDS: every message published is in the bag, in rosbag2's
layout, with the offered QoS, simulation-time log times and the provenance; it stops
cleanly at the end of the episode and on SIGINT/SIGTERM.

The publishers are test publishers of the real tslip_vp_msgs types on the contract
topics (an engine run, published as fast as DDS lets them: KEEP_ALL writers, so flow
control makes them wait for the recorder). Bags are read back with rosbags.
"""
import signal

import pytest
import yaml

import record_harness as H

from mcap.reader import make_reader  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402

from tslip_vp.ros.engine_bag import engine_messages  # noqa: E402

NS = H.unique_ns("rec_lossless")


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("lossless")
    bag = tmp / "run"
    messages = list(engine_messages(H.short_scenario(n_steps=5, kind="step_down", i_sd=2)))
    with H.recorder(tmp, bag, NS, config_file=str(H.DEFAULT)) as rec:
        with H.Publishers(NS) as pubs:
            pubs.wait_matched(1)             # the recorder subscribes the contract topics at start
            n = pubs.publish_run(messages)   # ends with the final episode status
            pubs.wait_acked()                # every message is in the recorder's reader
        # the episode has ended and its publishers have left: the recorder closes the bag
        rc = rec.wait(30)
        out = rec.output()
    assert rc == 0, out
    return bag, pubs.published, n, out


def test_every_published_message_is_in_the_bag(recorded):
    bag, published, n, out = recorded
    got, types = H.read_rosbags(bag)          # rosbags deserializes every message
    assert f"recorded {n} messages" in out and "end of episode" in out and "LOST" not in out
    assert sum(len(v) for v in got.values()) == n
    for name, msgs in published.items():
        topic = f"{NS}/{name}"
        assert len(got.get(topic, [])) == len(msgs), topic
        for (log_time, m_bag), m_pub in zip(got[topic], msgs):   # per-writer order is kept
            assert H.values(m_bag) == H.values(H.wire(m_pub)), topic
            assert log_time == H.stamp_ns(m_pub), topic      # log time = simulation time stamp
    assert types[f"{NS}/state"] == "tslip_vp_msgs/msg/State"
    assert len(published["state"]) > 1500 and len(published["markers"]) > 40


def test_bag_layout_qos_and_provenance(recorded):
    bag, published, n, _ = recorded
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["message_count"] == n
    meta = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    st = meta[f"{NS}/state"]["topic_metadata"]
    assert st["type_description_hash"].startswith("RIHS01_")
    assert st["offered_qos_profiles"][0]["reliability"] == "reliable"
    assert st["offered_qos_profiles"][0]["durability"] == "volatile"
    status = meta[f"{NS}/episode_status"]["topic_metadata"]["offered_qos_profiles"][0]
    assert status["durability"] == "transient_local"
    assert set(status) == {"history", "depth", "reliability", "durability", "deadline",
                           "lifespan", "liveliness", "liveliness_lease_duration",
                           "avoid_ros_namespace_conventions"}
    with open(bag / "run_0.mcap", "rb") as f:
        reader = make_reader(f)
        header, summary = reader.get_header(), reader.get_summary()
        assert header.profile == "ros2"
        assert summary.statistics.message_count == n and summary.chunk_indexes
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        state_schema = next(s for s in summary.schemas.values()
                            if s.name == "tslip_vp_msgs/msg/State")
        assert b"MSG: std_msgs/Header" in state_schema.data
        prov = {m.name: m.metadata for m in reader.iter_metadata()}["tslip_vp"]
    prov = {k: yaml.safe_load(v) for k, v in prov.items()}   # JSON values
    from tslip_vp import __version__
    assert prov["version"] == __version__
    assert len(prov["git_revision"]) >= 40 or prov["git_revision"] == "unknown"
    assert "rosbags" in prov["packages"] and "ros-jazzy-rclpy" in prov["packages"]
    scen = prov["config"]["scenario"]
    from tslip_vp.config import section
    assert section(scen, "plant")["n_steps"] == 60       # config/default.yaml in full
    assert "model" in section(scen, "/**")
    assert prov["recorder"]["flush_interval"] <= 1.0
    with Reader(bag) as r:                       # rosbags' rosbag2 reader: folder + metadata
        assert r.message_count == n


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_the_recorder_cleanly(tmp_path, sig):
    ns = H.unique_ns(f"rec_sig_{sig.name}")
    messages = list(engine_messages(H.short_scenario(n_steps=3)))
    with H.recorder(tmp_path, tmp_path / "run", ns) as rec, H.Publishers(ns) as pubs:
        pubs.wait_matched(1)
        n = pubs.publish_run(messages, stop_before="episode_status")   # the episode goes on
        pubs.wait_acked()
        rec.signal(sig)
        rc = rec.wait(30)
        out = rec.output()
    assert rc == 0, out
    assert f"recorded {n} messages" in out and "stopped: signal" in out
    with Reader(tmp_path / "run") as r:          # closed properly: summary and footer
        assert r.message_count == n
    got, _ = H.read_rosbags(tmp_path / "run")
    assert len(got[f"{ns}/state"]) == len(pubs.published["state"])


def test_a_stalled_recorder_makes_keep_all_writers_wait_and_reports_what_keep_last_lost(
        tmp_path):
    """SIGSTOP the recorder for 1 s while 6 s of states (KEEP_ALL writer) and clock
    (KEEP_LAST 10) are published. The state writer keeps what the recorder has not
    acknowledged; when its history is full (5000 samples) publishing waits: every state
    reaches the bag. The clock writer overwrote what the recorder had not taken, and the
    recorder says how many it lost, from the gaps in the writer's sequence numbers."""
    import threading
    import time
    ns = H.unique_ns("rec_stall")
    messages = [m for m in engine_messages(H.short_scenario(n_steps=20))
                if m[0] in ("state", "clock") and m[2] <= 6_000_000_000]
    with H.recorder(tmp_path, tmp_path / "run", ns) as rec:
        with H.Publishers(ns, topics=["state"]) as kept, \
                H.Publishers(ns, keep_all=False, topics=["clock"], name="test_clock") as last:
            kept.wait_matched(1)
            last.wait_matched(1)
            rec.signal(signal.SIGSTOP)
            resume = threading.Timer(1.0, rec.signal, (signal.SIGCONT,))
            resume.start()
            t0 = time.monotonic()
            try:
                for name, msg, _ in messages:
                    (kept if name == "state" else last).publish(name, msg)
            finally:
                resume.join()
                rec.signal(signal.SIGCONT)
            took = time.monotonic() - t0
            kept.wait_acked()
            last.wait_acked()
        assert rec.wait(30) == 0, rec.output()       # its publishers have left
        out = rec.output()
    got, _ = H.read_rosbags(tmp_path / "run")
    states, clocks = kept.published["state"], last.published["clock"]
    assert len(states) == 6001 and took >= 0.9      # the full writer waited for the recorder
    assert [H.values(m) for _, m in got[f"{ns}/state"]] == [H.values(m) for m in states]
    n_clock = len(got[f"{ns}/clock"])
    assert n_clock < len(clocks)
    assert f"LOST {len(clocks) - n_clock} messages" in out and f"{ns}/clock" in out
