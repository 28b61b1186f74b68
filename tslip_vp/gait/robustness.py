"""Robustness benchmark: a controller on ground drops it was not tuned for.

A run starts on the level periodic gait of its VP type and speed (config/gaits.yaml,
or solved here for a speed the library does not hold) and meets one of:

- `single`: the ground drops by `drop` at apex `step`;
- `double`: the same drop again `gap` steps later;
- `step_up`: the ground rises by |drop| at apex `step` (`drop` < 0);
- `misperceived`: a single drop whose height the controller perceives off by `error`
  (the APEX events carry ground + error from the drop on);
- `random`: seeded drops of 0-20 cm at random intervals of 8-30 steps, RANDOM_STEPS
  steps (survival, no recovery target).

Recovered (the project's criterion, cases.py): from RECOVER_WITHIN steps after the last
drop on, for HOLD_FOR steps, the apex speed is within 1 % and the mean trunk pitch within
1 deg of the run's level gait. A run off target after that point is stopped there.

The controller comes from gain files: scenario files whose controller section is used,
re-targeted to the run's gait (cases.on_gait). Default: the shipped step-down case files,
the nearest by speed, then by drop height (today's per-case gains); a file without a
tuned height (a per-speed gain set) serves every drop. Runs are grouped by (VP, speed)
into chunks, each chunk run as one batch (core.batch.simulate: every run bit for bit its
Engine run); chunks go to a local process pool or a Dask scheduler (parallel.py), the
same function either way, so the table is the same. `bench/bench_grid.py` measures it.
"""
from __future__ import annotations

import csv
import dataclasses
import math
import os
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from ..core.batch import simulate
from ..core.engine import Controller, Scenario
from ..core.params import ApexState, ControllerParams, ModelParams, SimParams
from ..core.terrain import Terrain
from .cases import HOLD_FOR, RECOVER_WITHIN, on_gait
from .library import GAITS_FILE, gait_key, gait_record, level_gait, load_library, save_library
from .distribution import FELL, _Stop, errors, recovery
from .parallel import run_tasks
from .schedule import (Schedule, ScheduleError, gait_at, is_schedule_file,
                       load_schedule)
from .tuner import CASES_DIR

KINDS = ("single", "double", "step_up", "misperceived", "random")
GROUND_INPUTS = ("apex", "touchdown", "none")
RANDOM_STEPS = 2000
RANDOM_DROPS = (0.0, 0.20)          # m, uniform
RANDOM_INTERVALS = (8, 30)          # steps, uniform (inclusive)
RANDOM_HEIGHT = 0.10                # the drop height that picks a gain file for random terrain
COLUMNS = ["vp", "speed", "drop", "step", "kind", "gap", "error", "seed", "recovered",
           "steps_to_recover", "fall_step", "status", "reason", "steps_run", "worst_late", "gains"]


def _cm(values) -> Tuple[float, ...]:
    return tuple(round(v / 100.0, 6) for v in values)


