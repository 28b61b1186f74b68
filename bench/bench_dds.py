"""Lockstep loop over DDS vs a raw two-process rclpy ping-pong of the same messages.

    ./tslip-vp exec python bench/bench_dds.py [--steps 20] [--repeat 3] [--executor events]

1. lockstep: the plant and controller nodes (separate processes) run the
   default scenario for --steps steps; ticks/s = ticks / wall time from tick 0
   to the end, as the plant measures it (EpisodeStatus.wall_time).
2. ping-pong: two bare rclpy processes exchange exactly the messages of that
   run, precomputed from the in-process engine: per tick the "plant" side
   publishes the ContactEvents and StepSummaries of that tick, a
   rosgraph_msgs/Clock and a State; the "controller" side (use_sim_time, so it
   subscribes /clock too) answers every State with a HipTorqueCommand and every
   APEX with a TouchdownCommand; the next tick starts when the answers are in.
   Same types, sizes, counts, QoS and executor; no physics, no conversions.

Both run in the same invocation, alternating, --repeat times; the best of
each is compared (ratio = lockstep / ping-pong, target >= 0.8).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


# -- the ping-pong processes ----------------------------------------------------------
def _messages(scenario_path):
    """Per tick: (contacts, summaries, state) the plant publishes, from the engine."""
    import numpy as np
    from tslip_vp.config import load_scenario
    from tslip_vp.core import layout as L
    from tslip_vp.core.engine import Engine
    from tslip_vp.ros.convert import event_to_contact, obs_to_state, result_to_summary
    sc = load_scenario(scenario_path)
    rate = sc.sim.control_rate
    blocks, events = [], []
    eng = Engine(sc, on_event=events.append, on_ticks=blocks.append)
    eng.run()
    rows = np.concatenate(blocks)
    final = eng.plant.observation()
    ticks = []
    by_tick = {}
    for ev in events:
        by_tick.setdefault(ev.tick, []).append(ev)
    for k in range(len(rows) + 1):
        obs = rows[k] if k < len(rows) else final
        evs = by_tick.get(k, [])
        contacts = [event_to_contact(ev, rate) for ev in evs]
        summaries = [result_to_summary(ev.step_result) for ev in evs if ev.step_result is not None]
        apex = any(ev.type == L.EV_APEX for ev in evs) or k == 0
        ticks.append((contacts, summaries, obs_to_state(obs, k, rate), apex))
    return ticks, rate


def role_ping(args):
    import rclpy
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    from tslip_vp_msgs.msg import (ContactEvent, HipTorqueCommand, State, StepSummary,
                                   TouchdownCommand)
    from tslip_vp.ros import topics as T
    from tslip_vp.ros.common import make_executor
    from tslip_vp.ros.convert import tick_stamp
    ticks, rate = _messages(args.scenario)
    rclpy.init()
    node = Node("plant")
    ex = make_executor(args.executor)
    ex.add_node(node)
    pub_clock = node.create_publisher(Clock, T.CLOCK, T.CLOCK_QOS)
    pub_state = node.create_publisher(State, T.STATE, T.STREAM_QOS)
    pub_contact = node.create_publisher(ContactEvent, T.CONTACT, T.STREAM_QOS)
    pub_summary = node.create_publisher(StepSummary, T.STEP_SUMMARY, T.SUMMARY_QOS)
    got = {"hip": -1, "td": -1}
    st = {"k": 0, "done": False}
    clock = Clock()

    def send(k):
        contacts, summaries, state, _ = ticks[k]
        for c in contacts:
            pub_contact.publish(c)
        for s in summaries:
            pub_summary.publish(s)
        tick_stamp(clock.clock, k, rate)
        pub_clock.publish(clock)
        pub_state.publish(state)

    def maybe_next():
        k = st["k"]
        if got["hip"] == k and (not ticks[k][3] or got["td"] == k):
            if k + 1 == len(ticks) - 1:      # the last state: the plant sends it, then ends
                send(k + 1)
                st["done"] = True
                return
            st["k"] = k + 1
            send(k + 1)

    def on_hip(m):
        got["hip"] = m.tick
        maybe_next()

    def on_td(m):
        got["td"] = m.tick
        maybe_next()

    sub_hip = node.create_subscription(HipTorqueCommand, T.HIP_TORQUE, on_hip, T.COMMAND_QOS)
    sub_td = node.create_subscription(TouchdownCommand, T.TOUCHDOWN, on_td, T.COMMAND_QOS)
    while (pub_state.get_subscription_count() < 1 or pub_contact.get_subscription_count() < 1
           or sub_hip.get_publisher_count() < 1 or sub_td.get_publisher_count() < 1):
        ex.spin_once(timeout_sec=0.05)
    t0, c0 = time.monotonic(), time.process_time()
    send(0)
    while not st["done"]:
        ex.spin_once(timeout_sec=0.05)
        if time.monotonic() - t0 > 300:
            break
    wall, cpu = time.monotonic() - t0, time.process_time() - c0
    print(json.dumps({"ticks": st["k"] + 1, "wall": wall, "cpu": cpu}), flush=True)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown()


def role_pong(args):
    import rclpy
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from tslip_vp_msgs.msg import ContactEvent, HipTorqueCommand, State, TouchdownCommand
    from tslip_vp.ros import topics as T
    from tslip_vp.ros.common import make_executor
    rclpy.init()
    node = Node("controller", parameter_overrides=[Parameter("use_sim_time", value=True)])
    ex = make_executor(args.executor)
    ex.add_node(node)
    pub_hip = node.create_publisher(HipTorqueCommand, T.HIP_TORQUE, T.COMMAND_QOS)
    pub_td = node.create_publisher(TouchdownCommand, T.TOUCHDOWN, T.COMMAND_QOS)
    hip, td = HipTorqueCommand(), TouchdownCommand()
    td.theta_td, td.r_vp, td.vp_frame = 1.17, -0.3, 1
    st = {"last": time.monotonic(), "started": False, "c0": 0.0, "c1": 0.0}

    def on_state(m):
        if not st["started"]:
            st["c0"] = time.process_time()
        hip.header.stamp = m.header.stamp
        hip.tick = m.tick
        hip.torque = m.hip_torque
        if m.tick == 0:        # tick 0 gets the step-0 touch-down command too
            td.tick, td.step = 0, 0
            pub_td.publish(td)
        pub_hip.publish(hip)
        st["last"], st["started"], st["c1"] = time.monotonic(), True, time.process_time()

    def on_contact(m):
        if m.type == ContactEvent.APEX:
            td.header.stamp = m.header.stamp
            td.tick, td.step = m.tick, m.step
            pub_td.publish(td)

    node.create_subscription(State, T.STATE, on_state, T.STREAM_QOS)
    node.create_subscription(ContactEvent, T.CONTACT, on_contact, T.STREAM_QOS)
    t0 = time.monotonic()
    while True:
        ex.spin_once(timeout_sec=0.1)
        now = time.monotonic()
        if st["started"] and now - st["last"] > 1.0 or now - t0 > 300:
            break
    print(json.dumps({"cpu": st["c1"] - st["c0"]}), flush=True)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown()


# -- the driver ------------------------------------------------------------------------------
def run_lockstep(scenario_path, tmp, executor, env):
    from tslip_vp.ros.launch import NodeProcess, executable, params_file_for, ros_args, stop_all
    from tslip_vp.ros.monitor import BackgroundSpin, EpisodeMonitor
    pf = params_file_for(scenario_path, tmp, "", plant={"transport.executor": executor},
                         controller={"transport.executor": executor})
    spin = BackgroundSpin(int(env["ROS_DOMAIN_ID"]))
    mon = spin.add(EpisodeMonitor("bench_monitor", context=spin.context))
    spin.start()
    procs = []
    logs = {n: Path(tmp) / f"{n}.log" for n in ("plant", "controller")}
    try:
        procs = [NodeProcess(n, executable(n) + ros_args(pf), env=env, stdout=subprocess_devnull(),
                             stderr=open(logs[n], "w")) for n in ("plant", "controller")]
        assert mon.wait_for(lambda: mon.final is not None, 600), "lockstep run did not end"
        f = mon.final
        assert f.status == "completed", f.reason
        for p in procs:
            p.wait(30)
        cpu = {n: _cpu_from_log(logs[n].read_text()) for n in logs}
        return f.ticks, f.wall_time, cpu
    finally:
        stop_all(procs)
        spin.close()


def _cpu_from_log(text):
    import re
    m = re.findall(r"([0-9.]+) s cpu", text)
    return float(m[-1]) if m else float("nan")


def run_pingpong(scenario_path, executor, env):
    import subprocess
    from tslip_vp.ros.launch import NodeProcess, stop_all
    base = [sys.executable, str(Path(__file__).resolve()), "--scenario", str(scenario_path),
            "--executor", executor, "--role"]
    pong = NodeProcess("pong", base + ["pong"], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess_devnull())
    ping = NodeProcess("ping", base + ["ping"], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess_devnull())
    try:
        out, _ = ping.popen.communicate(timeout=600)
        r = json.loads(out.strip().splitlines()[-1])
        pout, _ = pong.popen.communicate(timeout=60)
        rp = json.loads(pout.strip().splitlines()[-1])
        return r["ticks"], r["wall"], {"plant": r["cpu"], "controller": rp["cpu"]}
    finally:
        stop_all([ping, pong])


def subprocess_devnull():
    return open(os.devnull, "w")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--executor", choices=["events", "single"], default="events")
    ap.add_argument("--role", choices=["ping", "pong"])
    ap.add_argument("--scenario")
    args = ap.parse_args()
    if args.role == "ping":
        return role_ping(args)
    if args.role == "pong":
        return role_pong(args)

    import dataclasses
    from tslip_vp.config import load_scenario, write_scenario
    from tslip_vp.ros.launch import private_domain_id
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(private_domain_id()))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    tmp = tempfile.mkdtemp(prefix="bench_dds_")
    env.setdefault("ROS_LOG_DIR", os.path.join(tmp, "log"))
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE",
                                           "ROS_LOG_DIR")})
    sc = load_scenario(REPO / "config" / "default.yaml")
    path = write_scenario(dataclasses.replace(sc, n_steps=args.steps), Path(tmp) / "bench.yaml")
    lock, pp, cpu_l, cpu_p = [], [], [], []
    for i in range(args.repeat):
        t, w, cl = run_lockstep(path, tmp, args.executor, env)
        lock.append(t / w)
        t2, w2, cp = run_pingpong(path, args.executor, env)
        pp.append(t2 / w2)
        cpu_l.append({n: 1e6 * v / t for n, v in cl.items()})
        cpu_p.append({n: 1e6 * v / t2 for n, v in cp.items()})
        print(f"run {i + 1}: lockstep {t} ticks in {w:.3f} s = {t / w:7.0f} ticks/s "
              f"(cpu/tick: plant {cpu_l[-1]['plant']:.0f} us, controller "
              f"{cpu_l[-1]['controller']:.0f} us)   ping-pong {t2} rounds in {w2:.3f} s = "
              f"{t2 / w2:7.0f} round trips/s (cpu/round: ping {cpu_p[-1]['plant']:.0f} us, "
              f"pong {cpu_p[-1]['controller']:.0f} us)", flush=True)
    best_l, best_p = max(lock), max(pp)
    med = lambda rows, n: statistics.median(r[n] for r in rows)
    print(f"\nexecutor {args.executor}, {args.steps} steps of the default scenario, "
          f"{os.cpu_count()} cores")
    print(f"wall per tick (median): lockstep {1e6 / statistics.median(lock):.0f} us, "
          f"ping-pong {1e6 / statistics.median(pp):.0f} us")
    print(f"cpu per tick (median): plant {med(cpu_l, 'plant'):.0f} us vs ping "
          f"{med(cpu_p, 'plant'):.0f} us; controller {med(cpu_l, 'controller'):.0f} us vs pong "
          f"{med(cpu_p, 'controller'):.0f} us")
    print(f"lockstep over DDS : best {best_l:7.0f} ticks/s   (median {statistics.median(lock):7.0f})")
    print(f"raw rclpy ping-pong: best {best_p:7.0f} round trips/s (median {statistics.median(pp):7.0f})")
    print(f"ratio lockstep / ping-pong: {best_l / best_p:.2f} (best), "
          f"{statistics.median(lock) / statistics.median(pp):.2f} (median); target >= 0.8")


if __name__ == "__main__":
    sys.exit(main())
