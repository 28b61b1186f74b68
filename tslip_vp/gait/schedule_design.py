"""VP_A's gain schedule by design (issue 13): the step offsets from the physics first,
then the apex-law gains chosen on a training draw with the offsets held.

Why not a blind search: the offsets of a drop step have one job the physics states
exactly. A drop of h perceived at apex i brings m g h of energy and a longer flight;
the step's four free commands (the touch-down angle, the VP radius and angle, the leg
damping: theta'_td, r'_vp, theta'_vp, c') meet the four numbers that say the gait is
back (apex height above the new ground, apex speed, pitch, pitch rate at apex i+1).
So for each drop height on a fine grid a 4x4 root finding on the engine (one drop step
per evaluation, a few ms) gives the deadbeat offsets; they are smooth in the drop and
fitted by the schedule's form a1 u + a2 u|u| + a3 u^3 (u = h / 0.4 m) in least squares.
The damping law has `slope_window: 1`: the drop's own stance gets c + c'(h), the next
step the level damping (VP_A runs no downhill; the paper finds VP_A downhill unstable).

What is left to the apex laws is the fit's residual, the tick phase of a drop at
another apex and, between the tabulated speeds, the interpolation. Their gains are
chosen per speed among the shipped case files' (each with its own deadbeat offsets:
the offsets depend on the gains only through eq. 3's k_y term at the drop apex) by the
mean score over the tuner's training draw (distribution.py, the tuner's hold); the
held-out draw, heights, apexes and the speeds between are for judging only.

    ./tslip-vp exec python -m tslip_vp.gait.schedule_design --vp vp_a --speeds 2,3,4,5

writes the vp_a section of config/schedule.yaml (the other sections as they are) and
its provenance under `tuning: vp_a:`.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import platform
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..core.params import OFFSET_DROP_SCALE, ApexState, ControllerParams, ModelParams, SimParams
from .distribution import TRAIN_HOLD, Distribution
from .schedule import (FUNCTIONS, LAW_GAINS, SCHEDULE_FILE, GainSet, Schedule, ScheduleError,
                       load_schedule, save_schedule)

# the order of the unknowns of one drop step and their scale (one unit of the solver)
UNKNOWNS = ("theta_td_offset", "r_vp_offset", "theta_vp_offset", "leg_damping_offset")
X_SCALE = np.array([0.05, 0.05, 0.05, 1000.0])
# the design grid of drop heights [m] (0-47.5 cm: the fit covers the 45 cm reported alone)
HEIGHTS = tuple(round(0.025 * k, 4) for k in range(1, 20))
SLOPE_WINDOW = 1
# the residual: apex i+1 back on the gait, each term 1 at a tolerance-sized error
TOL_HEIGHT, TOL_SPEED, TOL_PITCH, TOL_RATE = 0.01, 0.01, math.radians(1.0), 0.1
SEED = 1
# the deadbeat tables of the last design (its provenance's data; the schedule file keeps a
# summary and points here)
DESIGN_FILE = Path(__file__).resolve().parents[2] / "results" / "schedule" / "vp_a_design.json"
# the training draw is run with the first drop perceived exactly and off by these [m]
# (perceived minus true height): an offset a little off, as the fit's residual, another
# apex's tick phase or the interpolation between speeds make it, must still recover
ERRORS = (0.0, -0.02, 0.02)
DISTRIBUTION = Distribution(counts=(("single", 12), ("double", 4), ("downhill", 0)))


@dataclasses.dataclass(frozen=True)
class Design:
    """One speed's design: the gains, the deadbeat table and its fit."""
    gains: ControllerParams             # law gains (targets on the gait)
    heights: Tuple[float, ...]
    table: np.ndarray                   # [len(heights), 4] offset values, UNKNOWNS order
    coefficients: Dict[str, Tuple[float, float, float]]
    fit_error: Dict[str, float]         # largest |fit - table| over the grid
    solve_residual: float               # largest residual norm of a solved height
    wall_s: float


def _base(cp: ControllerParams, gait: dict) -> ControllerParams:
    from .cases import on_gait
    zero = (0.0, 0.0, 0.0)
    return on_gait(dataclasses.replace(cp, vp_type=gait["vp_type"], r_vp_offset=zero,
                                       theta_vp_offset=zero, theta_td_offset=zero,
                                       leg_damping_offset=zero, slope_window=SLOPE_WINDOW),
                   gait)


