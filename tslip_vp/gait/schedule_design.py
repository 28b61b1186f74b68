"""The gain schedule by design (issue 13): one module, one recipe per VP type
(`./tslip-vp schedule design --vp vp_a vp_b`).

A drop of h perceived at apex i brings m g h of energy and a longer flight; a downhill of
dy per step brings m g |dy| at every step. The parts of a gain set that answer this follow
from the physics, not from a blind search over terrains; what is left (the apex laws'
seven gains) is chosen on a training draw. Per VP type a `Recipe` says how:

1. **Slope laws** (the `slope` mode; VP_B 'consecutive', VP_A 'off': the paper finds VP_A
   downhill unstable): the leg damping and touch-down angle of the library's periodic
   downhill gaits (config/gaits.yaml, 10-40 cm per step) minus the level gait's, fitted as
   functions of the slope estimate s (`leg_damping_offset`, `theta_td_slope_offset`;
   CONVENTIONS.md "Leg damping"). A slope's energy comes every step: the slope laws.
2. **Drop-step offsets, deadbeat.** A drop's energy comes once: the drop's own step has
   four free commands (theta'_td, r'_vp, theta'_vp and its damping c',
   `leg_damping_drop_offset`) and the gait is back when four numbers are (apex height
   above the new ground, speed, pitch, pitch rate at apex i+1). So for each drop height on
   a grid a 4x4 root finding on the engine (one drop step per evaluation, the slope laws
   on) gives them, by continuation in the drop (one smooth branch); they are fitted by the
   schedule's form a1 u + a2 u|u| + a3 u^3 (u = h / 0.4 m) in least squares.
   Why the damping: without it (VP_B's earlier design, offsets that settle speed and pitch
   only) the drop's energy stays in the gait as apex height for ~20 steps; a second drop
   in that window meets a gait off its fixed point (results/schedule/README.md).
3. **The law gains**: each shipped step-down case file's (and, with the consecutive slope
   estimate, each downhill case file's) at that speed, with its own designed offsets,
   scored on the training draw (distribution.py, the tuner's hold; the recipe's `errors`
   misperceive the first drop by that much); the best one (the most terrains recovered,
   then the lowest mean cost) and, with `generations` > 0,
   CMA-ES over its law gains (each member with its own designed offsets). The held-out
   draw, heights, apexes and the speeds between are for judging only.

Between the tabulated speeds the schedule interpolates the gains; with `offsets_between:
design` (both recipes) the offsets are designed again on the gait at that speed with the
interpolated law gains and slope laws (`offsets_at`: the deadbeat offsets are not linear
in the speed; interpolated, they leave 1-2.5 tolerances of apex error at 30-40 cm between
2 and 3 m/s for VP_B, designed 0.1-0.5).

Finished speeds are kept as JSON (runs/schedule_design/<vp>/<slope>/<speed>.json: data
only) with the design's inputs, and read back only when those match, so a killed run
resumes there. The solved tables go to results/schedule/<vp>_design.json, the provenance
to the schedule file's tuning.<vp>; the other VP type's section is kept whole.
Deterministic: no random numbers but the seeded draw and CMA-ES; the runs are Engine runs
(batch.simulate's, bit for bit).
"""
from __future__ import annotations

import dataclasses
import json
import math
import platform
import time
from functools import partial
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..core.batch import simulate
from ..core.engine import Engine, Scenario
from ..core.params import OFFSET_DROP_SCALE, ApexState, ControllerParams, ModelParams, SimParams
from ..core.terrain import Terrain
from .cases import on_gait
from .distribution import TRAIN_HOLD, Distribution
from .library import gait_key, load_library
from .schedule import (FUNCTIONS, LAW_GAINS, SCHEDULE_FILE, GainSet, Schedule, ScheduleError,
                       load_schedule, save_schedule)

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results" / "schedule"
RUNS_DIR = ROOT / "runs" / "schedule_design"
SEED = 1
HEADER = ("# The gain schedule (tslip_vp.gait.schedule): one gain set per VP type and speed\n"
          "# serving every ground drop; between the speeds the gains are interpolated.\n"
          "# Made by ./tslip-vp schedule design --vp vp_a vp_b (gait/schedule_design.py); each\n"
          "# VP section's provenance is tuning.<vp>, its solved tables results/schedule/<vp>_design.json.\n"
          "# VP_A: deadbeat drop-step offsets (the damping one of them), law gains tuned on a\n"
          "# training draw; between its speeds the offsets are designed again (offsets_between:\n"
          "# design). VP_B: the same deadbeat drop steps with the drop's own damping; on a slope\n"
          "# the damping and touch-down angle laws of the downhill gaits and slope_gains (slope laws).\n"
          "# The default scenario (config/default.yaml, ./tslip-vp schedule default) is this file's\n"
          "# run. Use: ./tslip-vp robustness --gains <this file>, ./tslip-vp schedule\n"
          "# scenario, ./tslip-vp schedule validate.\n")


