"""The recorder node's parameters, in one recording (one recorder process) that is paused
mid-run: wall_flush_interval (what has arrived reaches the disk while simulation time
stands still: the flush by simulation time is set out of reach), stop_at_episode_end false
(the final status does not end the recording: it ends when the publishers leave, and what
comes after the final status is in the bag), discover (a topic outside the contract under
the namespace is recorded, with its type), compression (lz4 chunks) and fsync (in the
bag's provenance with the other settings; the syncing itself: test_bag_writer)."""

import pytest

import record_harness as H

from tslip_vp.bag import open_bag  # noqa: E402
from tslip_vp.ros.engine_bag import engine_messages  # noqa: E402

NS = H.unique_ns("rec_params")
NS_PER_S = 1_000_000_000
PARAMS = dict(flush_interval=1e6, wall_flush_interval=0.2, stop_at_episode_end=False,
              discover=True, compression="lz4", fsync=True)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    tmp = tmp_path_factory.mktemp("params")
    bag = tmp / "run"
    messages = list(engine_messages(H.short_scenario(n_steps=3)))
    assert messages[-1][0] == "episode_status" and messages[-1][1].final
    half = [m for m in messages if m[2] < 0.5 * NS_PER_S]
    with H.recorder(tmp, bag, NS, **PARAMS) as rec:
        with H.Publishers(NS) as pubs:
            extra = pubs.node.create_publisher(
                String, "extra", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
            pubs.wait_matched(1)
            H.wait_until(lambda: extra.get_subscription_count() == 1, 30,
                         "the recorder discovering the extra topic")
            extra.publish(String(data="before"))
            n_half = pubs.publish_run(half)
            pubs.wait_acked()
            # paused at 0.5 s of simulation: only the wall-clock flush writes the states
            states = sum(1 for name, *_ in half if name == "state")
            H.wait_until(lambda: H.flushed_count(bag, f"{NS}/state") == states, 30,
                         "the states reaching the disk while the run is paused")
            on_disk_while_paused = open_bag(bag).message_count
            pubs.publish_run(messages[len(half):])
            pubs.wait_acked()
            extra.publish(String(data="after the final status"))
            H.wait_until(lambda: extra.wait_for_all_acked(), 30, "the extra message acknowledged")
            assert rec.popen.poll() is None, "the recorder stopped at the final status"
        assert rec.wait(30) == 0, rec.output()
    return bag, len(messages) + 2, n_half, on_disk_while_paused, rec.output()


def test_wall_flush_interval_writes_a_paused_run(recorded):
    bag, n, n_half, on_disk, _ = recorded
    assert on_disk >= n_half            # every message of the first half (and "before")


def test_the_final_status_does_not_end_the_recording(recorded):
    bag, n, _, _, out = recorded
    assert f"recorded {n} messages" in out and "(stopped: every publisher left)" in out, out
    got, types = H.read_rosbags(bag)
    assert got[f"{NS}/episode_status"][-1][1].final
    assert [m.data for _, m in got[f"{NS}/extra"]] == ["before", "after the final status"]


def test_discovered_topic_compression_and_settings_are_in_the_bag(recorded):
    bag, n, *_ = recorded
    from mcap.reader import make_reader
    b = open_bag(bag)
    assert b.topics[f"{NS}/extra"].type == "std_msgs/msg/String"
    with open(next(bag.glob("*.mcap")), "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert chunks and {c.compression for c in chunks} == {"lz4"}
    settings = b.provenance["recorder"]
    for k, v in PARAMS.items():
        assert settings[k] == v, k