def drop_step(base: ControllerParams, gait: dict, h: float, values: Sequence[float],
              n_steps: int = 3):
    """The run from the gait's apex with a drop of h at apex 1 whose step gets the offset
    `values` (UNKNOWNS order): proportional functions through their value at h."""
    from ..core.engine import Engine, Scenario
    from ..core.terrain import Terrain
    u = h / OFFSET_DROP_SCALE
    cp = dataclasses.replace(base, **{k: (float(x) / u, 0.0, 0.0) for k, x in zip(UNKNOWNS, values)})
    sc = Scenario(model=ModelParams(c=gait["c"]), sim=SimParams(),
                  terrain=Terrain(kind="sequence", heights=(0.0, -h)),
                  initial=ApexState(**gait["initial"]), controller=cp, n_steps=n_steps)
    return Engine(sc).run()


def residual(values, base, gait, h, height) -> np.ndarray:
    """Apex 2 (after the drop step) minus the gait's apex, in tolerances; a fall or an
    invalid step is a large residual the solver steps back from."""
    rs = drop_step(base, gait, h, np.asarray(values) * X_SCALE)
    a = gait["initial"]
    if len(rs) < 3 or not rs[2].valid:
        return np.full(4, 100.0)
    r = rs[2]
    return np.array([(r.apex_height - height) / TOL_HEIGHT,
                     (r.apex_x_dot - gait["speed"]) / (TOL_SPEED * gait["speed"]),
                     (r.apex_theta - a["theta"]) / TOL_PITCH,
                     (r.apex_theta_dot - a["theta_dot"]) / TOL_RATE])


def deadbeat_table(base: ControllerParams, gait: dict, heights=HEIGHTS) -> Tuple[np.ndarray, float]:
    """The offsets that put apex i+1 back on the gait, per height (continuation from the
    smaller drop); the largest residual norm."""
    from scipy.optimize import least_squares
    height = drop_step(base, gait, 0.1, np.zeros(4), n_steps=1)[0].apex_height
    x, out, worst = np.zeros(4), [], 0.0
    for h in heights:
        sol = least_squares(residual, x, args=(base, gait, h, height), diff_step=1e-4,
                            xtol=1e-12, ftol=1e-12)
        x = sol.x
        worst = max(worst, float(np.linalg.norm(sol.fun)))
        out.append(x * X_SCALE)
    return np.array(out), worst


def fit(heights, table) -> Tuple[Dict[str, tuple], Dict[str, float]]:
    """Least-squares coefficients of a1 u + a2 u|u| + a3 u^3 for each offset (VP_B's
    design_vp_b.fit_function) and the largest |fit - table| of each."""
    from .design_vp_b import basis, fit_function
    u = np.asarray(heights) / OFFSET_DROP_SCALE
    coef, err = {}, {}
    for k, name in enumerate(UNKNOWNS):
        coef[name] = fit_function(heights, table[:, k])
        err[name] = float(np.abs(basis(u) @ np.array(coef[name]) - table[:, k]).max())
    return coef, err


def design(cp: ControllerParams, gait: dict, heights=HEIGHTS) -> Design:
    t0 = time.time()
    base = _base(cp, gait)
    table, worst = deadbeat_table(base, gait, heights)
    coef, err = fit(heights, table)
    return Design(base, tuple(heights), table, coef, err, worst, time.time() - t0)


def gain_set(d: Design, speed: float) -> GainSet:
    return GainSet(float(speed), {k: float(getattr(d.gains, k)) for k in LAW_GAINS},
                   {**{k: (0.0, 0.0, 0.0) for k in FUNCTIONS}, **d.coefficients})


def _misperceiving(steps, shifts, b, sc, obs):
    from .robustness import MisperceivingController
    return MisperceivingController(sc.controller, sc.model.d_hip, obs, sc.model.c,
                                   steps[b], shifts[b])