# -- the offset functions' form ----------------------------------------------------------------
def basis(u) -> np.ndarray:
    u = np.asarray(u, dtype=float)
    return np.c_[u, u * np.abs(u), u ** 3]


def fit_function(drops: Sequence[float], values: Sequence[float],
                 weights: Optional[Sequence[float]] = None) -> Tuple[float, float, float]:
    """Least-squares a1, a2, a3 of a1 u + a2 u|u| + a3 u^3 (u = drop / 0.4 m) through
    (drop, value) points."""
    u = np.asarray(drops, dtype=float) / OFFSET_DROP_SCALE
    w = np.ones(len(u)) if weights is None else np.asarray(weights, dtype=float)
    a, *_ = np.linalg.lstsq(basis(u) * w[:, None], np.asarray(values) * w, rcond=None)
    return tuple(float(x) for x in a)


def fit_table(drops: Sequence[float], table: np.ndarray, names: Sequence[str],
              weights: Optional[Sequence[float]] = None
              ) -> Tuple[Dict[str, Tuple[float, float, float]], Dict[str, float]]:
    """The functions through a solved table (rows: drops, columns: `names`) and the largest
    |fit - solution| of each over the table."""
    u = np.asarray(drops, dtype=float) / OFFSET_DROP_SCALE
    coef, err = {}, {}
    for k, name in enumerate(names):
        coef[name] = fit_function(drops, table[:, k], weights)
        err[name] = float(np.abs(basis(u) @ np.array(coef[name]) - table[:, k]).max())
    return coef, err


# -- 1. the slope laws: damping and touch-down angle from the downhill gaits (downhill4) -------
def downhill_change(vp: str, speed: float, field: str,
                    lib: Optional[dict] = None) -> List[Tuple[float, float]]:
    """(drop per step, field_downhill - field_level) of the library's periodic downhill gaits
    (field: "c", the leg damping, or "theta_td")."""
    lib = load_library() if lib is None else lib
    level = lib[gait_key(vp, speed)][field]
    return sorted((-r["drop"], r[field] - level) for r in lib.values()
                  if isinstance(r, dict) and r.get("vp_type") == vp and r.get("speed") == speed
                  and r.get("drop", 0.0) < 0.0 and field in r)


def downhill_damping(vp: str, speed: float, lib: Optional[dict] = None) -> List[Tuple[float, float]]:
    """(drop per step, c_downhill - c_level) of the library's periodic downhill gaits."""
    return downhill_change(vp, speed, "c", lib)


def _slope_law(vp: str, speed: float, field: str, lib: Optional[dict]) -> Tuple[float, float, float]:
    pts = downhill_change(vp, speed, field, lib)
    if not pts:
        return (0.0, 0.0, 0.0)
    return fit_function([p[0] for p in pts], [p[1] for p in pts])


def damping_law(vp: str, speed: float, lib: Optional[dict] = None) -> Tuple[float, float, float]:
    """leg_damping_offset's coefficients through the downhill gaits' damping."""
    return _slope_law(vp, speed, "c", lib)


def theta_td_slope_law(vp: str, speed: float, lib: Optional[dict] = None) -> Tuple[float, float, float]:
    """theta_td_slope_offset's coefficients through the downhill gaits' touch-down angles
    (the angle a periodic downhill gait has; eq. 3's integrator would reach it only slowly)."""
    return _slope_law(vp, speed, "theta_td", lib)


# the slope modes: 'consecutive' (damping and touch-down angle of the downhill gaits on the
# consecutive-change slope estimate: a single drop gets neither), 'mean' (the damping on the
# mean of the perceived changes: a single drop gets it for slope_window steps), 'off' (the
# level damping, no slope law)
SLOPES = ("consecutive", "mean", "off")


def estimator(slope: str) -> str:
    """The controller's slope_estimate for a design's slope mode."""
    if slope not in SLOPES:
        raise ValueError(f"slope {slope!r} is not one of {', '.join(SLOPES)}")
    return "consecutive" if slope == "consecutive" else "mean"


SLOPE_LAWS = ("leg_damping_offset", "theta_td_slope_offset")


