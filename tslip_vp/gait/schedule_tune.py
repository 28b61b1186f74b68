"""Tuning the gain schedule over terrain distributions (issue 13).

For each VP type the speeds are tuned in a chain (2, 3, 4, 5 m/s), each by CMA-ES over
one gain set: eq. 3's five gains, k_r, k_theta_vp, and the first two coefficients of
each offset function (r'_vp, theta'_vp, theta'_td, the leg damping; a3 = 0). The
objective is the mean score (distribution.score_run) over a training draw of terrains
at that speed: random drops of 0-45 cm at random apexes, double drops 10-40 steps apart
and, for VP_B, downhill runs of 10-40 cm per step, all run from the level gait with the
tuner's shorter hold. A generation's runs (population x terrains) are spread over the
process pool or a Dask cluster (parallel.run_tasks), each with a stop rule for a run
that can no longer pass.

The start of each speed is the best, on the training draw, of the shipped case files'
gains at that speed (their offsets refitted as functions of the drop over the four
tuned heights) and the previous speed's result. Every generation is checkpointed
(runs/schedule/<vp>_<speed>.json, tuner's JSON format: data only, replayed on resume)
and every finished speed is kept (runs/schedule/<vp>_<speed>.result.json), so a killed
run resumes where it stopped. The result is config/schedule.yaml with its provenance.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import platform
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import __version__
from ..core.params import OFFSET_DROP_SCALE, ApexState, ModelParams, SimParams
from .distribution import TRAIN_HOLD, Distribution, Sample, score_run, stop_rule
from .schedule import (FUNCTIONS, LAW_GAINS, SCHEDULE_FILE, GainSet, Schedule, gain_set_of,
                       save_schedule)
from .tuner import ROOT, SCALE, cma_search

RUNS_DIR = ROOT / "runs" / "schedule"
SPEEDS = (2.0, 3.0, 4.0, 5.0)
SLOPE_WINDOW = {"vp_a": 5, "vp_b": 5}
# search scale of the offset coefficients (a1, a2) [their units], one CMA-ES unit
COEF_SCALE = {"r_vp_offset": 0.05, "theta_vp_offset": 0.03, "theta_td_offset": 0.02,
              "leg_damping_offset": 2000.0}
# the functions CMA-ES searches (the slope's touch-down angle stays zero: schedule_design)
TUNED = ("r_vp_offset", "theta_vp_offset", "theta_td_offset", "leg_damping_offset")
NAMES = LAW_GAINS + tuple(f"{f}.a{j}" for f in TUNED for j in (1, 2))


def scale() -> np.ndarray:
    return np.array([SCALE[n] if n in SCALE else COEF_SCALE[n.split(".")[0]] for n in NAMES])


def to_gain_set(u, speed: float) -> GainSet:
    x = np.asarray(u, dtype=float) * scale()
    g = {n: float(v) for n, v in zip(NAMES, x)}
    gains = {k: g[k] for k in LAW_GAINS}
    gains["k_r"] = abs(gains["k_r"])                      # eq. 4a: k_r >= 0
    funcs = {f: (g[f"{f}.a1"], g[f"{f}.a2"], 0.0) if f in TUNED else (0.0, 0.0, 0.0)
             for f in FUNCTIONS}
    return GainSet(float(speed), gains, funcs)


def from_gain_set(s: GainSet) -> np.ndarray:
    x = [s.gains[k] for k in LAW_GAINS] + [s.functions[f][j] for f in TUNED for j in (0, 1)]
    return np.array(x) / scale()


# -- the objective --------------------------------------------------------------------------
def scenarios_for(sets: Sequence[GainSet], vp: str, gait: dict, samples: Sequence[Sample],
                  window: int, hold: int, estimate: str = "mean"):
    from ..core.engine import Scenario
    from ..core.terrain import Terrain
    from .cases import on_gait
    out = []
    for s in sets:
        cp = on_gait(s.params(vp, window, estimate), gait)
        for smp in samples:
            out.append(Scenario(model=ModelParams(c=gait["c"]), sim=SimParams(),
                                terrain=smp.terrain(hold), initial=ApexState(**gait["initial"]),
                                controller=cp, n_steps=smp.n_steps(hold)))
    return out


# what the score reads per step (batch.simulate's fields; the stop rule's columns too)
RUN_FIELDS = ("apex_x_dot", "mean_theta_step", "valid")


def _run_chunk(scenarios: Sequence, index: Sequence[int], stop) -> List[tuple]:
    """Runs of one worker as one batch (core.batch.simulate): per scenario its rows
    (apex speed, mean pitch, valid) per step and the status; stop(b, rows) ends run b
    (global index) when it can no longer pass."""
    from functools import partial
    from ..core.batch import simulate
    res = simulate(scenarios, fields=RUN_FIELDS, stop=partial(_global_stop, stop, list(index)))
    return [(res.rows[j, :res.n_rows[j]], res.summaries[j].status) for j in range(len(res))]


def _global_stop(stop, index: Sequence[int], j: int, rows) -> bool:
    return stop(index[j], rows)


def simulate(scenarios: Sequence, stop, workers: Optional[int] = 1,
             scheduler: Optional[str] = None, pool=None) -> List[tuple]:
    """Every scenario run (chunks on the process pool or Dask when workers > 1, or on
    `pool`, a parallel.Workers kept open between calls), in order."""
    from .parallel import run_tasks
    n = len(scenarios)
    if pool is not None:
        workers, scheduler = pool.workers, pool.scheduler
    k = max(1, min(n, (workers or os.cpu_count() or 1) * 3 if (workers != 1 or scheduler) else 1))
    if k == 1:
        return _run_chunk(scenarios, range(n), stop)
    # interleaved chunks: a population's expensive members spread over the workers
    tasks = [([scenarios[b] for b in range(j, n, k)], list(range(j, n, k)), stop) for j in range(k)]
    parts = run_tasks(_run_chunk, tasks, workers=workers, scheduler=scheduler, pool=pool)
    out = [None] * n
    for j, part in enumerate(parts):
        for b, r in zip(range(j, n, k), part):
            out[b] = r
    return out


def evaluate_sets(sets: Sequence[GainSet], vp: str, gait: dict, samples: Sequence[Sample],
                  window: int, hold: int = TRAIN_HOLD, workers: Optional[int] = 1,
                  scheduler: Optional[str] = None, pool=None,
                  estimate: str = "mean") -> List[dict]:
    """Every gain set on every sample: per set, the mean cost, the number recovered and
    fallen, and the per-sample scores. The runs go as batches (core.batch.simulate) to
    the pool (`workers` local processes, a Dask `scheduler`, or `pool`: a
    parallel.Workers kept open over many calls, e.g. a whole CMA-ES search).
    estimate: the sets' slope_estimate."""
    scs = scenarios_for(sets, vp, gait, samples, window, hold, estimate)
    theta = gait["mean_theta_step"]
    stop = stop_rule([smp for _ in sets for smp in samples], gait["speed"], theta)
    out = simulate(scs, stop, workers, scheduler, pool)
    res = []
    k = len(samples)
    for i in range(len(sets)):
        scores = []
        for j, smp in enumerate(samples):
            rows, status = out[i * k + j]
            scores.append(score_run(smp, hold, gait["speed"], theta, rows[:, 0], rows[:, 1],
                                    rows[:, 2] > 0.5, status))
        res.append({"cost": float(np.mean([s.cost for s in scores])),
                    "recovered": sum(s.recovered for s in scores),
                    "fell": sum(s.fell for s in scores), "n": k, "scores": scores})
    return res