def evaluate(gs: GainSet, vp: str, gait: dict, samples, errors=ERRORS,
             hold: int = TRAIN_HOLD) -> dict:
    """A gain set on every training terrain, its first drop perceived off by each error
    (core.batch.simulate, in this process): the mean cost, recovered and fallen counts."""
    from functools import partial
    from ..core.batch import simulate
    from .distribution import score_run, stop_rule
    from .schedule_tune import scenarios_for
    scs = scenarios_for([gs], vp, gait, samples, SLOPE_WINDOW, hold)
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
    by = {float(e): sum(s.recovered for (ee, _, _), s in zip(runs, scores) if ee == e)
          for e in errors}
    return {"cost": float(np.mean([s.cost for s in scores])),
            "recovered": sum(s.recovered for s in scores), "fell": sum(s.fell for s in scores),
            "n": len(scores), "recovered_by_error": by}


_BETWEEN: Dict[tuple, Dict[str, tuple]] = {}


def offsets_at(vp: str, g: GainSet) -> GainSet:
    """The gain set `g` (law gains interpolated to a speed between two tabulated ones) with
    its offsets designed on the gait at that speed (schedule.gait_at: the library's or
    solved) instead of interpolated; kept per process. If the design does not solve (a
    residual above 1e-3 tolerances), the interpolated offsets stay, with a warning."""
    import warnings
    from .schedule import gait_at
    key = (vp, round(g.speed, 9), tuple(sorted(g.gains.items())))
    if key not in _BETWEEN:
        d = design(ControllerParams(vp_type=vp, **g.gains), gait_at(vp, g.speed))
        if d.solve_residual > 1e-3:
            warnings.warn(f"schedule: the {vp} offsets at {g.speed:g} m/s did not solve "
                          f"(residual {d.solve_residual:.1e}); interpolated offsets used")
            _BETWEEN[key] = {}
        else:
            _BETWEEN[key] = dict(d.coefficients)
    return GainSet(g.speed, g.gains, dict(g.functions, **_BETWEEN[key]))


def candidates(vp: str, speed: float, cases_dir=None) -> List[Tuple[str, ControllerParams]]:
    """The law gains of the shipped step-down case files at (vp, speed) (design_vp_b's
    candidates, their offsets left out: each gets its own deadbeat ones)."""
    from .design_vp_b import candidates as case_gains
    return [(name, ControllerParams(vp_type=vp, **c["laws"]))
            for name, c in case_gains(vp, speed, cases_dir).items()]


def design_speed(vp: str, speed: float, seed: int = SEED, dist: Distribution = DISTRIBUTION,
                 generations: int = 0, popsize: int = 8, workers: int = 2,
                 runs_dir=None, log=print) -> Tuple[GainSet, dict]:
    """Every case file's gains with their own deadbeat offsets, scored on the training
    draw (the tuner's hold); the best one, then (generations > 0) its law gains tuned by
    CMA-ES, each member with its own deadbeat offsets."""
    from .schedule_tune import RUNS_DIR
    runs_dir = RUNS_DIR if runs_dir is None else runs_dir
    from .library import gait_key, load_library
    gait = load_library()[gait_key(vp, speed)]
    t0 = time.time()
    samples = dist.sample(seed, vp, f"train {speed:g}")
    rows = []
    for name, cp in candidates(vp, speed):
        d = design(cp, gait)
        gs = gain_set(d, speed)
        r = evaluate(gs, vp, gait, samples)
        rows.append((r["cost"], name, gs, d, r))
        log(f"{vp} {speed:g} m/s, gains of {name}: deadbeat residual {d.solve_residual:.1e}, "
            f"fit error td {d.fit_error['theta_td_offset']:.4f} rad, r {d.fit_error['r_vp_offset']:.4f} m, "
            f"vp {d.fit_error['theta_vp_offset']:.4f} rad, c {d.fit_error['leg_damping_offset']:.0f}; "
            f"training {r['recovered']}/{r['n']} recovered (by error {r['recovered_by_error']}), {r['fell']} fell, cost {r['cost']:.2f} "
            f"({d.wall_s:.1f} s design, {time.time() - t0:.0f} s)")
    cost, name, gs, d, r = min(rows, key=lambda t: t[0])
    tuned = None
    if generations > 0:
        from .schedule_tune import _search_seed
        runs = Path(runs_dir)
        runs.mkdir(parents=True, exist_ok=True)
        cp, tcost, history, gens = tune_gains(vp, speed, d.gains, gait, samples,
                                              _search_seed(seed, vp, speed), generations, popsize,
                                              runs / f"design_{vp}_{speed:g}.json", workers, log)
        if tcost < cost:
            d = design(cp, gait)
            gs = gain_set(d, speed)
            r = evaluate(gs, vp, gait, samples)
            cost, name = r["cost"], f"{name}, tuned"
        tuned = {"generations": gens, "popsize": popsize, "history": history,
                 "start_cost": min(t[0] for t in rows)}
        log(f"{vp} {speed:g} m/s: tuned, training {r['recovered']}/{r['n']} recovered, "
            f"{r['fell']} fell, cost {r['cost']:.2f} ({time.time() - t0:.0f} s)")
    info = {"vp": vp, "speed": speed, "gains_of": name, "cost": cost, "recovered": r["recovered"],
            "fell": r["fell"], "n": r["n"], "errors": list(ERRORS),
            "candidates": {n: {"cost": c, "recovered": rr["recovered"]} for c, n, _, _, rr in rows},
            "deadbeat": {"heights": list(d.heights),
                         **{k: [float(f"{v:.6g}") for v in d.table[:, j]]
                            for j, k in enumerate(UNKNOWNS)},
                         "largest_residual": d.solve_residual},
            "fit_error": d.fit_error, "tuned": tuned, "wall_s": time.time() - t0}
    return gs, info


