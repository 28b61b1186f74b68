"""VP_B's gain schedule designed from the physics (issue 13), before any tuning
(`./tslip-vp schedule design --vp vp_b`; VP_A's design is its own module, schedule_design).

A drop of dy brings the energy m g |dy|; a downhill of dy per step brings it at every step.
Two parts of one gain set follow from that, not from a blind search over terrains:

1. **The leg damping command** (`leg_damping_offset`, a function of the controller's slope
   estimate s, CONVENTIONS.md "Leg damping"). The library's periodic downhill gaits
   (config/gaits.yaml, VP_B, 10-40 cm per step) are the damping at which the damper
   dissipates, per step, the level gait's share plus the m g dy the slope adds (less what the
   hip returns): f_c(s) is fitted through them (three coefficients, f_c(0) = 0). The same law
   answers a single drop: the slope estimate is then dy / W for W = slope_window steps, so the
   damper is raised for W steps by what a slope of dy / W needs, about W m g (dy / W) =
   m g |dy| in all: the drop's energy, taken out over W steps instead of one (`energy_check`
   measures both on the engine).
2. **The step offsets** (theta'_td, r'_vp, theta'_vp) per perceived drop: for each drop
   height on a grid, a small least-squares problem on the engine (a run of a few steps from
   the level gait, the drop at apex 1, the apex laws and the damping law on) for the three
   offset values that bring the following apexes' speed and mean pitch back to the level
   gait's. The grid is solved by continuation in the drop (each height starts from the last
   one's solution), so the solutions form one smooth branch; the offset functions are then
   fitted through it (least squares, the schedule's a1 u + a2 u|u| + a3 u^3) and the fit's
   residual is reported beside the solutions.

What is left to choose is the apex laws' seven gains: `design_speed` takes each shipped
case file's gains at that speed (and a previous set, if given) as candidates, designs the
offsets for each and keeps the one best on the training draw (schedule_tune's objective).
Deterministic: no random numbers; the runs are batch.simulate's (bit for bit Engine runs).
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..core.batch import simulate
from ..core.engine import Scenario
from ..core.params import (OFFSET_DROP_SCALE, ApexState, ControllerParams, ModelParams,
                           SimParams, offset_value)
from ..core.terrain import Terrain
from .cases import PITCH_TOL, SPEED_TOL, on_gait
from .library import gait_key, load_library
from .schedule import FUNCTIONS, LAW_GAINS, GainSet

STEP_OFFSETS = ("theta_td_offset", "r_vp_offset", "theta_vp_offset")
HEADER = ("# The gain schedule (tslip_vp.gait.schedule): one gain set per VP type and speed\n"
          "# serving every ground drop; between the speeds the gains are interpolated.\n"
          "# Each VP section's provenance is tuning.<vp> (VP_B: ./tslip-vp schedule design --vp\n"
          "# vp_b --slope consecutive). The default of NO scenario: results/README.md (\"The gain\n"
          "# schedule\") says why, measured. Use: ./tslip-vp robustness --gains <this file>,\n"
          "# ./tslip-vp schedule scenario, ./tslip-vp schedule validate.\n")
# the design grid of drop heights [m] and what a solve runs
DROPS = tuple(round(0.025 * k, 3) for k in range(1, 19))          # 2.5 ... 45 cm
SOLVE_STEPS = 14              # apexes run after the drop's (the residual's window)
FD_STEP = (2e-4, 2e-4, 2e-4)  # finite-difference steps of the three offsets [rad, m, rad]
FIELDS = ["apex_x_dot", "mean_theta_step", "apex_height", "valid"]
MISSING = 30.0                # residual of a step the run did not reach (it fell)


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


# -- 1. damping from the downhill gaits -----------------------------------------------------------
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


# -- 2. the step offsets, solved per drop ----------------------------------------------------------
def _controller(gs: GainSet, vp: str, gait: dict, window: int,
                estimate: str = "consecutive") -> ControllerParams:
    return on_gait(ControllerParams(vp_type=vp, **gs.gains, **gs.functions, slope_window=window,
                                    slope_estimate=estimate), gait)


def _with_values(gs: GainSet, drop: float, values: Sequence[float]) -> GainSet:
    """gs with the step offsets set so that they are `values` at this drop (a1 only)."""
    u = drop / OFFSET_DROP_SCALE
    f = dict(gs.functions)
    for name, v in zip(STEP_OFFSETS, values):
        f[name] = (float(v) / u, 0.0, 0.0)
    return dataclasses.replace(gs, functions=f)


def _scenario(gs: GainSet, vp: str, gait: dict, heights: Sequence[float], n_steps: int,
              window: int, estimate: str = "consecutive") -> Scenario:
    return Scenario(model=ModelParams(c=gait["c"]), sim=SimParams(),
                    terrain=Terrain(kind="sequence", heights=tuple(heights)),
                    initial=ApexState(**gait["initial"]),
                    controller=_controller(gs, vp, gait, window, estimate), n_steps=n_steps)


def residuals(batch, b: int, n_steps: int, speed: float, theta: float) -> np.ndarray:
    """Speed and mean-pitch errors (1 = the recovery bound) of apexes 2 .. n_steps of run b;
    a step the run did not complete counts MISSING in both."""
    n = int(batch.n_rows[b])
    xd = batch.column("apex_x_dot")[b, :n]
    th = batch.column("mean_theta_step")[b, :n]
    ok = batch.column("valid")[b, :n] > 0.5
    out = np.full((n_steps - 1, 2), MISSING)
    for i in range(1, n_steps):
        if i < n and ok[i]:
            out[i - 1] = ((xd[i] - speed) / (SPEED_TOL * speed), (th[i] - theta) / PITCH_TOL)
    return out.ravel()


def solve_drop(gs: GainSet, vp: str, gait: dict, drop: float, x0: Sequence[float],
               window: int, n_steps: int = SOLVE_STEPS, iterations: int = 12,
               estimate: str = "consecutive") -> Tuple[np.ndarray, float, int]:
    """The three offset values at `drop` (theta'_td [rad], r'_vp [m], theta'_vp [rad]) that
    minimise the speed and pitch errors of the apexes after the drop: Levenberg-Marquardt with
    a forward-difference Jacobian, each iteration's 4 runs one batch. Returns the values, the
    residual's RMS and the runs used."""
    heights = (0.0, -drop)
    speed, theta = gait["speed"], gait["mean_theta_step"]
    h = np.asarray(FD_STEP)

    def runs(points):
        scs = [_scenario(_with_values(gs, drop, p), vp, gait, heights, n_steps, window, estimate)
               for p in points]
        out = simulate(scs, fields=FIELDS)
        return [residuals(out, b, n_steps, speed, theta) for b in range(len(points))]
    x = np.asarray(x0, dtype=float)
    lam, used = 1e-2, 0
    r = runs([x])[0]
    used += 1
    cost = float(r @ r)
    for _ in range(iterations):
        pts = [x + h[j] * np.eye(3)[j] for j in range(3)]
        rs = runs(pts)
        used += 3
        Jm = np.stack([(rj - r) / h[j] for j, rj in enumerate(rs)], axis=1)
        # scale-free steps: columns normalised, the step trust-region damped (LM)
        g = Jm.T @ r
        A = Jm.T @ Jm
        improved = False
        for _try in range(4):
            step = -np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-12), g)
            cand = [x + step, x + 0.5 * step]
            rc = runs(cand)
            used += 2
            cc = [float(v @ v) for v in rc]
            k = int(np.argmin(cc))
            if cc[k] < cost:
                x, r, cost = cand[k], rc[k], cc[k]
                lam = max(lam / 3.0, 1e-6)
                improved = True
                break
            lam *= 10.0
        if not improved or float(np.linalg.norm(step)) < 1e-7:
            break
    return x, math.sqrt(cost / len(r)), used


