"""Core benchmark: simulated seconds per wall second, side by side in one run.

Prints, each the median of --repeats runs (numba cache warm, one process, one core):
- one run: the default gait (VP_B, 5 m/s, level) in sampled mode at 1 kHz and in
  continuous mode (core.engine.Engine, per-step results streamed);
- batched throughput: the 48 shipped case files (step-downs and downhill, both VP
  types, 2-5 m/s) as one batch (core.batch.simulate), and the same runs one by one;
- a plain scipy.integrate.solve_ivp implementation of the same equations
  (bench/solve_ivp_reference.py), continuous and sampled at 1 kHz, and the apex
  difference between it and the engine;
- the cost per step at N/4 and N steps (linear cost);
- `./tslip-vp reproduce` (both sweeps, table and figures) on every core, wall time;
- the load the machine carried meanwhile: the load average, and how many cores other
  processes kept busy during each measurement (from /proc/stat). Targets are for an
  idle machine; with other processes busy the figures are lower.

Run: ./tslip-vp exec python bench/bench_core.py [--steps N] [--repeats 5] [--no-reproduce]
"""
import argparse
import dataclasses
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from solve_ivp_reference import ReferenceTSLIP  # noqa: E402

from tslip_vp.config import load_scenario  # noqa: E402
from tslip_vp.core import layout as L  # noqa: E402
from tslip_vp.core.apex import Command  # noqa: E402
from tslip_vp.core.batch import simulate  # noqa: E402
from tslip_vp.core.engine import Engine, Plant  # noqa: E402
from tslip_vp.core.terrain import Terrain  # noqa: E402

REPO = HERE.parent
CASES = sorted((REPO / "config" / "cases").glob("*.yaml"))


def level(sc, mode, n):
    return dataclasses.replace(sc, terrain=Terrain(), n_steps=n,
                               sim=dataclasses.replace(sc.sim, mode=mode))


