"""Robustness grid and schedule tuning benchmark (issue 13's cost target).

Target (2 cores): the grid, >= 500 runs of 550 steps, in <= 60 s; tuning the whole
schedule in <= 60 min. Measured side by side in one invocation, each with the load
average and the cores other processes kept busy meanwhile (/proc/stat; the targets are
for an idle machine, with others busy the figures are slower):

1. the grid as a user runs it: `./tslip-vp robustness` in a fresh process (Python
   start-up, numba cache load, the gaits the library lacks solved, the runs, table,
   summary and figures) on GRID: 2 VP types x 7 speeds (2-5 m/s; 2.5, 3.5 and 4.5
   solved) x single drops of 5-40 cm at apex 1, 15 and 30 and double drops of 5-40 cm
   at apex 5, 10 and 30 steps apart = 560 runs, the shipped gains, --workers 2 (or
   --gains). Wall time, its phases (robustness.json), runs/s, simulated steps. Runs off
   target past their recovery point stop there, so the steps depend on the gains.
2. the same 560 runs each to its end (run_grid(full=True), 2 workers, in this process:
   no start-up): 553-589 steps each unless it falls: wall, runs/s, steps/s and the
   time of 500 runs of 550 steps at that rate, against the 60 s.
3. the schedule tuner's evaluation (schedule_tune.evaluate_sets, 2 workers): one
   CMA-ES generation (popsize gain sets drawn by the tuner's own optimiser around the
   best case-file start) on the default training draw, at one speed per VP type;
   from its wall, the whole tuning: VP types x speeds x (generations + the starts and
   the final evaluation). Early generations fall sooner than tuned ones, so the bound
   with every run to its end (from the steps/s of 2.) is printed too.

Run: ./tslip-vp exec python bench/bench_grid.py [--gains config/cases] [--workers 2]
     [--repeats 1] [--generations 40] [--popsize 12]
"""
import argparse
import csv
import json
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
from bench_core import Measured  # noqa: E402

from tslip_vp.gait import robustness as R  # noqa: E402
from tslip_vp.gait.cases import HOLD_FOR, RECOVER_WITHIN  # noqa: E402

REPO = HERE.parent
TARGET_GRID_S, TARGET_TUNE_S = 60.0, 3600.0
RUNS, STEPS = 500, 550                  # the target's grid: >= 500 runs of 550 steps
SPEEDS = (2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0)
GRID = R.Grid(vps=("vp_a", "vp_b"), speeds=SPEEDS, drops=R._cm(range(5, 45, 5)), steps=(1, 15, 30),
              double_steps=(5,), gaps=(10, 30), kinds=("single", "double"))


def cli_args(grid: R.Grid):
    cm = lambda v: ",".join(f"{round(100 * x):d}" for x in v)
    num = lambda v: ",".join(f"{x:g}" for x in v)
    return ["--vp", *grid.vps, "--speeds", num(grid.speeds), "--drops", cm(grid.drops),
            "--steps", num(grid.steps), "--double-steps", num(grid.double_steps),
            "--gaps", num(grid.gaps), "--kinds", *grid.kinds]


def load():
    return "%.2f %.2f %.2f" % os.getloadavg()


def grid_command(gains, workers, repeats):
    """`./tslip-vp robustness` on GRID as a user runs it; per repeat (wall, Measured, meta, rows)."""
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeats):
            dest = Path(tmp) / f"rob{k}"
            cmd = [sys.executable, "-m", "tslip_vp.cli", "robustness", "--out", str(dest),
                   "--workers", str(workers), *cli_args(GRID)] + (["--gains", gains] if gains else [])
            l0 = load()
            with Measured() as m:
                p = subprocess.run(cmd, capture_output=True, text=True)
            assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
            meta = json.loads((dest / R.META).read_text())
            rows = list(csv.DictReader(open(dest / R.TABLE)))
            out.append((m, meta, rows, l0, load()))
    return out