def solve_grid(gs: GainSet, vp: str, gait: dict, window: int, drops: Sequence[float] = DROPS,
               log=None, starts=None, estimate: str = "consecutive") -> List[dict]:
    """solve_drop over the drops by continuation: each drop starts from the best (on its
    residual) of the previous drop's solution, no offsets, and `starts(drop)` (e.g. the
    offsets a case file tuned, at this drop)."""
    x = np.zeros(3)
    rows = []
    speed, theta = gait["speed"], gait["mean_theta_step"]
    for d in drops:
        t0 = time.time()
        pts = [x, np.zeros(3)] + ([np.asarray(starts(d), dtype=float)] if starts else [])
        scs = [_scenario(_with_values(gs, d, p), vp, gait, (0.0, -d), SOLVE_STEPS, window,
                         estimate) for p in pts]
        ev = simulate(scs, fields=FIELDS)
        cost = [float(np.sum(residuals(ev, b, SOLVE_STEPS, speed, theta) ** 2))
                for b in range(len(pts))]
        x, rms, used = solve_drop(gs, vp, gait, d, pts[int(np.argmin(cost))], window,
                                  estimate=estimate)
        used += len(pts)
        rows.append({"drop": d, "values": [float(v) for v in x], "rms": rms, "runs": used,
                     "wall_s": time.time() - t0})
        if log:
            log(f"  {100 * d:4.1f} cm: theta_td' {x[0]:+.4f} rad, r_vp' {x[1]:+.4f} m, "
                f"theta_vp' {x[2]:+.4f} rad; rms error {rms:.2f} ({used} runs, "
                f"{time.time() - t0:.1f} s)")
    return rows


