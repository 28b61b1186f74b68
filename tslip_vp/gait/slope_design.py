"""The schedule's slope laws (issue 13 item 2): what one gain set per speed does on a downhill
(`./tslip-vp schedule slope --vp vp_b`).

A downhill of dy per step brings m g |dy| at every step. With `slope_estimate: consecutive`
the controller answers the first change of a downhill as a drop (the step offsets) and, from
the second on, as a slope s: the leg damping, the touch-down angle and the apex laws' gains
are then functions of s; a single or double drop never sees s != 0, so nothing here changes
what a set does for drops (tested, bit for bit).

What the physics fixes and what is chosen:
- The shape of the damping and touch-down-angle laws: fitted through the library's periodic
  downhill gaits (config/gaits.yaml; `damping_law`, `theta_td_slope_law` of the design
  module, gait/schedule_design.py). Those gaits sit at the damping limit (their stance ends by 98 % of the step): in
  the first steps of a downhill, when the robot carries more energy than the gait, the same
  damping ends the stance early or pitches the trunk over (results/README.md, "Downhill with
  the one schedule"). So each law is scaled per speed by one factor (`c_scale`, `td_scale`).
- `slope_gains`: each law gain k becomes k + g_k u(s) (u = 1 at 40 cm per step). The laws
  chosen for drops are linearly unstable on steep downhill gaits (VP_B at 2 m/s: closed-loop
  spectral radius 1.41-2.74 on the 20-40 cm gaits, `rho_on_gaits`).
Nine numbers per speed, chosen by CMA-ES (seeded) on training downhill runs only: 15, 25, 35
and 42.5 cm per step from apex 3 at each tabulated speed, the tuner's objective
(distribution.score_run) with 300 steps held. Judged on the paper's 16 downhill cases (10-40
cm per step, 2-5 m/s, the criteria of `reproduce`), a held-out set and a wider grid
(`judge`), none of which the search ran.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..core.params import LAW_GAINS, SimParams
from .distribution import Sample
from .library import gait_key, load_library
from .schedule import SCHEDULE_FILE, GainSet, Schedule, gait_at, load_schedule, save_schedule
from .schedule_design import RECIPES, damping_law, theta_td_slope_law

WINDOW = RECIPES["vp_b"].window     # VP_B's slope_window: 3 chosen on the training runs (1/2/3/5)

SLOPE_PARTS = ("slope_gains", "leg_damping_offset", "theta_td_slope_offset")
TRAIN_GRADES = (0.15, 0.25, 0.35, 0.425)     # m per step: none of the paper's 10/20/30/40
TRAIN_START = 3                               # apex of the first change (the paper's i_SD)
TRAIN_HOLD = 300                              # steps held after the recovery window
POPSIZE = 10
SEED = 1
# the paper's downhill cases (judge set), a held-out set (speeds, grades, start apexes none
# of the training runs have) and a wide grid (2-5 m/s by 0.25, 5-45 cm by 5, apex 1/4/9)
HELD_OUT = ((2.25, 0.12, 5), (2.25, 0.33, 2), (2.75, 0.27, 9), (2.75, 0.38, 4),
            (3.25, 0.18, 7), (3.25, 0.42, 3), (3.75, 0.23, 11), (3.75, 0.37, 6),
            (4.25, 0.13, 8), (4.25, 0.31, 4), (4.75, 0.22, 5), (4.75, 0.39, 10),
            (2.0, 0.27, 7), (3.0, 0.33, 12), (4.0, 0.17, 2), (5.0, 0.28, 9))
WIDE = tuple((2.0 + 0.25 * i, round(0.05 * j, 2), (1, 4, 9)[(i + j) % 3])
             for i in range(13) for j in range(1, 10))


# -- the laws ------------------------------------------------------------------------------
def gait_laws(vp: str, speed: float, lib=None) -> Dict[str, Tuple[float, float, float]]:
    """The damping and touch-down-angle slope laws fitted through the library's downhill
    gaits at this speed (zero where it has none)."""
    return {"leg_damping_offset": damping_law(vp, speed, lib),
            "theta_td_slope_offset": theta_td_slope_law(vp, speed, lib)}


def with_slope_laws(gs: GainSet, x: Sequence[float], laws: Dict[str, tuple]) -> GainSet:
    """gs with the slope laws of x = (7 slope gains, log c_scale, td_scale) on the gaits'
    laws `laws`; every other part of gs as it was."""
    x = [float(v) for v in x]
    f = dict(gs.functions)
    f["leg_damping_offset"] = tuple(math.exp(x[7]) * v for v in laws["leg_damping_offset"])
    f["theta_td_slope_offset"] = tuple(x[8] * v for v in laws["theta_td_slope_offset"])
    return dataclasses.replace(gs, functions=f, slope_gains=tuple(x[:7]))


def drop_part(gs: GainSet) -> dict:
    """What a set does for drops (everything but its slope laws): the key of a design."""
    d = gs.as_dict()
    for k in SLOPE_PARTS:
        d.pop(k, None)
    return d


def rho_on_gaits(gs: GainSet, vp: str, lib=None) -> Dict[float, float]:
    """Closed-loop spectral radius (gait/linear.py) of the set's laws, at the slope gains of
    each grade, on the library's downhill gaits at its speed (0: the level gait)."""
    from .cases import on_gait
    from .linear import linearise, spectral_radius
    from .tuner import gait_of
    from ..core.params import slope_fraction
    lib = load_library() if lib is None else lib
    out = {}
    for rec in sorted((r for r in lib.values() if isinstance(r, dict) and r.get("vp_type") == vp
                       and r.get("speed") == gs.speed and "initial" in r),
                      key=lambda r: -r["drop"]):
        u = slope_fraction(rec["drop"])
        laws = {k: gs.gains[k] + g * u for k, g in zip(LAW_GAINS, gs.slope_gains)}
        laws["k_r"] = max(0.0, laws["k_r"])
        cp = on_gait(gs.params(vp, 1, "consecutive"), lib[gait_key(vp, gs.speed)])
        cp = dataclasses.replace(cp, **laws)
        out[round(-rec["drop"], 3) + 0.0] = spectral_radius(linearise(gait_of(rec), SimParams()), cp)
    return out


