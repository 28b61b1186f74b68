"""Reproduction sweeps: every shipped case run in-process, tabulated, compared with the paper.

Each case's parameter file (config/cases/<case>.yaml, what the nodes load) is
simulated with the sampled hip law, in batches (core.batch); chunks of cases go
to local processes or, given a scheduler address, to a Dask cluster (`Workers`):
the same function either way, so the table is the same. The table (Markdown +
CSV) goes to `out`; the figures are drawn from the returned rows by
analysis/paper_figures.py (gait/ never imports analysis/).

Beside the case files, the same cases run with the gain schedule (config/schedule.yaml,
its gains at the case's speed for every drop; cases.schedule_scenario): same terrain,
start and criterion (distribution.recovery, cases.py), the columns schedule_*; a case
the schedule does not recover and its own file does is marked `needs_own_gains`. The
table's other columns (the gait, forces, work), the figures and the paper comparison are
the case files' runs.
"""
from __future__ import annotations

import csv
import dataclasses
import math
import os
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..config import SAFE_LOADER, load_scenario
from ..core.metrics import COL, StepResult, StepResults
from .cases import I_SD, RECOVER_WITHIN, Case, all_cases, score, target_record
from .library import GAITS_FILE, load_library
from .parallel import Workers, progress_lines
from .schedule import SCHEDULE_FILE
from .tuner import CASES_DIR

# the paper's stated ranges (section IV-C, V)
PAPER = {
    "level_duty": {"vp_a": (0.40, 0.28), "vp_b": (0.35, 0.25)},   # at 2 and 5 m/s
    "downhill_duty": (0.20, 0.32),
    "level_peak_grf": (2.0, 2.7),                                   # BW, 2 -> 5 m/s
    "downhill_peak_grf_max": 5.4,
}
DUTY_TOL = 0.02           # a duty factor within 2 points of the paper's line matches
ROUND_TOL = 0.005         # the paper quotes whole percent: 32.4 % is "32 %"
GRF_TOL = 0.1             # BW

COLUMNS = ["case", "kind", "vp", "speed", "height_cm", "recovered", "steps_to_recover",
           "schedule_recovered", "schedule_steps_to_recover", "schedule_status",
           "needs_own_gains", "rho_open", "rho_closed",
           "c", "duty_factor", "stance_start_pct", "stance_end_pct", "peak_grf_y_bw", "peak_brake_bw", "peak_prop_bw",
           "net_leg_work_J", "net_hip_work_J", "delta_E_P_J", "flags"]


def run_cases(case_names: Sequence[str], cases_dir: str = str(CASES_DIR),
              gaits_file: str = str(GAITS_FILE), details: bool = False,
              compare: bool = False) -> List[dict]:
    """Simulate shipped case files (what the nodes load) as one batch; per case its
    outcome and per-step results (`rows`, columns metrics.FIELDS; `with_steps` makes
    the dicts). details: a downhill case is run once, by comparison.case_details (the
    same run, with the paper comparison's tick metrics: `details`), not in the batch.
    compare: details, and a step-down too carries its `details` (and `steps`), made here
    from its run in the batch, with the comparison's two other runs of it
    (comparison.extra_scenarios) in batches too: the comparison then runs nothing."""
    import yaml
    from ..core.batch import simulate
    from .cases import case_by_name
    details = details or compare
    lib = load_library(gaits_file)
    out, todo = [], []
    for name in case_names:
        case = case_by_name(name)
        path = Path(cases_dir) / f"{case.name}.yaml"
        if not path.exists():
            try:
                target_record(case, lib)
                why = f"{path.name} does not exist (not tuned)"
            except KeyError as e:
                why = f"no case file: {e.args[0]}"
            out.append({"case": case.name, "missing": why})
            continue
        sc = load_scenario(path)
        target = target_record(case, lib)
        tuning = (yaml.load(path.read_text(), Loader=SAFE_LOADER).get("tuning") or {}).get(
            "ros__parameters", {})
        run = {"case": case.name,
               "rho_open": max(target.get("open_loop_eigenvalues", [float("nan")])),
               "rho_closed": tuning.get("rho_linear", float("nan")), "c_level": sc.model.c,
               "m": sc.model.m, "g": sc.model.g}
        out.append(run)
        if details and case.kind == "downhill":
            from .comparison import case_details
            run["details"] = d = case_details(case.name, cases_dir, scenario=sc)
            run["steps"] = d["steps"]
            _finish(run, case, sc, target, *([r[f] for r in d["steps"]] for f in _FINISH),
                    d["status"])
            continue
        todo.append((run, case, sc, target))
    extra = [t for t in todo if compare and t[1].kind == "step_down"]
    if extra:
        from .comparison import extra_scenarios
        plain, free = zip(*(extra_scenarios(t[2]) for t in extra))
        free = _free_runs(extra, free)
    batch = simulate([t[2] for t in todo] + (list(plain) if extra else []))
    for j, (run, case, sc, target) in enumerate(todo):
        rows = batch.rows[j, :batch.n_rows[j]]
        _finish(run, case, sc, target, *rows[:, [COL[f] for f in _FINISH]].T.tolist(),
                batch.summaries[j].status)
        run["rows"] = rows
    for i, (run, case, sc, _) in enumerate(extra):
        from .comparison import case_details, plain_drop_step
        with_steps(run)
        drop = StepResult.from_row(batch.rows[len(todo) + i, I_SD])
        run["details"] = case_details(
            case.name, cases_dir, known={"steps": run["steps"], "status": run["status"]},
            extras={"plain_drop_step": plain_drop_step(drop),
                    "recovered_without_offsets": free[i]}, scenario=sc)
    return out