# -- the law gains, tuned with the offsets designed for each candidate ---------------------
def law_vector(cp: ControllerParams) -> np.ndarray:
    from .tuner import SCALE
    return np.array([getattr(cp, k) / SCALE[k] for k in LAW_GAINS])


def member_cost(u, vp: str, speed: float, gait: dict, samples, start: ControllerParams):
    """One CMA-ES member: its law gains (search units), its own deadbeat offsets, its
    training score (cost, recovered, fell)."""
    from .tuner import SCALE
    cp = dataclasses.replace(start, **{k: float(x) * SCALE[k] for k, x in zip(LAW_GAINS, u)})
    cp = dataclasses.replace(cp, k_r=abs(cp.k_r))                   # eq. 4a: k_r >= 0
    try:
        d = design(cp, gait)
    except Exception as e:                                             # a gain set with no design
        return (2e4, 0, 0, f"{type(e).__name__}: {e}")
    r = evaluate(gain_set(d, speed), vp, gait, samples)
    return (r["cost"], r["recovered"], r["fell"], "")


def tune_gains(vp: str, speed: float, start: ControllerParams, gait: dict, samples, seed: int,
               generations: int, popsize: int, checkpoint: Optional[Path], workers: int = 2,
               log=print):
    """CMA-ES over eq. 3's five gains, k_r and k_theta_vp (each member with its own deadbeat
    offsets) on the training draw with its misperceived drops; JSON checkpoints (resume)."""
    from .parallel import Workers, run_tasks
    from .tuner import cma_search
    header = {"search": f"schedule_design {vp} {speed:g}", "names": list(LAW_GAINS),
              "samples": [s.label() for s in samples], "errors": list(ERRORS)}
    with Workers(workers) as pool:
        def costs(pop):
            return [r[0] for r in run_tasks(member_cost, [(u, vp, speed, gait, samples, start)
                                                          for u in pop], pool=pool)]
        best, history, gens = cma_search(costs, law_vector(start), seed, popsize, generations,
                                         header, checkpoint, log=log, label=f"{vp} {speed:g} m/s")
    from .tuner import SCALE
    cp = dataclasses.replace(start, **{k: float(x) * SCALE[k] for k, x in zip(LAW_GAINS, best[1])})
    return dataclasses.replace(cp, k_r=abs(cp.k_r)), best[0], history, gens