# -- the search ----------------------------------------------------------------------------
def training_runs(grades: Sequence[float] = TRAIN_GRADES, start: int = TRAIN_START) -> List[Sample]:
    return [Sample("downhill", start, (float(h),)) for h in grades]


def tune_speed(vp: str, gs: GainSet, gait: dict, generations: int = 30, popsize: int = POPSIZE,
               seed: int = SEED, window: int = WINDOW, pool=None, workers: int = 1,
               laws=None, log=print) -> dict:
    """CMA-ES on the nine slope numbers of one set over the training runs (schedule_tune's
    objective). Stops after `generations`, or from generation 12 on once every training run
    recovers with a mean cost below 0.5 (the tracking term of a recovered run)."""
    import cma
    from .schedule_tune import evaluate_sets
    laws = gait_laws(vp, gs.speed) if laws is None else laws
    samples = training_runs()
    # scale: the law gains' own size; log c_scale and td_scale of order 1
    scale = np.array([abs(gs.gains[k]) + 0.02 for k in LAW_GAINS] + [0.3, 0.5])
    x0 = np.r_[np.zeros(7), 0.0, 1.0]
    t0 = time.time()

    def costs(X):
        sets = [with_slope_laws(gs, np.asarray(x) * scale, laws) for x in X]
        return evaluate_sets(sets, vp, gait, samples, window, TRAIN_HOLD, workers=workers,
                             pool=pool, estimate="consecutive")
    start = costs([x0 / scale])[0]
    best = {"cost": start["cost"], "recovered": start["recovered"], "x": x0}
    es = cma.CMAEvolutionStrategy(x0 / scale, 0.5, {"seed": seed, "popsize": popsize,
                                                     "verbose": -9, "maxiter": generations})
    gen = 0
    while not es.stop():
        X = es.ask()
        ev = costs(X)
        es.tell(X, [e["cost"] for e in ev])
        gen += 1
        k = int(np.argmin([e["cost"] for e in ev]))
        if ev[k]["cost"] < best["cost"]:
            best = {"cost": ev[k]["cost"], "recovered": ev[k]["recovered"],
                    "x": np.asarray(X[k]) * scale}
        log(f"  {vp} {gs.speed:g} m/s generation {gen}: best cost {best['cost']:.2f}, "
            f"{best['recovered']}/{len(samples)} training runs recovered ({time.time() - t0:.0f} s)")
        if gen >= 12 and best["recovered"] == len(samples) and best["cost"] < 0.5:
            break
    x = [float(v) for v in best["x"]]
    return {"speed": gs.speed, "x": x, "c_scale": math.exp(x[7]), "td_scale": x[8],
            "cost": best["cost"], "recovered": best["recovered"], "n": len(samples),
            "start_cost": start["cost"], "start_recovered": start["recovered"],
            "generations": gen, "wall_s": time.time() - t0}