def fit_offsets(rows: Sequence[dict]) -> Dict[str, Tuple[float, float, float]]:
    """The offset functions through the solved branch (weights: 1 / (1 + rms), a solve that
    could not bring the gait back counts less)."""
    d = [r["drop"] for r in rows]
    w = [1.0 / (1.0 + r["rms"]) for r in rows]
    return {name: fit_function(d, [r["values"][j] for r in rows], w)
            for j, name in enumerate(STEP_OFFSETS)}


def fit_error(rows: Sequence[dict], funcs: Dict[str, Tuple[float, float, float]]) -> Dict[str, float]:
    """Largest |fit - solution| per offset over the branch."""
    return {name: max(abs(offset_value(funcs[name], -r["drop"]) - r["values"][j]) for r in rows)
            for j, name in enumerate(STEP_OFFSETS)}


SLOPES = ("consecutive", "mean", "off")


def design(gs: GainSet, vp: str, gait: dict, window: int, lib=None, log=None,
           slope: str = "consecutive") -> Tuple[GainSet, dict]:
    """gs's laws with the designed slope laws and, solved with them, the step offsets; and
    the design's record. slope: 'consecutive' (the damping and touch-down angle of the
    downhill gaits, on the consecutive-change slope estimate: a single drop gets neither),
    'mean' (the damping on the mean of the perceived changes: a single drop gets it for
    slope_window steps), 'off' (the level damping and no slope law)."""
    t0 = time.time()
    fc = damping_law(vp, gait["speed"], lib) if slope != "off" else (0.0, 0.0, 0.0)
    ftd = theta_td_slope_law(vp, gait["speed"], lib) if slope == "consecutive" else (0.0, 0.0, 0.0)
    base = dataclasses.replace(gs, functions={**{n: (0.0, 0.0, 0.0) for n in FUNCTIONS},
                                              "leg_damping_offset": fc,
                                              "theta_td_slope_offset": ftd})
    own = {n: gs.functions[n] for n in STEP_OFFSETS}
    rows = solve_grid(base, vp, gait, window, log=log,
                      starts=lambda d: [offset_value(own[n], -d) for n in STEP_OFFSETS],
                      estimate=estimator(slope))
    funcs = fit_offsets(rows)
    out = dataclasses.replace(base, functions={**base.functions, **funcs})
    return out, {"damping": list(fc), "theta_td_slope": list(ftd), "solutions": rows, "fit": {k: list(v) for k, v in funcs.items()},
                 "fit_error": fit_error(rows, funcs), "wall_s": time.time() - t0}


# -- one speed, the whole schedule -------------------------------------------------------------------
def estimator(slope: str) -> str:
    """The controller's slope_estimate for a design's slope mode."""
    if slope not in SLOPES:
        raise ValueError(f"slope {slope!r} is not one of {', '.join(SLOPES)}")
    return "consecutive" if slope == "consecutive" else "mean"