def slope_laws(vp: str, speed: float, slope: str, lib: Optional[dict] = None) -> Dict[str, tuple]:
    """The functions a slope mode fixes before the drop-step design."""
    fc = damping_law(vp, speed, lib) if slope in ("consecutive", "mean") else (0.0, 0.0, 0.0)
    ftd = theta_td_slope_law(vp, speed, lib) if slope == "consecutive" else (0.0, 0.0, 0.0)
    return {"leg_damping_offset": fc, "theta_td_slope_offset": ftd}


# -- 2. drop-step offsets, deadbeat on the next apex --------------------------------------------------
# the four commands of the drop step; its damping is the drop's own function (the slope
# laws' leg_damping_offset answers a slope, not a drop)
UNKNOWNS = ("theta_td_offset", "r_vp_offset", "theta_vp_offset", "leg_damping_drop_offset")
X_SCALE = np.array([0.05, 0.05, 0.05, 1000.0])        # one solver unit of each unknown
# the residual: apex i+1 back on the gait, each term 1 at a tolerance-sized error
TOL_HEIGHT, TOL_SPEED, TOL_PITCH, TOL_RATE = 0.01, 0.01, math.radians(1.0), 0.1


def _controller(gs: GainSet, vp: str, gait: dict, window: int,
                estimate: str = "consecutive") -> ControllerParams:
    return on_gait(gs.params(vp, window, estimate), gait)


def deadbeat_base(vp: str, gs: GainSet, gait: dict, slope: Optional[str] = None,
                  lib: Optional[dict] = None, keep_slope_laws: bool = False) -> ControllerParams:
    """The controller a deadbeat table is solved with: gs's law gains on the gait, the slope
    mode's laws (slope_laws through the downhill gaits at the gait's speed, or gs's own with
    keep_slope_laws: a speed between the library's), the recipe's window, no step offsets."""
    rc, slope = recipe(vp, slope)
    laws = ({n: gs.functions[n] for n in SLOPE_LAWS} if keep_slope_laws
            else slope_laws(vp, gait["speed"], slope, lib))
    funcs = {**{n: (0.0, 0.0, 0.0) for n in FUNCTIONS}, **laws}
    return _controller(GainSet(float(gait["speed"]), dict(gs.gains), funcs, gs.slope_gains), vp,
                       gait, rc.window, estimator(slope))


def drop_step(base: ControllerParams, gait: dict, h: float, values: Sequence[float],
              n_steps: int = 3, unknowns: Sequence[str] = UNKNOWNS):
    """The run from the gait's apex with a drop of h at apex 1 whose step gets the offset
    `values` (`unknowns` order): proportional functions through their value at h."""
    u = h / OFFSET_DROP_SCALE
    cp = dataclasses.replace(base, **{k: (float(x) / u, 0.0, 0.0)
                                      for k, x in zip(unknowns, values)})
    sc = Scenario(model=ModelParams(c=gait["c"]), sim=SimParams(),
                  terrain=Terrain(kind="sequence", heights=(0.0, -h)),
                  initial=ApexState(**gait["initial"]), controller=cp, n_steps=n_steps)
    return Engine(sc).run()


def deadbeat_residual(values, base, gait, h, height, unknowns=UNKNOWNS) -> np.ndarray:
    """Apex 2 (after the drop step) minus the gait's apex, in tolerances; a fall or an
    invalid step is a large residual the solver steps back from."""
    rs = drop_step(base, gait, h, np.asarray(values) * X_SCALE, unknowns=unknowns)
    a = gait["initial"]
    if len(rs) < 3 or not rs[2].valid:
        return np.full(4, 100.0)
    r = rs[2]
    return np.array([(r.apex_height - height) / TOL_HEIGHT,
                     (r.apex_x_dot - gait["speed"]) / (TOL_SPEED * gait["speed"]),
                     (r.apex_theta - a["theta"]) / TOL_PITCH,
                     (r.apex_theta_dot - a["theta_dot"]) / TOL_RATE])


def deadbeat_table(base: ControllerParams, gait: dict, heights: Sequence[float],
                   unknowns: Sequence[str] = UNKNOWNS) -> Tuple[np.ndarray, List[float]]:
    """The offsets that put apex i+1 back on the gait, per height (continuation from the
    smaller drop); each height's residual norm."""
    from scipy.optimize import least_squares
    height = drop_step(base, gait, 0.1, np.zeros(4), n_steps=1, unknowns=unknowns)[0].apex_height
    x, out, res = np.zeros(4), [], []
    for h in heights:
        sol = least_squares(deadbeat_residual, x, args=(base, gait, h, height, unknowns),
                            diff_step=1e-4, xtol=1e-12, ftol=1e-12)
        x = sol.x
        res.append(float(np.linalg.norm(sol.fun)))
        out.append(x * X_SCALE)
    return np.array(out), res


