"""Lockstep loop over DDS vs a raw two-process rclpy ping-pong of the same messages.

    ./tslip-vp exec python bench/bench_dds.py [--steps 20] [--repeat 3] [--executor events]
        [--placements one,two,free] [--cpu N] [--cpus A,B]

1. lockstep: the plant and controller nodes (separate processes) run the
   default scenario for --steps steps; ticks/s = ticks / wall time from tick 0
   to the end, as the plant measures it (EpisodeStatus.wall_time).
2. ping-pong: two bare rclpy processes exchange exactly the messages of that
   run, precomputed from the in-process engine: per tick the "plant" side
   publishes the ContactEvents and StepSummaries of that tick, a
   rosgraph_msgs/Clock and a State; the "controller" side (use_sim_time, so it
   subscribes /clock too) answers every State with a HipTorqueCommand and every
   APEX with a TouchdownCommand; the next tick starts when the answers are in.
   Same types, sizes, counts, QoS and Fast DDS profile (ros/fastdds_profile.xml, as
   the nodes load it); no physics, no conversions.
   object ping-pong: message objects, received by rclpy's --executor (what a
   plain rclpy node does);
   bytes ping-pong: the plant side publishes the same messages as CDR bytes
   encoded before the run (the Clocks too), the controller side takes raw bytes,
   reads the State through its fixed layout (cdr.Fixed) and answers with bytes
   packed the same way; as the nodes do, both publish the per-tick messages
   through takeloop.bytes_publisher, receive through tslip_vp.ros.takeloop,
   decode a HipTorqueCommand with wire.HipWire and freeze the garbage collector
   before the run. CPU is counted from the first State to the last one, with no
   clock read per tick (the nodes read theirs at the start and at the end).

All three run in the same invocation, alternating, --repeat times. Targets
(issue 11): lockstep >= 1.2x the object ping-pong (stretch 1.5x) and >= 0.9x
the bytes ping-pong.

Placements (--placements, default one,two,free): a lockstep tick is a strict
ping-pong, and on this 2-vCPU machine a wake-up across CPUs costs each side tens of
microseconds of CPU (FIGURES.md, tick5), so where the scheduler puts the two processes
decides a run's CPU/tick as much as their own work. Every kind is measured under each
placement, the rows alternating (run i: each placement, each kind):
  one   both processes on one CPU (taskset -c, --cpu, default the last one)
  two   the plant side on one CPU, the controller side on the other (--cpus A,B)
  free  unpinned: where the scheduler puts them
Each row also says in how many of its samples both processes had last run on the same
CPU (/proc/PID/stat, sampled every 20 ms while both used CPU), and the ratios are
printed per placement.
"""
from __future__ import annotations

import argparse
import copy
import gc
import json
import os
import statistics
import sys
import tempfile
import threading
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


class Spinner:
    """The receive loop of a ping-pong role: rclpy's executor (--executor), or with
    --bytes the nodes' own loop (tslip_vp.ros.takeloop: raw takes from one wait set)."""

    def __init__(self, node, args):
        self.node, self.take = node, args.bytes
        if self.take:
            from tslip_vp.ros.takeloop import TakeLoop
            self.loop = TakeLoop(node)
        else:
            if args.executor == "events":
                from rclpy.experimental import EventsExecutor
                self.ex = EventsExecutor()
            else:
                from rclpy.executors import SingleThreadedExecutor
                self.ex = SingleThreadedExecutor()
            self.ex.add_node(node)

    def subscribe(self, msg_type, topic, callback, qos, raw):
        if self.take:
            return self.loop.subscribe(msg_type, topic, qos, lambda data, info: callback(data),
                                       raw=raw)
        return self.node.create_subscription(msg_type, topic, callback, qos, raw=raw)

    def spin_once(self, timeout_sec):
        if self.take:
            self.loop.spin_once(timeout_sec)
        else:
            self.ex.spin_once(timeout_sec=timeout_sec)

    def shutdown(self):
        if self.take:
            self.loop.destroy()
        else:
            self.ex.shutdown()


