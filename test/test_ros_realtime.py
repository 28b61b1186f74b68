"""Realtime mode over real DDS at 1 kHz: wall-clock ticks, the hold rule, late touch-down
commands applied during flight; the reported counts checked against a recording of the run.

The run is recorded by the recorder node (the bag holds every command the controller sent,
every state, step summary and refusal); the test's own monitor takes only the statuses and
step summaries, so no slow Python reader sits on the 1 kHz streams.
"""
import math
import os
import re

from ros_harness import LEVEL, Sim, scenario

RATE = 1000.0
HOLD = 0.005


def _record(tmp_path, sim):
    from tslip_vp.bringup import recorder_command
    from tslip_vp.ros.launch import NodeProcess
    from ros_harness import env
    bag = tmp_path / "rt_bag"
    cmd = recorder_command(bag, sim.ns, sim.params)
    log = open(tmp_path / "recorder.log", "w")
    return bag, NodeProcess("recorder", cmd, env=env(), stdout=log, stderr=log)


def _read(bag, ns):
    from rclpy.serialization import deserialize_message
    from tslip_vp.bag import open_bag
    from tslip_vp_msgs.msg import (CommandRefusal, EpisodeStatus, HipTorqueCommand, State,
                                   StepSummary, TouchdownCommand)
    types = {"state": State, "hip_torque": HipTorqueCommand, "touchdown": TouchdownCommand,
             "step_summary": StepSummary, "command_refusals": CommandRefusal,
             "episode_status": EpisodeStatus}
    out = {name: [] for name in types}
    for topic, _, _, data in open_bag(bag).messages():
        name = topic[len(ns) + 1:]
        if name in types:
            out[name].append(deserialize_message(data, types[name]))
    return out