def design_slope_laws(path=SCHEDULE_FILE, vp: str = "vp_b", out=None, generations: int = 30,
                      workers: int = 1, scheduler: Optional[str] = None, seed: int = SEED,
                      runs_dir=None, progress=print) -> Schedule:
    """The slope laws of every set of `vp` in the schedule `path` tuned (the rest of each set
    as it is) and written to `out` (default: `path`), slope_window WINDOW; provenance in
    tuning.<vp>.slope_laws. A finished speed is kept as JSON (runs/slope_design/, keyed by
    the set's drop part: a set designed anew is tuned anew) and read back."""
    from .parallel import Workers
    from .tuner import ROOT
    sched = load_schedule(path)
    runs = Path(runs_dir or ROOT / "runs" / "slope_design")
    runs.mkdir(parents=True, exist_ok=True)
    lib = load_library()
    rows, sets = [], []
    t0 = time.time()
    with Workers(workers, scheduler) as pool:
        for gs in sched.sets[vp]:
            key = hashlib.sha256(json.dumps([drop_part(gs), TRAIN_GRADES, TRAIN_HOLD, WINDOW,
                                             generations, seed], sort_keys=True).encode()
                                 ).hexdigest()[:16]
            done = runs / f"{vp}_{gs.speed:g}_{key}.json"
            if done.exists():
                r = json.loads(done.read_text())
                progress(f"{vp} {gs.speed:g} m/s: read back from {done}")
            else:
                r = tune_speed(vp, gs, gait_at(vp, gs.speed, lib), generations, seed=seed,
                               pool=pool, laws=gait_laws(vp, gs.speed, lib), log=progress)
                tmp = done.with_name(done.name + ".tmp")
                tmp.write_text(json.dumps(r) + "\n")
                tmp.replace(done)
            new = with_slope_laws(gs, r["x"], gait_laws(vp, gs.speed, lib))
            r["rho_on_gaits"] = {f"{100 * h:g}": v for h, v in rho_on_gaits(new, vp, lib).items()}
            rows.append(r)
            sets.append(new)
            progress(f"{vp} {gs.speed:g} m/s: training {r['start_recovered']}/{r['n']} -> "
                     f"{r['recovered']}/{r['n']} recovered; c x{r['c_scale']:.2f}, theta_td "
                     f"x{r['td_scale']:.2f}; rho on the gaits " +
                     " ".join(f"{k} cm {v:.2f}" for k, v in r["rho_on_gaits"].items()))
    tuning = dict(sched.tuning)
    prov = dict(sched.provenance(vp))
    prov["slope_laws"] = {
        "tool": "tslip_vp.gait.slope_design (./tslip-vp schedule slope): slope_gains and the "
                "scales of the downhill gaits' damping and touch-down-angle laws, CMA-ES on "
                "training downhill runs; every other part of the sets kept",
        "training": {"grades_m": list(TRAIN_GRADES), "start": TRAIN_START, "hold": TRAIN_HOLD},
        "slope_window": WINDOW, "seed": seed, "popsize": POPSIZE, "generations": generations,
        "per_speed": [{k: r[k] for k in ("speed", "c_scale", "td_scale", "cost", "recovered",
                                         "n", "start_cost", "start_recovered", "generations",
                                         "wall_s", "rho_on_gaits")} for r in rows],
        "wall_s": time.time() - t0}
    tuning[vp] = prov
    new = Schedule({**sched.sets, vp: tuple(sets)}, {**sched.slope_window, vp: WINDOW}, tuning,
                   {**sched.slope_estimate, vp: "consecutive"}, dict(sched.offsets_between))
    save_schedule(new, out or path, header=header_of(path))
    return new


def header_of(path) -> str:
    """The comment lines a schedule file starts with (kept when its slope laws are rewritten)."""
    lines = []
    for line in Path(path).read_text().splitlines():
        if not line.startswith("#"):
            break
        lines.append(line)
    return "\n".join(lines) + "\n" if lines else ""


# -- the judgement -------------------------------------------------------------------------
def paper_cases(schedule: Schedule) -> List[dict]:
    """The paper's 16 VP_B downhill cases with the schedule, judged as `reproduce` judges
    them (cases.outcome against the case's downhill gait)."""
    from ..core.batch import simulate
    from .cases import I_SD, downhill_cases, outcome, schedule_scenario, target_record
    from .distribution import FELL
    lib = load_library()
    cases = downhill_cases()
    fields = ["apex_x_dot", "mean_theta_step", "valid", "leg_damping", "duty_factor",
              "peak_grf_y_bw"]
    b = simulate([schedule_scenario(c, lib, schedule) for c in cases], fields=fields)
    rows = []
    for j, c in enumerate(cases):
        r = b.rows[j, :b.n_rows[j]]
        ok = r[r[:, 2] > 0.5]
        status = b.summaries[j].status
        o = outcome(c, ok[:, 0], ok[:, 1], status in FELL, status, target_record(c, lib))
        rows.append({"set": "paper", "case": c.name, "speed": c.speed, "drop": c.height,
                     "start": I_SD, "recovered": o.recovered, "status": o.status,
                     "steps_run": o.steps_run, "worst_late": o.worst_late,
                     "c_end": float(ok[-1, 3]), "duty_end": float(ok[-1, 4]),
                     "peak_grf_end": float(ok[-1, 5])})
    return rows