def role_ping(args):
    import rclpy
    from tslip_vp.ros import cdr
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    from tslip_vp_msgs.msg import (ContactEvent, HipTorqueCommand, State, StepSummary,
                                   TouchdownCommand)
    from tslip_vp.ros import topics as T
    from tslip_vp.ros.convert import tick_stamp
    ticks, rate = _messages(args.scenario)
    raw = args.bytes
    if raw:     # the same messages as CDR bytes, encoded before the run (publish_raw)
        from tslip_vp.ros.wire import ClockWire, HipWire
        enc = lambda m: cdr.codec(type(m)).encode(m)
        clock_wire = ClockWire(rate)
        ticks = [([enc(c) for c in cs], [enc(s) for s in ss], enc(st), apex)
                 for cs, ss, st, apex in ticks]
        clocks = [clock_wire.encode(k) for k in range(len(ticks))]
        hip_fields = HipWire().fields           # the plant's decoder: (run, controller, tick, tau)
        td_tick = cdr.codec(TouchdownCommand).index("tick")
        unpack_td = cdr.codec(TouchdownCommand).unpack
    from tslip_vp.ros.common import use_dds_profile
    use_dds_profile()       # the nodes' Fast DDS profile (as init_rclpy): a fair comparison
    rclpy.init()
    node = Node("plant")
    ex = Spinner(node, args)
    pub_clock = node.create_publisher(Clock, T.CLOCK, T.CLOCK_QOS)
    pub_state = node.create_publisher(State, T.STATE, T.STREAM_QOS)
    pub_contact = node.create_publisher(ContactEvent, T.CONTACT, T.STREAM_QOS)
    pub_summary = node.create_publisher(StepSummary, T.STEP_SUMMARY, T.SUMMARY_QOS)
    if raw:     # the plant's per-tick writers (its contacts and summaries go through publish())
        from tslip_vp.ros.takeloop import bytes_publisher
        put_clock, put_state = bytes_publisher(pub_clock), bytes_publisher(pub_state)
    got = {"hip": -1, "td": -1}
    st = {"k": 0, "done": False}
    clock = Clock()

    def send(k):
        contacts, summaries, state, _ = ticks[k]
        for c in contacts:
            pub_contact.publish(c)
        for s in summaries:
            pub_summary.publish(s)
        if raw:
            put_clock(clocks[k])
            put_state(state)
            return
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

    # max: an answer to a State 0 sent again (below) may come after later ones
    def on_hip(m):
        got["hip"] = max(got["hip"], hip_fields(m)[2] if raw else m.tick)
        maybe_next()

    def on_td(m):
        got["td"] = max(got["td"], unpack_td(m)[td_tick] if raw else m.tick)
        maybe_next()

    sub_hip = ex.subscribe(HipTorqueCommand, T.HIP_TORQUE, on_hip, T.COMMAND_QOS, raw)
    sub_td = ex.subscribe(TouchdownCommand, T.TOUCHDOWN, on_td, T.COMMAND_QOS, raw)
    while (pub_state.get_subscription_count() < 1 or pub_contact.get_subscription_count() < 1
           or sub_hip.get_publisher_count() < 1 or sub_td.get_publisher_count() < 1):
        ex.spin_once(timeout_sec=0.05)
    if raw:     # as the nodes: what start-up made is out of the collector's way
        gc.collect()
        gc.freeze()
    t0, c0 = time.monotonic(), time.process_time()
    send(0)
    resent = 0
    while not st["done"]:
        ex.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        if st["k"] == 0 and now - t0 > 0.2:
            # State 0 again until it is answered (the run's clocks start again): a writer
            # that sees its reader matched may send before that (volatile) reader has
            # matched the writer, which then never gets it (the run stalled at tick 0 until
            # the 300 s limit, once at load 4)
            t0, c0 = now, time.process_time()
            send(0)
            resent += 1
        if now - t0 > 300:
            break
    wall, cpu = time.monotonic() - t0, time.process_time() - c0
    print(json.dumps({"ticks": st["k"] + 1, "wall": wall, "cpu": cpu, "done": st["done"],
                      "resent": resent}), flush=True)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown()


