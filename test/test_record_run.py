"""The recorder and the markers node of one run (transport.run_id, as bringup sets it) record
and draw only that run: another run's messages in the namespace (an earlier run's latched
final status, an orphan's states, a stranger's commands) are not in the bag, do not end
the recording, and are not drawn.

Both nodes run in this process (each on its own rclpy context) over real DDS; a test
publisher sends a whole other run first (its final status included), then the run itself.
"""
import dataclasses
import math

import record_harness as H

from tslip_vp.ros.engine_bag import engine_messages  # noqa: E402

NS = H.unique_ns("rec_one_run")
MINE, OTHER = 0xA11CE, 0xB0B


def of_run(messages, run_id):
    out = []
    for name, msg, stamp in messages:
        if hasattr(msg, "run_id"):
            msg.run_id = run_id
        out.append((name, msg, stamp))
    return out


def com_points(arrays):
    """(stamp ns, com x, com y) of each MarkerArray."""
    out = []
    for a in arrays:
        m = next(m for m in a.markers if m.ns == "com")
        s = m.header.stamp
        out.append((s.sec * 10 ** 9 + s.nanosec, m.pose.position.x, m.pose.position.y))
    return out


def test_run_ids_read_from_the_bytes_are_the_messages_own():
    from rclpy.serialization import serialize_message
    from tslip_vp.ros.recorder_node import run_id_reader
    seen = set()
    for name, msg, _ in of_run(engine_messages(H.short_scenario(n_steps=1)), 2 ** 64 - 3):
        read = run_id_reader(type(msg))
        if hasattr(msg, "run_id"):
            msg.header.frame_id = "w" * (len(seen) % 8)     # every alignment of what follows
            assert read(serialize_message(msg)) == 2 ** 64 - 3, name
            seen.add(name)
        else:
            assert read is None, name
    assert seen == {"state", "contact", "hip_torque", "touchdown", "step_summary",
                    "episode_status"}


def test_the_recorder_and_markers_of_a_run_take_only_that_run(tmp_path):
    import rclpy
    from rclpy.context import Context
    from rclpy.duration import Duration
    from tslip_vp.ros.markers_node import MarkersNode
    from tslip_vp.ros.recorder_node import KNOWN_TYPES, Recorder
    sc = H.short_scenario(n_steps=2)
    mine = of_run(engine_messages(sc), MINE)
    # the other run 10 m further on: its states and markers differ from ours
    other = of_run(engine_messages(dataclasses.replace(
        sc, initial=dataclasses.replace(sc.initial, x=sc.initial.x + 10.0))), OTHER)
    assert other[-1][0] == "episode_status" and other[-1][1].final
    contexts, nodes = [], []
    for name in ("recorder", "markers"):
        ctx = Context()
        rclpy.init(context=ctx)
        contexts.append(ctx)
        nodes.append(rclpy.create_node(name, namespace=NS, context=ctx))
    try:
        rec = Recorder(nodes[0], str(tmp_path / "run"), list(KNOWN_TYPES), NS, discover=False,
                       run_id=MINE)
        markers = MarkersNode(nodes[1], run_id=MINE)
        topics = [t for t in H.CONTRACT_TOPICS if t != "markers"]
        with H.Publishers(NS, topics=topics) as pubs:
            pubs.wait_matched(1)
            pubs.wait_matched(2, topics=["state", "touchdown"])      # recorder and markers
            H.wait_until(lambda: markers.pub.get_subscription_count() > 0, 30,
                         "the recorder matching markers")

            def take():
                markers.loop.take_all()
                markers._draw_queued(force=True)
                assert markers.pub.wait_for_all_acked(Duration(seconds=10))
                rec.loop.take_all()
            # the other run, all of it (but its clock, which has no run_id: CONTRACT.md)
            pubs.publish_run([m for m in other if m[0] != "clock"])
            pubs.wait_acked()
            take()
            assert rec.writer.message_count == 0 and markers.published == 0
            assert not rec._episode_ended, "another run's final status ended the recording"
            assert markers.n_foreign > 0 and rec.n_foreign > 0     # seen, and ignored
            n = pubs.publish_run(mine)
            pubs.wait_acked()
            take()
        assert rec._episode_ended
        assert rec.run_id == MINE and rec.tick == max(m.tick for t, m, _ in mine if t == "state")
        line = rec.close()
        assert f"recorded {n + markers.published} messages" in line, line
    finally:
        for node, ctx in zip(nodes, contexts):
            node.destroy_node()
            ctx.try_shutdown()
    got, _ = H.read_rosbags(tmp_path / "run")
    for topic in topics:
        ours = [m for t, m, _ in mine if t == topic]
        assert len(got[f"{NS}/{topic}"]) == len(ours), topic
        assert all(m.run_id == MINE for _, m in got[f"{NS}/{topic}"] if hasattr(m, "run_id"))
    # drawn: our run's states only, each display instant once, as the in-process run draws them
    drawn = com_points(m for _, m in got[f"{NS}/markers"])
    expected = com_points(m for t, m, _ in mine if t == "markers")
    assert len(drawn) == len(expected) > 5
    assert all(a[0] == b[0] and math.isclose(a[1], b[1]) and math.isclose(a[2], b[2])
               for a, b in zip(drawn, expected)), (drawn[:3], expected[:3])