# -- the recipes ----------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Recipe:
    """How one VP type's section is designed (module docstring)."""
    slope: str                        # the default slope mode (SLOPES)
    slopes: Tuple[str, ...]           # the slope modes it takes
    window: int                       # slope_window of the damping law
    drops: Tuple[float, ...]          # the design grid of drop heights [m]
    distribution: Distribution        # the training draw
    errors: Tuple[float, ...]         # the training draw's first drop perceived off by [m]
    between: str                      # offsets_between: 'interpolate' | 'design'
    generations: int                  # CMA-ES generations over the law gains (0: none)
    popsize: int


RECIPES = {
    # the fit covers the 45 cm reported alone; the training draw misperceives the first
    # drop by +-2 cm (an offset a little off, as the fit's residual, another apex's tick
    # phase or the interpolation between speeds make it, must still recover); no downhill
    "vp_a": Recipe("off", ("off",), 1, tuple(round(0.025 * k, 4) for k in range(1, 20)),
                   Distribution(counts=(("single", 12), ("double", 4), ("downhill", 0))),
                   (0.0, -0.02, 0.02), "design", 12, 8),
    # the slope laws on the consecutive estimate (a drop is the deadbeat offsets', a slope the
    # slope laws'); laws chosen among the step-down and downhill case files' (no CMA-ES);
    # window 3: what the slope laws were chosen with (gait/slope_design.py); a single or
    # double drop never sees the slope estimate under 'consecutive', whatever the window
    "vp_b": Recipe("consecutive", ("consecutive", "mean", "off"), 3,
                   tuple(round(0.025 * k, 3) for k in range(1, 19)), Distribution(),
                   (0.0,), "design", 0, 8),
}


def recipe(vp: str, slope: Optional[str] = None) -> Tuple[Recipe, str]:
    """vp's recipe and the slope mode (default the recipe's); a clear error for a mode the
    VP type does not take."""
    if vp not in RECIPES:
        raise ValueError(f"no design recipe for {vp!r} (one of {', '.join(RECIPES)})")
    r = RECIPES[vp]
    slope = r.slope if slope is None else slope
    if slope not in r.slopes:
        raise ValueError(f"{vp}'s design takes --slope {' or '.join(r.slopes)}, not {slope!r}")
    return r, slope


@dataclasses.dataclass(frozen=True)
class Design:
    """One gain set's designed offsets: the set, its solved table and the fit."""
    gain_set: GainSet
    heights: Tuple[float, ...]
    table: np.ndarray                   # [len(heights), len(UNKNOWNS)]
    residual: Tuple[float, ...]         # per height: the deadbeat residual's norm
    fit_error: Dict[str, float]         # largest |fit - table| over the grid
    wall_s: float

    @property
    def solve_residual(self) -> float:
        return max(self.residual)

    @property
    def coefficients(self) -> Dict[str, Tuple[float, float, float]]:
        return {k: self.gain_set.functions[k] for k in UNKNOWNS}

    def record(self) -> dict:
        """The solved table as data (full precision: the fit is recomputed from it)."""
        return {"heights": list(self.heights),
                **{k: [float(v) for v in self.table[:, j]] for j, k in enumerate(UNKNOWNS)},
                "residual": [float(v) for v in self.residual],
                "largest_residual": self.solve_residual}


def design_offsets(vp: str, gs: GainSet, gait: dict, slope: Optional[str] = None,
                   lib: Optional[dict] = None, drops: Optional[Sequence[float]] = None,
                   log=None, keep_slope_laws: bool = False) -> Design:
    """gs's law gains with the recipe's slope laws (gs's own with keep_slope_laws) and the
    drop-step offsets designed on `gait`: the deadbeat table over the drops, fitted."""
    t0 = time.time()
    rc, slope = recipe(vp, slope)
    drops = rc.drops if drops is None else tuple(drops)
    base = deadbeat_base(vp, gs, gait, slope, lib, keep_slope_laws)
    table, res = deadbeat_table(base, gait, drops)
    coef, err = fit_table(drops, table, UNKNOWNS)
    funcs = {**{n: tuple(getattr(base, n)) for n in FUNCTIONS}, **coef}
    out = GainSet(float(gs.speed), {k: float(gs.gains[k]) for k in LAW_GAINS}, funcs, gs.slope_gains)
    return Design(out, drops, table, tuple(res), err, time.time() - t0)


# -- scoring on the training draw ---------------------------------------------------------------------
def _misperceiving(steps, shifts, b, sc, obs):
    from .robustness import MisperceivingController
    return MisperceivingController(sc.controller, sc.model.d_hip, obs, sc.model.c,
                                   steps[b], shifts[b])


