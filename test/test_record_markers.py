"""Markers node: the robot as a MarkerArray at 30 Hz of simulation time (not every tick),
drawn from the states it receives, and recorded with the rest of the run."""
import math

import record_harness as H

from tslip_vp.core.vp import vp_position  # noqa: E402
from tslip_vp.ros.engine_bag import engine_messages  # noqa: E402
from tslip_vp.ros.markers_node import NAMESPACES  # noqa: E402

NS = H.unique_ns("rec_markers")
RATE = 30.0


def test_markers_at_the_display_rate_recorded_with_the_run(tmp_path):
    sc = H.short_scenario(n_steps=4)
    messages = [m for m in engine_messages(sc) if m[0] != "markers"]
    topics = [t for t in H.CONTRACT_TOPICS if t != "markers"]
    with H.recorder(tmp_path, tmp_path / "run", NS) as rec, \
            H.NodeProc("tslip_vp.ros.markers_node", tmp_path, "markers", NS,
                       {"rate": RATE, "model.m": 80.0, "wait_for_subscribers": 1}) as mk:
        with H.Publishers(NS, topics=topics) as pubs:
            pubs.wait_matched(2, topics=["state", "touchdown"])   # recorder and markers node
            pubs.wait_matched(1)
            assert messages[-1][0] == "episode_status" and messages[-1][1].final
            pubs.publish_run(messages[:-1])
            # the episode ends once the recorder has matched the markers node (it has
            # recorded an array): it stops when every publisher it knows has left
            H.wait_until(lambda: H.flushed_count(tmp_path / "run", f"{NS}/markers") > 0, 30,
                         "the recorder recording marker arrays")
            pubs.publish_run(messages[-1:])
            pubs.wait_acked()
        assert mk.wait(30) == 0, mk.output()      # the state publisher left: it stops
        assert rec.wait(30) == 0, rec.output()
    got, types = H.read_rosbags(tmp_path / "run")
    assert types[f"{NS}/markers"] == "visualization_msgs/msg/MarkerArray"
    states = pubs.published["state"]
    stamps = [H.stamp_ns(s) for s in states]
    period = round(1e9 / RATE)
    due = sorted({min(s for s in stamps if s >= k * period)
                  for k in range(int(stamps[-1] // period) + 1)})
    arrays = got[f"{NS}/markers"]
    assert f"published {len(due)} marker arrays" in mk.output()
    assert [t for t, _ in arrays] == due           # log time = the drawn state's stamp
    assert len(arrays) < len(states) / 20          # a display rate, not every control tick
    by_stamp = {H.stamp_ns(s): s for s in states}
    commands = {c.step: c for c in pubs.published["touchdown"]}
    seen_stance = False
    for t, arr in arrays:
        s = by_stamp[t]
        m = {mk_.ns: mk_ for mk_ in arr.markers}
        assert set(m) <= set(NAMESPACES) and {"trunk", "leg", "foot", "com", "ground"} <= set(m)
        assert all(x.header.frame_id == "world" and H.stamp_ns(x) == t for x in arr.markers)
        # expected positions from the state and the model (CONVENTIONS.md: the hip sits
        # d_hip below the CoM on the trunk axis), not from the node's own helpers
        d = sc.model.d_hip
        hip = (s.x - d * math.cos(s.theta), s.y - d * math.sin(s.theta))
        leg = m["leg"].points
        assert math.isclose(leg[0].x, hip[0], abs_tol=1e-9)
        assert math.isclose(leg[0].y, hip[1], abs_tol=1e-9)
        assert (leg[1].x, leg[1].y) == (s.foot_x, s.foot_y)
        assert (m["com"].pose.position.x, m["com"].pose.position.y) == (s.x, s.y)
        if s.phase == 1:
            seen_stance = True
            arrow = m["grf"].points
            assert m["grf"].action == 0 and arrow[0].x == s.foot_x
            assert math.isclose(arrow[1].y - arrow[0].y, 0.25 * s.grf_y / (80.0 * 9.81),
                                rel_tol=1e-12)
            c = commands[s.step]
            vx, vy = vp_position(s.x, s.y, s.theta, c.r_vp, c.theta_vp, c.vp_frame)
            assert math.isclose(m["vp"].pose.position.x, vx, abs_tol=1e-12)
            assert math.isclose(m["vp"].pose.position.y, vy, abs_tol=1e-12)
        else:
            assert m["grf"].action == 2 and m["vp"].action == 2    # DELETE in flight
    assert seen_stance
