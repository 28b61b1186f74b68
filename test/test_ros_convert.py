"""tslip_vp.ros.convert: core values <-> messages, every float copied exactly (no DDS)."""
import dataclasses
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from tslip_vp_msgs.msg import ContactEvent, State, StepSummary, TouchdownCommand

from ros_harness import DEFAULT


def _run(n_steps=2):
    from tslip_vp.config import load_scenario
    from tslip_vp.core.engine import Engine
    sc = dataclasses.replace(load_scenario(DEFAULT), n_steps=n_steps)
    events, blocks = [], []
    eng = Engine(sc, on_event=events.append, on_ticks=blocks.append)
    results = eng.run()
    return sc, events, np.concatenate(blocks), results


def test_state_round_trip_is_bit_exact_through_cdr():
    from tslip_vp.core import layout as L
    from tslip_vp.ros.convert import bits, obs_to_state, state_to_obs
    sc, _, rows, _ = _run()
    for k in (0, 1, 137, len(rows) - 1):
        m = obs_to_state(rows[k], k, sc.sim.control_rate)
        back = deserialize_message(serialize_message(m), State)
        obs = state_to_obs(back)
        assert obs.view(np.uint64).tolist() == rows[k].view(np.uint64).tolist()
        assert back.tick == k and back.time == rows[k][L.O_T]
        assert back.header.stamp.sec * 10**9 + back.header.stamp.nanosec == k * 10**6


def test_contact_event_carries_the_apex_info():
    from tslip_vp.core import layout as L
    from tslip_vp.ros.convert import contact_to_apex, event_to_contact
    sc, events, _, _ = _run()
    apexes = [ev for ev in events if ev.type == L.EV_APEX]
    assert apexes
    for ev in apexes:
        m = deserialize_message(serialize_message(event_to_contact(ev, sc.sim.control_rate)),
                                ContactEvent)
        assert m.type == ContactEvent.APEX and m.tick == ev.tick and m.step == ev.apex.step
        assert m.time == ev.time and m.state.time == ev.time
        assert contact_to_apex(m) == ev.apex     # every float equal
    takeoffs = [ev for ev in events if ev.type == L.EV_TAKEOFF]
    m = event_to_contact(takeoffs[0], sc.sim.control_rate)
    assert m.reason == takeoffs[0].reason and m.mean_theta_step == 0.0


def test_touchdown_command_round_trip():
    from tslip_vp.core.apex import Command
    from tslip_vp.ros.convert import command_to_touchdown, touchdown_to_command
    c = Command(step=7, theta_td=1.1737910536322367, r_vp=-0.3000000000000001,
                theta_vp=-1e-17, vp_frame=1, leg_damping=1234.5678901234567)
    m = deserialize_message(serialize_message(command_to_touchdown(c, 2222)), TouchdownCommand)
    assert m.tick == 2222 and touchdown_to_command(m) == c
    with pytest.raises(ValueError, match="without a leg damping"):
        command_to_touchdown(dataclasses.replace(c, leg_damping=None), 2222)


def test_step_summary_round_trip_keeps_nan_and_every_bit():
    from tslip_vp.ros.convert import bits, result_to_summary, summary_to_result
    _, _, _, results = _run()
    r = dataclasses.replace(results[0], stance_start_pct=math.nan)
    m = deserialize_message(serialize_message(result_to_summary(r)), StepSummary)
    back = summary_to_result(m)
    assert bits(dataclasses.astuple(back)) == bits(dataclasses.astuple(r))
    assert math.isnan(back.stance_start_pct)


def test_params_file_for_a_namespace_matches_any_namespace_and_merges_overrides(tmp_path):
    from tslip_vp.ros.launch import params_file_for
    p = params_file_for(DEFAULT, tmp_path, "/sim1", plant={"n_steps": 3, "transport.mode": "realtime"},
                        controller={"transport.wait_for": ["hip_torque:2"]})
    # what rcl gives the nodes in /sim1: the file's values, the overrides winning
    plant = rcl_overrides(["--params-file", str(p), "-r", "__ns:=/sim1"], "plant")
    assert plant["n_steps"] == 3 and plant["transport.mode"] == "realtime"
    assert plant["sim.control_rate"] == 1000.0 and plant["model.k"] == 20000.0
    ctrl = rcl_overrides(["--params-file", str(p), "-r", "__ns:=/sim1"], "controller")
    assert ctrl["transport.wait_for"] == ["hip_torque:2"] and "n_steps" not in ctrl


def rcl_overrides(ros_args, name):
    """{parameter: value} rcl hands node `name` for these ROS arguments (own context)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    ctx = Context()
    rclpy.init(args=["x", "--ros-args"] + list(ros_args), context=ctx)
    try:
        node = Node(name, context=ctx)
        out = {k: p.value for k, p in node._parameter_overrides.items()}
        node.destroy_node()
        return out
    finally:
        rclpy.shutdown(context=ctx)