def role_pong(args):
    import rclpy
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from tslip_vp_msgs.msg import ContactEvent, HipTorqueCommand, State, TouchdownCommand
    from tslip_vp.ros import topics as T
    from tslip_vp.ros.common import use_dds_profile
    use_dds_profile()       # the nodes' Fast DDS profile (as init_rclpy): a fair comparison
    rclpy.init()
    node = Node("controller", parameter_overrides=[Parameter("use_sim_time", value=True)])
    ex = Spinner(node, args)
    pub_hip = node.create_publisher(HipTorqueCommand, T.HIP_TORQUE, T.COMMAND_QOS)
    pub_td = node.create_publisher(TouchdownCommand, T.TOUCHDOWN, T.COMMAND_QOS)
    hip, td = HipTorqueCommand(), TouchdownCommand()
    td.theta_td, td.r_vp, td.vp_frame = 1.17, -0.3, 1
    st = {"last": time.monotonic(), "started": False, "c0": 0.0, "c1": 0.0}
    last_tick = len(_messages(args.scenario)[0]) - 1     # its CPU is counted up to this State

    raw = args.bytes
    if raw:     # take CDR bytes, decode them, answer with encoded bytes (publish_raw)
        from tslip_vp.ros import cdr
        from tslip_vp.ros.convert import FRAME_ID
        from tslip_vp.ros.takeloop import bytes_publisher
        cs, cc = cdr.codec(State), cdr.codec(ContactEvent)
        ch, ct = cdr.codec(HipTorqueCommand), cdr.codec(TouchdownCommand)
        i_tick, i_tau, i_ctype = cs.index("tick"), cs.index("hip_torque"), cc.index("type")
        i_ctick, i_cstep = cc.index("tick"), cc.index("step")
        i_csec, i_cnsec = cc.index("header.stamp.sec"), cc.index("header.stamp.nanosec")
        tdv = list(ct.from_msg(td))
        # the per-tick State and HipTorqueCommand through their fixed layouts (as the nodes'
        # wire codecs): the plant's frame_id, the answer's empty one
        s0 = State()
        s0.header.frame_id = FRAME_ID
        sfx, hfx = cs.fixed(cs.from_msg(s0)), ch.fixed(ch.from_msg(hip))
        p_sec, p_nsec, p_tick, p_tau = (sfx.pos[0], sfx.pos[1], sfx.pos[i_tick],
                                        sfx.pos[i_tau])
        ha, hpack = hfx.args(), hfx.struct.pack
        h_sec, h_nsec = (hfx.pos[ch.index("header.stamp.sec")],
                         hfx.pos[ch.index("header.stamp.nanosec")])
        h_tick, h_tau = hfx.pos[ch.index("tick")], hfx.pos[ch.index("torque")]
        puts = {pub_hip: bytes_publisher(pub_hip), pub_td: bytes_publisher(pub_td)}

    # answers held until both writers are matched with the ping side (as the controller
    # node's outbox does): the ping side starts once it sees these writers, but a writer
    # may see its reader later, and a volatile answer sent before that is lost (the run
    # then hung until its 300 s limit, 2 of ~25 runs on a loaded machine)
    outbox, matched = [], [False]

    def publish(pub, m):
        if matched[0]:
            if raw:
                puts[pub](m)
            else:
                pub.publish(m)
        else:
            outbox.append((pub, m))
            flush()

    def flush():
        if not matched[0] and pub_hip.get_subscription_count() >= 1 \
                and pub_td.get_subscription_count() >= 1:
            matched[0] = True
            for pub, m in outbox:
                pub.publish(m)
            outbox.clear()

    def send_td(sec, nsec, tick, step):
        if raw:
            tdv[ct.index("header.stamp.sec")], tdv[ct.index("header.stamp.nanosec")] = sec, nsec
            tdv[ct.index("tick")], tdv[ct.index("step")] = tick, step
            publish(pub_td, ct.pack(tdv))
        else:
            td.header.stamp.sec, td.header.stamp.nanosec = sec, nsec
            td.tick, td.step = tick, step
            publish(pub_td, td if matched[0] else copy.deepcopy(td))

    def on_state(m):
        if not st["started"]:
            st["c0"] = time.process_time()
        if raw:
            v = sfx.unpack(m)
            tick = v[p_tick]
            if tick == 0:      # tick 0 gets the step-0 touch-down command too
                send_td(v[p_sec], v[p_nsec], 0, 0)
            ha[h_sec], ha[h_nsec], ha[h_tick], ha[h_tau] = v[p_sec], v[p_nsec], tick, v[p_tau]
            publish(pub_hip, hpack(*ha))
        else:
            hip.header.stamp = m.header.stamp
            hip.tick = m.tick
            hip.torque = m.hip_torque
            if m.tick == 0:
                send_td(m.header.stamp.sec, m.header.stamp.nanosec, 0, 0)
            publish(pub_hip, hip if matched[0] else copy.deepcopy(hip))
            tick = m.tick
        st["last"], st["started"] = time.monotonic(), True
        if tick == last_tick:
            st["c1"] = time.process_time()

    def on_contact(m):
        if raw:
            v = cc.unpack(m)
            if v[i_ctype] == ContactEvent.APEX:
                send_td(v[i_csec], v[i_cnsec], v[i_ctick], v[i_cstep])
        elif m.type == ContactEvent.APEX:
            send_td(m.header.stamp.sec, m.header.stamp.nanosec, m.tick, m.step)

    ex.subscribe(State, T.STATE, on_state, T.STREAM_QOS, raw)
    ex.subscribe(ContactEvent, T.CONTACT, on_contact, T.STREAM_QOS, raw)
    if raw:     # as the nodes: what start-up made is out of the collector's way
        gc.collect()
        gc.freeze()
    t0 = time.monotonic()
    while True:
        ex.spin_once(timeout_sec=0.1 if matched[0] else 0.01)
        flush()
        now = time.monotonic()
        if st["started"] and now - st["last"] > 1.0 or now - t0 > 300:
            break
    print(json.dumps({"cpu": st["c1"] - st["c0"]}), flush=True)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown()


