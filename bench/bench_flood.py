"""A lockstep run with and without an outside publisher flooding the plant's hip_torque topic.

    ./tslip-vp exec python bench/bench_flood.py [--steps 10] [--repeat 3] [--rate 10000]

Each round runs the default scenario (plant and controller processes, as bringup does:
one run_id given to both) once undisturbed and once per flood, alternating, all in the same
invocation (the machine's load is the same for all). The flooder is test/dds_peer.py, its own
process with Fast DDS's default settings, publishing at --rate messages per second:

  foreign    valid torques for the next ticks, carrying another run's run_id (a second
             simulation's controller, an orphan)
  anonymous  NaN torques for the current tick with no identity (`ros2 topic pub`)
  same-run   valid torques for the next ticks with this run's run_id and another
             controller_id (a second controller answering this plant)

Printed per mode (medians over the rounds): ticks/s (EpisodeStatus ticks / wall_time), the
slowdown against the undisturbed run, the strangers' commands the plant counted per second
of the run (from tick 0; those it took while waiting for its peers are printed apart),
the plant's CPU time per tick, and its RSS growth from tick ~300 to the end.
"""
from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
PEER = REPO / "test" / "dds_peer.py"
MODES = ("none", "foreign", "anonymous", "same-run")


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def run(mode, scenario_path, tmp, env, rate):
    from tslip_vp.ros.launch import NodeProcess, executable, params_file_for, ros_args, stop_all
    from tslip_vp.ros.monitor import BackgroundSpin, EpisodeMonitor
    from tslip_vp.ros.topics import new_id
    run_id = new_id()
    ns = f"/bench_flood_{os.getpid()}"
    wait = ["state:2", "contact:1"] if mode == "none" else ["state:3", "contact:1"]
    pf = params_file_for(scenario_path, tmp, ns,
                         plant={"transport.run_id": run_id, "transport.wait_for": wait},
                         controller={"transport.run_id": run_id})
    spin = BackgroundSpin(int(env["ROS_DOMAIN_ID"]))
    mon = spin.add(EpisodeMonitor("bench_monitor", namespace=ns, run_id=run_id, streams=True,
                                  context=spin.context))
    spin.start()
    log = Path(tmp) / f"plant.{mode}.log"
    procs, peer = [], None
    try:
        if mode != "none":
            kind, rid, cid = {"foreign": ("valid", new_id(), new_id()),
                              "anonymous": ("nan", 0, 0),
                              "same-run": ("valid", run_id, new_id())}[mode]
            peer = subprocess.Popen([sys.executable, str(PEER), "flood", "--namespace", ns,
                                     "--kind", kind, "--rate", str(rate), "--run-id", str(rid),
                                     "--controller-id", str(cid)], env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    start_new_session=True)
        procs = [NodeProcess("plant", executable("plant") + ros_args(pf, ns), env=env,
                             stdout=subprocess.DEVNULL, stderr=open(log, "w")),
                 NodeProcess("controller", executable("controller")
                             + ros_args(pf, ns, clock_remap=True), env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        assert mon.wait_for(lambda: len(mon.states) > 300 or mon.final is not None, 300)
        rss0 = rss_kib(procs[0].pid)
        rss1 = rss0
        while not mon.wait_for(lambda: mon.final is not None, 0.2):
            rss1 = max(rss1, rss_kib(procs[0].pid))
        f = mon.final
        assert f.status == "completed", f.reason
        procs[0].wait(30)
        m = re.findall(r"([0-9.]+) s cpu", log.read_text())
        cpu = float(m[-1]) if m else float("nan")
        # commands_foreign counts from the plant's start, wall_time from tick 0: the rate is
        # over the ticks (what the status said at tick 0 subtracted); the flood the plant
        # took while it waited for its peers is given apart
        with mon.cond:
            t0 = next(s for s in mon.statuses if s.code != s.STARTING)
        return {"tps": f.ticks / f.wall_time,
                "foreign": (f.commands_foreign - t0.commands_foreign) / (f.wall_time - t0.wall_time),
                "before": t0.commands_foreign, "cpu_us": 1e6 * cpu / f.ticks,
                "rss_kib": rss1 - rss0}
    finally:
        if peer is not None:
            peer.kill()
            peer.wait()
        stop_all(procs)
        spin.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rate", type=float, default=10000.0)
    ap.add_argument("--modes", nargs="*", default=list(MODES), choices=MODES)
    args = ap.parse_args()

    import dataclasses
    from tslip_vp.config import load_scenario, write_scenario
    from tslip_vp.ros.launch import allocate_domain
    env = dict(os.environ)
    if not env.get("ROS_DOMAIN_ID"):
        lease = allocate_domain()        # held until this process exits
        env["ROS_DOMAIN_ID"] = str(lease.domain_id)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    tmp = tempfile.mkdtemp(prefix="bench_flood_")
    env.setdefault("ROS_LOG_DIR", os.path.join(tmp, "log"))
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE",
                                           "ROS_LOG_DIR")})
    sc = load_scenario(REPO / "config" / "default.yaml")
    path = write_scenario(dataclasses.replace(sc, n_steps=args.steps), Path(tmp) / "bench.yaml")
    modes = ["none"] + [m for m in args.modes if m != "none"]
    results = {m: [] for m in modes}
    for i in range(args.repeat):
        for mode in modes:
            r = run(mode, path, tmp, env, args.rate)
            results[mode].append(r)
            print(f"round {i + 1} {mode:9s}: {r['tps']:6.0f} ticks/s, strangers counted "
                  f"{r['foreign']:6.0f}/s (and {r['before']:.0f} before tick 0), plant cpu {r['cpu_us']:5.0f} us/tick, RSS "
                  f"{r['rss_kib']:+6d} KiB", flush=True)
    load = os.getloadavg()
    print(f"\n{args.steps} steps of the default scenario, flood {args.rate:.0f} msg/s, "
          f"{os.cpu_count()} cores, load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}")
    med = {m: {k: statistics.median(r[k] for r in results[m]) for k in results[m][0]}
           for m in modes}
    base = med["none"]["tps"]
    for m in modes:
        r = med[m]
        print(f"{m:9s}: {r['tps']:6.0f} ticks/s  slowdown {base / r['tps']:4.2f}x  strangers "
              f"{r['foreign']:6.0f}/s  plant cpu {r['cpu_us']:5.0f} us/tick  RSS growth "
              f"{r['rss_kib']:+6.0f} KiB (medians of {len(results[m])})")


if __name__ == "__main__":
    sys.exit(main())