def _free_runs(todo, scenarios) -> List[bool]:
    """Whether each case (todo: run_cases') recovers in its scenario (comparison: without
    the step offsets), as cases.score judges it, run as one batch stopped where a run
    cannot recover any more (as run_schedule)."""
    from ..core.batch import simulate
    from .cases import outcome
    from .distribution import FELL, _Stop
    from .robustness import RUN_FIELDS
    rules = [_Stop([I_SD + RECOVER_WITHIN], case.speed, target["mean_theta_step"], margin=0)
             for _, case, _, target in todo]
    batch = simulate(scenarios, fields=RUN_FIELDS, stop=_EachRun(rules))
    out = []
    for j, (_, case, _, target) in enumerate(todo):
        rows = batch.rows[j, :batch.n_rows[j]]
        valid = rows[:, 2] > 0.5
        status = batch.summaries[j].status
        out.append(outcome(case, rows[valid, 0], rows[valid, 1], status in FELL, status,
                           target).recovered)
    return out


# what _finish reads of a run's steps
_FINISH = ("apex_x_dot", "mean_theta_step", "valid", "leg_damping")


def _finish(run: dict, case: Case, sc, target: dict, x_dot: list, mean_theta: list,
            valid: list, leg_damping: list, status: str):
    """A case file's run: its outcome and final damping, from its steps' fields _FINISH
    (lists, step 0 first; no StepResult objects made)."""
    from .cases import outcome
    fell = bool(valid) and not valid[-1]
    run["status"] = status
    ok = len(valid) - 1 if fell else len(valid)
    run["outcome"] = dataclasses.asdict(outcome(case, x_dot[:ok], mean_theta[:ok], fell,
                                                run["status"], target))
    # the damping the controller commanded for the last step (downhill: the gait's)
    run["c_final"] = leg_damping[-1] if leg_damping else sc.model.c


def run_schedule(case_names: Sequence[str], schedule: str = str(SCHEDULE_FILE),
                 gaits_file: str = str(GAITS_FILE)) -> List[dict]:
    """The cases run with a gain schedule file, as one batch: per case its outcome (judged
    as the case files' runs are), its run status and per-step apex speed; a run off target
    past its recovery point is stopped there (it cannot recover: robustness.off_target)."""
    from ..core.batch import simulate
    from .cases import case_by_name, outcome, schedule_scenario
    from .distribution import FELL, _Stop
    from .robustness import RUN_FIELDS
    from .schedule import ScheduleError, shipped
    lib = load_library(gaits_file)
    sched = shipped(schedule)
    out, todo = [], []
    for name in case_names:
        case = case_by_name(name)
        run = {"case": case.name, "gains": "schedule"}
        out.append(run)
        try:
            sc, target = schedule_scenario(case, lib, sched), target_record(case, lib)
        except (ScheduleError, KeyError) as e:
            run["missing"] = str(e.args[0])
            continue
        todo.append((run, case, sc, _Stop([I_SD + RECOVER_WITHIN], case.speed,
                                          target["mean_theta_step"], margin=0), target))
    batch = simulate([t[2] for t in todo], fields=RUN_FIELDS, stop=_EachRun([t[3] for t in todo]))
    for j, (run, case, sc, _, target) in enumerate(todo):
        rows = batch.rows[j, :batch.n_rows[j]]
        valid = rows[:, 2] > 0.5
        run["status"] = batch.summaries[j].status
        run["apex_x_dot"] = rows[valid, 0]
        run["outcome"] = dataclasses.asdict(outcome(case, rows[valid, 0], rows[valid, 1],
                                                    run["status"] in FELL, run["status"], target))
    return out