# -- the driver ------------------------------------------------------------------------------
def run_pair(scenario_path, tmp, env, plant=None, controller=None, timeout=600.0, prefix=(),
             extra=(), on_start=None):
    """Plant and controller node processes on a scenario, watched by a monitor in this
    process: (the final EpisodeStatus, {node: cpu seconds from its summary line}).
    prefix: a command put before each node's (e.g. chrt or nice), or {node: command} for one
    per node; extra: (name, command)
    of other processes of the run (a recorder), waited for at the end too; on_start: called
    with the plant's and the controller's process ids once they are started, returns a
    callable called when the run has ended (SameCpu)."""
    from tslip_vp.ros.launch import NodeProcess, executable, params_file_for, ros_args, stop_all
    from tslip_vp.ros.monitor import BackgroundSpin, EpisodeMonitor
    # tick 0 waits for the monitor's step_summary reader too: a plant that ended before it
    # matched the monitor took its final (latched) status along (the benchmark then waited
    # for its whole timeout, seen once at load 6)
    plant = {"transport.wait_for": ["state", "contact", "step_summary"], **(plant or {})}
    pf = params_file_for(scenario_path, tmp, "", plant=plant, controller=controller)
    spin = BackgroundSpin(int(env["ROS_DOMAIN_ID"]))
    mon = spin.add(EpisodeMonitor("bench_monitor", context=spin.context))
    spin.start()
    procs = []
    logs = {n: Path(tmp) / f"{n}.log" for n in ("plant", "controller")}
    try:
        pre = prefix if isinstance(prefix, dict) else {"plant": prefix, "controller": prefix}
        procs = [NodeProcess(n, list(pre[n]) + executable(n) + ros_args(pf), env=env,
                             stdout=subprocess_devnull(), stderr=open(logs[n], "w"))
                 for n in ("plant", "controller")]
        procs += [NodeProcess(n, list(cmd), env=env, stdout=subprocess_devnull(),
                              stderr=subprocess_devnull()) for n, cmd in extra]
        done = on_start(procs[0].pid, procs[1].pid) if on_start else None
        assert mon.wait_for(lambda: mon.final is not None, timeout), "the run did not end"
        if done:
            done()
        for p in procs:
            p.wait(30)
        return mon.final, {n: _cpu_from_log(logs[n].read_text()) for n in logs}
    finally:
        stop_all(procs)
        spin.close()


