"""transport.dds_filters (CONTRACT.md, "Run identity"): every content-filtered reader of the
plant and the controller is created with its filter, and keeps it.

Two Fast DDS 2.14 behaviours make anything else lose or crash a run:
- a reader's FIRST filter replaces its DataReader (a new GUID): a writer in another process
  that matched the first one and published at once sent to it only, and a volatile topic
  never resends (the CI failure of test_ros_identity_floods[valid-True]: the plant's State 0
  went to the controller's replaced state reader; the plant waited for the answers, the
  controller for a State);
- a filter's parameters changed while samples flow crash the writer that evaluates them (or
  the reader).
In one process (one DDS participant) a writer matches a local reader the moment it is
created, so a replaced reader shows as one match too many, every time.
"""
import rclpy

from ros_harness import DOMAIN_ID, LEVEL, scenario, unique_ns
from test_ros_order import _cdr


def test_filtered_readers_get_their_filters_when_created_and_binding_changes_none(tmp_path):
    from tslip_vp.config import load_scenario
    from tslip_vp.core.engine import Controller, Plant
    from tslip_vp.ros import topics as T
    from tslip_vp.ros.controller_node import ControllerNode
    from tslip_vp.ros.convert import command_to_touchdown
    from tslip_vp.ros.filters import IDENTITY, NOT_IDENTITY, RUN, U64_MAX, get_filter, \
        matched_events
    from tslip_vp.ros.launch import params_file_for, ros_args
    from tslip_vp.ros.plant_node import PlantNode
    from tslip_vp_msgs.msg import (ContactEvent, EpisodeStatus, HipTorqueCommand, State,
                                   TouchdownCommand)
    path = scenario(tmp_path, "filters", n_steps=3, terrain=LEVEL)
    ns, run_id = unique_ns("filters"), T.new_id()
    opt = {"transport.dds_filters": True, "transport.run_id": run_id}
    pf = params_file_for(path, tmp_path, ns, plant=opt, controller=opt)
    rclpy.init(args=["x"] + ros_args(pf, ns), domain_id=DOMAIN_ID)
    nodes = []
    try:
        # writers on every topic the two nodes read, there before the readers
        peer = rclpy.create_node("peer", namespace=ns)
        nodes.append(peer)
        topics = {T.STATE: (State, T.STREAM_QOS), T.CONTACT: (ContactEvent, T.STREAM_QOS),
                  T.EPISODE_STATUS: (EpisodeStatus, T.STATUS_QOS),
                  T.HIP_TORQUE: (HipTorqueCommand, T.COMMAND_QOS),
                  T.TOUCHDOWN: (TouchdownCommand, T.COMMAND_QOS)}
        writers = {name: peer.create_publisher(t, name, qos) for name, (t, qos) in topics.items()}
        events = dict(zip(writers, matched_events(writers.values())))
        assert len(events) == len(writers)
        plant = PlantNode()
        nodes.append(plant)
        ctrl = ControllerNode()
        nodes.append(ctrl)
        assert plant.filtered and len(plant.audit_subs) == 2
        # readers: the plant's command reader and strangers' reader on each command topic,
        # its own status reader; the controller's state, contact and status readers
        readers = {T.STATE: 1, T.CONTACT: 1, T.EPISODE_STATUS: 2, T.HIP_TORQUE: 2,
                   T.TOUCHDOWN: 2}
        matches = {}
        for name, ev in events.items():
            st = ev.take_event()
            matches[name] = (st.total_count, st.current_count)
        # each reader matched once: none replaced after a writer had it
        assert matches == {n: (k, k) for n, k in readers.items()}, matches
        run = str(run_id)
        ours = {"plant hip_torque": (plant.sub_hip.handle, IDENTITY, [run, "1", str(U64_MAX)]),
                "plant touchdown": (plant.sub_td.handle, IDENTITY, [run, "1", str(U64_MAX)]),
                "controller state": (ctrl.sub_state.handle, RUN, [run, run]),
                "controller contact": (ctrl.sub_contact.handle, RUN, [run, run]),
                "controller status": (ctrl.sub_status.handle, RUN, [run, run])}
        for sub in plant.audit_subs:
            ours[f"plant strangers' {sub.topic}"] = (sub.handle, NOT_IDENTITY,
                                                     [run, "1", str(U64_MAX)])
        expected = {k: (e, p) for k, (_, e, p) in ours.items()}
        assert {k: get_filter(h) for k, (h, _, _) in ours.items()} == expected
        # binding (the plant takes its controller's touch-down command for tick 0) changes
        # no filter: the run's other controllers are told apart by the plant's own checks
        sc = load_scenario(path)
        cmd = Controller(sc.controller, sc.model.d_hip, Plant.from_scenario(sc).observation(),
                         sc.model.c).command
        plant.start()
        plant._on_touchdown(_cdr(command_to_touchdown(cmd, 0, None, run_id, 7)))
        assert plant.controller_id == 7
        assert {k: get_filter(h) for k, (h, _, _) in ours.items()} == expected
        assert all((ev.take_event().total_count_change == 0) for ev in events.values())
    finally:
        for n in reversed(nodes):
            n.destroy_node()
        rclpy.shutdown()