# -- starts ---------------------------------------------------------------------------------
def case_starts(vp: str, speed: float, cases_dir=None) -> List[GainSet]:
    """The shipped case files' gains at (vp, speed), one set per file, with the offsets
    refitted over the tuned heights as a1 u + a2 u|u| (least squares, u = drop / 0.4 m)
    and, for VP_B, the leg damping offset through the downhill gaits' damping (each set
    also without it)."""
    from .library import load_library
    from .tuner import CASES_DIR
    from ..config import load_scenario
    cases_dir = Path(cases_dir or CASES_DIR)
    files = sorted(cases_dir.glob(f"sd_{vp}_{speed:.0f}ms_*cm.yaml")) if speed == int(speed) else []
    sds = [load_scenario(p) for p in files]
    if not sds:
        return []
    u = np.array([abs(sc.terrain.step_height) / OFFSET_DROP_SCALE for sc in sds])
    basis = np.c_[u, u * u]

    def fit(values):
        a, *_ = np.linalg.lstsq(basis, np.asarray(values), rcond=None)
        return (float(a[0]), float(a[1]), 0.0)
    # the files hold a1 = offset * 0.4 / drop: their value at their own drop is a1 u
    funcs = {f: fit([getattr(sc.controller, f)[0] * uu for sc, uu in zip(sds, u)])
             for f in ("r_vp_offset", "theta_vp_offset", "theta_td_offset")}
    funcs["leg_damping_offset"] = (0.0, 0.0, 0.0)
    funcs["theta_td_slope_offset"] = (0.0, 0.0, 0.0)
    if vp == "vp_b":
        lib = load_library()
        lv = lib.get(f"{vp}_{speed:.1f}")
        dh = [(abs(r["drop"]) / OFFSET_DROP_SCALE, r["c"] - lv["c"]) for r in lib.values()
              if isinstance(r, dict) and r.get("vp_type") == vp and r.get("speed") == speed
              and r.get("drop", 0.0) < 0.0 and "c" in r] if lv else []
        if dh:
            uu = np.array([d[0] for d in dh])
            a, *_ = np.linalg.lstsq(np.c_[uu, uu * uu], np.array([d[1] for d in dh]), rcond=None)
            funcs["leg_damping_offset"] = (float(a[0]), float(a[1]), 0.0)
    sets = [GainSet(float(speed), {k: float(getattr(sc.controller, k)) for k in LAW_GAINS},
                    dict(funcs)) for sc in sds]
    if any(funcs["leg_damping_offset"]):
        # the same gains with the level damping throughout: the downhill fit raises the
        # damping for slope_window steps after a single drop, which these gains never saw
        sets += [dataclasses.replace(g, functions=dict(g.functions,
                                                       leg_damping_offset=(0.0, 0.0, 0.0)))
                 for g in sets]
    return sets


