"""An in-process engine run as the messages the node suite publishes, and as a bag.

`engine_messages` yields (topic name, message, stamp in ns) with the topics,
types and simulation-time stamps the plant, controller and markers nodes
publish: clock, state and hip_torque every tick, contact events, touchdown
commands, step summaries, the final episode status, markers at the display
rate. The messages come from tslip_vp.ros.convert like the nodes'; the hip
torque is the sampled VP law at each tick's state (the controller's answer).
`record_engine` writes them to a bag without DDS: for offline figures
(`tslip-vp report`) and tests. Sampled mode only (continuous mode has no ticks).
"""
from __future__ import annotations

from typing import Iterator, Tuple

from ..bag import BagWriter, default_qos
from ..core import layout as L
from ..core.engine import Engine
from .markers_node import DisplayClock, build_markers
from .recorder_node import KNOWN_TYPES

STREAM = default_qos(depth=1000)
LATCHED = default_qos(depth=1000, durability="transient_local")
QOS = {"clock": default_qos(depth=10), "state": STREAM, "contact": STREAM,
       "step_summary": LATCHED, "episode_status": default_qos(depth=1, durability="transient_local"),
       "hip_torque": default_qos(depth=100), "touchdown": default_qos(depth=100),
       "markers": default_qos(depth=100)}
STATUS = {"completed": 3, "fall": 4, "damping_limit": 5, "error": 6}


def engine_messages(scenario, markers_rate=30.0, n_steps=None, summary_out=None
                    ) -> Iterator[Tuple[str, object, int]]:
    """(relative topic name, rclpy message, stamp ns) of a run, in publishing order.

    summary_out: a list that receives the engine's RunSummary at the end.
    """
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock
    from tslip_vp_msgs.msg import EpisodeStatus
    from . import convert as C

    if scenario.sim.mode != "sampled":
        raise ValueError("engine_messages needs sampled mode (continuous mode has no ticks)")
    rate = scenario.sim.control_rate
    bw = scenario.model.m * scenario.model.g
    display = DisplayClock(markers_rate)
    pending = []
    ref = {}
    last = {"cmd_step": None}

    def ns_of(tick):
        return int(round(tick * 1e9 / rate))

    def command_due(tick):
        c = ref["ctrl"].command
        if c.step != last["cmd_step"]:     # a new command: the answer to the apex tick
            last["cmd_step"] = c.step
            pending.append(("touchdown", C.command_to_touchdown(
                c, tick, C.tick_stamp(Time(), tick, rate)), ns_of(tick)))

    def on_ticks(block):
        ctrl = ref["ctrl"]
        for obs in block:
            tick = int(round(obs[L.O_T] * rate))
            command_due(tick)
            t_ns = ns_of(tick)
            clock = Clock()
            C.tick_stamp(clock.clock, tick, rate)
            pending.append(("clock", clock, t_ns))
            state = C.obs_to_state(obs, tick, rate)
            pending.append(("state", state, t_ns))
            tau = ctrl.hip_torque(obs) if obs[L.O_PHASE] > 0.5 else 0.0
            pending.append(("hip_torque", C.hip_torque_msg(tick, tau, state.header.stamp), t_ns))
            if display.due(t_ns):
                cmd = C.command_to_touchdown(ctrl.command, tick)
                pending.append(("markers", build_markers(state, cmd, bw), t_ns))

    def on_event(ev):
        pending.append(("contact", C.event_to_contact(ev, rate), ns_of(ev.tick)))
        if ev.step_result is not None:
            stamp = C.tick_stamp(Time(), ev.tick, rate)
            pending.append(("step_summary", C.result_to_summary(ev.step_result, stamp),
                            ns_of(ev.tick)))

    eng = Engine(scenario, on_event=on_event, on_ticks=on_ticks)
    ref["ctrl"] = eng.controller
    for _ in eng.steps(n_steps):
        yield from pending
        pending.clear()
    yield from pending
    s = eng.summary
    st = EpisodeStatus()
    C.tick_stamp(st.header.stamp, s.ticks, rate)
    st.code = STATUS.get(s.status, 6)
    st.contract_version = EpisodeStatus.CONTRACT_VERSION
    st.status, st.reason, st.final, st.mode = s.status, s.reason, True, "lockstep"
    st.steps, st.ticks, st.sim_time = s.steps, s.ticks, s.sim_time
    yield "episode_status", st, ns_of(s.ticks)
    if summary_out is not None:
        summary_out.append(s)


def record_engine(scenario, bag_dir, namespace="/tslip", provenance=None, markers_rate=30.0,
                  n_steps=None):
    """Run the scenario in-process and write its messages to the bag folder bag_dir.

    Returns (RunSummary, {topic: message count}).
    """
    from rclpy.serialization import serialize_message

    ns = namespace.rstrip("/")
    topic = {name: f"{ns}/{name}" for name in QOS}
    counts = {t: 0 for t in topic.values()}
    if provenance is None:
        from ..config import scenario_to_doc
        from ..provenance import provenance as make_provenance
        provenance = make_provenance(config={"scenario": scenario_to_doc(scenario)},
                                     extra={"recorder": {"source": "tslip_vp.ros.engine_bag"}})
    summary = []
    with BagWriter(bag_dir, provenance) as w:
        for name, t in topic.items():
            w.add_topic(t, KNOWN_TYPES[name], QOS[name])
        for name, msg, stamp in engine_messages(scenario, markers_rate, n_steps, summary):
            w.write(topic[name], serialize_message(msg), stamp)
            counts[topic[name]] += 1
    return summary[0], counts