class _EachRun:
    """A batch stop rule made of one rule per run (picklable)."""

    def __init__(self, rules):
        self.rules = list(rules)

    def __call__(self, b: int, rows) -> bool:
        return self.rules[b](0, rows)

    def bounds(self, b: int):
        return self.rules[b].bounds(0)


def with_steps(run: dict) -> dict:
    """A run of run_cases with its result rows as `steps`: StepResult.as_dict() dicts."""
    if "rows" in run:
        run["steps"] = [StepResult.dict_from_row(r) for r in run.pop("rows")]
    return run


def run_case(case_name: str, cases_dir: str = str(CASES_DIR),
             gaits_file: str = str(GAITS_FILE)) -> dict:
    """One shipped case file simulated: its run, with `steps`."""
    return with_steps(run_cases([case_name], cases_dir, gaits_file)[0])


def chunks_of(items: Sequence, n: int) -> List[list]:
    """items in n contiguous chunks of (nearly) equal size, none empty."""
    items = list(items)
    n = max(1, min(n, len(items)))
    k, r = divmod(len(items), n)
    out, i = [], 0
    for j in range(n):
        m = k + (1 if j < r else 0)
        out.append(items[i:i + m])
        i += m
    return out


def run_all(case_names: Sequence[str], workers: Optional[int] = None,
            scheduler: Optional[str] = None, progress=print, pool: Optional[Workers] = None,
            schedule: Optional[str] = None, on_runs=None, **kw) -> List[dict]:
    """run_cases over every case, in chunks on local processes or a Dask cluster (or on
    `pool`); the runs carry their per-step results as `steps` dicts, in the order of
    case_names. schedule: a gain schedule file: each run also carries the case run with
    it as `schedule` (run_schedule), its chunks after the case files'. on_runs(runs):
    called with the case files' runs done so far after each of their chunks, in the order
    of case_names (the schedule's chunks may still run), e.g. to draw from them meanwhile."""
    if pool is None:
        with Workers(workers, scheduler) as w:
            return run_all(case_names, progress=progress, pool=w, schedule=schedule,
                           on_runs=on_runs, **kw)
    names = list(case_names)
    # a few chunks per worker (a worker slowed by a busy machine holds up less); on a
    # cluster of unknown size, chunks of about 4 cases
    n = 2 * pool.workers if pool.local else math.ceil(len(names) / 4)
    chunks = chunks_of(names, n)
    if on_runs is not None and pool.local:
        # the case files' runs in chunks of 8 in the order of the names (the paper's: VP_A
        # step-downs, VP_B, downhill), so the figures of the first ones can start early
        chunks = chunks_of(names, max(n, math.ceil(len(names) / 8)))
    tasks = [(run_cases, c, kw) for c in chunks]
    if schedule is not None:
        gk = {"gaits_file": kw["gaits_file"]} if "gaits_file" in kw else {}
        tasks += [(run_schedule, c, dict(gk, schedule=str(schedule)))
                  for c in chunks_of(names, n)]
    # all submitted at once (a pool runs them in this order); waited for in this order
    futures = [pool.submit(_task, t) for t in tasks]
    done = progress_lines(progress, len(tasks), "chunk of cases")
    parts, own = [], []
    for f in futures:
        parts.append(f.result())
        done(parts[-1])
        if len(parts) <= len(chunks):
            own += [with_steps(r) for r in parts[-1]]
            if on_runs is not None:
                on_runs(own)
    by_schedule = [r for part in parts[len(chunks):] for r in part]
    for r, s in zip(own, by_schedule):
        r["schedule"] = s
    return own


def _task(task):
    fn, names, kw = task
    return fn(names, **kw)