def evaluate(gs: GainSet, vp: str, gait: dict, samples, window: int, estimate: str,
             errors: Sequence[float] = (0.0,), hold: int = TRAIN_HOLD) -> dict:
    """A gain set on every training terrain, its first drop perceived off by each error
    (core.batch.simulate, in this process): the mean cost, recovered and fallen counts
    (by error and by terrain kind)."""
    from .distribution import score_run, stop_rule
    from .schedule_tune import scenarios_for
    scs = scenarios_for([gs], vp, gait, samples, window, hold, estimate)
    runs = [(e, smp, sc) for e in errors for smp, sc in zip(samples, scs)]
    out = simulate([sc for _, _, sc in runs], fields=["apex_x_dot", "mean_theta_step", "valid"],
                   stop=stop_rule(samples, gait["speed"], gait["mean_theta_step"]),
                   controller=partial(_misperceiving, [smp.step for _, smp, _ in runs],
                                      [-e for e, _, _ in runs]))
    scores = []
    for b, (e, smp, _) in enumerate(runs):
        rows = out.rows[b, :out.n_rows[b]]
        scores.append(score_run(smp, hold, gait["speed"], gait["mean_theta_step"], rows[:, 0],
                                rows[:, 1], rows[:, 2] > 0.5, out.summaries[b].status))
    by_error = {float(e): sum(s.recovered for (ee, _, _), s in zip(runs, scores) if ee == e)
                for e in errors}
    kinds: Dict[str, List[int]] = {}
    for (_, smp, _), s in zip(runs, scores):
        k = kinds.setdefault(smp.kind, [0, 0, 0])
        k[0] += int(s.recovered)
        k[1] += int(s.fell)
        k[2] += 1
    return {"cost": float(np.mean([s.cost for s in scores])),
            "recovered": sum(s.recovered for s in scores), "fell": sum(s.fell for s in scores),
            "n": len(scores), "recovered_by_error": by_error, "kinds": kinds}


# -- the law gains --------------------------------------------------------------------------------------
def candidates(vp: str, speed: float, cases_dir=None, downhill: bool = False
               ) -> Dict[str, Dict[str, float]]:
    """The apex laws' gains to design from: each shipped step-down case file's at this speed
    and, with `downhill`, each downhill case file's (their offsets are not used)."""
    from ..config import load_scenario
    from .tuner import CASES_DIR
    out = {}
    kinds = ("sd", "dh") if downhill else ("sd",)
    files = [p for k in kinds
             for p in sorted(Path(cases_dir or CASES_DIR).glob(f"{k}_{vp}_{speed:.0f}ms_*cm.yaml"))]
    for p in files:
        sc = load_scenario(p)
        out[p.stem] = {k: float(getattr(sc.controller, k)) for k in LAW_GAINS}
    return out


def member_cost(u, vp: str, slope: str, gait: dict, samples, start: GainSet):
    """One CMA-ES member: its law gains (search units), its own designed offsets, its
    training score (cost, recovered, fell, error)."""
    from .tuner import SCALE
    gains = dict(start.gains, **{k: float(x) * SCALE[k] for k, x in zip(LAW_GAINS, u)})
    gains["k_r"] = abs(gains["k_r"])                                   # eq. 4a: k_r >= 0
    rc, slope = recipe(vp, slope)
    try:
        d = design_offsets(vp, dataclasses.replace(start, gains=gains), gait, slope)
    except Exception as e:                                             # a gain set with no design
        return (2e4, 0, 0, f"{type(e).__name__}: {e}")
    r = evaluate(d.gain_set, vp, gait, samples, rc.window, estimator(slope), rc.errors)
    return (r["cost"], r["recovered"], r["fell"], "")


def tune_gains(vp: str, slope: str, start: GainSet, gait: dict, samples, seed: int,
               generations: int, popsize: int, checkpoint: Optional[Path], workers: int = 2,
               log=print) -> Tuple[GainSet, float, list, int]:
    """CMA-ES over eq. 3's five gains, k_r and k_theta_vp (each member with its own designed
    offsets) on the training draw with the recipe's misperceived drops; JSON checkpoints
    (resume). Returns the best law gains (start's functions), its cost, history, generations."""
    from .parallel import Workers, run_tasks
    from .tuner import SCALE, cma_search
    rc, slope = recipe(vp, slope)
    header = {"search": f"schedule_design {vp} {start.speed:g}", "names": list(LAW_GAINS),
              "samples": [s.label() for s in samples], "errors": list(rc.errors)}
    x0 = np.array([start.gains[k] / SCALE[k] for k in LAW_GAINS])
    with Workers(workers) as pool:
        def costs(pop):
            return [r[0] for r in run_tasks(member_cost, [(u, vp, slope, gait, samples, start)
                                                          for u in pop], pool=pool)]
        best, history, gens = cma_search(costs, x0, seed, popsize, generations, header,
                                         checkpoint, log=log, label=f"{vp} {start.speed:g} m/s")
    gains = {k: float(x) * SCALE[k] for k, x in zip(LAW_GAINS, best[1])}
    gains["k_r"] = abs(gains["k_r"])
    return dataclasses.replace(start, gains=gains), best[0], history, gens