def full_length(gains, workers):
    """GRID's runs each to its end, in this process (the gaits solved before timing)."""
    files = R.load_gain_files(gains or R.CASES_DIR)
    gaits = R.gaits_for(GRID.vps, GRID.speeds, progress=lambda m: None)
    specs = GRID.specs()
    l0 = load()
    with Measured() as m:
        rows = R.run_grid(specs, files, gaits, workers=workers, progress=lambda m: None,
                          select=R.selector(files), full=True)
    return m, rows, l0, load()


def tuning(workers, popsize, vp_speeds=(("vp_a", 3.0), ("vp_b", 4.0))):
    """One CMA-ES generation of the schedule tuner per (VP, speed): (vp, speed, runs,
    Measured, steps, full-length steps)."""
    from tslip_vp.gait import schedule_tune as T
    from tslip_vp.gait.distribution import TRAIN_HOLD, Distribution
    from tslip_vp.gait.library import gait_key, load_library
    from tslip_vp.gait.parallel import Workers
    from tslip_vp.gait.tuner import new_optimiser
    lib, dist, out = load_library(), Distribution(), []
    with Workers(workers) as pool:
        for vp, v in vp_speeds:
            gait, window = lib[gait_key(vp, v)], T.SLOPE_WINDOW[vp]
            samples = dist.sample(1, vp, f"train {v:g}")
            starts = T.case_starts(vp, v)
            first = T.evaluate_sets(starts, vp, gait, samples, window, pool=pool)
            x0 = T.from_gain_set(starts[int(np.argmin([r["cost"] for r in first]))])
            pop = new_optimiser(x0, 1, popsize).ask()
            sets = [T.to_gain_set(u, v) for u in pop]
            l0 = load()
            with Measured() as m:
                res = T.evaluate_sets(sets, vp, gait, samples, window, pool=pool)
            # every run to its end (no fall, no stop): the steps of the bound
            n_full = len(sets) * sum(s.n_steps(TRAIN_HOLD) for s in samples)
            out.append((vp, v, len(sets) * len(samples), m, n_full, l0, load(), len(starts), res))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gains", help="robustness --gains (default: the shipped case files)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1, help="runs of the command (median shown)")
    ap.add_argument("--generations", type=int, default=40, help="of the tuning estimate")
    ap.add_argument("--popsize", type=int, default=12)
    ap.add_argument("--speeds-per-vp", type=int, default=4, help="tabulated speeds (tuning estimate)")
    ap.add_argument("--quick", action="store_true", help="a few runs: does the script run")
    args = ap.parse_args()
    global GRID
    if args.quick:
        GRID = R.Grid(vps=("vp_b",), speeds=(3.0, 3.5), drops=(0.1, 0.3), steps=(1,),
                      double_steps=(5,), gaps=(10,), kinds=("single", "double"))
        args.popsize = 3
    print(f"robustness grid / schedule tuning benchmark: {os.cpu_count()} cores, "
          f"{args.workers} workers; load average (1, 5, 15 min) {load()} at the start")
    n_specs = len(GRID.specs())

    # 1. the command
    runs = grid_command(args.gains, args.workers, args.repeats)
    walls = [m.wall for m, *_ in runs]
    m, meta, rows, l0, l1 = sorted(runs, key=lambda r: r[0].wall)[len(runs) // 2]
    steps = meta["steps_simulated"]
    ph = meta["phases_s"]
    rec = sum(r["recovered"] == "True" for r in rows)
    wall = statistics.median(walls)
    print(f"\n1. ./tslip-vp robustness {' '.join(cli_args(GRID))} --workers {args.workers}"
          + (f" --gains {args.gains}" if args.gains else "") + " (figures included)")
    print(f"   {n_specs} runs, {rec} recovered; {steps} steps simulated ({steps / n_specs:.0f} per "
          f"run: off-target runs stop at their recovery point)")
    print(f"   wall {wall:.1f} s" + (f" (median of {len(walls)}: " + ", ".join(f"{w:.1f}" for w in walls)
                                   + ")" if len(walls) > 1 else "")
          + f"; inside: gains+gaits {ph['gains_and_gaits']:.1f} s, runs {ph['runs']:.1f} s, "
          f"the rest (start-up, table, figures) {wall - meta['wall_s']:.1f} s + "
          f"{meta['wall_s'] - ph['gains_and_gaits'] - ph['runs']:.1f} s")
    print(f"   {n_specs / wall:.1f} runs/s, {steps / wall:.0f} steps/s over the whole command; "
          f"CPU {m.cpu:.1f} s (its processes); others kept {m.others:.2f} cores busy; "
          f"load {l0} -> {l1}")
    print(f"   ratio to the target (60 s): {TARGET_GRID_S / wall:.2f}  "
          f"[this grid has {n_specs} runs of {steps / n_specs:.0f} steps on average]; on "
          f"{args.workers} free cores about {m.cpu / args.workers:.1f} s (its CPU time / "
          f"{args.workers}: an estimate, low by the serial start-up and figures)")

    # 2. every run to its end
    m2, rows2, l0, l1 = full_length(args.gains, args.workers)
    steps2 = int(sum(r["steps_run"] for r in rows2))
    fell = sum(r["fall_step"] >= 0 for r in rows2)
    t_target = RUNS * STEPS / (steps2 / m2.wall)
    print(f"\n2. the same {n_specs} runs each to its end (run_grid full=True, {args.workers} workers, "
          f"in-process: no start-up, gaits solved before)")
    print(f"   {steps2} steps ({steps2 / n_specs:.0f} per run; {fell} runs fell before their end) "
          f"in {m2.wall:.1f} s: {n_specs / m2.wall:.1f} runs/s, {steps2 / m2.wall:.0f} steps/s "
          f"({steps2 / m2.cpu:.0f} per CPU s); others kept {m2.others:.2f} cores busy; "
          f"load {l0} -> {l1}")
    t_free = RUNS * STEPS / (steps2 / m2.cpu) / args.workers
    print(f"   {RUNS} runs of {STEPS} steps at this rate: {t_target:.1f} s; ratio to the target "
          f"(60 s): {TARGET_GRID_S / t_target:.2f}; on {args.workers} free cores (at the rate per "
          f"CPU s, an estimate): {t_free:.1f} s, ratio {TARGET_GRID_S / t_free:.2f}")

    # 3. the tuner
    gens = args.generations
    print(f"\n3. schedule tuning: one CMA-ES generation (popsize {args.popsize}, the tuner's "
          f"optimiser around the best case-file start) on the default training draw (no "
          f"'others busy' here: the open pool's workers are this benchmark's own)")
    total, bound = 0.0, 0.0
    for vp, v, n, m3, n_full, l0, l1, n_starts, res in tuning(args.workers, args.popsize):
        fell = sum(r["fell"] for r in res)
        evals = gens * args.popsize + n_starts + 1            # per speed
        per_eval = m3.wall / args.popsize
        est = args.speeds_per_vp * evals * per_eval
        full = args.speeds_per_vp * evals * (n_full / args.popsize) / (steps2 / m2.wall)
        total, bound = total + est, bound + full
        print(f"   {vp} {v:g} m/s: {n} runs ({fell} of {n} fell) in {m3.wall:.1f} s = "
              f"{per_eval:.2f} s per gain set; {args.speeds_per_vp} speeds x ({gens} x "
              f"{args.popsize} + {n_starts} starts + 1) evaluations: {est / 60:.1f} min "
              f"(every run to its end: {full / 60:.1f} min); load {l0} -> {l1}")
    print(f"   the whole schedule (2 VP types): about {total / 60:.1f} min at this generation's "
          f"cost, at most {bound / 60:.1f} min with every run to its end; ratio to the target "
          f"(60 min): {TARGET_TUNE_S / total:.2f} ({TARGET_TUNE_S / bound:.2f} at the bound)")
    print(f"\nload average at the end {load()}; figures on a busy machine are slower than idle")


if __name__ == "__main__":
    main()