def _interp(pair, speed):
    a, b = pair
    return a + (b - a) * (speed - 2.0) / 3.0


def schedule_columns(run: dict, own_recovered: bool) -> dict:
    """The schedule's columns of a row (empty without a schedule run)."""
    s = run.get("schedule")
    if s is None:
        return {}
    if "missing" in s:
        return {"schedule_recovered": False, "schedule_steps_to_recover": -1,
                "schedule_status": s["missing"], "needs_own_gains": own_recovered}
    o = s["outcome"]
    status = "recovered" if o["recovered"] else {"stopped": "off target"}.get(
        s["status"], f"{s['status']} at step {o['steps_run']}" if s["status"] != "completed"
        else "off target")
    return {"schedule_recovered": bool(o["recovered"]),
            "schedule_steps_to_recover": o["steps_to_recover"], "schedule_status": status,
            "needs_own_gains": bool(own_recovered and not o["recovered"])}


def row_of(case: Case, run: dict) -> dict:
    if "missing" in run:
        return {"case": case.name, "kind": case.kind, "vp": case.vp_type, "speed": case.speed,
                "height_cm": case.height * 100, "recovered": False, "flags": run["missing"],
                **schedule_columns(run, False)}
    steps = StepResults(run["steps"])
    o = run["outcome"]
    flags = []
    m, g = run["m"], run["g"]
    dEp = m * g * case.height
    if case.kind == "step_down":
        ref, pert = steps[0], steps[min(I_SD, len(steps) - 1)]
        duty = ref.duty_factor
        line = _interp(PAPER["level_duty"][case.vp_type], case.speed)
        if abs(duty - line) > DUTY_TOL:
            flags.append(f"level duty {duty:.3f} vs paper {line:.3f}")
        grf_line = _interp(PAPER["level_peak_grf"], case.speed)
        if abs(ref.peak_grf_y_bw - grf_line) > GRF_TOL:
            flags.append(f"level peak GRF {ref.peak_grf_y_bw:.2f} BW vs paper {grf_line:.2f}")
        at = pert
    else:
        at = steps[-1]
        duty = at.duty_factor
        lo, hi = PAPER["downhill_duty"]
        if not lo - ROUND_TOL <= duty <= hi + ROUND_TOL:
            flags.append(f"downhill duty {duty:.3f} outside paper {lo:.2f}-{hi:.2f}")
        if at.peak_grf_y_bw > PAPER["downhill_peak_grf_max"] + GRF_TOL:
            flags.append(f"downhill peak GRF {at.peak_grf_y_bw:.2f} BW above paper's 5.4")
    if not o["recovered"]:
        flags.append("NOT recovered" if case.kind == "step_down" else "NOT periodic")
    leg = at.work_spring_pos + at.work_spring_neg + at.work_damper
    hip = at.work_hip_pos + at.work_hip_neg
    return {"case": case.name, "kind": case.kind, "vp": case.vp_type, "speed": case.speed,
            "height_cm": round(case.height * 100), "recovered": bool(o["recovered"]),
            "steps_to_recover": o["steps_to_recover"], **schedule_columns(run, o["recovered"]),
            "rho_open": run["rho_open"], "rho_closed": run["rho_closed"],
            "c": run["c_final"] if case.kind == "downhill" else run["c_level"],
            "duty_factor": duty, "stance_start_pct": (ref if case.kind == "step_down" else at).stance_start_pct,
            "stance_end_pct": (ref if case.kind == "step_down" else at).stance_end_pct,
            "peak_grf_y_bw": at.peak_grf_y_bw,
            "peak_brake_bw": at.min_grf_x_bw, "peak_prop_bw": at.peak_grf_x_bw,
            "net_leg_work_J": leg, "net_hip_work_J": hip, "delta_E_P_J": dEp,
            "flags": "; ".join(flags)}


