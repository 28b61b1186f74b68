"""Core benchmark: simulated seconds per wall second, side by side in one run.

Prints, for the default gait (VP_B, 5 m/s, level ground, one core):
- the engine in continuous mode and in sampled mode at 1 kHz,
- a plain scipy.integrate.solve_ivp implementation of the same equations
  with events (bench/solve_ivp_reference.py),
- the apex-state difference between the engine (continuous) and solve_ivp,
- the cost per step at N/4 and N steps (linear cost).

Run: ./tslip-vp exec python bench/bench_core.py [--steps N]
"""
import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from solve_ivp_reference import ReferenceTSLIP  # noqa: E402

from tslip_vp.config import load_scenario  # noqa: E402
from tslip_vp.core import layout as L  # noqa: E402
from tslip_vp.core.apex import Command  # noqa: E402
from tslip_vp.core.engine import Engine, Plant  # noqa: E402
from tslip_vp.core.terrain import Terrain  # noqa: E402


def level(sc, mode, n):
    return dataclasses.replace(sc, terrain=Terrain(), n_steps=n,
                               sim=dataclasses.replace(sc.sim, mode=mode))


def engine_speed(sc, repeats=5):
    best = None
    for _ in range(repeats):
        eng = Engine(sc)
        t0 = time.perf_counter()
        n = sum(1 for _ in eng.steps())
        wall = time.perf_counter() - t0
        assert eng.summary.status == "completed", eng.summary
        best = wall if best is None else min(best, wall)
    return eng.summary.sim_time / best, best / n, eng.summary.sim_time


def kernel_apexes(sc, n):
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=120)
    ap.add_argument("--scenario", default=str(HERE.parent / "config" / "default.yaml"))
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    n = args.steps
    Engine(level(sc, "sampled", 2)).run()        # compile / load the cache first
    Engine(level(sc, "continuous", 2)).run()

    rows = []
    for mode in ("continuous", "sampled"):
        rt, per_step, sim_t = engine_speed(level(sc, mode, n))
        rows.append((f"engine {mode}" + (" 1 kHz" if mode == "sampled" else ""), rt, per_step))
    # the open-loop gait (commands held) is what the reference integrates
    m, c, a = sc.model, sc.controller, sc.initial
    ref = ReferenceTSLIP(m=m.m, J=m.J, l0=m.l0, k=m.k, d_hip=m.d_hip, g=m.g, c=m.c,
                         theta_td=c.theta_td, r_vp=c.r_vp, theta_vp=c.theta_vp,
                         body_frame=(c.vp_type == "vp_a"))
    n_ref = 10
    ref_wall = float("inf")
    for _ in range(3):                    # best of three, as for the engine
        t0 = time.perf_counter()
        ref_apex, ref_sim = ref.run((a.x, a.y, a.theta, a.x_dot, a.theta_dot), n_ref)
        ref_wall = min(ref_wall, time.perf_counter() - t0)
    rows.append(("solve_ivp DOP853 (rtol=atol=1e-12)", ref_sim / ref_wall, ref_wall / n_ref))

    ours = kernel_apexes(sc, n_ref)
    diff = np.max(np.abs(ours - np.array(ref_apex)), axis=0)

    print(f"TSLIP + VP core benchmark ({n} level steps of {Path(args.scenario).name}, one core)")
    print(f"{'':38s} {'sim s / wall s':>15s} {'wall per step':>14s}")
    for name, rt, ps in rows:
        print(f"{name:38s} {rt:15.0f} {ps * 1e6:11.1f} us")
    print(f"\nratio engine continuous / solve_ivp: {rows[0][1] / rows[2][1]:8.0f}x   (target >= 100x)")
    print(f"ratio engine sampled    / solve_ivp: {rows[1][1] / rows[2][1]:8.0f}x")
    print(f"real-time factor continuous / sampled: {rows[0][1]:.0f}x / {rows[1][1]:.0f}x   (target >= 1000x)")
    print(f"apex difference engine (continuous) vs solve_ivp over {n_ref} steps "
          f"(x, y, theta, xdot, thetadot): " + ", ".join(f"{d:.1e}" for d in diff)
          + f"   max {diff.max():.1e} (target <= 1e-8)")
    # linear cost: wall time per step at n and 4n steps
    _, ps1, _ = engine_speed(level(sc, "sampled", n // 4), repeats=3)
    _, ps4, _ = engine_speed(level(sc, "sampled", n), repeats=3)
    print(f"sampled wall per step at {n // 4} / {n} steps: {ps1 * 1e6:.1f} / {ps4 * 1e6:.1f} us "
          f"(ratio {ps4 / ps1:.2f}, 1.00 = linear)")


if __name__ == "__main__":
    main()