def _busy_jiffies():
    """(busy, total) jiffies of the whole machine so far (/proc/stat), or None."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except OSError:
        return None
    idle = v[3] + v[4]                   # idle + iowait
    return sum(v) - idle, sum(v)


def _cpu():
    """CPU seconds of this process (ns resolution: os.times() counts 10 ms ticks) and of its
    finished children."""
    t = os.times()
    return time.process_time() + t.children_user + t.children_system


class Measured:
    """Wall time of a block, the CPU time we (and our children) used in it, and the cores
    other processes kept busy meanwhile."""

    def __enter__(self):
        self.j0, self.c0, self.t0 = _busy_jiffies(), _cpu(), time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.t0
        self.cpu = _cpu() - self.c0
        j1 = _busy_jiffies()
        self.others = float("nan")
        if self.j0 and j1 and self.wall > 0:
            hz = os.sysconf("SC_CLK_TCK")
            busy = (j1[0] - self.j0[0]) / hz
            self.others = max(0.0, busy - self.cpu) / self.wall


def median_of(fn, repeats):
    """fn() -> simulated seconds, `repeats` times: (median rate, min, max, median wall,
    median cpu rate, median cores busy with other processes)."""
    rates, walls, cpu_rates, others = [], [], [], []
    for _ in range(repeats):
        with Measured() as m:
            sim = fn()
        rates.append(sim / m.wall)
        walls.append(m.wall)
        cpu_rates.append(sim / m.cpu if m.cpu > 0 else float("nan"))
        others.append(m.others)
    return (statistics.median(rates), min(rates), max(rates), statistics.median(walls),
            statistics.median(cpu_rates), statistics.median(others))


def one_run(sc):
    def fn():
        eng = Engine(sc)
        for _ in eng.steps():
            pass
        assert eng.summary.status == "completed", eng.summary
        fn.steps = eng.summary.steps
        return eng.summary.sim_time
    return fn


def batch_of(scs):
    def fn():
        out = simulate(scs)
        assert all(s.status == "completed" for s in out.summaries)
        fn.steps = int(sum(s.steps for s in out.summaries))
        return sum(s.sim_time for s in out.summaries)
    return fn


def one_by_one(scs):
    def fn():
        sim, fn.steps = 0.0, 0
        for sc in scs:
            eng = Engine(sc)
            for _ in eng.steps():
                pass
            sim += eng.summary.sim_time
            fn.steps += eng.summary.steps
        return sim
    return fn


def kernel_apexes(sc, n):
    """(x, y, theta, x_dot, theta_dot) at the first n apexes, continuous mode, commands held."""
    c = sc.controller
    cmd = Command(0, c.theta_td, c.r_vp, c.theta_vp, c.frame)
    plant = Plant(sc.model, dataclasses.replace(sc.sim, mode="continuous"), Terrain(),
                  sc.initial, cmd)
    out = []
    while len(out) < n:
        for ev in plant.advance_continuous():
            if ev.type == L.EV_APEX:
                o = ev.obs
                out.append((o[L.O_X], o[L.O_Y], o[L.O_TH], o[L.O_XD], o[L.O_THD]))
                plant.apply_command(dataclasses.replace(cmd, step=plant.step))
    return np.array(out)


def reproduce_wall(repeats):
    """Wall time of `./tslip-vp reproduce` (all cores, figures), as a user runs it."""
    walls, others, cpus = [], [], []
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "tslip_vp.cli", "reproduce", "--out", out]
        subprocess.run(cmd, check=True, capture_output=True)       # warm the file cache
        for _ in range(repeats):
            with Measured() as m:
                r = subprocess.run(cmd, capture_output=True, text=True)
            assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
            walls.append(m.wall)
            others.append(m.others)
            cpus.append(m.cpu)          # the command and its worker processes
    return (statistics.median(walls), min(walls), max(walls), statistics.median(others),
            statistics.median(cpus))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=120, help="steps of the one-run and batch runs")
    ap.add_argument("--repeats", type=int, default=5, help="runs per figure (the median is shown)")
    ap.add_argument("--scenario", default=str(REPO / "config" / "default.yaml"))
    ap.add_argument("--no-reproduce", action="store_true", help="skip timing ./tslip-vp reproduce")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    n, reps = args.steps, args.repeats
    cases = [dataclasses.replace(load_scenario(p), n_steps=n) for p in CASES]
    load0 = os.getloadavg()
    Engine(level(sc, "sampled", 2)).run()        # compile / load the cache first
    Engine(level(sc, "continuous", 2)).run()
    simulate(cases[:2])

    rows = []                                    # (name, median rate, min, max, cpu rate, others, us/step)

    def add(name, fn):
        med, lo, hi, wall, cpu_rate, others = median_of(fn, reps)
        rows.append((name, med, lo, hi, cpu_rate, others, wall / fn.steps))
        return med
    one = add("engine sampled 1 kHz, one run", one_run(level(sc, "sampled", n)))
    cont = add("engine continuous, one run", one_run(level(sc, "continuous", n)))
    batch = add(f"batch of the {len(cases)} case files, sampled 1 kHz", batch_of(cases))
    singles = add(f"the same {len(cases)} runs one by one (Engine)", one_by_one(cases))

    # the open-loop gait (commands held) is what the reference integrates
    m, c, a = sc.model, sc.controller, sc.initial
    n_ref = 10
    for name, rate in (("solve_ivp DOP853 (rtol=atol=1e-12), continuous", None),
                       ("solve_ivp DOP853, sampled 1 kHz", sc.sim.control_rate)):
        ref = ReferenceTSLIP(m=m.m, J=m.J, l0=m.l0, k=m.k, d_hip=m.d_hip, g=m.g, c=m.c,
                             theta_td=c.theta_td, r_vp=c.r_vp, theta_vp=c.theta_vp,
                             body_frame=(c.vp_type == "vp_a"), rate=rate)

        def ref_fn(ref=ref):
            ref_fn.apexes, t = ref.run((a.x, a.y, a.theta, a.x_dot, a.theta_dot), n_ref)
            ref_fn.steps = n_ref
            return t
        add(name, ref_fn)
        if rate is None:
            ref_apex = ref_fn.apexes
            ref_cont = rows[-1][1]
        else:
            ref_sampled = rows[-1][1]
    diff = np.max(np.abs(kernel_apexes(sc, n_ref) - np.array(ref_apex)), axis=0)
    load1 = os.getloadavg()

    print(f"TSLIP + VP core benchmark: {n} steps per run, median of {reps}, one process, "
          f"numba cache warm")
    print(f"machine: {os.cpu_count()} cores; load average (1, 5, 15 min) "
          f"{load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} before, "
          f"{load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} after")
    print(f"\n{'':52s} {'sim s / wall s':>14s} {'(min-max)':>15s} {'per cpu s':>10s} "
          f"{'wall/step':>10s} {'others busy':>12s}")
    for name, med, lo, hi, cpu_rate, others, per_step in rows:
        print(f"{name:52s} {med:14.0f} {f'({lo:.0f}-{hi:.0f})':>15s} {cpu_rate:10.0f} "
              f"{per_step * 1e6:7.1f} us {others:7.2f} cores")
    print("  (per cpu s: simulated seconds per second of this process's CPU time; others busy:")
    print("   cores other processes kept busy meanwhile, from /proc/stat)")
    print(f"\none run, sampled 1 kHz:            {one:8.0f}x real time   (target >= 2000x)")
    print(f"batched throughput (one core):     {batch:8.0f}x real time   (target >= 5000x), "
          f"{batch / singles:.2f}x the same runs one by one")
    print(f"engine continuous / solve_ivp:     {cont / ref_cont:8.0f}x   (target >= 100x)")
    print(f"engine sampled / solve_ivp sampled:{one / ref_sampled:8.0f}x")
    print(f"apex difference engine (continuous) vs solve_ivp over {n_ref} steps "
          f"(x, y, theta, xdot, thetadot): " + ", ".join(f"{d:.1e}" for d in diff)
          + f"   max {diff.max():.1e} (target <= 1e-8)")
    # linear cost: wall time per step at n/4 and n steps
    per = []
    for k in (n // 4, n):
        fn = one_run(level(sc, "sampled", k))
        per.append(median_of(fn, 3)[3] / fn.steps)
    print(f"sampled wall per step at {n // 4} / {n} steps: {per[0] * 1e6:.1f} / {per[1] * 1e6:.1f} us "
          f"(ratio {per[1] / per[0]:.2f}, 1.00 = linear)")
    if not args.no_reproduce:
        med, lo, hi, others, cpu = reproduce_wall(max(1, min(reps, 3)))
        print(f"./tslip-vp reproduce (48 cases, table and figures, {os.cpu_count()} cores): "
              f"{med:.1f} s ({lo:.1f}-{hi:.1f}), {others:.2f} cores busy with other processes "
              f"meanwhile   (target <= 5 s); CPU {cpu:.1f} s in all (its processes)")


if __name__ == "__main__":
    main()
