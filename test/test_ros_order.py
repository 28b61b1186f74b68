"""Delivery order never matters: the plant and controller nodes' callbacks fed directly
(in this process, no spinning), in both orders, give the same answers."""
import rclpy
import pytest
from rclpy.context import Context

from tslip_vp_msgs.msg import ContactEvent

from ros_harness import DOMAIN_ID, LEVEL, scenario, unique_ns


@pytest.fixture
def ros(tmp_path):
    """The default rclpy context with the scenario as parameter file (what the nodes read)."""
    path = scenario(tmp_path, "order", n_steps=3, terrain=LEVEL)
    from tslip_vp.ros.launch import params_file_for, ros_args
    ns = unique_ns("order")
    pf = params_file_for(path, tmp_path, ns)
    rclpy.init(args=["x"] + ros_args(pf, ns), domain_id=DOMAIN_ID)
    yield path
    rclpy.shutdown()


def _capture(node, pub):
    """Replace publish, and the node's per-tick bytes path to the same writer
    (takeloop.bytes_publisher: the controller's _put, the plant's _put_state); keep a copy
    (a node may reuse its message object) or, for CDR bytes, the message they hold."""
    import copy
    from rclpy.serialization import deserialize_message
    out = []

    def publish(m):
        out.append(deserialize_message(m, pub.msg_type) if isinstance(m, bytes)
                   else copy.deepcopy(m))
    pub.publish = publish
    if pub in getattr(node, "_put", {}):
        node._put[pub] = publish
    if pub is getattr(node, "pub_state", None):
        node._put_state = publish
    return out


def _cdr(msg) -> bytes:
    """What the nodes' raw subscriptions take: the message's CDR bytes."""
    from rclpy.serialization import serialize_message
    return serialize_message(msg)


def test_controller_answers_an_apex_states_hip_torque_at_once_its_touchdown_with_its_event(ros):
    """At an apex (a new step's first state, in flight) the hip torque goes out at once, as a
    realtime plant needs it by the next deadline (in flight it is 0, whatever the apex laws
    give); the touch-down command waits for the step's APEX event. Either order of state and
    event gives the same answers, each sent once."""
    from tslip_vp.config import load_scenario
    from tslip_vp.core import layout as L
    from tslip_vp.core.engine import Engine
    from tslip_vp.ros.controller_node import ControllerNode
    from tslip_vp.ros.convert import event_to_contact, obs_to_state
    sc = load_scenario(ros)
    events, blocks = [], []
    Engine(sc, on_event=events.append, on_ticks=blocks.append).run()
    apex = next(ev for ev in events if ev.type == L.EV_APEX)
    rate = sc.sim.control_rate
    import numpy as np
    rows = np.concatenate(blocks)
    answers = []
    for contact_first in (False, True):
        node = ControllerNode()
        node.matched = True
        hips, tds = _capture(node, node.pub_hip), _capture(node, node.pub_td)
        node._on_state(_cdr(obs_to_state(rows[0], 0, rate)))
        assert [m.tick for m in tds] == [0] and [m.tick for m in hips] == [0]
        k = apex.tick
        st = obs_to_state(rows[k], k, rate)
        ce = event_to_contact(apex, rate)
        assert st.phase == 0                # an apex is in flight
        if contact_first:
            node._on_contact(_cdr(ce))
            assert len(tds) == 1 and len(hips) == 1   # nothing yet: no state for it
            node._on_state(_cdr(st))
        else:
            node._on_state(_cdr(st))
            # the hip torque at once; the touch-down command waits for the event
            assert len(tds) == 1 and [m.tick for m in hips] == [0, k]
            node._on_contact(_cdr(ce))
        assert [m.tick for m in tds] == [0, k] and tds[1].step == apex.apex.step
        assert [m.tick for m in hips] == [0, k]
        answers.append((tds[1].theta_td, tds[1].r_vp, tds[1].theta_vp, hips[1].torque))
        node.destroy_node()
    assert answers[0] == answers[1]


def test_plant_integrates_a_tick_only_with_every_command_due_either_order(ros):
    from tslip_vp.ros.convert import command_to_touchdown, hip_torque_msg
    from tslip_vp.ros.plant_node import PlantNode
    from tslip_vp.config import load_scenario
    from tslip_vp.core.engine import Controller, Plant
    sc = load_scenario(ros)
    p0 = Plant.from_scenario(sc)
    cmd = Controller(sc.controller, sc.model.d_hip, p0.observation(), sc.model.c).command
    finals = []
    for hip_first in (False, True):
        node = PlantNode()
        states = _capture(node, node.pub_state)
        node.start()
        assert node.plant.k == 0 and node.plant.awaiting_command
        ids = (node.run_id, 7)                  # this run's, from one controller
        td = _cdr(command_to_touchdown(cmd, 0, None, *ids))
        hip = _cdr(hip_torque_msg(0, 0.0, None, *ids))
        first, second = (node._on_hip, node._on_touchdown) if hip_first else \
            (node._on_touchdown, node._on_hip)
        first(hip if hip_first else td)
        assert node.plant.k == 0                 # one of the two is not enough
        # a command for a later tick is buffered, not used for this one
        node._on_hip(_cdr(hip_torque_msg(1, 0.0, None, *ids)))
        assert node.plant.k == 0
        second(td if hip_first else hip)
        assert node.plant.k == 2                 # tick 0, then the buffered tick 1
        finals.append(node.plant.observation().tobytes())
        assert len(states) == 3
        node.destroy_node()
    assert finals[0] == finals[1]