@dataclass(frozen=True)
class Grid:
    """What `./tslip-vp robustness` runs. Heights in m (> 0: down), steps are apex indices."""
    vps: Tuple[str, ...] = ("vp_a", "vp_b")
    speeds: Tuple[float, ...] = (2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0)
    drops: Tuple[float, ...] = _cm(range(5, 50, 5))
    steps: Tuple[int, ...] = tuple(range(1, 31))          # single drops
    double_steps: Tuple[int, ...] = (1, 10, 20, 30)       # first of the two drops
    gaps: Tuple[int, ...] = (10, 20, 30, 40)
    step_ups: Tuple[float, ...] = _cm(range(1, 11))
    errors: Tuple[float, ...] = _cm((-5, -2, 2, 5))       # perceived minus true drop height
    error_drops: Tuple[float, ...] = _cm((10, 20, 30, 40))
    aux_steps: Tuple[int, ...] = (1, 15, 30)              # step_up and misperceived
    seeds: int = 100                                      # random sequences per VP and speed
    kinds: Tuple[str, ...] = KINDS
    # the controller's ground (CONVENTIONS.md, "Unperceived drops"): 'apex' perceived,
    # 'touchdown' or 'none' unperceived (the plant then reports no ground: NaN)
    ground_input: str = "apex"

    def __post_init__(self):
        def bad(what, why):
            raise ValueError(f"robustness grid: {what} {why}")
        for name in ("steps", "double_steps", "aux_steps", "gaps"):
            if any(int(v) != v or v < 1 for v in getattr(self, name)):
                bad(name, f"{getattr(self, name)} must be whole numbers >= 1 (apex 0 is the start)")
        for name in ("drops", "step_ups", "error_drops"):
            if any(not 0 < v < 1 for v in getattr(self, name)):
                bad(name, f"{getattr(self, name)} must be heights between 0 and 100 cm")
        if any(v <= 0 for v in self.speeds) or self.seeds < 0:
            bad("speeds/seeds", "must be positive")
        if set(self.kinds) - set(KINDS):
            bad("kinds", f"{sorted(set(self.kinds) - set(KINDS))} are not in {list(KINDS)}")
        if self.ground_input not in GROUND_INPUTS:
            bad("ground_input", f"{self.ground_input!r} is not one of {list(GROUND_INPUTS)}")
        if self.ground_input != "apex" and "misperceived" in self.kinds:
            bad("kinds", "'misperceived' needs a perceived ground (ground_input 'apex')")

    def specs(self) -> List["Spec"]:
        out = []
        for vp in self.vps:
            for v in self.speeds:
                if "single" in self.kinds:
                    out += [Spec(vp, v, "single", d, s) for d in self.drops for s in self.steps]
                if "double" in self.kinds:
                    out += [Spec(vp, v, "double", d, s, gap=g) for d in self.drops
                            for s in self.double_steps for g in self.gaps]
                if "step_up" in self.kinds:
                    out += [Spec(vp, v, "step_up", -h, s) for h in self.step_ups
                            for s in self.aux_steps]
                if "misperceived" in self.kinds:
                    out += [Spec(vp, v, "misperceived", d, s, error=e) for d in self.error_drops
                            for e in self.errors for s in self.aux_steps]
                if "random" in self.kinds:
                    out += [Spec(vp, v, "random", 0.0, 0, seed=k) for k in range(self.seeds)]
        return out


QUICK = Grid(speeds=(2.0, 3.5, 5.0), drops=_cm((10, 25, 40)), steps=(1, 12, 30),
             double_steps=(5,), gaps=(10, 40), step_ups=_cm((1, 3)), errors=_cm((-5, 5)),
             error_drops=_cm((10, 40)), aux_steps=(7,), seeds=4)


@dataclass(frozen=True)
class Spec:
    """One run of the benchmark."""
    vp: str
    speed: float
    kind: str
    drop: float                 # m, > 0 down (< 0: a step-up)
    step: int                   # apex of the (first) ground change
    gap: int = 0                # double: steps between the two drops
    error: float = 0.0          # misperceived: perceived minus true height of the drop [m]
    seed: int = -1              # random: the sequence's seed

    def heights(self) -> Tuple[float, ...]:
        """Ground of steps 0, 1, ... (the last one holds)."""
        if self.kind == "random":
            return random_terrain(self.seed)
        if self.kind == "double":
            return (0.0,) * self.step + (-self.drop,) * self.gap + (-2 * self.drop,)
        return (0.0,) * self.step + (-self.drop,)

    @property
    def last_change(self) -> int:
        return self.step + self.gap

    @property
    def n_steps(self) -> int:
        if self.kind == "random":
            return RANDOM_STEPS
        return self.last_change + RECOVER_WITHIN + HOLD_FOR

    @property
    def gain_height(self) -> float:
        """The drop height by which a gain file is chosen."""
        return RANDOM_HEIGHT if self.kind == "random" else abs(self.drop)


def random_terrain(seed: int, n_steps: int = RANDOM_STEPS) -> Tuple[float, ...]:
    """Seeded ground heights: a drop of U(0, 20 cm) after every U{8..30} steps."""
    rng = np.random.default_rng([20260, seed])
    heights, g, i = [], 0.0, 0
    nxt = int(rng.integers(RANDOM_INTERVALS[0], RANDOM_INTERVALS[1] + 1))
    while i < n_steps + 1:
        if i == nxt:
            g -= float(rng.uniform(*RANDOM_DROPS))
            nxt += int(rng.integers(RANDOM_INTERVALS[0], RANDOM_INTERVALS[1] + 1))
        heights.append(g)
        i += 1
    return tuple(heights)


# -- the controller: gain files ----------------------------------------------------------
@dataclass(frozen=True)
class GainFile:
    name: str
    vp: str
    speed: float
    height: Optional[float]     # the drop it was tuned at; None: serves every drop
    controller: ControllerParams