def provenance(infos, speeds, seed, dist, wall, workers=1) -> dict:
    import numba
    import scipy
    from .. import __version__
    from ..provenance import git_revision
    return {"tool": "tslip_vp.gait.schedule_design (deadbeat step offsets per drop height, "
                    "fitted; law gains: the best case file's on the training draw, then CMA-ES "
                    "(per_speed.tuned) with each member's own deadbeat offsets)",
            "offsets": "per height of the design grid, theta'_td, r'_vp, theta'_vp and c' of "
                       "the drop step solved (scipy least_squares on the engine) so that the "
                       "next apex is the level gait's (height above ground, speed, pitch, "
                       "pitch rate); fitted as a1 u + a2 u|u| + a3 u^3",
            "objective": "mean over the training terrains, each with its first drop perceived "
                         f"off by {list(ERRORS)} m, of distribution.score_run "
                         f"(hold {TRAIN_HOLD} steps after the recovery point)",
            "distribution": dataclasses.asdict(dist), "seed": seed, "speeds": list(speeds),
            "slope_window": SLOPE_WINDOW, "per_speed": infos, "wall_s": wall,
            "workers": f"{workers} local process(es) (core.batch.simulate in each)", "tslip_vp": __version__,
            "git_revision": git_revision(), "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__}


def write(vp: str, sets: Sequence[GainSet], tuning: dict, path=SCHEDULE_FILE,
          design_file=DESIGN_FILE) -> Path:
    """The schedule file with `vp`'s section replaced (the others and their provenance
    kept); this VP type's provenance under tuning[vp], its deadbeat tables in design_file."""
    import json
    design_file = Path(design_file)
    design_file.parent.mkdir(parents=True, exist_ok=True)
    design_file.write_text(json.dumps({"vp": vp, "per_speed": [
        {"speed": p["speed"], "gains_of": p["gains_of"], "deadbeat": p["deadbeat"],
         "fit_error": p["fit_error"]} for p in tuning["per_speed"]]}, indent=1) + "\n")
    tuning = dict(tuning, deadbeat_tables=_shown(design_file),
                  per_speed=[{k: v for k, v in p.items() if k != "deadbeat"}
                             for p in tuning["per_speed"]])
    path = Path(path)
    try:
        old = load_schedule(path)
        header = "".join(l for l in path.read_text().splitlines(True) if l.startswith("#"))
    except ScheduleError:
        old, header = Schedule({}, {}, {}), ""
    out = dict(old.sets)
    out[vp] = tuple(sorted(sets, key=lambda s: s.speed))
    windows = dict(old.slope_window)
    windows[vp] = SLOPE_WINDOW
    t = dict(old.tuning)
    t[vp] = tuning
    between = dict(old.offsets_between, **{vp: "design"})
    return save_schedule(dataclasses.replace(old, sets=out, slope_window=windows, tuning=t,
                                             offsets_between=between), path, header=header)


def _shown(path: Path) -> str:
    root = Path(__file__).resolve().parents[2]
    try:
        return str(Path(path).resolve().relative_to(root))
    except ValueError:
        return str(path)


def design_tables(tuning: dict, root=None) -> dict:
    """The deadbeat tables of a schedule's vp_a provenance, by speed."""
    import json
    root = Path(root) if root else Path(__file__).resolve().parents[2]
    doc = json.loads((root / tuning["deadbeat_tables"]).read_text())
    return {p["speed"]: p["deadbeat"] for p in doc["per_speed"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tslip_vp.gait.schedule_design",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--vp", default="vp_a", choices=("vp_a", "vp_b"))
    ap.add_argument("--speeds", default="2,3,4,5")
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--out", default=str(SCHEDULE_FILE))
    ap.add_argument("--design-out", default=str(DESIGN_FILE),
                    help="the deadbeat tables (JSON; default results/schedule/vp_a_design.json)")
    ap.add_argument("--generations", type=int, default=0,
                    help="CMA-ES generations over the law gains per speed (0: the best case "
                         "file's gains)")
    ap.add_argument("--popsize", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    speeds = [float(s) for s in a.speeds.split(",")]
    t0 = time.time()
    sets, infos = [], []
    for v in speeds:
        gs, info = design_speed(a.vp, v, a.seed, DISTRIBUTION, a.generations, a.popsize, a.workers)
        sets.append(gs)
        infos.append(info)
        print(f"{a.vp} {v:g} m/s: gains of {info['gains_of']}, training {info['recovered']}/"
              f"{info['n']} recovered ({info['wall_s']:.0f} s)", flush=True)
    path = write(a.vp, sets, provenance(infos, speeds, a.seed, DISTRIBUTION,
                                        time.time() - t0, a.workers), a.out, a.design_out)
    print(f"wrote {path} ({time.time() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