def runs_judged(schedule: Schedule, name: str, specs, workers: int = 1,
                scheduler: Optional[str] = None) -> List[dict]:
    """Downhill runs (speed, m per step, start apex) from the level gait, 500 steps held
    (distribution.score_run against the level gait: the downhill gaits keep its speed and
    mean pitch)."""
    from .cases import HOLD_FOR
    from .schedule_tune import evaluate_sets
    vp, rows = "vp_b", []
    for v in sorted({s[0] for s in specs}):
        mine = [s for s in specs if s[0] == v]
        ev = evaluate_sets([schedule.gain_set(vp, v)], vp, gait_at(vp, v),
                           [Sample("downhill", s[2], (s[1],)) for s in mine],
                           schedule.slope_window[vp], HOLD_FOR, workers=workers,
                           scheduler=scheduler, estimate=schedule.slope_estimate.get(vp, "mean"))[0]
        for s, sc in zip(mine, ev["scores"]):
            rows.append({"set": name, "speed": v, "drop": s[1], "start": s[2],
                         "recovered": bool(sc.recovered), "fell": bool(sc.fell)})
    return rows


def judge(schedule: Schedule, workers: int = 1, scheduler: Optional[str] = None) -> List[dict]:
    """Training runs (4 grades at 2/3/4/5 m/s and 15/25/35 cm at 2.5/3.5/4.5 m/s), the
    paper's cases, the held-out set and the wide grid."""
    train = [(v, h, TRAIN_START) for v in schedule.speeds("vp_b") for h in TRAIN_GRADES] + \
        [(v, h, TRAIN_START) for v in (2.5, 3.5, 4.5) for h in TRAIN_GRADES[:3]]
    kw = {"workers": workers, "scheduler": scheduler}
    return (runs_judged(schedule, "training", train, **kw) + paper_cases(schedule)
            + runs_judged(schedule, "held-out", HELD_OUT, **kw)
            + runs_judged(schedule, "wide", WIDE, **kw))


def judgement_markdown(rows: Sequence[dict], meta: dict) -> str:
    names = {"training": "training runs (what the search ran)",
             "paper": "the paper's 16 downhill cases (judge set)",
             "held-out": "held-out (speeds, grades, start apexes of no training run)",
             "wide": "wide grid, 2-5 m/s by 0.25, 5-45 cm per step by 5, apex 1/4/9"}
    out = [f"# VP_B downhill with the one schedule ({meta['schedule']})", "",
           f"{meta['what']}", "", "| set | recovered | fell | failed runs |", "|---|---|---|---|"]
    for k, text in names.items():
        mine = [r for r in rows if r["set"] == k]
        if not mine:
            continue
        fell = sum(1 for r in mine if r.get("fell") or r.get("status") in ("fall", "damping_limit"))
        bad = [f"{r['speed']:g} m/s {100 * r['drop']:g} cm" for r in mine if not r["recovered"]]
        out.append(f"| {text} | {sum(r['recovered'] for r in mine)}/{len(mine)} | {fell} | "
                   f"{', '.join(bad) or '-'} |")
    wide = [r for r in rows if r["set"] == "wide"]
    if wide:
        in_range = [r for r in wide if r["drop"] <= 0.4 + 1e-9]
        out += ["", f"Wide grid 5-40 cm: {sum(r['recovered'] for r in in_range)}/{len(in_range)}; "
                f"45 cm: {sum(r['recovered'] for r in wide if r['drop'] > 0.4 + 1e-9)}/"
                f"{sum(1 for r in wide if r['drop'] > 0.4 + 1e-9)}."]
    paper = [r for r in rows if r["set"] == "paper"]
    if paper:
        out += ["", "| paper case | outcome | worst error late (1 = bound) | c at the end [N s/m^2] "
                "| duty factor | peak GRF [BW] |", "|---|---|---|---|---|---|"]
        for r in paper:
            out.append(f"| {r['case']} | {'recovered' if r['recovered'] else r['status']} | "
                       f"{r['worst_late']:.2f} | {r['c_end']:.0f} | {r['duty_end']:.3f} | "
                       f"{r['peak_grf_end']:.2f} |")
    out += ["", f"{meta['wall_s']:.0f} s, {meta['workers']}."]
    return "\n".join(out) + "\n"