def load_gain_files(where=CASES_DIR):
    """Gain files: one scenario file or a folder of them (downhill files are left out:
    their gains are for a ground that drops at every step), or a gain schedule
    (schedule.py: one set per VP type and speed, interpolated between speeds)."""
    from ..config import load_scenario
    where = Path(where)
    if is_schedule_file(where):
        return load_schedule(where)
    paths = sorted(where.glob("*.yaml")) if where.is_dir() else [where]
    out = []
    for p in paths:
        sc = load_scenario(p)
        if sc.terrain.kind == "downhill":
            continue
        h = abs(sc.terrain.step_height) if sc.terrain.kind == "step_down" else None
        out.append(GainFile(p.stem, sc.controller.vp_type, sc.controller.xdot_des, h, sc.controller))
    if not out:
        raise FileNotFoundError(f"no gain files (non-downhill scenario files) in {str(where)!r}")
    return out


def schedule_gains(schedule: Schedule, vp: str, speed: float, height: float) -> GainFile:
    """The schedule's gains at the run's speed (interpolated), whatever the drop."""
    return GainFile(f"schedule {vp} {speed:g} m/s", vp, speed, None, schedule.gains(vp, speed))


def selector(files):
    """How a run's gains are picked from `files`: by the schedule, or the nearest file."""
    return schedule_gains if isinstance(files, Schedule) else nearest_gains


def nearest_gains(files: Sequence[GainFile], vp: str, speed: float, height: float) -> GainFile:
    """The nearest by speed, then by tuned height; ties go to the lower speed and the
    larger height (the file tuned for the larger perturbation)."""
    mine = [f for f in files if f.vp == vp]
    if not mine:
        raise KeyError(f"no gain file for {vp}")
    return min(mine, key=lambda f: (round(abs(f.speed - speed), 9), f.speed,
                                    round(abs(f.height - height), 9) if f.height is not None else 0.0,
                                    -(f.height or 0.0)))


# -- gaits ---------------------------------------------------------------------------------
def gaits_for(vps: Iterable[str], speeds: Iterable[float], lib: Optional[dict] = None,
              progress=print) -> Dict[str, dict]:
    """Level gait records for every (VP, speed): the library's, or solved now (seeded from
    the library's gaits at the neighbouring speeds, schedule.gait_at)."""
    lib = load_library(GAITS_FILE) if lib is None else lib
    out = {}
    for vp in vps:
        for v in speeds:
            out[gait_key(vp, v)] = gait_at(vp, v, lib, progress=progress)
    return out


def foot_clearance(gait: dict, model: ModelParams = ModelParams()) -> float:
    """Height of the foot above the ground at the gait's apex (leg at rest length and at
    theta_td): a step-up higher than this trips (CONVENTIONS.md, 'trip')."""
    a = gait["initial"]
    return (a["y"] - model.d_hip * math.sin(a["theta"]) - model.l0 * math.sin(gait["theta_td"]))


# -- one run -------------------------------------------------------------------------------
class MisperceivingController(Controller):
    """A controller whose APEX events carry the ground shifted by `shift` from apex `step` on."""

    def __init__(self, cp, d_hip, obs0, c, step: int, shift: float):
        super().__init__(cp, d_hip, obs0, c)
        self._step, self._shift = step, shift

    def on_apex(self, apex):
        if apex.step >= self._step:
            apex = dataclasses.replace(apex, ground=apex.ground + self._shift)
        return super().on_apex(apex)


def scenario_of(spec: Spec, gait: dict, gains: ControllerParams,
                ground_input: str = "apex") -> Scenario:
    """The scenario of a run (what `./tslip-vp simulate` reruns; misperception aside);
    unperceived (ground_input 'touchdown' | 'none'): a plant that reports no ground."""
    cp = dataclasses.replace(on_gait(gains, gait), ground_input=ground_input)
    return Scenario(model=ModelParams(c=gait["c"]),
                    sim=SimParams(ground_sensing=ground_input == "apex"),
                    terrain=Terrain(kind="sequence", heights=spec.heights()),
                    initial=ApexState(**gait["initial"]), controller=cp, n_steps=spec.n_steps)


# what a run keeps per step (batch.simulate's fields): judge needs no more
RUN_FIELDS = ("apex_x_dot", "mean_theta_step", "valid")


