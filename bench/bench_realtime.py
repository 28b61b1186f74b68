"""Realtime at 1 kHz over DDS: late commands, overruns, latency and falls, idle and with one
extra busy core, each run beside what the machine itself allows.

    ./tslip-vp exec python bench/bench_realtime.py [--sim-time 60] [--idle 1] [--busy 10]
                                                   [--prefix "chrt -f 10"] [--record]
                                                   [--rows timer.c,pipe.c,timer.py,floor,product]
                                                   [--no-floor] [--cpu-latency on|off|both]
                                                   [--also-prefix "taskset -c 1 chrt -f 10"]
                                                   [--trace [DIR]]

A run is a set of rows, one after the other under the same load and --prefix, each for as
many 1 kHz ticks as --sim-time (the decomposition of the product's late hip torques):
- timer.c: a C loop (bench/rt_probe.c, compiled with the system's cc) sleeping to absolute
  1 ms deadlines with clock_nanosleep, nothing else: how late this machine wakes a thread.
  A hip torque's budget is the period less the plant's tick before its state is out and the
  exchange's round trip (BUDGET, 0.6 ms); "late" counts wake-ups that alone take more than
  that from a tick;
- pipe.c: the same loop exchanging one byte per tick with a second C process over pipes:
  the answer must be in at the next deadline (two processes, no Python, no DDS);
- timer.py: the plant's own pacing in Python (precise_sleep, time.sleep to the Pacer's
  deadline), no work;
- floor: a bare paced exchange of the same hot messages over DDS (bench_dds.py's bytes
  ping-pong roles, no physics): its "plant" side sleeps to the 1 kHz deadline, takes what
  has arrived, counts the answer to the previous state as late if it is not there, and
  publishes the tick's contact events, clock and state as CDR bytes; its "controller" side
  (bench_dds.py --role pong --bytes) answers every state at once;
- product: the plant and controller node processes in realtime mode on the default scenario,
  for as many steps as take about --sim-time seconds of simulated time (from the in-process
  engine's step time); figures from the plant's final EpisodeStatus.
Late %, overruns and latency are counted by the same rules (tslip_vp.ros.realtime's Pacer
and histogram). Each row also prints the VM's CPU steal and the CPU pressure (PSI) over it
and the load average at its start. A "busy" run keeps one extra process spinning on a core
for each row. --prefix puts a command before each process's (a scheduling priority, e.g.
"chrt -f 10"; CPU affinity, "taskset -c 1"; needs the right to use it). --record runs the
recorder node beside the product (every topic to a bag, as `./tslip-vp run --record` does).
--also-prefix runs every row again under another prefix (column P), alternating the order
run by run: e.g. both nodes on one CPU beside the default placement, in one invocation.
--trace records both nodes' per-tick traces (tslip_vp.ros.realtime.TickTrace) in the product's
rows and prints what made each late hip torque late: its path from the plant's deadline to
the plant's reception split into segments (the plant's tick, the state's DDS delivery, the
controller's wake-up and work, the hip torque's delivery), the segment most over its median,
and what was near (a new step's first state, a collection, the step's status write, an
overrun, a run of 3+ late ticks); the floor row prints its runs of late ticks beside it.
Every row's DDS traffic is UDPv4 on localhost (the profile's defaultUnicastLocatorList; under the
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST of bench_dds.bench_environment rmw_fastrtps registers
shared memory too, and FASTDDS_BUILTIN_TRANSPORTS has no effect: CONTRACT.md, "Shared memory").
--cpu-latency: "on" (default, as the nodes do in realtime) holds a PM QoS CPU latency request
of 0 us (tslip_vp.ros.realtime.CpuLatency) for each row: the bench holds it for the timer,
pipe and floor rows, the product's nodes hold their own (transport.cpu_latency_us 0); "off"
makes none (transport.cpu_latency_us -1); "both" runs each row twice, without and with,
alternating which goes first. The request is the whole machine's: it also acts on the other
processes while held.

Targets (issue 11), idle: <= 0.1 % late hip torques, no touch-down command too late to
apply, no fall; with one busy core: no fall in >= 9 of 10 runs.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))


def steps_for(sc, sim_time: float) -> int:
    """Steps of the scenario that last about sim_time seconds (in-process engine runs: the
    first steps are longer than the gait's, so the estimate is refined on the run itself)."""
    from tslip_vp.core.engine import Engine
    n = 10
    for _ in range(4):
        eng = Engine(dataclasses.replace(sc, n_steps=n))
        eng.run()
        done = max(1, eng.summary.steps)
        m = max(1, int(math.ceil(sim_time * done / max(eng.summary.sim_time, 1e-9))))
        if m == n or done < n:        # converged, or the run ended (fell) before n steps
            return m
        n = m
    return n


BUSY = ("import ctypes\n"
        "ctypes.CDLL(None).prctl(1, 9)   # PR_SET_PDEATHSIG: SIGKILL when this bench dies\n"
        "while True:\n    pass\n")


def busy_process():
    """One process that keeps a core busy until it is stopped (by its PID, or with the bench)."""
    return subprocess.Popen([sys.executable, "-c", BUSY])


BUDGET = 0.6e-3
"""A hip torque's budget for the timer rows: the 1 ms period less the plant's work before the
state is out (~0.15 ms, realtime_tick) and the exchange's round trip (~0.25 ms p50, the
floor's latency): a wake-up that takes more than this from a tick leaves its answer late."""


class Machine:
    """What the machine did during one row: CPU steal (the VM's vCPUs not running, /proc/stat)
    and CPU pressure (time some runnable task waited for a CPU, /proc/pressure/cpu), as % of
    the row's wall time (steal per CPU, averaged over the CPUs)."""

    def __init__(self):
        self.t0, self.s0, self.p0 = time.monotonic(), self._steal(), self._pressure()

    @staticmethod
    def _steal():
        try:
            with open("/proc/stat") as f:
                return int(f.readline().split()[8]) / os.sysconf("SC_CLK_TCK")
        except (OSError, IndexError, ValueError):
            return float("nan")

    @staticmethod
    def _pressure():
        try:
            with open("/proc/pressure/cpu") as f:
                return int(f.readline().split("total=")[1]) * 1e-6
        except (OSError, IndexError, ValueError):
            return float("nan")

    def done(self) -> dict:
        dt = max(time.monotonic() - self.t0, 1e-9)
        return {"steal": 100.0 * (self._steal() - self.s0) / dt / (os.cpu_count() or 1),
                "psi": 100.0 * (self._pressure() - self.p0) / dt}


def sleep_to_deadline(pacer) -> float:
    """Sleep to the pacer's next deadline as the plant node does; the time it woke."""
    while True:
        now = time.monotonic()
        wait = pacer.wait(now)
        if wait <= 0.0:
            return now
        time.sleep(wait)


def role_timer(args):
    """The plant's pacing alone (precise_sleep, time.sleep to the Pacer's deadline), no work:
    late = a wake-up more than BUDGET later than the next one, not an overrun (rt_probe.c)."""
    import json
    from tslip_vp.ros.plant_node import precise_sleep
    from tslip_vp.ros.realtime import LatencyHistogram, Pacer
    precise_sleep()
    hist = LatencyHistogram()
    pacer = Pacer(1e-3, time.monotonic() + 1e-3)
    late, prev, c0 = 0, 0.0, time.process_time()
    for k in range(args.ticks):
        now = sleep_to_deadline(pacer)
        w = now - pacer.deadline
        hist.add(w)
        if k and prev <= pacer.period and prev - w > BUDGET:
            late += 1
        prev = w
        pacer.started(now)
    print(json.dumps({"ticks": args.ticks, "late": late, "missing": late,
                      "overruns": pacer.overruns, "overrun_max": pacer.overrun_max,
                      "p50": hist.quantile(0.5), "p99": hist.quantile(0.99), "max": hist.max,
                      "cpu": time.process_time() - c0}), flush=True)


def role_paced(args):
    """The paced "plant" side of the machine's floor (see the module's docstring)."""
    import json
    import rclpy
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    from tslip_vp_msgs.msg import ContactEvent, HipTorqueCommand, State, StepSummary, TouchdownCommand
    from tslip_vp.ros import cdr, topics as T
    from tslip_vp.ros.convert import tick_stamp
    from tslip_vp.ros.plant_node import precise_sleep
    from tslip_vp.ros.realtime import LatencyHistogram, Pacer
    from tslip_vp.ros.takeloop import TakeLoop
    from bench_dds import _messages
    ticks, rate = _messages(args.scenario)
    enc = lambda m: cdr.codec(type(m)).encode(m)
    cs = cdr.codec(State)
    # contact events and summaries as bytes; the state as values, packed per tick with its
    # tick and stamp (the messages repeat, the ticks go on)
    ticks = [([enc(c) for c in cc], [enc(x) for x in ss], list(cs.from_msg(st)))
             for cc, ss, st, _ in ticks]
    i_st_tick, i_sec, i_nsec = (cs.index("tick"), cs.index("header.stamp.sec"),
                                cs.index("header.stamp.nanosec"))
    clock_codec, clock = cdr.codec(Clock), Clock()
    ch = cdr.codec(HipTorqueCommand)
    i_tick = ch.index("tick")
    from tslip_vp.ros.common import use_dds_profile
    use_dds_profile()       # the nodes' Fast DDS profile, as the pong side and the nodes load it
    rclpy.init()
    node = Node("plant")
    loop = TakeLoop(node)
    pub_clock = node.create_publisher(Clock, T.CLOCK, T.CLOCK_QOS)
    pub_state = node.create_publisher(State, T.STATE, T.STREAM_QOS)
    pub_contact = node.create_publisher(ContactEvent, T.CONTACT, T.STREAM_QOS)
    pub_summary = node.create_publisher(StepSummary, T.STEP_SUMMARY, T.SUMMARY_QOS)
    ring = 4096
    sent_tick, sent_wall = [-1] * ring, [0.0] * ring
    lat = LatencyHistogram()
    st = {"newest": -1, "late": 0, "k": 0}

    def on_hip(data, info):
        t = ch.unpack(data)[i_tick]
        j = t % ring
        if sent_tick[j] == t:
            lat.add(info["received_timestamp"] * 1e-9 - sent_wall[j])
        if t < st["k"]:
            st["late"] += 1           # after the deadline it was due for
        if t > st["newest"]:
            st["newest"] = t

    sub_hip = loop.subscribe(HipTorqueCommand, T.HIP_TORQUE, T.COMMAND_QOS, on_hip)
    loop.subscribe(TouchdownCommand, T.TOUCHDOWN, T.COMMAND_QOS, lambda data, info: None)
    while pub_state.get_subscription_count() < 1 or sub_hip.get_publisher_count() < 1:
        loop.spin_once(0.05)

    def send(k):
        contacts, summaries, state = ticks[k % len(ticks)]
        for c in contacts:
            pub_contact.publish(c)
        for x in summaries:
            pub_summary.publish(x)
        tick_stamp(clock.clock, k, rate)
        sec, nsec = clock.clock.sec, clock.clock.nanosec
        pub_clock.publish(clock_codec.pack((sec, nsec)))
        state[i_st_tick], state[i_sec], state[i_nsec] = k, sec, nsec
        pub_state.publish(cs.pack(state))
        sent_tick[k % ring], sent_wall[k % ring] = k, time.time()

    send(0)                           # the first answer starts the clock, as in the product
    while st["newest"] < 0:
        loop.spin_once(0.05)
    precise_sleep()
    pacer = Pacer(1.0 / rate, time.monotonic())
    c0, missing = time.process_time(), 0
    flags = bytearray(args.ticks)
    for k in range(args.ticks):
        now = sleep_to_deadline(pacer)
        loop.take_all()
        pacer.started(now)
        if st["newest"] < k:
            missing += 1              # the answer to state k is not in at its deadline
            flags[k] = 1
        st["k"] = k + 1
        send(k + 1)
    print(json.dumps({"ticks": args.ticks, "late": st["late"], "missing": missing,
                      "overruns": pacer.overruns, "overrun_max": pacer.overrun_max,
                      "p50": lat.quantile(0.5), "p99": lat.quantile(0.99), "max": lat.max,
                      "cpu": time.process_time() - c0, "runs": runs_text(flags)}), flush=True)
    loop.destroy()
    node.destroy_node()
    rclpy.shutdown()


def probe_binary(tmp):
    """rt_probe.c compiled into tmp (None without a C compiler)."""
    import shutil
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return None
    exe = Path(tmp) / "rt_probe"
    r = subprocess.run([cc, "-O2", "-o", str(exe), str(Path(__file__).resolve().parent /
                                                         "rt_probe.c")], capture_output=True)
    return exe if r.returncode == 0 else None


def probe_run(label, cmd, ticks, busy: bool, prefix):
    """A timer or exchange row without the product (rt_probe.c, or role_timer)."""
    import json
    hog = busy_process() if busy else None
    try:
        out = subprocess.run(list(prefix["plant"]) + [str(c) for c in cmd], capture_output=True,
                             text=True, timeout=ticks / 100.0 + 120, check=True).stdout
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
    r = json.loads(out.strip().splitlines()[-1])
    n = max(1, r["ticks"])
    return {"status": label, "steps": 0, "ticks": r["ticks"], "wall": float("nan"),
            "hip_late": 100.0 * r["late"] / n, "hip_missing": 100.0 * r["missing"] / n,
            "td_late": 0, "td_missing": 0, "overruns": r["overruns"],
            "overrun_max": 1e3 * r["overrun_max"], "p50": 1e3 * r["p50"],
            "p99": 1e3 * r["p99"], "max": 1e3 * r["max"], "cpu_plant": 1e6 * r["cpu"] / n,
            "cpu_ctrl": float("nan")}


def floor_run(path, ticks, env, busy: bool, prefix):
    """The machine's floor for `ticks` ticks (role_paced against bench_dds' bytes pong)."""
    import json
    from tslip_vp.ros.launch import NodeProcess, stop_all
    here = Path(__file__).resolve().parent
    hog = busy_process() if busy else None
    pong = NodeProcess("pong", list(prefix["controller"]) + [
                           sys.executable, str(here / "bench_dds.py"), "--scenario", str(path),
                           "--bytes", "--role", "pong"],
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    ping = NodeProcess("ping", list(prefix["plant"]) + [
                           sys.executable, str(Path(__file__).resolve()), "--scenario", str(path),
                           "--ticks", str(ticks), "--role", "paced"],
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    try:
        out, _ = ping.popen.communicate(timeout=ticks / 100.0 + 120)
        r = json.loads(out.strip().splitlines()[-1])
        pout, _ = pong.popen.communicate(timeout=60)
        cpu_ctrl = json.loads(pout.strip().splitlines()[-1])["cpu"]
    finally:
        stop_all([ping, pong])
        if hog is not None:
            hog.kill()
            hog.wait()
    n = max(1, r["ticks"])
    return {"status": "floor", "steps": 0, "ticks": r["ticks"], "wall": float("nan"),
            "hip_late": 100.0 * r["late"] / n, "hip_missing": 100.0 * r["missing"] / n,
            "td_late": 0, "td_missing": 0, "overruns": r["overruns"],
            "overrun_max": 1e3 * r["overrun_max"], "p50": 1e3 * r["p50"],
            "p99": 1e3 * r["p99"], "max": 1e3 * r["max"], "cpu_plant": 1e6 * r["cpu"] / n,
            "cpu_ctrl": 1e6 * cpu_ctrl / n, "runs": r["runs"]}


def runs_of(flags) -> dict:
    """Lengths of the runs of consecutive late ticks: {1: n singles, 2: n pairs, 3: n of 3+}
    (a stall of a few ms makes a run of several; a slow answer a single one)."""
    out, n = {1: 0, 2: 0, 3: 0}, 0
    for f in list(flags) + [0]:
        if f:
            n += 1
        elif n:
            out[min(n, 3)] += 1
            n = 0
    return out


def runs_text(flags) -> str:
    r = runs_of(flags)
    ticks = r[1] + 2 * r[2]
    return (f"runs of late ticks: {r[1]} single, {r[2]} of 2, {r[3]} of 3 or more "
            f"({sum(flags) - ticks} ticks)")


SEGMENTS = (("plant", "the plant: deadline of tick k-1 -> state k written (its wake-up and tick)"),
            ("state dds", "DDS: state k written -> received in the controller"),
            ("ctrl wake", "the controller: state k received -> taken by its loop"),
            ("ctrl work", "the controller: state k taken -> hip torque k written"),
            ("hip dds", "DDS: hip torque k written -> received in the plant"))


# the plant segment split: its deadline -> woken, the commands taken, its tick until the
# state was written (physics, encode, writes), the write's source stamp after that (< 0)
PLANT_PARTS = ("woken", "takes", "tick", "stamp")


def decompose(directory) -> str:
    """Why the product's hip torques were late, from its nodes' traces (TickTrace,
    TSLIP_VP_RT_TRACE): each late one's path split into SEGMENTS, the cause the segment
    that overran its median most, and what was near it (an apex, a collection, the step's
    status write, an overrun, a run of late ticks)."""
    import numpy as np
    files = {f.name.split("-")[0]: np.load(f) for f in Path(directory).glob("*.npz")}
    if set(files) != {"plant", "controller"}:
        return f"  trace: incomplete ({sorted(files)} in {directory})"
    P, C = files["plant"], files["controller"]
    off = float(P["mono"])
    tick = {int(r[0]): r for r in P["tick"]}
    hip_rx = {int(t): rx for t, rx, _ in P["hip"]}
    ans = {int(r[0]): r for r in C["hip"]}
    status = [(a + off, b + off) for _, a, b in P["status"]]
    gcs = [(a, b) for _, a, b in C["gc"]]
    # a new step's first state: the one published after the tick whose events had its APEX
    apex_ticks = {int(r[0]) + 1 for r in P["tick"] if r[6] > 0}
    ks = sorted(tick)
    missing = [k for k in ks if tick[k][5] > 0 and k > 1]
    flags = [1 if tick[k][5] > 0 else 0 for k in ks]
    seg = {}
    for k in ks:
        if k - 1 not in tick or k not in ans or k not in hip_rx:
            continue
        _, src, rx, taken, sent, _ = ans[k]
        seg[k] = (src - (tick[k - 1][1] + off), rx - src, taken - rx, sent - taken,
                  hip_rx[k] - sent)
    med = np.median(np.array(list(seg.values())), axis=0) if seg else np.zeros(5)
    p99 = np.percentile(np.array(list(seg.values())), 99, axis=0) if seg else np.zeros(5)
    causes, near = {}, {"apex": 0, "collection": 0, "status": 0, "overrun": 0, "run3": 0}
    plant_parts = []          # the plant segment of those it made late, in PLANT_PARTS
    run_len, r = {}, 0
    for k in ks:
        r = r + 1 if tick[k][5] > 0 else 0
        run_len[k] = r
    for k in ks[::-1]:             # the length of the run a tick is in
        if tick[k][5] > 0 and k + 1 in run_len and tick[k + 1][5] > 0:
            run_len[k] = run_len[k + 1]
    period = float(np.median(np.diff(P["tick"][:, 1])))
    for k in missing:
        if k not in seg:
            causes["never arrived" if k not in hip_rx else "no answer traced"] = \
                causes.get("never arrived" if k not in hip_rx else "no answer traced", 0) + 1
            continue
        excess = np.array(seg[k]) - med
        name = SEGMENTS[int(np.argmax(excess))][0]
        causes[name] = causes.get(name, 0) + 1
        if name == "plant":
            _, deadline, wake, taken, sent = tick[k - 1][:5]
            plant_parts.append((wake - deadline, taken - wake, sent - taken,
                                ans[k][1] - (sent + off)))
        lo, hi = ans[k][1], hip_rx[k]
        near["apex"] += k in apex_ticks
        near["collection"] += any(a < ans[k][4] and b > ans[k][3] for a, b in gcs)
        near["status"] += any(a < hi and b > lo for a, b in status)
        near["overrun"] += any(j in tick and tick[j][2] - tick[j][1] > period
                               for j in range(k - 5, k + 2))
        near["run3"] += run_len.get(k, 0) >= 3
    n = max(1, len(ks))
    lines = [f"  trace: {len(missing)} late of {len(ks)} ticks ({100.0 * len(missing) / n:.3f} %); "
             + runs_text(flags),
             "  per tick (all answered ticks), median / p99 ms: "
             + "; ".join(f"{name} {1e3 * m:.3f} / {1e3 * q:.3f}"
                         for (name, _), m, q in zip(SEGMENTS, med, p99)),
             "  late ones by cause (the segment most over its median): "
             + (", ".join(f"{c} {v}" for c, v in sorted(causes.items(), key=lambda x: -x[1]))
                or "none"),
             "  late ones near: " + ", ".join(f"{v} {w}" for w, v in (
                 (near["apex"], "at a new step's first state"),
                 (near["collection"], "with a collection in the controller's answer"),
                 (near["status"], "with the step's status written on their path"),
                 (near["overrun"], "within 5 ticks of a plant overrun"),
                 (near["run3"], "in runs of 3+"))),
             "  the plant segment of the late ones it made (median / max ms): "
             + ("; ".join(f"{name} {1e3 * m:.3f} / {1e3 * x:.3f}" for name, m, x in zip(
                 PLANT_PARTS, np.median(plant_parts, axis=0), np.max(plant_parts, axis=0)))
                if plant_parts else "none"),
             f"  collections in the controller: {len(gcs)}, longest "
             f"{1e3 * max((b - a for a, b in gcs), default=0.0):.3f} ms; status writes: "
             f"{len(status)}, median {1e3 * float(np.median([b - a for a, b in status] or [0])):.3f}"
             f" ms, max {1e3 * max((b - a for a, b in status), default=0.0):.3f} ms"]
    return "\n".join(lines)


def one_run(path, tmp, env, busy: bool, prefix, record: bool, qos: bool, trace=None):
    from bench_dds import run_pair
    if trace is not None:
        from tslip_vp.ros.realtime import TickTrace
        if trace:
            os.makedirs(trace, exist_ok=True)
        trace_dir = tempfile.mkdtemp(prefix="trace_", dir=trace or tmp)
        env = dict(env, **{TickTrace.ENV: trace_dir})
    hog = busy_process() if busy else None
    us = 0 if qos else -1      # the nodes' own PM QoS request (or none)
    plant = {"transport.mode": "realtime", "transport.cpu_latency_us": us}
    ctrl, extra = {"transport.cpu_latency_us": us}, []
    if record:     # the recorder node on every topic of the run, as bringup --record starts it
        from tslip_vp.bringup import recorder_command
        bag = Path(tempfile.mkdtemp(prefix="bag_", dir=tmp)) / "rt"
        extra = [("recorder", recorder_command(bag, "", path))]
        plant["transport.wait_for"] = ["state:2", "contact:2", "step_summary:2", "clock:2"]
        ctrl["transport.wait_for"] = ["hip_torque:2", "touchdown:2"]
    try:
        f, cpu = run_pair(path, tmp, env, plant=plant, controller=ctrl, timeout=3600.0,
                          prefix=prefix, extra=extra)
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
    ticks = max(1, f.ticks)
    if trace is not None:
        print(decompose(trace_dir) + (f"\n  trace kept in {trace_dir}" if trace else ""),
              flush=True)
    if record:      # what the bag holds of the run (the recorder must keep up, lossless)
        from tslip_vp.bag.reader import open_bag
        counts = {t.name.rsplit("/", 1)[-1]: t.count for t in open_bag(bag).topics.values()}
        print(f"  recorded: {counts.get('state', 0)} states of {f.ticks + 1} published, "
              f"{counts.get('hip_torque', 0)} hip torques, {counts.get('contact', 0)} contact "
              f"events", flush=True)
    return {
        "status": f.status, "steps": f.steps, "ticks": f.ticks, "sim": f.sim_time,
        "wall": f.wall_time,
        "hip_late": 100.0 * f.hip_torques_late / ticks,
        "hip_missing": 100.0 * f.hip_torques_missing / ticks,
        "td_late": f.touchdowns_too_late, "td_missing": f.touchdowns_missing,
        "overruns": f.overruns, "overrun_max": 1e3 * f.overrun_max,
        "p50": 1e3 * f.latency_p50, "p99": 1e3 * f.latency_p99, "max": 1e3 * f.latency_max,
        "cpu_plant": 1e6 * cpu["plant"] / ticks, "cpu_ctrl": 1e6 * cpu["controller"] / ticks,
    }


ROW = ("{status:9s} {qos:3s} {pfx:1d} {steps:5d} {ticks:7d} {wall:7.2f} {hip_late:7.3f} {hip_missing:7.3f} "
       "{td_late:5d} {td_missing:5d} {overruns:6d} {overrun_max:8.2f} {p50:6.3f} {p99:7.3f} "
       "{max:8.2f} {cpu_plant:6.0f} {cpu_ctrl:6.0f} {steal:6.2f} {psi:6.1f}  {load:5.2f}")
HEAD = ("row       qos P steps   ticks  wall s  late %  miss %  tdlt  tdms  ovrun  ovmax ms  p50 ms "
        " p99 ms   max ms  cpu/t  cpu/t steal%   psi%  load\n"
        "                                       (hip torques)    (touch-downs)                (latency)"
        "                 plant  ctrl us")
LEGEND = """rows, each under the same load and prefix (--no-floor: the product alone):
  timer.c   a C loop sleeping to each 1 ms deadline (clock_nanosleep), nothing else; late: a
            wake-up more than {budget:.2f} ms later than the next one (a hip torque's budget:
            the period less the plant's tick and the exchange's round trip), overruns
            excepted (the schedule restarts after one: the next tick has a whole period)
  pipe.c    the same loop exchanging a byte per tick with a second C process over pipes;
            late: the answer not in at the next deadline
  timer.py  the plant's own pacing in Python (precise_sleep, time.sleep to the deadline), no work
  floor     the bare paced exchange of the same messages over DDS (Python, no physics)
  product   the plant and controller nodes (status: completed / fell / ...)
  qos       on: a PM QoS CPU latency request of 0 us held over the row (the bench's for the
            timer, pipe and floor rows, the nodes' own for the product), off: none
  timer and pipe rows: p50/p99/max are the wake-up's lateness after its deadline, not a
  latency. steal%: the VM's CPU steal; psi%: CPU pressure (some task waited for a CPU);
  load: the 1-minute load average at the row's start"""


def row(kind, fn, qos: bool, hold: bool):
    """One row; `hold`: the bench holds a PM QoS request of 0 us over it (`qos` says whether
    anyone does: the product's nodes hold their own)."""
    from tslip_vp.ros.realtime import CpuLatency
    with CpuLatency(0 if hold else -1) as cl:
        if hold and not cl.held:
            raise SystemExit(f"bench_realtime: --cpu-latency: {cl.text()}")
        load, m = os.getloadavg()[0], Machine()
        r = fn()
        r.update(m.done(), load=load, qos="on" if qos else "off")
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-time", type=float, default=60.0, help="simulated seconds per run")
    ap.add_argument("--idle", type=int, default=1, help="runs without an extra load")
    ap.add_argument("--busy", type=int, default=10, help="runs with one extra busy core")
    ap.add_argument("--prefix", default="", help="command before each node's, e.g. 'chrt -f 10'")
    ap.add_argument("--plant-prefix", help="the plant side's own prefix (default: --prefix)")
    ap.add_argument("--controller-prefix", help="the controller side's own (default: --prefix)")
    ap.add_argument("--also-prefix", action="append", default=[], metavar="PREFIX",
                    help="run every row again with this prefix for both sides (repeatable; "
                         "column P: 0 --prefix, 1.. these), the order alternating per run: "
                         "placements side by side in one invocation, e.g. "
                         "'taskset -c 1 chrt -f 10'")
    ap.add_argument("--record", action="store_true", help="record every run (the recorder node)")
    ap.add_argument("--no-floor", action="store_true", help="the product's runs only")
    ap.add_argument("--trace", nargs="?", const="", metavar="DIR",
                    help="per-tick traces of the product's nodes: why its answers were late "
                         "(kept under DIR if given)")
    ap.add_argument("--cpu-latency", choices=["on", "off", "both"], default="on",
                    help="a PM QoS CPU latency request of 0 us over each row (both: each row "
                         "without and with, alternating)")
    ap.add_argument("--rows", default="timer.c,pipe.c,timer.py,floor,product",
                    help="which rows to run, comma-separated")
    ap.add_argument("--role", choices=["paced", "timer"], help=argparse.SUPPRESS)
    ap.add_argument("--scenario", help=argparse.SUPPRESS)
    ap.add_argument("--ticks", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role == "paced":
        return role_paced(args)
    if args.role == "timer":
        return role_timer(args)

    from tslip_vp.config import load_scenario, write_scenario
    from bench_dds import bench_environment
    env, tmp = bench_environment("bench_realtime_")
    sc = load_scenario(REPO / "config" / "default.yaml")
    n = steps_for(sc, args.sim_time)
    path = write_scenario(dataclasses.replace(sc, n_steps=n), Path(tmp) / "bench_rt.yaml")
    # the floor's messages: those of 10 steps, over and over
    floor_path = write_scenario(dataclasses.replace(sc, n_steps=10), Path(tmp) / "floor.yaml")
    ticks = int(round(args.sim_time * sc.sim.control_rate))
    # the plant side (plant node, paced loops) and the controller side (controller node, pong)
    prefix = {"plant": shlex.split(args.prefix if args.plant_prefix is None else args.plant_prefix),
              "controller": shlex.split(args.prefix if args.controller_prefix is None
                                        else args.controller_prefix)}
    prefixes = [prefix] + [{"plant": shlex.split(p), "controller": shlex.split(p)}
                           for p in args.also_prefix]
    rows = ["product"] if args.no_floor else args.rows.split(",")
    probe = probe_binary(tmp) if {"timer.c", "pipe.c"} & set(rows) else None
    if probe is None:
        rows = [r for r in rows if not r.endswith(".c")]
    us = str(int(round(BUDGET * 1e6)))
    me = [sys.executable, str(Path(__file__).resolve())]
    make = {
        "timer.c": lambda busy, pf: probe_run("timer.c", [probe, "timer", ticks, us], ticks, busy,
                                              pf),
        "pipe.c": lambda busy, pf: probe_run("pipe.c", [probe, "pipe", ticks, us], ticks, busy, pf),
        "timer.py": lambda busy, pf: probe_run("timer.py", me + ["--role", "timer", "--ticks",
                                                                 ticks], ticks, busy, pf),
        "floor": lambda busy, pf: floor_run(floor_path, ticks, env, busy, pf),
        "product": lambda busy, pf, qos: one_run(path, tmp, env, busy, pf, args.record, qos,
                                                 args.trace),
    }
    print(f"realtime at {sc.sim.control_rate:.0f} Hz, default scenario, {n} steps "
          f"(~{args.sim_time:.0f} s simulated); {os.cpu_count()} cores"
          + "".join(f"; {side} started with {' '.join(p)}" for side, p in prefix.items() if p)
          + "".join(f"; P {i}: both started with {p}" for i, p in enumerate(args.also_prefix, 1))
          + f"{'; recorded' if args.record else ''}; PM QoS CPU latency {args.cpu_latency}"
          + "; load average "
          + " / ".join(f"{x:.2f}" for x in os.getloadavg())
          + "\n(background load may include other sessions' nice-19 work)", flush=True)
    print(LEGEND.format(budget=BUDGET * 1e3) + ("" if probe or args.no_floor else
                                                 "\n(no C compiler: no .c rows)"))
    results = {"idle": {}, "busy": {}}
    settings = {"on": [True], "off": [False], "both": [False, True]}[args.cpu_latency]
    for kind, count in (("idle", args.idle), ("busy", args.busy)):
        if not count:
            continue
        print(f"\n{kind}{' (one extra busy core)' if kind == 'busy' else ''}, "
              f"{ticks} ticks per row:\n{HEAD}", flush=True)
        for i in range(count):
            for what in rows:
                for j, qos in [(j, q) for j in range(len(prefixes))
                               for q in (settings if i % 2 == 0 else settings[::-1])][
                        ::1 if i % 2 == 0 else -1]:
                    busy, pf = kind == "busy", prefixes[j]
                    fn = ((lambda: make[what](busy, pf, qos)) if what == "product"
                          else (lambda: make[what](busy, pf)))
                    r = row(kind, fn, qos, hold=qos and what != "product")
                    r["pfx"] = j
                    key = what if len(settings) == 1 else f"{what} qos {r['qos']}"
                    key += f" P {j}" if len(prefixes) > 1 else ""
                    results[kind].setdefault(key, []).append(r)
                    print(ROW.format(**r), flush=True)
                    if r.get("runs"):
                        print(f"  {what}: {r['runs']}", flush=True)
    print()
    for kind, by_row in results.items():
        for what, rs in by_row.items():
            med = lambda key, rs=rs: statistics.median(r[key] for r in rs)
            text = (f"{kind} {what}: median late {med('hip_late'):.3f} %, missing "
                    f"{med('hip_missing'):.3f} %; overruns (median) {med('overruns'):.0f}, worst "
                    f"{max(r['overrun_max'] for r in rs):.2f} ms; p50 {med('p50'):.3f} ms, p99 "
                    f"{med('p99'):.3f} ms, worst max {max(r['max'] for r in rs):.2f} ms; steal "
                    f"{med('steal'):.2f} %, psi {med('psi'):.1f} %")
            if what.startswith("product"):
                falls = sum(r["status"] != "completed" for r in rs)
                text += (f"; {len(rs) - falls} of {len(rs)} completed; touch-downs too late "
                         f"{sum(r['td_late'] for r in rs)}, missing "
                         f"{sum(r['td_missing'] for r in rs)}; cpu per tick plant "
                         f"{med('cpu_plant'):.0f} us, controller {med('cpu_ctrl'):.0f} us")
            print(text)
        if len(by_row) > 1:
            late = {w: statistics.median(r["hip_late"] for r in rs) for w, rs in by_row.items()}
            print(f"{kind} decomposition (median late %): "
                  + ", ".join(f"{w} {v:.3f}" for w, v in late.items()))
    load = os.getloadavg()
    print(f"load average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}")
    print("targets: idle <= 0.1 % late hip torques, no touch-down too late, no fall; "
          "busy: no fall in >= 9 of 10")


if __name__ == "__main__":
    sys.exit(main())