# -- one speed --------------------------------------------------------------------------------------------
def design_speed(vp: str, speed: float, samples, slope: Optional[str] = None,
                 lib: Optional[dict] = None, generations: Optional[int] = None,
                 popsize: Optional[int] = None, seed: int = SEED, workers: int = 2,
                 runs_dir: Optional[Path] = None, log=print) -> dict:
    """Every candidate's laws with designed offsets, scored on the training draw `samples`;
    the best one, then (generations > 0) its law gains tuned by CMA-ES. Returns the chosen
    set (`set`), its record and the candidates'."""
    rc, slope = recipe(vp, slope)
    generations = rc.generations if generations is None else generations
    popsize = rc.popsize if popsize is None else popsize
    lib = load_library() if lib is None else lib
    gait = lib[gait_key(vp, speed)]
    window, estimate = rc.window, estimator(slope)
    t0 = time.time()
    rows = []
    for name, c in candidates(vp, speed, downhill=slope == "consecutive").items():
        zero = {n: (0.0, 0.0, 0.0) for n in FUNCTIONS}
        d = design_offsets(vp, GainSet(float(speed), dict(c), zero), gait, slope, lib)
        ev = evaluate(d.gain_set, vp, gait, samples, window, estimate, rc.errors)
        rows.append((ev["cost"], name, d, ev))
        log(f"{vp} {speed:g} m/s, laws of {name}: training {ev['recovered']}/{ev['n']} "
            f"recovered, {ev['fell']} fell ({', '.join(f'{k} {v[0]}/{v[2]}' for k, v in ev['kinds'].items())}"
            f"{', by error ' + str(ev['recovered_by_error']) if len(rc.errors) > 1 else ''}), "
            f"cost {ev['cost']:.2f}; design residual at the drops "
            f"{' '.join(f'{r:.1g}' for r in d.residual)}; fit error "
            f"{', '.join(f'{k} {v:.3g}' for k, v in d.fit_error.items())} "
            f"({d.wall_s:.1f} s design, {time.time() - t0:.0f} s)")
    # the most training terrains recovered, then the lowest mean cost: the cost weights a fall
    # 100 times an unrecovered run, so by cost alone a set that recovers 3 of 20 and falls
    # twice beats one that recovers 17 and falls 3 times (VP_B at 2 m/s, slope window 3)
    cost, name, d, ev = min(rows, key=lambda t: (-t[3]["recovered"], t[0]))
    tuned = None
    if generations > 0:
        from .schedule_tune import _search_seed
        runs = Path(runs_dir or RUNS_DIR)
        runs.mkdir(parents=True, exist_ok=True)
        start_cost = cost
        gs, tcost, history, gens = tune_gains(vp, slope, d.gain_set, gait, samples,
                                              _search_seed(seed, vp, speed), generations,
                                              popsize, runs / f"cma_{vp}_{speed:g}.json",
                                              workers, log)
        if tcost < cost:
            d = design_offsets(vp, gs, gait, slope, lib)
            ev = evaluate(d.gain_set, vp, gait, samples, window, estimate, rc.errors)
            cost, name = ev["cost"], f"{name}, tuned"
        tuned = {"generations": gens, "popsize": popsize, "history": history,
                 "start_cost": start_cost}
        log(f"{vp} {speed:g} m/s: tuned, training {ev['recovered']}/{ev['n']} recovered, "
            f"{ev['fell']} fell, cost {ev['cost']:.2f} ({time.time() - t0:.0f} s)")
    return {"vp": vp, "speed": float(speed), "set": d.gain_set.as_dict(), "laws_from": name,
            "cost": cost, "recovered": ev["recovered"], "fell": ev["fell"], "n": ev["n"],
            "kinds": ev["kinds"], "recovered_by_error": {str(k): v for k, v in ev["recovered_by_error"].items()},
            "table": d.record(), "fit_error": d.fit_error, "tuned": tuned,
            "candidates": {n: {"cost": c, "recovered": e["recovered"], "fell": e["fell"],
                               "n": e["n"]} for c, n, _, e in rows},
            "wall_s": time.time() - t0}