def judge(spec: Spec, gait: dict, x_dot, mean_theta, valid, status: str) -> dict:
    """Recovered / steps to recover / fall step from a run's per-step apex speed, mean
    pitch and valid flags and how it ended ('completed', 'stopped' off target, or the
    plant's 'fall' | 'damping_limit' | 'error'); recovered as distribution.recovery
    decides it, with the benchmark's hold (HOLD_FOR steps)."""
    valid = np.asarray(valid, dtype=bool)
    fell = status in FELL
    err = errors(np.asarray(x_dot)[valid], np.asarray(mean_theta)[valid], spec.speed,
                 gait["mean_theta_step"])
    n_valid = len(err)
    late = err[spec.last_change + RECOVER_WITHIN:]
    row = {"fall_step": n_valid if fell else -1, "steps_run": n_valid,
           "worst_late": float(late.max()) if len(late) else float("nan")}
    if spec.kind == "random":
        row.update(recovered=not fell and n_valid >= spec.n_steps, steps_to_recover=-1)
    else:
        rec = recovery(err, spec.last_change, HOLD_FOR, fell)
        row.update(recovered=rec.recovered, steps_to_recover=rec.steps_to_recover)
    row["status"] = ("recovered" if row["recovered"] else status if fell else
                     "survived" if spec.kind == "random" else "off_target")
    return row


def off_target(specs: Sequence[Spec], speed: float, gait: dict) -> _Stop:
    """The runs' stop rule: past its recovery point a step off target (error > 1, as
    `recovery` judges it) decides a run, it cannot recover: it is stopped there. Random
    terrain runs to its end."""
    return _Stop([s.n_steps if s.kind == "random" else s.last_change + RECOVER_WITHIN
                  for s in specs], speed, gait["mean_theta_step"], margin=0)


def _controller(shifts: Dict[int, Tuple[int, float]], b: int, sc: Scenario, obs0):
    """Run b's controller: a MisperceivingController for the runs in `shifts`."""
    if b not in shifts:
        return None
    step, shift = shifts[b]
    return MisperceivingController(sc.controller, sc.model.d_hip, obs0, sc.model.c, step, shift)


def run_chunk(specs: Sequence[Spec], gait: dict, gains: Dict[float, GainFile],
              ground_input: str = "apex", full: bool = False) -> List[dict]:
    """Runs of one (VP, speed), as one batch (core.batch.simulate); gains: the gain file
    for each drop height. A row per spec, in order. Unless `full`, a run off target past
    its recovery point is stopped there (`off_target`); full: every run to its end."""
    speed = specs[0].speed if specs else 0.0
    if any((s.vp, s.speed) != (specs[0].vp, speed) for s in specs):
        raise ValueError("run_chunk: the runs of one chunk share their VP type and speed")
    scs = [scenario_of(s, gait, gains[s.gain_height].controller, ground_input) for s in specs]
    # misperceived: the perceived ground is the true one minus the error in the drop's height
    shifts = {b: (s.step, -s.error) for b, s in enumerate(specs) if s.kind == "misperceived"}
    res = simulate(scs, fields=RUN_FIELDS, stop=None if full else off_target(specs, speed, gait),
                   controller=partial(_controller, shifts) if shifts else None)
    out = []
    for b, spec in enumerate(specs):
        r, summ = res.rows[b, :res.n_rows[b]], res.summaries[b]
        row = dataclasses.asdict(spec)
        row.update(judge(spec, gait, r[:, 0], r[:, 1], r[:, 2] > 0.5, summ.status),
                   gains=gains[spec.gain_height].name,
                   reason=summ.reason if summ.status in FELL else "")
        out.append(row)
    return out


def run_spec(spec: Spec, gait: dict, gains: GainFile, ground_input: str = "apex") -> dict:
    """One run of the benchmark: its row."""
    return run_chunk([spec], gait, {spec.gain_height: gains}, ground_input)[0]


def chunks(specs: Sequence[Spec], files: Sequence[GainFile], gaits: Dict[str, dict],
           size: int = 24, select=nearest_gains, ground_input: str = "apex",
           full: bool = False) -> List[tuple]:
    """run_chunk's tasks: runs of one (VP, speed), `size` at most, the longest first (the
    most steps to run: random terrain), so that no worker is left with a long chunk at
    the end."""
    by: Dict[tuple, List[Spec]] = {}
    for s in specs:
        by.setdefault((s.vp, s.speed), []).append(s)
    out = []
    for (vp, v), group in by.items():
        gains = {s.gain_height: select(files, vp, v, s.gain_height) for s in group}
        for j in range(0, len(group), size):
            out.append((group[j:j + size], gaits[gait_key(vp, v)], gains, ground_input, full))
    return sorted(out, key=lambda task: -sum(s.n_steps for s in task[0]))