def candidates(vp: str, speed: float, cases_dir=None, downhill: bool = False
               ) -> Dict[str, Dict[str, float]]:
    """The apex laws' gains to design from: each shipped step-down case file's at this speed,
    with its own offsets (a start of the solves), and with `downhill` the downhill case
    files' (no offsets)."""
    from ..config import load_scenario
    from .tuner import CASES_DIR
    from pathlib import Path
    out = {}
    kinds = ("sd", "dh") if downhill else ("sd",)
    files = [p for k in kinds
             for p in sorted(Path(cases_dir or CASES_DIR).glob(f"{k}_{vp}_{speed:.0f}ms_*cm.yaml"))]
    for p in files:
        sc = load_scenario(p)
        out[p.stem] = {"laws": {k: float(getattr(sc.controller, k)) for k in LAW_GAINS},
                       "functions": {**{n: (0.0, 0.0, 0.0) for n in FUNCTIONS},
                                     **{n: tuple(getattr(sc.controller, n)) for n in STEP_OFFSETS}}}
    return out


def design_speed(vp: str, speed: float, samples, window: int, slope: str = "consecutive",
                 lib=None, extra: Optional[Dict[str, Dict[str, float]]] = None, workers=1,
                 log=print) -> dict:
    """Every candidate's laws with designed offsets, scored on the training draw `samples`
    (schedule_tune's objective, the tuner's hold); the best one's set and the record of all."""
    from .schedule_tune import evaluate_sets
    lib = load_library() if lib is None else lib
    gait = lib[gait_key(vp, speed)]
    t0 = time.time()
    cands = {**candidates(vp, speed, downhill=slope == "consecutive"), **(extra or {})}
    rows, best = [], None
    for name, gains in cands.items():
        gs, rec = design(GainSet(float(speed), dict(gains["laws"]), gains["functions"]),
                         vp, gait, window, lib, slope=slope)
        ev = evaluate_sets([gs], vp, gait, samples, window, workers=workers,
                           estimate=estimator(slope))[0]
        kinds = {}
        for smp, sc in zip(samples, ev["scores"]):
            k = kinds.setdefault(smp.kind, [0, 0, 0])
            k[0] += int(sc.recovered)
            k[1] += int(sc.fell)
            k[2] += 1
        row = {"laws_from": name, "cost": ev["cost"], "recovered": ev["recovered"],
               "fell": ev["fell"], "n": ev["n"], "kinds": kinds, "set": gs.as_dict(),
               "solve_rms": [round(r["rms"], 3) for r in rec["solutions"]],
               "solutions": rec["solutions"], "fit_error": rec["fit_error"],
               "design_s": rec["wall_s"]}
        rows.append(row)
        log(f"{vp} {speed:g} m/s, laws of {name}: training {ev['recovered']}/{ev['n']} recovered, "
            f"{ev['fell']} fell ({', '.join(f'{k} {v[0]}/{v[2]}' for k, v in kinds.items())}), "
            f"cost {ev['cost']:.1f}; solve rms at the drops "
            f"{' '.join(f'{r:.1f}' for r in row['solve_rms'])} ({time.time() - t0:.0f} s)")
        if best is None or row["cost"] < best["cost"]:
            best = row
    return {"vp": vp, "speed": speed, "best": best, "candidates": rows,
            "wall_s": time.time() - t0}