def test_realtime_at_1khz_completes_and_its_counts_are_those_of_the_recording(tmp_path,
                                                                            monkeypatch):
    from tslip_vp.ros.realtime import TickTrace
    trace = tmp_path / "trace"          # both nodes' per-tick records (TickTrace), checked below
    monkeypatch.setenv(TickTrace.ENV, str(trace))
    path = scenario(tmp_path, "rt", n_steps=6, terrain=LEVEL, sim={"control_rate": RATE})
    # both nodes on one CPU (transport.cpu), as CONTRACT.md's "One CPU for both" runs them: a
    # stall of this VM (~100 ms, dozens a minute) then holds the plant with its controller;
    # unpinned, a controller stalled alone left the plant's stance without hip torque after
    # the 5 ms hold, and it fell (pitch, trip) in 4 of 15 runs on an idle machine
    cpu = max(os.sched_getaffinity(0))
    plant = {"transport.mode": "realtime", "transport.hold_timeout": HOLD, "transport.cpu": cpu,
             # the controller, the recorder and this test's monitor
             "transport.wait_for": ["state:2", "contact:2", "step_summary:2", "clock:2"]}
    ctrl = {"transport.wait_for": ["hip_torque:2", "touchdown:2"],      # the plant, the recorder
            "transport.cpu": cpu}
    with Sim(tmp_path, path, "rt", plant_params=plant, controller_params=ctrl,
             streams=False) as sim:
        bag, rec = _record(tmp_path, sim)
        try:
            final = sim.wait_final(120)
            rc = sim.wait_exit(sim.plant)
            assert rec.wait(60) == 0, (tmp_path / "recorder.log").read_text()
        finally:
            rec.stop()
        log = sim.log("plant")
        ctrl_log = sim.log("controller")
    print(f"realtime 1 kHz: {final.status}, {final.ticks} ticks in {final.wall_time:.2f} s; hip "
          f"{final.hip_torques_late} late, {final.hip_torques_missing} missing; touch-downs "
          f"{final.touchdowns_too_late} too late, {final.touchdowns_missing} missing; "
          f"{final.overruns} overruns (max {1e3 * final.overrun_max:.1f} ms); latency p50 "
          f"{1e3 * final.latency_p50:.3f} ms, max {1e3 * final.latency_max:.2f} ms")
    # no pass on a fall: realtime at 1 kHz must hold the gait
    assert (final.status, final.steps, rc) == ("completed", 6, 0), (final.reason, log)
    assert final.mode == "realtime" and final.final
    n = final.ticks
    assert abs(n / RATE - final.sim_time) < 1e-9
    # one tick per period, never faster; slower only by the delays of the overruns it reports
    lost = float(re.search(r"overruns: \d+ \(max [0-9.]+ ms, ([0-9.]+) s lost in all\)",
                           log).group(1))
    assert final.overruns * 1.0 / RATE <= lost <= final.overruns * final.overrun_max + 1e-3
    assert n / RATE <= final.wall_time <= (n + 1) / RATE + lost + 1e-3, \
        "the paced ticks took longer than their periods and the reported overruns"
    assert 0 < final.latency_p50 <= final.latency_p99 <= final.latency_max
    assert (f"hip torques: {final.hip_torques_late} late, {final.hip_torques_missing} missing"
            in log) and "latency p50" in log
    # transport.cpu_latency_us (default 0): both nodes hold a PM QoS request for the realtime
    # run where the device may be written (root), else they say why not; the plant's summary
    # line says which
    from tslip_vp.ros.realtime import CpuLatency
    said = ("CPU latency: PM QoS request of 0 us held" if os.access(CpuLatency.DEVICE, os.W_OK)
            else "CPU latency: no PM QoS request of 0 us (cannot open")
    summary = [line for line in log.splitlines() if "plant: completed after" in line]
    assert len(summary) == 1 and said in summary[0], (said, log[-3000:])
    assert said in ctrl_log, (said, ctrl_log[-3000:])

    got = _read(bag, sim.ns)
    states = {m.tick: m for m in got["state"]}
    assert sorted(states) == list(range(n + 1)), "the recording misses states"
    hip = {m.tick: m.torque for m in got["hip_torque"]}
    assert sorted(hip) == list(range(n + 1))         # the controller answered every state
    tds = {m.step: m for m in got["touchdown"]}
    summaries = {m.step: m for m in got["step_summary"]}
    assert sorted(summaries) == list(range(6))

    # hip torques: each tick is integrated with its own command or a missing one; every
    # command received was on time (used for its tick) or late
    on_time = n - final.hip_torques_missing
    hip_received = on_time + final.hip_torques_late
    assert final.hip_torques_late <= final.hip_torques_missing
    # the plant never waits: at the end the answers to the last states may still be on the
    # way (as many as the controller lags behind). One writer delivers in order, so the
    # commands received are exactly those up to the newest one (none lost or dropped)
    newest = int(re.search(r"hip torques: \d+ late, \d+ missing \(received up to tick "
                           r"(-?\d+)\)", log).group(1))
    assert hip_received == newest + 1 and newest < n, (hip_received, newest, n)
    # the torque integrated over each stance tick (State k+1 in stance reports it): its own
    # command, or the held one (the newest of the last hold_timeout), or zero
    hold = int(round(HOLD * RATE))
    not_own = 0
    for k in range(n):
        a, b = states[k], states[k + 1]
        if not (a.phase == b.phase == 1 and a.step == b.step):
            continue
        tau = b.hip_torque
        if tau == hip[k]:
            continue
        not_own += 1
        assert tau == 0.0 or any(tau == hip[j] for j in range(max(0, k - hold), k)), \
            f"tick {k}: integrated torque {tau} is neither its command nor a held one"
    assert not_own <= final.hip_torques_missing

    # touch-downs: a step flies on its own command, or on the previous step's held one
    held = 0
    for i in range(6):
        own = tds[i].theta_td
        used = summaries[i].theta_td
        if used != own:
            held += 1
            assert i > 0 and used == summaries[i - 1].theta_td, (i, used, own)
    assert final.touchdowns_missing == held
    # the step's status goes out in a period's slack after its apex tick (the plant's
    # status_in_slack), within STATUS_DEFER ticks, once per step, in order
    from tslip_vp.ros.plant_node import STATUS_DEFER
    apex_tick = {s: min(k for k, m in states.items() if m.step == s) for s in range(1, 6)}
    running = [m for m in got["episode_status"] if m.status == "running" and m.ticks > 0]
    assert sorted(m.steps for m in running) == [m.steps for m in running]
    for s in range(1, 6):
        (m,) = [m for m in running if m.steps == s]
        assert 0 <= m.ticks - apex_tick[s] <= STATUS_DEFER, (s, m.ticks, apex_tick[s])
    too_late = [r for r in got["command_refusals"] if r.cause == r.TOO_LATE]
    assert final.touchdowns_too_late == len(too_late) <= held
    # every command the plant counted: the hip torques above and the touch-down commands of
    # the 6 steps (the one for the apex that ended the run came after the end)
    assert final.commands_received == hip_received + 6
    assert math.isfinite(final.latency_max)

    # the per-tick records (bench_realtime --trace decomposes them) say what the counts say
    import numpy as np
    (pf,), (cf,) = trace.glob("plant-*.npz"), trace.glob("controller-*.npz")
    P, C = np.load(pf), np.load(cf)
    ticks = P["tick"]
    assert ticks[:, 0].tolist() == list(range(n))        # every tick integrated once, in order
    assert int(ticks[:, 5].sum()) == final.hip_torques_missing
    assert int(ticks[:, 6].sum()) == final.steps            # the apexes' ticks
    assert (np.diff(ticks[:, 1]) > 0).all() and (ticks[:, 2] >= ticks[:, 1]).all()
    missing = set(ticks[ticks[:, 5] > 0, 0].astype(int))
    got_hip = P["hip"][:, 0].astype(int)
    assert len(got_hip) == hip_received
    assert sum(k in missing for k in got_hip) == final.hip_torques_late
    answered = C["hip"]
    assert set(range(1, n + 1)) <= set(answered[:, 0].astype(int))
    # each answer's path in time order: written, received, taken, answered (one clock)
    src, rx, taken, sent = answered[answered[:, 1] > 0, 1:5].T
    assert (src <= rx).all() and (rx <= taken).all() and (taken <= sent).all()
    assert len(P["status"]) >= 5


