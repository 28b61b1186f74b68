"""Realtime at 1 kHz over DDS: late commands, overruns, latency and falls, idle and with one
extra busy core.

    ./tslip-vp exec python bench/bench_realtime.py [--sim-time 60] [--idle 1] [--busy 10]
                                                   [--prefix "chrt -f 10"] [--record]
                                                   [--no-floor]

Each run starts the plant and controller node processes in realtime mode on the default
scenario (1 kHz), for as many steps as take about --sim-time seconds of simulated time
(from the in-process engine's step time), and reads the figures from the plant's final
EpisodeStatus. Beside each run, under the same load and prefix, the machine's floor: a
bare paced exchange of the same hot messages (bench_dds.py's bytes ping-pong roles, no
physics) for as many ticks: its "plant" side sleeps to a 1 kHz deadline, takes what has
arrived, counts the answer to the previous state as late if it is not there, and
publishes the tick's contact events, clock and state as CDR bytes; its "controller" side
(bench_dds.py --role pong --bytes) answers every state at once. Late %, overruns and
latency are counted by the same rules (tslip_vp.ros.realtime's Pacer and histogram), so
the product's figures are printed beside what this machine allows at that moment. A "busy" run also keeps one extra process spinning on a core for the whole
run. --prefix puts a command before each node's (a scheduling priority, e.g.
"chrt -f 10" or "nice -n -10"; needs the right to use it). --record runs the recorder
node beside them (every topic to a bag, as `./tslip-vp run --record` does).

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
    for k in range(args.ticks):
        while True:
            now = time.monotonic()
            wait = pacer.wait(now)
            if wait <= 0.0:
                break
            time.sleep(wait)
        loop.take_all()
        pacer.started(now)
        if st["newest"] < k:
            missing += 1              # the answer to state k is not in at its deadline
        st["k"] = k + 1
        send(k + 1)
    print(json.dumps({"ticks": args.ticks, "late": st["late"], "missing": missing,
                      "overruns": pacer.overruns, "overrun_max": pacer.overrun_max,
                      "p50": lat.quantile(0.5), "p99": lat.quantile(0.99), "max": lat.max,
                      "cpu": time.process_time() - c0}), flush=True)
    loop.destroy()
    node.destroy_node()
    rclpy.shutdown()


def floor_run(path, ticks, env, busy: bool, prefix):
    """The machine's floor for `ticks` ticks (role_paced against bench_dds' bytes pong)."""
    import json
    from tslip_vp.ros.launch import NodeProcess, stop_all
    here = Path(__file__).resolve().parent
    hog = busy_process() if busy else None
    pong = NodeProcess("pong", list(prefix) + [sys.executable, str(here / "bench_dds.py"),
                                               "--scenario", str(path), "--bytes", "--role",
                                               "pong"],
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    ping = NodeProcess("ping", list(prefix) + [sys.executable, str(Path(__file__).resolve()),
                                               "--scenario", str(path), "--ticks", str(ticks),
                                               "--role", "paced"],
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
            "cpu_ctrl": 1e6 * cpu_ctrl / n}


def one_run(path, tmp, env, busy: bool, prefix, record: bool):
    from bench_dds import run_pair
    hog = busy_process() if busy else None
    plant, ctrl, extra = {"transport.mode": "realtime"}, {}, []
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


ROW = ("{status:9s} {steps:5d} {ticks:7d} {wall:7.2f} {hip_late:7.3f} {hip_missing:7.3f} "
       "{td_late:5d} {td_missing:5d} {overruns:6d} {overrun_max:8.2f} {p50:6.3f} {p99:7.3f} "
       "{max:8.2f} {cpu_plant:6.0f} {cpu_ctrl:6.0f}")
HEAD = ("status    steps   ticks  wall s  late %  miss %  tdlt  tdms  ovrun  ovmax ms  p50 ms "
        " p99 ms   max ms  cpu/t  cpu/t\n"
        "                                 (hip torques)    (touch-downs)                (latency)"
        "                 plant  ctrl us")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-time", type=float, default=60.0, help="simulated seconds per run")
    ap.add_argument("--idle", type=int, default=1, help="runs without an extra load")
    ap.add_argument("--busy", type=int, default=10, help="runs with one extra busy core")
    ap.add_argument("--prefix", default="", help="command before each node's, e.g. 'chrt -f 10'")
    ap.add_argument("--record", action="store_true", help="record every run (the recorder node)")
    ap.add_argument("--no-floor", action="store_true", help="skip the machine's floor runs")
    ap.add_argument("--role", choices=["paced"], help=argparse.SUPPRESS)
    ap.add_argument("--scenario", help=argparse.SUPPRESS)
    ap.add_argument("--ticks", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role == "paced":
        return role_paced(args)

    from tslip_vp.config import load_scenario, write_scenario
    from bench_dds import bench_environment
    env, tmp = bench_environment("bench_realtime_")
    sc = load_scenario(REPO / "config" / "default.yaml")
    n = steps_for(sc, args.sim_time)
    path = write_scenario(dataclasses.replace(sc, n_steps=n), Path(tmp) / "bench_rt.yaml")
    # the floor's messages: those of 10 steps, over and over
    floor_path = write_scenario(dataclasses.replace(sc, n_steps=10), Path(tmp) / "floor.yaml")
    floor_ticks = int(round(args.sim_time * sc.sim.control_rate))
    prefix = shlex.split(args.prefix)
    print(f"realtime at {sc.sim.control_rate:.0f} Hz, default scenario, {n} steps "
          f"(~{args.sim_time:.0f} s simulated); {os.cpu_count()} cores"
          f"{'; nodes started with ' + args.prefix if prefix else ''}"
          f"{'; recorded' if args.record else ''}; load average "
          + " / ".join(f"{x:.2f}" for x in os.getloadavg())
          + "\n(background load may include other sessions' nice-19 work)", flush=True)
    results = {"idle": [], "busy": []}
    floors = {"idle": [], "busy": []}
    for kind, count in (("idle", args.idle), ("busy", args.busy)):
        if not count:
            continue
        print(f"\n{kind}{' (one extra busy core)' if kind == 'busy' else ''}; each run beside "
              f"the machine's floor (a bare paced exchange of the same messages, "
              f"{floor_ticks} ticks):\n{HEAD}", flush=True)
        for _ in range(count):
            if not args.no_floor:
                load = os.getloadavg()[0]
                r = floor_run(floor_path, floor_ticks, env, kind == "busy", prefix)
                floors[kind].append(r)
                print(ROW.format(**r) + f"   (load {load:.2f})", flush=True)
            load = os.getloadavg()[0]
            r = one_run(path, tmp, env, kind == "busy", prefix, args.record)
            results[kind].append(r)
            print(ROW.format(**r) + f"   (load {load:.2f})", flush=True)
    print()
    for kind, rows in results.items():
        if not rows:
            continue
        falls = sum(r["status"] != "completed" for r in rows)
        med = lambda key, rows=rows: statistics.median(r[key] for r in rows)
        print(f"{kind}: {len(rows) - falls} of {len(rows)} completed; median late hip torques "
              f"{med('hip_late'):.3f} %, missing {med('hip_missing'):.3f} %; touch-downs too "
              f"late {sum(r['td_late'] for r in rows)}, missing {sum(r['td_missing'] for r in rows)};"
              f" overruns (median) {med('overruns'):.0f}, worst {max(r['overrun_max'] for r in rows):.2f}"
              f" ms; latency p50 {med('p50'):.3f} ms, p99 {med('p99'):.3f} ms, worst max "
              f"{max(r['max'] for r in rows):.2f} ms; cpu per tick plant {med('cpu_plant'):.0f} us, "
              f"controller {med('cpu_ctrl'):.0f} us")
        fl = floors[kind]
        if fl:
            fmed = lambda key: statistics.median(r[key] for r in fl)
            print(f"{' ' * len(kind)}  machine's floor, same conditions: median late "
                  f"{fmed('hip_missing'):.3f} % (product - floor: "
                  f"{med('hip_missing') - fmed('hip_missing'):+.3f} points), overruns (median) "
                  f"{fmed('overruns'):.0f}; latency p50 {fmed('p50'):.3f} ms (product / floor "
                  f"{med('p50') / max(fmed('p50'), 1e-9):.2f}x), p99 {fmed('p99'):.3f} ms "
                  f"({med('p99') / max(fmed('p99'), 1e-9):.2f}x); cpu per tick {fmed('cpu_plant'):.0f}"
                  f" + {fmed('cpu_ctrl'):.0f} us")
    load = os.getloadavg()
    print(f"load average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}")
    print("targets: idle <= 0.1 % late hip torques, no touch-down too late, no fall; "
          "busy: no fall in >= 9 of 10")


if __name__ == "__main__":
    sys.exit(main())
