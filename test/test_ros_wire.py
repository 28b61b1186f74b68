"""tslip_vp.ros.wire: the hot messages as bytes equal the object path (convert.py + rclpy)."""
import dataclasses

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from tslip_vp_msgs.msg import HipTorqueCommand, State, TouchdownCommand

from ros_harness import DEFAULT


def _rows(n_steps=2):
    from tslip_vp.config import load_scenario
    from tslip_vp.core.engine import Engine
    sc = dataclasses.replace(load_scenario(DEFAULT), n_steps=n_steps)
    blocks = []
    Engine(sc, on_ticks=blocks.append).run()
    return sc, np.concatenate(blocks)


def _same_but_padding(ours: bytes, msg) -> bool:
    """Equal to rclpy's serialization, or differing only where rclpy's own bytes are padding."""
    from tslip_vp.ros import cdr
    theirs = bytes(serialize_message(msg))
    c = cdr.codec(type(msg))
    return len(ours) == len(theirs) and c.unpack(ours) == c.unpack(theirs) and \
        all(a == b or a == 0 for a, b in zip(ours, theirs))


def test_state_bytes_equal_the_message_path_and_decode_bit_exact():
    from tslip_vp.ros import cdr
    from tslip_vp.ros.convert import obs_to_state, state_to_obs
    from tslip_vp.ros.wire import StateWire
    sc, rows = _rows()
    rate = sc.sim.control_rate
    w = StateWire(run_id=2**63 - 5, rate=rate)
    for k in list(range(0, len(rows), 37)) + [len(rows) - 1]:
        m = obs_to_state(rows[k], k, rate)
        m.run_id = 2**63 - 5
        data = w.encode(rows[k], k)
        assert data == cdr.codec(State).encode(m)
        assert _same_but_padding(data, m)
        run_id, tick, stamp, obs = w.decode(data)
        assert (run_id, tick, stamp) == (m.run_id, k, (m.header.stamp.sec, m.header.stamp.nanosec))
        ref = state_to_obs(deserialize_message(data, State))
        assert obs.view(np.uint64).tolist() == ref.view(np.uint64).tolist()
        assert obs.view(np.uint64).tolist() == rows[k].view(np.uint64).tolist()
        m.header.frame_id = "odom"        # another layout: decoded the general way, alike
        again = w.decode(cdr.codec(State).encode(m))
        assert again[:3] == (run_id, tick, stamp)
        assert again[3].view(np.uint64).tolist() == obs.view(np.uint64).tolist()


def test_command_and_clock_bytes_equal_the_message_path():
    from tslip_vp.core.apex import Command
    from tslip_vp.ros.convert import (command_to_touchdown, hip_torque_msg, tick_stamp,
                                      touchdown_to_command)
    from tslip_vp.ros.wire import ClockWire, HipWire, TouchdownWire
    from builtin_interfaces.msg import Time
    for k in (0, 1, 999, 1000, 123456789):
        stamp = tick_stamp(Time(), k, 1000.0)
        h = HipWire(7, 2**62 + 3)
        data = h.encode(k, (stamp.sec, stamp.nanosec), -12.25)
        assert _same_but_padding(data, hip_torque_msg(k, -12.25, stamp, 7, 2**62 + 3))
        assert h.decode(data) == (7, 2**62 + 3, k, -12.25)
        m = hip_torque_msg(k, -12.25, stamp, 7, 2**62 + 3)
        m.header.frame_id = "base"        # another layout: decoded the general way, alike
        assert h.decode(bytes(serialize_message(m))) == (7, 2**62 + 3, k, -12.25)
        c = Command(step=k % 50, theta_td=1.17, r_vp=-0.3, theta_vp=0.02, vp_frame=1,
                    leg_damping=10.5)
        t = TouchdownWire(7, 9)
        data = t.encode(c, k, (stamp.sec, stamp.nanosec))
        assert _same_but_padding(data, command_to_touchdown(c, k, stamp, 7, 9))
        d = t.decode(data)
        assert (d.run_id, d.controller_id, d.tick, d.leg_damping) == (7, 9, k, 10.5)
        assert touchdown_to_command(d) == c
        clock = Clock()
        tick_stamp(clock.clock, k, 1000.0)
        assert _same_but_padding(ClockWire(1000.0).encode(k), clock)


def test_contact_and_summary_bytes_equal_the_message_path():
    """Every event of a run (touch-down, take-off, apex with its step means, the step
    summaries, a fall's) as bytes equals convert.py's message through rclpy."""
    from builtin_interfaces.msg import Time
    from tslip_vp.config import load_scenario
    from tslip_vp.core import layout as L
    from tslip_vp.core.engine import Engine
    from tslip_vp.ros.convert import (contact_to_apex, event_to_contact, result_to_summary,
                                      state_to_obs, tick_stamp)
    from tslip_vp.ros.wire import ContactWire, SummaryWire
    events = []
    sc = dataclasses.replace(load_scenario(DEFAULT), n_steps=3)
    Engine(sc, on_event=events.append).run()
    fall = dataclasses.replace(sc, n_steps=30, controller=dataclasses.replace(
        sc.controller, theta_td=1.0))         # a steep leg: the run falls
    Engine(fall, on_event=events.append).run()
    types = {ev.type for ev in events}
    assert {L.EV_TOUCHDOWN, L.EV_TAKEOFF, L.EV_APEX, L.EV_FALL} <= types, types
    rate, run_id = sc.sim.control_rate, 2**64 - 3
    cw, sw = ContactWire(run_id, rate), SummaryWire(run_id, rate)
    n_summaries = 0
    for ev in events:
        m = event_to_contact(ev, rate, run_id)
        assert _same_but_padding(cw.encode(ev), m), ev.type
        # decoded (the controller's path), from ours and from rclpy's bytes: what it reads
        # of the message, float bits included (the apex laws' inputs, the touch-down state)
        for got in (cw.decode(cw.encode(ev)), cw.decode(serialize_message(m))):
            assert (got.run_id, got.type, got.reason, got.step, got.tick) == \
                (m.run_id, m.type, m.reason, m.step, m.tick)
            assert np.array([got.time, got.mean_theta_step, got.mean_theta_stance,
                             got.theta_dot_takeoff]).tobytes() == np.array(
                [m.time, m.mean_theta_step, m.mean_theta_stance, m.theta_dot_takeoff]).tobytes()
            assert state_to_obs(got.state).tobytes() == state_to_obs(m.state).tobytes()
            assert got.state.tick == m.state.tick
            if m.type == m.APEX:
                assert repr(contact_to_apex(got)) == repr(contact_to_apex(m))
        if ev.step_result is not None:
            n_summaries += 1
            m = result_to_summary(ev.step_result, tick_stamp(Time(), ev.tick, rate), run_id)
            assert _same_but_padding(sw.encode(ev.step_result, ev.tick), m)
    assert n_summaries >= 4