# -- one speed -------------------------------------------------------------------------------
def tune_speed(vp: str, speed: float, gait: dict, samples: Sequence[Sample], seed: int,
               generations: int, popsize: int, starts: Sequence[GainSet], window: int,
               checkpoint: Optional[Path], log=print, workers: Optional[int] = 1,
               scheduler: Optional[str] = None) -> dict:
    t0 = time.time()
    starts = list(starts)
    par = dict(workers=workers, scheduler=scheduler)
    first = evaluate_sets(starts, vp, gait, samples, window, **par)
    j = int(np.argmin([r["cost"] for r in first]))
    log(f"{vp} {speed:g} m/s: {len(samples)} training terrains; start {j + 1} of {len(starts)}: "
        f"cost {first[j]['cost']:.2f}, {first[j]['recovered']}/{len(samples)} recovered, "
        f"{first[j]['fell']} fell ({time.time() - t0:.0f} s)")
    x0 = from_gain_set(starts[j])

    def costs(pop):
        return [r["cost"] for r in evaluate_sets([to_gain_set(u, speed) for u in pop], vp, gait,
                                                 samples, window, **par)]
    header = {"search": f"schedule {vp} {speed:g}", "names": list(NAMES),
              "samples": [s.label() for s in samples], "window": window}
    best, history, gens = cma_search(costs, x0, seed, popsize, generations, header, checkpoint,
                                     log=log, label=f"{vp} {speed:g} m/s",
                                     converged=lambda b, h: False)
    best_set = to_gain_set(best[1], speed) if best[0] < first[j]["cost"] else starts[j]
    fin = evaluate_sets([best_set], vp, gait, samples, window, **par)[0]
    log(f"{vp} {speed:g} m/s: done, cost {fin['cost']:.2f}, {fin['recovered']}/{len(samples)} "
        f"recovered, {fin['fell']} fell ({time.time() - t0:.0f} s)")
    return {"vp": vp, "speed": speed, "set": best_set.as_dict(), "cost": fin["cost"],
            "recovered": fin["recovered"], "fell": fin["fell"], "n": len(samples),
            "start_cost": first[j]["cost"], "generations": gens, "history": history,
            "wall_s": time.time() - t0}