def run_grid(specs: Sequence[Spec], files: Sequence[GainFile], gaits: Dict[str, dict],
             workers: Optional[int] = None, scheduler: Optional[str] = None,
             progress=print, select=nearest_gains, ground_input: str = "apex",
             full: bool = False) -> List[dict]:
    """Every run, on a process pool or a Dask cluster; rows in the order of `specs`.
    select(files, vp, speed, height) -> GainFile picks a run's gains (default: the
    nearest file; a gain schedule may interpolate and return a GainFile of its own).
    full: no run is stopped off target (run_chunk)."""
    work = chunks(specs, files, gaits, select=select, ground_input=ground_input, full=full)
    t0 = time.time()
    done, shown, rows = 0, 0.0, {}
    total = len(specs)

    def report(part):
        nonlocal done, shown
        done += len(part)
        for r in part:
            rows[_key(r)] = r
        el = time.time() - t0
        if done < total and el - shown < 10.0:       # a line every 10 s, and the last
            return
        shown = el
        ok = sum(r["recovered"] for r in rows.values())
        progress(f"[{done}/{total}] runs, {ok} recovered ({100 * ok / done:.0f} %), "
                 f"{el:.0f} s" + (f", about {el / done * (total - done):.0f} s left"
                                  if done < total else ""))

    run_tasks(run_chunk, work, workers=workers, scheduler=scheduler, on_done=report)
    return [rows[_key(dataclasses.asdict(s))] for s in specs]


def _key(r: dict) -> tuple:
    return tuple(r[k] for k in ("vp", "speed", "kind", "drop", "step", "gap", "error", "seed"))


# -- table -----------------------------------------------------------------------------------
def write_csv(rows: Sequence[dict], path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in COLUMNS})
    return path


def read_csv(path: Path) -> List[dict]:
    ints = {"step", "gap", "seed", "steps_to_recover", "fall_step", "steps_run"}
    floats = {"speed", "drop", "error", "worst_late"}
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k in ints:
                r[k] = int(r[k])
            for k in floats:
                r[k] = float(r[k])
            r["recovered"] = r["recovered"] == "True"
            out.append(r)
    return out


def spec_of(row: dict) -> Spec:
    return Spec(row["vp"], float(row["speed"]), row["kind"], float(row["drop"]), int(row["step"]),
                int(row["gap"]), float(row["error"]), int(row["seed"]))


def largest_recoverable(rows: Sequence[dict], vp: str, speed: float, kind: str = "single",
                        fraction: float = 1.0) -> float:
    """The largest drop up to which every grid drop (from the smallest) recovers in at
    least `fraction` of its runs; 0 if the smallest does not."""
    best = 0.0
    for d in sorted({r["drop"] for r in rows if r["kind"] == kind and r["drop"] > 0}):
        sel = [r for r in rows if r["vp"] == vp and r["speed"] == speed and r["kind"] == kind
               and r["drop"] == d]
        if not sel:
            continue
        if np.mean([r["recovered"] for r in sel]) + 1e-12 < fraction:
            break
        best = d
    return best


def _percents(rows, vp, speed, values, key) -> List[str]:
    """Recovered % of the rows of (vp, speed) at each value of key(row); '-' if none."""
    cells = []
    for x in values:
        sel = [r for r in rows if r["vp"] == vp and r["speed"] == speed and key(r) == x]
        cells.append(f"{100 * np.mean([r['recovered'] for r in sel]):.0f}" if sel else "-")
    return cells


