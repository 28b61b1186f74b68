"""When the recorder stops, decided in a fixed order: the graph shows no publisher before
the loop has taken the final EpisodeStatus (a busy machine: the receive loop is late).
The recorder must still see the end of the episode and record it, not stop as if the
publishers had vanished mid-run.

The recorder runs in this process (tslip_vp.ros.recorder_node.Recorder on its own rclpy
context) over real DDS; the order is forced, not left to timing: every message is
acknowledged by the recorder's reader (so it is in there), the publishers leave, the
recorder's graph shows none, and only then does its loop run, with a receive wait that
takes nothing (the late loop).
"""
import time

import record_harness as H

from tslip_vp.ros.engine_bag import engine_messages  # noqa: E402

NS = H.unique_ns("rec_stop_order")


def test_the_graph_showing_no_publisher_before_the_final_status_is_taken(tmp_path):
    import rclpy
    from rclpy.context import Context
    from tslip_vp.ros.recorder_node import KNOWN_TYPES, Recorder
    messages = list(engine_messages(H.short_scenario(n_steps=2)))
    assert messages[-1][0] == "episode_status" and messages[-1][1].final
    ctx = Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("recorder", namespace=NS, context=ctx)
    rec = Recorder(node, str(tmp_path / "run"), list(KNOWN_TYPES), NS, discover=False)
    try:
        with H.Publishers(NS) as pubs:
            pubs.wait_matched(1)
            head = pubs.publish_run(messages[:100])
            pubs.wait_acked()
            rec.loop.take_all()                  # the recorder has taken a part of the run
            assert rec.writer.message_count == head
            n = head + pubs.publish_run(messages[100:])   # ... up to the final status
            pubs.wait_acked()                    # all of it is in the recorder's readers
        # the publishers have left; wait until the recorder's graph shows none of them
        H.wait_until(lambda: rec.publisher_count() == 0, 30, "the publishers leaving the graph")
        assert rec.writer.message_count == head  # nothing more taken yet

        def late_wait(timeout_s, **_):           # the receive loop takes nothing (late)
            time.sleep(timeout_s)
            return 0
        rec.loop.spin_once = late_wait
        give_up = time.monotonic() + 30          # a recorder that never stops fails below
        reason = rec.run(lambda: time.monotonic() > give_up)
        line = rec.close()
    finally:
        node.destroy_node()
        ctx.try_shutdown()
    assert reason == "end of episode", line
    assert f"recorded {n} messages" in line and "stopped: end of episode" in line
    got, _ = H.read_rosbags(tmp_path / "run")
    assert sum(len(v) for v in got.values()) == n
    assert got[f"{NS}/episode_status"][-1][1].final
    # the publishers left before the graph was looked at: each channel still has its
    # offered QoS as far as the matched reader tells it (a latched topic stays latched,
    # so a player offers it TRANSIENT_LOCAL again), and the bag says it was inferred
    from tslip_vp.bag import open_bag
    topics = open_bag(tmp_path / "run").topics
    assert all(len(t.qos) == 1 and t.qos[0]["reliability"] == "reliable"
               for t in topics.values()), {k: t.qos for k, t in topics.items()}
    assert {k for k, t in topics.items() if t.qos[0]["durability"] == "transient_local"} == \
        {f"{NS}/episode_status", f"{NS}/step_summary"}