def run_lockstep(scenario_path, tmp, env, prefix=(), on_start=None):
    f, cpu = run_pair(scenario_path, tmp, env, prefix=prefix, on_start=on_start)
    assert f.status == "completed", f.reason
    return f.ticks, f.wall_time, cpu


def _cpu_from_log(text):
    import re
    m = re.findall(r"([0-9.]+) s cpu", text)
    return float(m[-1]) if m else float("nan")


def run_pingpong(scenario_path, executor, env, raw=False, prefix=(), on_start=None):
    """prefix: a command before each side's, or {"plant": ..., "controller": ...} (the ping
    side is the plant's, the pong side the controller's); on_start: as run_pair's."""
    import subprocess
    from tslip_vp.ros.launch import NodeProcess, stop_all
    pre = prefix if isinstance(prefix, dict) else {"plant": prefix, "controller": prefix}
    base = [sys.executable, str(Path(__file__).resolve()), "--scenario", str(scenario_path),
            "--executor", executor] + (["--bytes"] if raw else []) + ["--role"]
    pong = NodeProcess("pong", list(pre["controller"]) + base + ["pong"], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess_devnull())
    ping = NodeProcess("ping", list(pre["plant"]) + base + ["ping"], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess_devnull())
    done = on_start(ping.pid, pong.pid) if on_start else None
    try:
        out, _ = ping.popen.communicate(timeout=600)
        if done:
            done()
        r = json.loads(out.strip().splitlines()[-1])
        assert r["done"], f"the ping-pong stalled at tick {r['ticks'] - 1} ({r['wall']:.0f} s)"
        pout, _ = pong.popen.communicate(timeout=60)
        rp = json.loads(pout.strip().splitlines()[-1])
        return r["ticks"], r["wall"], {"plant": r["cpu"], "controller": rp["cpu"]}
    finally:
        stop_all([ping, pong])


class SameCpu:
    """Where two processes' main threads run while they exchange: every PERIOD seconds,
    /proc/PID/task/PID/stat's last CPU of each, counted only when both blocked and were woken
    at least WAKES times since the previous sample (voluntary context switches: a tick wakes
    each side once or more), so start-up, imports (preempted, not woken) and idle waits do
    not count. share() is the fraction of those samples in which both were on the same CPU
    (nan without any)."""
    PERIOD, WAKES = 0.02, 10

    def __init__(self, a: int, b: int):
        self.pids, self.same, self.both = (a, b), 0, 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    @staticmethod
    def _read(pid: int):
        base = f"/proc/{pid}/task/{pid}/"
        with open(base + "status") as f:
            s = f.read()
        i = s.index("voluntary_ctxt_switches:")
        wakes = int(s[i + 24:s.index("\n", i)])
        with open(base + "stat") as f:
            s = f.read()
        return wakes, int(s[s.rindex(")") + 2:].split()[36])     # field 39: processor

    def _run(self):
        last = None
        while not self._stop.wait(self.PERIOD):
            try:
                now = [self._read(p) for p in self.pids]
            except (OSError, ValueError, IndexError):
                last = None              # not started yet (exec), or gone
                continue
            if last is not None and all(n[0] - o[0] >= self.WAKES for n, o in zip(now, last)):
                self.both += 1
                self.same += now[0][1] == now[1][1]
            last = now

    def stop(self):
        self._stop.set()
        self._thread.join()

    def share(self) -> float:
        return self.same / self.both if self.both else float("nan")