def _set_of(doc: dict) -> GainSet:
    return GainSet(float(doc["speed"]), {k: float(doc[k]) for k in LAW_GAINS},
                   {f: tuple(float(v) for v in doc.get(f, (0.0, 0.0, 0.0))) for f in FUNCTIONS},
                   tuple(float(v) for v in doc.get("slope_gains", (0.0,) * len(LAW_GAINS))))


# -- between the tabulated speeds ---------------------------------------------------------------------
_BETWEEN: Dict[tuple, Dict[str, tuple]] = {}


def offsets_at(vp: str, g: GainSet, slope: Optional[str] = None) -> GainSet:
    """The gain set `g` (law gains interpolated to a speed between two tabulated ones) with
    its offsets designed on the gait at that speed (schedule.gait_at: the library's or
    solved) instead of interpolated; kept per process. If the design does not solve (a
    deadbeat residual above 1e-3 tolerances), the interpolated offsets stay, with a warning."""
    import warnings
    from .schedule import gait_at
    key = (vp, slope, round(g.speed, 9), tuple(sorted(g.gains.items())))
    if key not in _BETWEEN:
        d = design_offsets(vp, g, gait_at(vp, g.speed), slope, keep_slope_laws=True)
        if d.solve_residual > 1e-3:
            warnings.warn(f"schedule: the {vp} offsets at {g.speed:g} m/s did not solve "
                          f"(residual {d.solve_residual:.1e}); interpolated offsets used")
            _BETWEEN[key] = {}
        else:
            _BETWEEN[key] = dict(d.coefficients)
    return dataclasses.replace(g, functions=dict(g.functions, **_BETWEEN[key]))


# -- the schedule section --------------------------------------------------------------------------
def _inputs(vp: str, rc: Recipe, slope: str, seed: int, generations: int, popsize: int) -> dict:
    """What a finished speed was designed from (a cached speed is read back only if these match)."""
    return {"vp": vp, "slope": slope, "seed": seed, "recipe": json.loads(json.dumps(
        dataclasses.asdict(rc))), "generations": generations, "popsize": popsize}


def design_schedule(vp: str, speeds=(2.0, 3.0, 4.0, 5.0), seed: int = SEED,
                    slope: Optional[str] = None, out=None, runs_dir=None,
                    design_file=None, generations: Optional[int] = None,
                    popsize: Optional[int] = None, workers: int = 2, progress=print) -> Schedule:
    """Design vp's section of the schedule file (`out`, default the shipped one): per speed
    design_speed on the training draw (seed, label 'train <speed>': the draw schedule_tune
    trains on). The file's other VP section is kept whole. Finished speeds are kept as JSON
    (runs_dir/<vp>/<slope>/<speed>.json, data only) and read back if their inputs match, so a
    killed run resumes there. The solved tables go to design_file (default
    results/schedule/<vp>_design.json), the provenance to tuning.<vp>."""
    rc, slope = recipe(vp, slope)
    generations = rc.generations if generations is None else generations
    popsize = rc.popsize if popsize is None else popsize
    out = Path(out or SCHEDULE_FILE)
    runs = Path(runs_dir or RUNS_DIR) / vp / slope
    runs.mkdir(parents=True, exist_ok=True)
    inputs = _inputs(vp, rc, slope, seed, generations, popsize)
    lib = load_library()
    results = []
    for v in speeds:
        done = runs / f"{v:g}.json"
        r = json.loads(done.read_text()) if done.exists() else None
        if r is not None and r.get("inputs") == inputs:
            progress(f"{vp} {v:g} m/s: read back from {done}")
        else:
            if r is not None:
                progress(f"{vp} {v:g} m/s: {done} was designed from other inputs; designing again")
            samples = rc.distribution.sample(seed, vp, f"train {v:g}")
            r = dict(design_speed(vp, v, samples, slope, lib, generations, popsize, seed,
                                  workers, runs, progress), inputs=inputs)
            tmp = done.with_name(done.name + ".tmp")
            tmp.write_text(json.dumps(r) + "\n")
            tmp.replace(done)
        progress(f"{vp} {v:g} m/s: laws of {r['laws_from']}, training {r['recovered']}/{r['n']} "
                 f"recovered, {r['fell']} fell ({r['wall_s']:.0f} s)")
        results.append(r)
    design_file = Path(design_file or RESULTS / f"{vp}_design.json")
    design_file.parent.mkdir(parents=True, exist_ok=True)
    design_file.write_text(json.dumps({"vp": vp, "slope": slope, "per_speed": [
        {"speed": r["speed"], "laws_from": r["laws_from"], "table": r["table"],
         "fit_error": r["fit_error"]} for r in results]}, indent=1) + "\n")
    tuning = provenance(vp, rc, slope, results, seed, generations, popsize, workers, design_file)
    return write_section(vp, [_set_of(r["set"]) for r in results], tuning, rc.window,
                         estimator(slope), rc.between, out)