def test_takeloop_serve_answers_parameter_services_and_feeds_the_sim_clock():
    """TakeLoop.serve (between the receive loop's waits) answers the node's services and
    gives rclpy's TimeSource its /clock messages (use_sim_time), without the executor."""
    import time
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from rosgraph_msgs.msg import Clock
    from ros_harness import DOMAIN_ID, unique_ns
    from tslip_vp.ros import topics as T
    from tslip_vp.ros.monitor import BackgroundSpin
    from tslip_vp.ros.takeloop import TakeLoop
    ns = unique_ns("serve")
    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    spin = BackgroundSpin(DOMAIN_ID)
    try:
        node = Node("served", namespace=ns, context=ctx,
                    parameter_overrides=[Parameter("use_sim_time", value=True)])
        node.declare_parameter("gain", 1.0)
        loop = TakeLoop(node, service_period=0.0)
        peer = spin.add(Node("peer", namespace=ns, context=spin.context))
        clock_pub = peer.create_publisher(Clock, "/clock", T.CLOCK_QOS)   # TimeSource's topic
        client = AsyncParameterClient(peer, f"{ns}/served")
        spin.start()
        deadline = time.monotonic() + 30
        m = Clock()
        m.clock.sec, m.clock.nanosec = 1234, 5
        fut = None
        while time.monotonic() < deadline:
            loop.spin_once(0.01)
            clock_pub.publish(m)
            if fut is None and client.services_are_ready():
                fut = client.set_parameters([Parameter("gain", value=2.5)])
            if fut is not None and fut.done() and \
                    node.get_clock().now().nanoseconds == 1234_000_000_005:
                break
        assert fut is not None and fut.done(), "the parameter service was not answered"
        assert fut.result().results[0].successful
        assert node.get_parameter("gain").value == 2.5
        assert node.get_clock().now().nanoseconds == 1234_000_000_005, \
            "the node's clock did not follow /clock"
        loop.destroy()
        node.destroy_node()
    finally:
        spin.close()
        rclpy.shutdown(context=ctx)


def test_takeloop_unwaited_subscription_is_taken_by_serve_not_by_the_wait():
    """subscribe(wait=False) keeps a reader out of the wait set (the nodes' statuses: a
    reader waited on costs every tick): its messages are taken by serve() and take_all(),
    never by the wait that takes a waited reader's copy of the same message."""
    import time
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from tslip_vp_msgs.msg import EpisodeStatus
    from ros_harness import DOMAIN_ID, unique_ns
    from tslip_vp.ros import topics as T
    from tslip_vp.ros.takeloop import TakeLoop
    ns = unique_ns("unwaited")
    ctx = Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    try:
        node = Node("loop", namespace=ns, context=ctx)
        loop = TakeLoop(node, service_period=3600.0)
        waited, unwaited = [], []
        loop.subscribe(EpisodeStatus, "status", T.STATUS_QOS,
                       lambda m, info: waited.append(m.ticks), raw=False)
        loop.subscribe(EpisodeStatus, "status", T.STATUS_QOS,
                       lambda m, info: unwaited.append(m.ticks), raw=False, wait=False)
        pub = node.create_publisher(EpisodeStatus, "status", T.STATUS_QOS)
        loop.spin_once(0.0)              # serves once now, then not for an hour
        assert len(loop._handles) == 1, "the unwaited reader is in the wait set"
        deadline = time.monotonic() + 30
        for k in (1, 2):
            pub.publish(EpisodeStatus(ticks=k))
            while len(waited) < k and time.monotonic() < deadline:
                loop.spin_once(0.1)
        assert waited == [1, 2], waited
        assert unwaited == [], "the wait took the unwaited reader's messages"
        while len(unwaited) < 2 and time.monotonic() < deadline:
            loop._next_service = 0.0     # serve() is due
            loop.serve()
        assert unwaited == [1, 2], unwaited
        pub.publish(EpisodeStatus(ticks=3))
        while len(unwaited) < 3 and time.monotonic() < deadline:
            loop.take_all()
        assert unwaited == [1, 2, 3] and waited[-1] in (2, 3)
        loop.destroy()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