# placement name -> what it is (bench_dds --placements)
PLACEMENTS = {"one": "both on CPU {one}", "two": "plant side on CPU {a}, controller side on "
              "CPU {b}", "free": "unpinned"}


def placement_prefix(name: str, one: int, two=(0, 1)) -> dict:
    """{"plant": command prefix, "controller": command prefix} of a placement."""
    pin = lambda cpu: ("taskset", "-c", str(cpu))
    if name == "one":
        return {"plant": pin(one), "controller": pin(one)}
    if name == "two":
        return {"plant": pin(two[0]), "controller": pin(two[1])}
    return {"plant": (), "controller": ()}


_LEASE = None      # the private domain of this benchmark process


def bench_environment(prefix: str):
    """(env, tmp) for a benchmark's node processes: a private domain (held until this process
    exits) unless ROS_DOMAIN_ID is set, localhost discovery, ROS logs in a temporary folder;
    also put into this process's environment (its own monitor node)."""
    from tslip_vp.ros.launch import allocate_domain
    env = dict(os.environ)
    if not env.get("ROS_DOMAIN_ID"):
        global _LEASE
        _LEASE = allocate_domain()        # held until this process exits
        env["ROS_DOMAIN_ID"] = str(_LEASE.domain_id)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    tmp = tempfile.mkdtemp(prefix=prefix)
    env.setdefault("ROS_LOG_DIR", os.path.join(tmp, "log"))
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE",
                                           "ROS_LOG_DIR")})
    return env, tmp


