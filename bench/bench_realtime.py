"""Realtime at 1 kHz over DDS: late commands, overruns, latency and falls, idle and with one
extra busy core.

    ./tslip-vp exec python bench/bench_realtime.py [--sim-time 60] [--idle 1] [--busy 10]
                                                   [--prefix "chrt -f 10"] [--record]

Each run starts the plant and controller node processes in realtime mode on the default
scenario (1 kHz), for as many steps as take about --sim-time seconds of simulated time
(from the in-process engine's step time), and reads the figures from the plant's final
EpisodeStatus. A "busy" run also keeps one extra process spinning on a core for the whole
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
    """Steps of the scenario that last about sim_time seconds (in-process engine)."""
    from tslip_vp.core.engine import Engine
    eng = Engine(dataclasses.replace(sc, n_steps=10))
    eng.run()
    per_step = eng.summary.sim_time / max(1, eng.summary.steps)
    return max(1, int(math.ceil(sim_time / per_step)))


BUSY = ("import ctypes\n"
        "ctypes.CDLL(None).prctl(1, 9)   # PR_SET_PDEATHSIG: SIGKILL when this bench dies\n"
        "while True:\n    pass\n")


def busy_process():
    """One process that keeps a core busy until it is stopped (by its PID, or with the bench)."""
    return subprocess.Popen([sys.executable, "-c", BUSY])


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
    args = ap.parse_args()

    from tslip_vp.config import load_scenario, write_scenario
    from bench_dds import bench_environment
    env, tmp = bench_environment("bench_realtime_")
    sc = load_scenario(REPO / "config" / "default.yaml")
    n = steps_for(sc, args.sim_time)
    path = write_scenario(dataclasses.replace(sc, n_steps=n), Path(tmp) / "bench_rt.yaml")
    prefix = shlex.split(args.prefix)
    print(f"realtime at {sc.sim.control_rate:.0f} Hz, default scenario, {n} steps "
          f"(~{args.sim_time:.0f} s simulated); {os.cpu_count()} cores"
          f"{'; nodes started with ' + args.prefix if prefix else ''}"
          f"{'; recorded' if args.record else ''}", flush=True)
    results = {"idle": [], "busy": []}
    for kind, count in (("idle", args.idle), ("busy", args.busy)):
        if not count:
            continue
        print(f"\n{kind}{' (one extra busy core)' if kind == 'busy' else ''}:\n{HEAD}", flush=True)
        for _ in range(count):
            load = os.getloadavg()[0]
            r = one_run(path, tmp, env, kind == "busy", prefix, args.record)
            results[kind].append(r)
            print(ROW.format(**r) + f"   (load {load:.2f})", flush=True)
    print()
    for kind, rows in results.items():
        if not rows:
            continue
        falls = sum(r["status"] != "completed" for r in rows)
        med = lambda key: statistics.median(r[key] for r in rows)
        print(f"{kind}: {len(rows) - falls} of {len(rows)} completed; median late hip torques "
              f"{med('hip_late'):.3f} %, missing {med('hip_missing'):.3f} %; touch-downs too "
              f"late {sum(r['td_late'] for r in rows)}, missing {sum(r['td_missing'] for r in rows)};"
              f" overruns (median) {med('overruns'):.0f}, worst {max(r['overrun_max'] for r in rows):.2f}"
              f" ms; latency p50 {med('p50'):.3f} ms, p99 {med('p99'):.3f} ms, worst max "
              f"{max(r['max'] for r in rows):.2f} ms; cpu per tick plant {med('cpu_plant'):.0f} us, "
              f"controller {med('cpu_ctrl'):.0f} us")
    load = os.getloadavg()
    print(f"load average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}")
    print("targets: idle <= 0.1 % late hip torques, no touch-down too late, no fall; "
          "busy: no fall in >= 9 of 10")


if __name__ == "__main__":
    sys.exit(main())