def design_schedule(vp: str = "vp_b", speeds=(2.0, 3.0, 4.0, 5.0), seed: int = 1,
                    dist=None, slope: str = "consecutive", out=None, runs_dir=None, workers=1,
                    progress=print, header: str = ""):
    """Design one VP type's section of the schedule file (`out`, default the shipped one):
    per speed the designed set of the best candidate laws on the training draw (seed, label
    'train <speed>': the draw schedule_tune trains on). The file's other VP section is kept
    as it is. Finished speeds are kept as JSON (runs/schedule_design/<vp>_<speed>.json: data
    only) and read back, so a killed run resumes there. Provenance in tuning.<vp>."""
    import json
    import os
    import platform
    from pathlib import Path
    from .. import __version__
    from ..provenance import git_revision
    from .distribution import TRAIN_HOLD, Distribution
    from .schedule import SCHEDULE_FILE, Schedule, load_schedule, save_schedule
    from .schedule_tune import SLOPE_WINDOW
    from .tuner import ROOT
    dist = Distribution() if dist is None else dist
    out = Path(out or SCHEDULE_FILE)
    runs = Path(runs_dir or ROOT / "runs" / "schedule_design") / slope
    runs.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    lib = load_library()
    window = SLOPE_WINDOW[vp]
    results = []
    for v in speeds:
        done = runs / f"{vp}_{v:g}.json"
        if done.exists():
            r = json.loads(done.read_text())
            progress(f"{vp} {v:g} m/s: read back from {done}")
        else:
            samples = dist.sample(seed, vp, f"train {v:g}")
            r = design_speed(vp, v, samples, window, slope=slope, lib=lib,
                             workers=workers, log=progress)
            tmp = done.with_name(done.name + ".tmp")
            tmp.write_text(json.dumps(r) + "\n")
            tmp.replace(done)
        results.append(r)
    sets = tuple(GainSet(r["speed"], {k: r["best"]["set"][k] for k in LAW_GAINS},
                         {f: tuple(r["best"]["set"].get(f, (0.0, 0.0, 0.0))) for f in FUNCTIONS})
                 for r in results)
    old = load_schedule(out) if out.exists() else None
    tuning = {}
    for other in (old.sets if old is not None else {}):
        if other != vp:
            # the other VP type's provenance: its own section, or the whole file's (one tuner
            # run) if that run tuned it; this VP's old provenance goes with its old sets
            prov = old.provenance(other)
            if prov is not old.tuning or any(r.get("vp") == other
                                             for r in prov.get("per_speed", ())):
                tuning[other] = prov
    import cma  # noqa: F401  (the versions below; cma is not used by the design)
    import numba
    tuning[vp] = {
        "tool": "tslip_vp.gait.design_vp_b (offsets solved per drop on the engine, "
                "damping from the downhill gaits, laws chosen on the training draw)",
        "slope": {"consecutive": "slope_estimate consecutive; leg_damping_offset and "
                                 "theta_td_slope_offset fitted through config/gaits.yaml's "
                                 "downhill gaits",
                  "mean": "slope_estimate mean; leg_damping_offset fitted through "
                          "config/gaits.yaml's downhill gaits",
                  "off": "no slope law (the level damping on every step)"}[slope],
        "drop_grid_m": list(DROPS), "solve_steps": SOLVE_STEPS,
        "objective": "laws chosen by the mean over the training terrains of "
                     f"distribution.score_run (hold {TRAIN_HOLD} steps)",
        "distribution": dataclasses.asdict(dist), "seed": seed,
        "per_speed": [{"speed": r["speed"], "laws_from": r["best"]["laws_from"],
                       "cost": r["best"]["cost"], "recovered": r["best"]["recovered"],
                       "fell": r["best"]["fell"], "n": r["best"]["n"],
                       "fit_error": r["best"]["fit_error"],
                       "candidates": {c["laws_from"]: [c["recovered"], c["fell"], c["n"]]
                                      for c in r["candidates"]},
                       "wall_s": r["wall_s"]} for r in results],
        # the design's own time (speeds read back keep the time they took)
        "wall_s": float(sum(r["wall_s"] for r in results)),
        "workers": f"{workers} local processes, nice 19, shared 2-core machine",
        "tslip_vp": __version__, "git_revision": git_revision(),
        "python": platform.python_version(), "numpy": np.__version__,
        "numba": numba.__version__}
    s_sets = dict(old.sets) if old is not None else {}
    s_sets[vp] = sets
    windows = dict(old.slope_window) if old is not None else {}
    windows[vp] = window
    estimates = dict(old.slope_estimate) if old is not None else {}
    estimates[vp] = estimator(slope)
    sched = Schedule(s_sets, windows, tuning, estimates)
    save_schedule(sched, out, header=header or HEADER)
    return sched