def provenance(vp, rc: Recipe, slope, results, seed, generations, popsize, workers,
               design_file) -> dict:
    import numba
    import scipy
    from .. import __version__
    from ..provenance import git_revision
    how = ("per drop height of the grid, theta'_td, r'_vp, theta'_vp and the drop step's damping "
           "c' (leg_damping_drop_offset) solved (scipy least_squares on the engine, the slope "
           "laws on) so that the next apex is the level gait's (height above ground, speed, "
           "pitch, pitch rate); fitted as a1 u + a2 u|u| + a3 u^3")
    slopes = {"consecutive": "slope_estimate consecutive; leg_damping_offset and "
                             "theta_td_slope_offset fitted through config/gaits.yaml's downhill gaits",
              "mean": "slope_estimate mean; leg_damping_offset fitted through config/gaits.yaml's "
                      "downhill gaits",
              "off": "no slope law (the level damping but on a drop's step)"}
    return {
        "tool": "tslip_vp.gait.schedule_design (./tslip-vp schedule design: deadbeat drop-step "
                "offsets solved per drop height on the engine and fitted; law gains: the best "
                "case file's on the training draw"
                + (", then CMA-ES with each member's own designed offsets" if generations else "")
                + ")",
        "offsets": how, "slope": slopes[slope], "drop_grid_m": list(rc.drops),
        "objective": "mean over the training terrains"
                     + (f", each with its first drop perceived off by {list(rc.errors)} m,"
                        if len(rc.errors) > 1 else "")
                     + f" of distribution.score_run (hold {TRAIN_HOLD} steps after the recovery point)",
        "distribution": dataclasses.asdict(rc.distribution), "seed": seed,
        "speeds": [r["speed"] for r in results], "slope_window": rc.window,
        "generations": generations, "popsize": popsize,
        "per_speed": [{k: r[k] for k in ("speed", "laws_from", "cost", "recovered", "fell", "n",
                                         "kinds", "recovered_by_error", "fit_error", "tuned",
                                         "candidates", "wall_s")} for r in results],
        "tables": _shown(design_file),
        # the design's own time (speeds read back keep the time they took)
        "wall_s": float(sum(r["wall_s"] for r in results)),
        "workers": f"{workers} local process(es) for CMA-ES, nice 19, shared 2-core machine",
        "tslip_vp": __version__, "git_revision": git_revision(),
        "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
        "numba": numba.__version__}


def write_section(vp: str, sets: Sequence[GainSet], tuning: dict, window: int, estimate: str,
                  between: str, path=SCHEDULE_FILE, header: str = HEADER) -> Schedule:
    """The schedule file with vp's section (sets, slope window and estimate, offsets_between,
    provenance) replaced; the other VP types' sections and provenance kept as they are."""
    path = Path(path)
    try:
        old = load_schedule(path)
    except ScheduleError:
        if path.exists():
            raise
        old = Schedule({}, {}, {}, {}, {})
    own = {o: old.provenance(o) for o in old.sets if o != vp}
    # a file tuned in one run (schedule_tune) has one tuning for all: keep it for the
    # others only if that run tuned them
    own = {o: p for o, p in own.items()
           if p is not old.tuning or any(r.get("vp") == o for r in p.get("per_speed", ()))}
    t = {}
    for o in [k for k in old.tuning if k in own or k == vp] + [vp] + list(own):
        t[o] = tuning if o == vp else own[o]
    sets_ = dict(old.sets, **{vp: tuple(sorted(sets, key=lambda s: s.speed))})
    between_ = {o: b for o, b in old.offsets_between.items() if o != vp}
    if between != "interpolate":
        between_[vp] = between
    sched = Schedule(sets_, dict(old.slope_window, **{vp: window}), t,
                     dict(old.slope_estimate, **{vp: estimate}), between_)
    save_schedule(sched, path, header=header)
    return sched


def _shown(path: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def design_tables(tuning: dict, root=None) -> dict:
    """The solved tables of a VP section's provenance, by speed."""
    root = Path(root) if root else ROOT
    doc = json.loads((root / tuning["tables"]).read_text())
    return {p["speed"]: p["table"] for p in doc["per_speed"]}