def tune_chain(vp: str, speeds: Sequence[float], seed: int, generations: int, popsize: int,
               dist: Distribution, runs_dir: str = str(RUNS_DIR), cases_dir=None,
               workers: Optional[int] = 1, scheduler: Optional[str] = None,
               log=print) -> List[dict]:
    """The speeds of one VP type in order, each started from the best of its case files'
    gains and the previous speed's result; finished speeds are read back, not redone."""
    from .library import load_library, gait_key
    from .tuner import write_checkpoint
    lib = load_library()
    prev, out = None, []
    window = SLOPE_WINDOW[vp]
    for v in speeds:
        done = Path(runs_dir) / f"{vp}_{v:g}.result.json"
        if done.exists():
            r = json.loads(done.read_text())
            log(f"{vp} {v:g} m/s: read back from {done} (cost {r['cost']:.2f})")
        else:
            samples = dist.sample(seed, vp, f"train {v:g}")
            starts = case_starts(vp, v, cases_dir) + ([dataclasses.replace(prev, speed=v)]
                                                     if prev is not None else [])
            r = tune_speed(vp, v, lib[gait_key(vp, v)], samples,
                           _search_seed(seed, vp, v), generations, popsize, starts, window,
                           Path(runs_dir) / f"{vp}_{v:g}.json", log=log, workers=workers,
                           scheduler=scheduler)
            write_checkpoint(done, r)
        out.append(r)
        prev = GainSet(float(v), {k: r["set"][k] for k in LAW_GAINS},
                       {f: tuple(r["set"].get(f, (0.0, 0.0, 0.0))) for f in FUNCTIONS})
    return out


def _search_seed(seed: int, vp: str, v: float) -> int:
    import hashlib
    return int(hashlib.sha256(f"{seed}:{vp}:{v:g}".encode()).hexdigest()[:8], 16)


def tune(vps=("vp_a", "vp_b"), speeds=SPEEDS, seed: int = 1, generations: int = 40,
         popsize: int = 12, dist: Distribution = Distribution(), workers=None, scheduler=None,
         out=SCHEDULE_FILE, runs_dir=RUNS_DIR, progress=print) -> Schedule:
    """Tune the schedule (the VP chains one after the other, each population's runs on
    the process pool or Dask) and write it with its provenance."""
    t0 = time.time()
    chains = [tune_chain(vp, tuple(speeds), seed, generations, popsize, dist, str(runs_dir),
                         workers=workers, scheduler=scheduler, log=progress) for vp in vps]
    sets = {vp: tuple(GainSet(r["speed"], {k: r["set"][k] for k in LAW_GAINS},
                              {f: tuple(r["set"].get(f, (0.0, 0.0, 0.0))) for f in FUNCTIONS})
                        for r in ch)
            for vp, ch in zip(vps, chains)}
    sched = Schedule(sets, {vp: SLOPE_WINDOW[vp] for vp in vps},
                     provenance(chains, vps, speeds, seed, generations, popsize, dist,
                                time.time() - t0, workers, scheduler))
    save_schedule(sched, out, header=HEADER)
    return sched


HEADER = ("# The gain schedule (tslip_vp.gait.schedule): one gain set per VP type and speed\n"
          "# serving every ground drop; between the speeds the gains are interpolated.\n"
          "# Written by ./tslip-vp schedule tune; the 'tuning' section is provenance.\n")