def summary_markdown(rows: Sequence[dict], meta: dict) -> str:
    """The summary a reader starts from: fractions per VP type and kind, per speed, the
    largest recoverable drop, step-ups, misperception, random terrain."""
    def frac(sel):
        return (f"{sum(r['recovered'] for r in sel)}/{len(sel)} "
                f"({100 * np.mean([r['recovered'] for r in sel]):.0f} %)") if sel else "-"
    vps = sorted({r["vp"] for r in rows})
    speeds = sorted({r["speed"] for r in rows})
    lines = [f"# Robustness with the gains of {meta['gains']}", "",
             f"{len(rows)} runs ({meta['wall_s']:.0f} s on {meta['workers']}); recovered: from "
             f"{RECOVER_WITHIN} steps after the last drop, apex speed within 1 % and mean trunk "
             f"pitch within 1 deg of the level gait for {HOLD_FOR} steps. Random terrain: "
             f"{RANDOM_STEPS} steps without a fall. Table: robustness.csv.", "",
             "| kind | " + " | ".join(v.upper() for v in vps) + " |",
             "|---|" + "---|" * len(vps)]
    for kind in KINDS:
        if any(r["kind"] == kind for r in rows):
            lines.append(f"| {kind} | " + " | ".join(
                frac([r for r in rows if r["kind"] == kind and r["vp"] == vp]) for vp in vps) + " |")
    for kind in ("single", "double"):
        sub = [r for r in rows if r["kind"] == kind]
        if not sub:
            continue
        drops = sorted({r["drop"] for r in sub})
        lines += ["", f"**{kind} drops: recovered fraction by speed and drop** "
                  f"(largest drop recovered at every step, from the smallest: last column)", "",
                  "| VP | speed | " + " | ".join(f"{100 * d:.0f} cm" for d in drops) + " | largest |",
                  "|---|---|" + "---|" * (len(drops) + 1)]
        for vp in vps:
            for v in speeds:
                cells = _percents(sub, vp, v, drops, lambda r: r["drop"])
                big = largest_recoverable(rows, vp, v, kind)
                lines.append(f"| {vp.upper()} | {v:g} | " + " | ".join(cells)
                             + f" | {100 * big:.0f} cm |")
    up = [r for r in rows if r["kind"] == "step_up"]
    if up:
        hs = sorted({-r["drop"] for r in up})
        clear = meta.get("foot_clearance_cm", {})
        lines += ["", "**Step-ups: recovered fraction** (the model's limit: the foot's height "
                  "above the ground at apex, last column; a higher step trips)", "",
                  "| VP | speed | " + " | ".join(f"{100 * h:.0f} cm" for h in hs) + " | clearance |",
                  "|---|---|" + "---|" * (len(hs) + 1)]
        for vp in vps:
            for v in speeds:
                cells = _percents(up, vp, v, hs, lambda r: -r["drop"])
                c = clear.get(gait_key(vp, v))
                lines.append(f"| {vp.upper()} | {v:g} | " + " | ".join(cells)
                             + (f" | {c:.1f} cm |" if c is not None else " | - |"))
    mis = [r for r in rows if r["kind"] == "misperceived"]
    if mis:
        errs = sorted({r["error"] for r in mis})
        lines += ["", "**Misperceived drops: recovered fraction by perception error** "
                  "(perceived minus true drop height; the same drops perceived exactly: "
                  "the single-drop rows)", "",
                  "| VP | " + " | ".join(f"{100 * e:+.0f} cm" for e in errs) + " | exact |",
                  "|---|" + "---|" * (len(errs) + 1)]
        for vp in vps:
            ds = {r["drop"] for r in mis if r["vp"] == vp}
            exact = [r for r in rows if r["kind"] == "single" and r["vp"] == vp and r["drop"] in ds]
            lines.append(f"| {vp.upper()} | " + " | ".join(
                frac([r for r in mis if r["vp"] == vp and r["error"] == e]) for e in errs)
                + f" | {frac(exact)} |")
    rnd = [r for r in rows if r["kind"] == "random"]
    if rnd:
        lines += ["", f"**Random terrain** (drops U(0, 20 cm) every U{{8..30}} steps, "
                  f"{RANDOM_STEPS} steps): sequences without a fall", "",
                  "| VP | " + " | ".join(f"{v:g} m/s" for v in speeds) + " |",
                  "|---|" + "---|" * len(speeds)]
        for vp in vps:
            lines.append(f"| {vp.upper()} | " + " | ".join(
                frac([r for r in rnd if r["vp"] == vp and r["speed"] == v]) for v in speeds) + " |")
    lines += ["", "Gain files used (nearest by speed, then drop height):", ""]
    used = sorted({(r["vp"], r["speed"], r["gains"]) for r in rows if r["kind"] != "random"})
    for vp in vps:
        for v in speeds:
            names = sorted({g for p, s, g in used if p == vp and s == v})
            if names:
                lines.append(f"- {vp.upper()} {v:g} m/s: " + ", ".join(names))
    return "\n".join(lines) + "\n"