def subprocess_devnull():
    return open(os.devnull, "w")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--executor", choices=["events", "single"], default="events")
    ap.add_argument("--role", choices=["ping", "pong"])
    ap.add_argument("--scenario")
    ap.add_argument("--bytes", action="store_true", help="ping-pong roles: CDR bytes (raw)")
    ap.add_argument("--placements", default="one,two,free",
                    help="comma-separated, measured in turn: one (both processes on CPU "
                    "--cpu), two (one per CPU, --cpus), free (unpinned); default %(default)s")
    ap.add_argument("--cpu", type=int, default=(os.cpu_count() or 1) - 1,
                    help="the CPU of placement 'one' (default the last: %(default)s)")
    ap.add_argument("--cpus", default="0,1",
                    help="placement 'two': the plant side's CPU, the controller side's")
    args = ap.parse_args()
    if args.role == "ping":
        return role_ping(args)
    if args.role == "pong":
        return role_pong(args)
    placements = [x.strip() for x in args.placements.split(",") if x.strip()]
    bad = [x for x in placements if x not in PLACEMENTS]
    two = tuple(int(c) for c in args.cpus.split(","))
    if bad or not placements or len(two) != 2:
        ap.error(f"--placements takes {', '.join(PLACEMENTS)}; --cpus two CPUs")
    where = {pl: PLACEMENTS[pl].format(one=args.cpu, a=two[0], b=two[1]) for pl in placements}

    import dataclasses
    from tslip_vp.config import load_scenario, write_scenario
    env, tmp = bench_environment("bench_dds_")
    sc = load_scenario(REPO / "config" / "default.yaml")
    path = write_scenario(dataclasses.replace(sc, n_steps=args.steps), Path(tmp) / "bench.yaml")
    kinds = ("lockstep", "object ping-pong", "bytes ping-pong")
    rate = {(pl, k): [] for pl in placements for k in kinds}
    cpu = {key: [] for key in rate}
    same = {key: [] for key in rate}
    for i in range(args.repeat):
        for pl in placements:
            pre = placement_prefix(pl, args.cpu, two)
            line = []
            for kind in kinds:
                watch = []

                def on_start(a, b):
                    watch.append(SameCpu(a, b))
                    return watch[0].stop
                try:
                    if kind == "lockstep":
                        t, w, c = run_lockstep(path, tmp, env, prefix=pre, on_start=on_start)
                    else:
                        t, w, c = run_pingpong(path, args.executor, env,
                                               raw=kind.startswith("bytes"), prefix=pre,
                                               on_start=on_start)
                finally:
                    for x in watch:
                        x.stop()
                key = (pl, kind)
                rate[key].append(t / w)
                cpu[key].append({n: 1e6 * v / t for n, v in c.items()})
                same[key].append(100.0 * watch[0].share())
                line.append(f"{kind} {t} ticks in {w:.3f} s = {t / w:5.0f}/s (cpu/tick "
                            f"{cpu[key][-1]['plant']:.0f} + {cpu[key][-1]['controller']:.0f} "
                            f"us, same CPU {same[key][-1]:.0f} %)")
            print(f"run {i + 1}, {pl} (load {os.getloadavg()[0]:.2f}): " + ";  ".join(line),
                  flush=True)
    med = statistics.median
    load = os.getloadavg()
    print(f"\nobject ping-pong on the {args.executor} executor, {args.steps} steps of the "
          f"default scenario, {os.cpu_count()} cores, load average {load[0]:.2f} / "
          f"{load[1]:.2f} / {load[2]:.2f}; same CPU: the share of 20 ms samples, both "
          "processes busy, in which they had last run on the same CPU")
    table = []
    for pl in placements:
        print(f"\nplacement {pl} ({where[pl]}):")
        for kind in kinds:
            key = (pl, kind)
            print(f"  {kind:17s}: best {max(rate[key]):6.0f}/s, median {med(rate[key]):6.0f}/s "
                  f"({1e6 / med(rate[key]):4.0f} us/tick); cpu/tick (median): plant side "
                  f"{med(r['plant'] for r in cpu[key]):4.0f} us, controller side "
                  f"{med(r['controller'] for r in cpu[key]):4.0f} us; same CPU "
                  f"{med(same[key]):3.0f} %")
        row = [pl]
        for base, target in (("object ping-pong", "1.2 (stretch 1.5)"),
                             ("bytes ping-pong", "0.9")):
            # run i's kinds ran one after the other: their ratio drifts less than the rates
            # between runs
            paired = [a / b for a, b in zip(rate[(pl, "lockstep")], rate[(pl, base)])]
            print(f"  ratio lockstep / {base}: {med(paired):.2f} (median of the runs' own "
                  f"ratios {' '.join(f'{r:.2f}' for r in paired)}), "
                  f"{med(rate[(pl, 'lockstep')]) / med(rate[(pl, base)]):.2f} (median / "
                  f"median); target >= {target}")
            row.append(med(paired))
        table.append(row)
    print("\n| placement | lockstep / object ping-pong | lockstep / bytes ping-pong | "
          "lockstep cpu/tick plant + controller | bytes cpu/tick plant + controller |")
    print("|---|---|---|---|---|")
    for pl, ro, rb in table:
        cl, cb = cpu[(pl, "lockstep")], cpu[(pl, "bytes ping-pong")]
        print(f"| {pl} | {ro:.2f} | {rb:.2f} | {med(r['plant'] for r in cl):.0f} + "
              f"{med(r['controller'] for r in cl):.0f} us | {med(r['plant'] for r in cb):.0f} + "
              f"{med(r['controller'] for r in cb):.0f} us |")


if __name__ == "__main__":
    sys.exit(main())