def write_table(rows: List[dict], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "reproduction.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in COLUMNS})
    fmt = {"speed": "{:.0f}", "c": "{:.0f}", "duty_factor": "{:.3f}", "peak_grf_y_bw": "{:.2f}",
           "stance_start_pct": "{:.0f}", "stance_end_pct": "{:.0f}", "rho_open": "{:.3f}",
           "rho_closed": "{:.3f}",
           "peak_brake_bw": "{:.2f}", "peak_prop_bw": "{:.2f}", "net_leg_work_J": "{:.1f}",
           "net_hip_work_J": "{:.1f}", "delta_E_P_J": "{:.1f}"}
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        cells = []
        for k in COLUMNS:
            v = r.get(k, "")
            if k == "needs_own_gains":          # the mark: only where it holds
                v = "**yes**" if v is True else ""
            cells.append(fmt[k].format(v) if k in fmt and isinstance(v, (int, float)) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    (out / "reproduction_table.md").write_text("\n".join(lines) + "\n")


def write_generated(readme: Path, begin: str, end: str, text: str) -> List[Path]:
    """Put text between the markers begin and end of readme (a README with generated
    sections); [readme] if it has them, else []."""
    if not readme.exists() or begin not in readme.read_text():
        return []
    head, rest = readme.read_text().split(begin, 1)
    tail = rest.split(end, 1)[1] if end in rest else ""
    readme.write_text(head + begin + "\n" + text + end + tail)
    return [readme]


# results/README.md holds the schedule's outcome between these markers
SCHEDULE_BEGIN = "<!-- schedule outcome: generated by ./tslip-vp reproduce, do not edit -->"
SCHEDULE_END = "<!-- end of the generated schedule outcome -->"


def schedule_outcome(rows: Sequence[dict], schedule: str) -> str:
    """The schedule's outcome on the cases, in words (results/README.md)."""
    def count(sel):
        sel = list(sel)
        return f"{sum(bool(r.get('schedule_recovered')) for r in sel)}/{len(sel)}"
    sd = [r for r in rows if r["kind"] == "step_down"]
    dh = [r for r in rows if r["kind"] == "downhill"]
    own = [r for r in rows if r.get("needs_own_gains")]
    neither = [r for r in rows if not r.get("schedule_recovered") and not r.get("recovered")]
    text = (f"**With the gain schedule** (`{schedule}`: its gains at the case's speed, whatever "
            f"the drop; the same terrain, start and criterion): **{count(rows)}**: the "
            f"step-downs {count(sd)} (VP_A {count(r for r in sd if r['vp'] == 'vp_a')}, VP_B "
            f"{count(r for r in sd if r['vp'] == 'vp_b')}), the downhill runs {count(dh)}.")
    if own:
        text += (f" {len(own)} still need their own gains (`needs_own_gains` in the table): "
                 + ", ".join(f"{r['case']} ({r['schedule_status']})" for r in own) + ".")
    if neither:
        text += " Recovered by neither: " + ", ".join(r["case"] for r in neither) + "."
    return text + "\n"


def reproduce(out: Path, case_names: Optional[Sequence[str]] = None, workers: Optional[int] = None,
              scheduler: Optional[str] = None, progress=print, pool: Optional[Workers] = None,
              schedule: Optional[str] = str(SCHEDULE_FILE), details: bool = False,
              compare: bool = False, on_runs=None):
    """Run both sweeps, with the case files and (unless schedule is None) with the gain
    schedule, and write the table (Markdown, CSV); return (rows, runs by case: the case
    files' runs, each with its schedule run as `schedule`). The figures are
    analysis/paper_figures.py's, drawn from these (on_runs: run_all's, with the case files'
    runs by case, while the others run). details: the downhill cases' runs are
    comparison.case_details' (run_cases), for the comparison; compare: every case's details
    made in the sweep (run_cases)."""
    from .cases import case_by_name
    names = list(case_names or [c.name for c in all_cases()])
    hook = None if on_runs is None else (lambda own: on_runs({r["case"]: r for r in own}))
    runs = run_all(names, workers=workers, scheduler=scheduler, progress=progress, pool=pool,
                   schedule=schedule, details=details, compare=compare, on_runs=hook)
    rows = [row_of(case_by_name(r["case"]), r) for r in runs]
    write_table(rows, Path(out))
    if schedule is not None and sorted(names) == sorted(c.name for c in all_cases()):
        shown = Path(schedule).resolve()
        root = Path(SCHEDULE_FILE).resolve().parents[1]
        shown = shown.relative_to(root) if shown.is_relative_to(root) else shown
        write_generated(Path(out) / "README.md", SCHEDULE_BEGIN, SCHEDULE_END,
                        schedule_outcome(rows, str(shown)))
    return rows, {r["case"]: r for r in runs}