def provenance(chains, vps, speeds, seed, generations, popsize, dist, wall, workers,
               scheduler) -> dict:
    import cma
    import numba
    from ..provenance import git_revision
    return {"tool": "tslip_vp.gait.schedule_tune (CMA-ES per VP type and speed)",
            "objective": "mean over the training terrains of distribution.score_run "
                         f"(hold {TRAIN_HOLD} steps after the recovery point)",
            "distribution": dataclasses.asdict(dist), "seed": seed,
            "max_generations": generations, "popsize": popsize,
            "per_speed": [{k: r[k] for k in ("vp", "speed", "cost", "recovered", "fell", "n",
                                              "start_cost", "generations", "wall_s")}
                          for ch in chains for r in ch],
            "wall_s": wall, "workers": scheduler or f"{workers or os.cpu_count()} local processes",
            "tslip_vp": __version__, "git_revision": git_revision(),
            "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__, "cma": cma.__version__}


# -- validation: the training draw and a held-out draw, at full hold -------------------------
def distribution_of(tuning: dict) -> Distribution:
    """The distribution a schedule was tuned on (its provenance), else the default."""
    d = tuning.get("distribution")
    if not d:
        return Distribution()
    return Distribution(**{k: tuple(tuple(x) if isinstance(x, list) else x for x in v)
                           for k, v in d.items()})


def validate(schedule_file=SCHEDULE_FILE, vps=("vp_a", "vp_b"), speeds=None,
             held_out_speeds=None, dist: Optional[Distribution] = None,
             seed: Optional[int] = None, hold: Optional[int] = None, workers=None,
             scheduler=None, progress=print) -> List[dict]:
    """The schedule on its training draws (the tuner's terrains, now with the benchmark's
    hold) and on held-out draws (another seed: heights, apexes and gaps the tuner never
    ran) at its tabulated speeds and at speeds between them (default: the midpoints; their
    gains interpolated, their gaits solved)."""
    from .cases import HOLD_FOR
    from .schedule import gait_at, load_schedule
    hold = HOLD_FOR if hold is None else hold
    s = load_schedule(schedule_file)
    rows = []
    given_dist, given_seed = dist, seed
    for vp in vps:
        # the training draw is the tuner's own (its distribution and seed, from the provenance)
        dist = given_dist if given_dist is not None else distribution_of(s.provenance(vp))
        seed = given_seed if given_seed is not None else int(s.provenance(vp).get("seed", 1))
        tab = tuple(speeds) if speeds is not None else s.speeds(vp)
        mid = (tuple(held_out_speeds) if held_out_speeds is not None
               else tuple(0.5 * (a + b) for a, b in zip(tab, tab[1:])))
        for which, vs in (("training", tab), ("held-out", tab + mid)):
            for v in vs:
                t0 = time.time()
                label = f"train {v:g}" if which == "training" else f"held-out {v:g}"
                samples = dist.sample(seed if which == "training" else seed + 1000, vp, label)
                res = evaluate_sets([s.gain_set(vp, v)], vp, gait_at(vp, v, progress=progress),
                                    samples, s.slope_window[vp], hold, workers=workers,
                                    scheduler=scheduler,
                                    estimate=s.slope_estimate.get(vp, "mean"))[0]
                rows += [{"vp": vp, "speed": v, "set": which, "terrain": smp.kind,
                          "label": smp.label(), "recovered": sc.recovered, "fell": sc.fell,
                          "steps_to_recover": sc.steps_to_recover, "cost": sc.cost}
                         for smp, sc in zip(samples, res["scores"])]
                progress(f"{vp} {v:g} m/s {which}: {res['recovered']}/{res['n']} recovered, "
                         f"{res['fell']} fell ({time.time() - t0:.0f} s)")
    return rows


def validation_markdown(rows: Sequence[dict], meta: dict) -> str:
    """Training beside held-out, per VP type, speed and kind of terrain."""
    def frac(sel):
        if not sel:
            return "-"
        ok = sum(r["recovered"] for r in sel)
        fell = sum(r["fell"] for r in sel)
        return f"{ok}/{len(sel)}" + (f" ({fell} fell)" if fell else "")
    kinds = [k for k in ("single", "double", "downhill") if any(r["terrain"] == k for r in rows)]
    lines = [f"# The gain schedule on its training terrains and on held-out terrains", "",
             f"Schedule: {meta['schedule']}; {len(rows)} runs, {meta['wall_s']:.0f} s on "
             f"{meta['workers']}. Recovered: from {meta['recover_within']} steps after the last "
             f"ground change, {meta['hold']} steps with the apex speed within 1 % and the mean "
             "pitch within 1 deg of the level gait. Training: the tuner's own terrains (it "
             f"held {TRAIN_HOLD} steps); held-out: another seed, and speeds the tuner never "
             "ran (their gains interpolated, their gaits solved).", "",
             "| VP | speed | set | " + " | ".join(kinds) + " | all |",
             "|---|---|---|" + "---|" * (len(kinds) + 1)]
    for vp in sorted({r["vp"] for r in rows}):
        for v in sorted({r["speed"] for r in rows if r["vp"] == vp}):
            for which in ("training", "held-out"):
                sel = [r for r in rows if r["vp"] == vp and r["speed"] == v and r["set"] == which]
                if sel:
                    lines.append(f"| {vp.upper()} | {v:g} | {which} | " + " | ".join(
                        frac([r for r in sel if r["terrain"] == k]) for k in kinds)
                        + f" | {frac(sel)} |")
    for vp in sorted({r["vp"] for r in rows}):
        for which in ("training", "held-out"):
            sel = [r for r in rows if r["vp"] == vp and r["set"] == which]
            lines.append(f"\n**{vp.upper()} {which}: {frac(sel)} recovered**")
    return "\n".join(lines) + "\n"