# -- the benchmark -----------------------------------------------------------------------------
TABLE, SUMMARY, META, GAITS = "robustness.csv", "robustness.md", "robustness.json", "robustness_gaits.yaml"


def benchmark(out: Path, grid: Grid = Grid(), gains=CASES_DIR, workers: Optional[int] = None,
              scheduler: Optional[str] = None, progress=print,
              select=None) -> Tuple[List[dict], dict]:
    """Run the grid; write the table, the summary, the gaits and what was run (provenance)
    to `out`; return (rows, meta). The figures are analysis/robustness_figures.py's."""
    import json
    import platform
    from .. import __version__
    from ..provenance import git_revision, package_versions
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    files = load_gain_files(gains)
    select = select or selector(files)
    gaits = gaits_for(grid.vps, grid.speeds, progress=progress)
    save_library(gaits, out / GAITS, header="# level gaits the robustness runs start from "
                 "(config/gaits.yaml's, or solved by ./tslip-vp robustness)\n")
    clearance = {k: 100 * foot_clearance(g) for k, g in gaits.items()}
    specs = grid.specs()
    t_runs = time.time()
    progress(f"{len(specs)} runs ({', '.join(grid.kinds)}) with gains from {gains}, "
             f"{'on ' + scheduler if scheduler else f'{workers or os.cpu_count()} local workers'}")
    rows = run_grid(specs, files, gaits, workers=workers, scheduler=scheduler, progress=progress,
                    select=select, ground_input=grid.ground_input)
    meta = {"gains": _shown(gains), "grid": {k: list(v) if isinstance(v, tuple) else v
                                          for k, v in dataclasses.asdict(grid).items()},
            "runs": len(rows), "wall_s": time.time() - t0,
            # where the time went: gain files and gaits (solving those the library lacks),
            # then the runs; and how many steps they simulated (valid steps)
            "phases_s": {"gains_and_gaits": t_runs - t0, "runs": time.time() - t_runs},
            "steps_simulated": int(sum(r["steps_run"] for r in rows)),
            "foot_clearance_cm": clearance,
            "workers": scheduler or f"{workers or os.cpu_count()} local processes",
            "tslip_vp": __version__, "git_revision": git_revision(),
            "python": platform.python_version(),
            "packages": {k: v for k, v in package_versions().items() if k in ("numpy", "numba")}}
    write_csv(rows, out / TABLE)
    (out / META).write_text(json.dumps(meta, indent=1) + "\n")
    (out / SUMMARY).write_text(summary_markdown(rows, meta))
    return rows, meta


def _shown(path) -> str:
    """A path as the user would write it: relative to the repository if inside it."""
    from .tuner import ROOT
    p = Path(path).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)


def row_scenario(out: Path, index: int, select=None) -> Tuple[Scenario, dict]:
    """The scenario of row `index` of a benchmark's table in `out` (a misperceived row's
    scenario is its true terrain: simulate perceives it exactly)."""
    import json
    import yaml
    from .tuner import ROOT
    out = Path(out)
    rows = read_csv(out / TABLE)
    if not 0 <= index < len(rows):
        raise IndexError(f"row {index} is not in {out / TABLE} ({len(rows)} rows)")
    row = rows[index]
    meta = json.loads((out / META).read_text())
    gaits = yaml.safe_load((out / GAITS).read_text())
    spec = spec_of(row)
    files = load_gain_files(ROOT / meta["gains"])
    gains = (select or selector(files))(files, spec.vp, spec.speed, spec.gain_height)
    if gains.name != row["gains"]:
        raise KeyError(f"row {index} ran with gains {row['gains']!r}; {meta['gains']} now gives "
                       f"{gains.name!r}")
    # by the record's own speed: folders written before gait_key kept a speed's digits
    # key a 2.25 m/s gait as 2.2
    gait = next((g for g in gaits.values() if g.get("vp_type") == spec.vp
                 and abs(g.get("speed", -1.0) - spec.speed) < 1e-9), None)
    if gait is None:
        raise KeyError(f"{out / GAITS} holds no {spec.vp} gait at {spec.speed:g} m/s")
    return scenario_of(spec, gait, gains.controller,
                       meta["grid"].get("ground_input", "apex")), row
