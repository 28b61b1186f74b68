"""Every number of the paper's results and discussion beside ours, with a verdict.

Each shipped case file is run in-process (sampled hip law at 1 kHz, as the nodes) with
its ticks recorded around the perturbation, and per-step quantities the step summary
does not hold are computed from them: the largest leg compression, the extremes of the
cumulative hip work over a stance (the paper's "peak positive / negative hip work"),
the braking and propulsion intervals, the positive and negative leg work, the time of
the vertical GRF peak and the leg angle at take-off. `compare` turns those into the
table (quantity, paper, ours, verdict) that results/paper_comparison.md shows.

Conventions of the comparison (the paper does not state them): a step-down factor is
the drop step (the stance on the new ground, step I_SD) over the level step before it;
a downhill factor is the periodic downhill gait (the run's last step) over the level
step before the slope. Impulses are normalised by m sqrt(g l0). Verdicts compare
ranges at the paper's printed precision (half a unit of its last digit).
"""
from __future__ import annotations

import csv
import functools
import math
import pickle
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..core import layout as L
from ..core.engine import Engine
from ..core.metrics import StepResult, StepResults
from .cases import DOWNHILL_SLOPE_WINDOW, I_SD, Case, all_cases, case_by_name
from .parallel import run_tasks
from .tuner import CASES_DIR

DETAIL_AFTER = 8             # steps after I_SD with tick metrics (step-downs)


def _tick_metrics(o: np.ndarray, r: StepResult, l0: float) -> dict:
    """Stance quantities of one step from its ticks (rows of layout.O_*)."""
    st = o[:, L.O_PHASE] > 0.5
    if not st.any():
        return {}
    s = o[st]
    t = s[:, L.O_T]
    # cumulative hip work: tau held over (k, k+1] (the next tick's O_TAU) times the change
    # of the leg-trunk angle; its net equals the kernel's integral to about 1e-4
    phi = math.pi - s[:, L.O_LA]
    d_rel = np.diff(phi) - np.diff(s[:, L.O_TH])
    w_hip = np.concatenate([[0.0], np.cumsum(s[1:, L.O_TAU] * d_rel)])
    p_leg = s[:, L.O_FAX] * s[:, L.O_LD]            # axial force along u times l_dot
    dt = np.diff(t, prepend=t[0])
    fy, fx = s[:, L.O_GY], s[:, L.O_GX]
    t_st = t[-1] - t[0] if len(t) > 1 else 0.0
    half = t < t[0] + 0.5 * t_st
    return {
        "compression": float(l0 - s[:, L.O_L].min()),
        "hip_cum_max": float(w_hip.max()), "hip_cum_min": float(w_hip.min()),
        "hip_cum_end": float(w_hip[-1]),
        "hip_first_half": float(w_hip[half][-1]) if half.any() else 0.0,
        "leg_work_pos": float(np.sum(np.maximum(p_leg, 0.0) * dt)),
        "leg_work_neg": float(np.sum(np.minimum(p_leg, 0.0) * dt)),
        "brake_pct": 100.0 * float(np.sum(dt[fx < 0])) / r.step_time,
        "prop_pct": 100.0 * float(np.sum(dt[fx > 0])) / r.step_time,
        "peak_fy_at_pct": 100.0 * float(t[np.argmax(fy)] - t[0]) / t_st if t_st > 0 else float("nan"),
        "takeoff_leg_angle": float(s[-1, L.O_LA]),
        "v_touchdown": float(-s[0, L.O_YD]),           # downward CoM speed at touch-down
        "ldot_touchdown": float(-s[0, L.O_LD]),        # leg compression speed at touch-down
    }


def extra_scenarios(sc):
    """A step-down case's two other runs the comparison measures: its drop step once more
    with the laws' own command there (offsets and k_y off; I_SD + 1 steps), and the whole
    case without the step offsets (paper III-C: why they are there)."""
    import dataclasses
    zero = (0.0, 0.0, 0.0)
    cp = dataclasses.replace(sc.controller, r_vp_offset=zero, theta_vp_offset=zero,
                             theta_td_offset=zero, k_y=0.0)
    plain = dataclasses.replace(sc, controller=cp, n_steps=I_SD + 1)
    cp = dataclasses.replace(sc.controller, r_vp_offset=zero, theta_vp_offset=zero)
    return plain, dataclasses.replace(sc, controller=cp)


def plain_drop_step(r: StepResult) -> dict:
    """The plain drop step's measures (r: step I_SD of extra_scenarios' first run)."""
    return {"hip": r.work_hip_pos + r.work_hip_neg, "damper": r.work_damper}


def case_details(name: str, cases_dir: str = str(CASES_DIR), known: Optional[dict] = None,
                 extras: Optional[dict] = None, scenario=None) -> dict:
    """Run a shipped case; its per-step results and, for the steps around the perturbation
    (and the last ones), the tick metrics.

    known: the case's run from the sweep (its `steps` dicts and `status`): a step-down
    then runs only the steps it measures ticks of and takes the rest from there (the same
    runs, bit for bit: checked on the steps run here). extras: a step-down's
    `plain_drop_step` and `recovered_without_offsets` from the runs of extra_scenarios
    made elsewhere (the sweep's batch), not run here. scenario: the case file, loaded."""
    from ..config import load_scenario
    case = case_by_name(name)
    sc = scenario if scenario is not None else load_scenario(Path(cases_dir) / f"{case.name}.yaml")
    first = min(I_SD + DETAIL_AFTER + 1, sc.n_steps)
    last = min(3, sc.n_steps - first)
    if known is not None and case.kind == "step_down":
        last = 0                 # the step-down comparison measures no ticks of its last steps
    keep = set(range(0, first)) | set(range(sc.n_steps - last, sc.n_steps))
    blocks = []

    def on_ticks(rows):
        sel = np.isin(rows[:, L.O_STEP], list(keep))
        if sel.any():
            blocks.append(rows[sel])
    # ticks recorded only for the kept steps (recording changes nothing in the run)
    eng = Engine(sc, on_ticks=on_ticks)
    results = eng.run(first)
    status = eng.summary.status
    if known is not None and case.kind == "step_down":
        steps = [r.as_dict() for r in results]
        _same_run(case, steps, known["steps"][:len(steps)])
        steps, status = known["steps"], known["status"]
        # the steps with ticks (the first ones: steps[i] is step i) and the last one
        results = [StepResult(**d) for d in steps[:first] + steps[max(first, len(steps) - 1):]]
    else:
        eng.record(None)
        results += eng.run(sc.n_steps - first - last)
        eng.record(on_ticks)
        results += eng.run(last)
        steps, status = [r.as_dict() for r in results], eng.summary.status
        if known is not None:
            _same_run(case, steps, known["steps"])
    ticks = np.concatenate(blocks) if blocks else np.zeros((0, L.N_O))
    detail = {}
    for r in results:
        if r.step in keep and r.valid:
            detail[r.step] = _tick_metrics(ticks[ticks[:, L.O_STEP] == r.step], r, sc.model.l0)
    plain = no_offsets = None
    if case.kind == "step_down" and extras is not None:
        plain, no_offsets = extras["plain_drop_step"], extras["recovered_without_offsets"]
    elif case.kind == "step_down":
        from .cases import score, target_record
        plain_sc, free_sc = extra_scenarios(sc)
        plain = plain_drop_step(Engine(plain_sc).run()[I_SD])
        no_offsets = score(case, free_sc, target_record(case, _library())).recovered
    return {"case": case.name, "status": status, "steps": steps,
            "detail": detail, "plain_drop_step": plain, "recovered_without_offsets": no_offsets, "m": sc.model.m, "g": sc.model.g, "l0": sc.model.l0,
            # the level damping, and the one the controller commanded for the last step
            "c_level": sc.model.c,
            "c_final": results[-1].leg_damping if results else sc.model.c}


def _same_run(case: Case, ours: List[dict], sweeps: List[dict]):
    """The sweep's steps (another process, a batch) are this run's, to the last bit."""
    if pickle.dumps(ours) != pickle.dumps(sweeps):      # floats pickle as their 8 bytes
        raise RuntimeError(f"{case.name}: the sweep's run and this one differ")


@functools.lru_cache(maxsize=1)
def _library() -> dict:
    """The gait library, read once per process (read only here)."""
    from .library import load_library
    return load_library()


def run_details(names: Sequence[str], workers=None, scheduler=None, progress=print,
                pool=None, runs: Optional[Dict[str, dict]] = None) -> Dict[str, dict]:
    """case_details of every case; runs: the sweep's runs by case (sweep.reproduce), so a
    step-down is not run in full a second time, and a downhill run with its details
    (sweep.run_cases(details=True)) not at all."""
    ran = {n: runs[n]["details"] for n in names if runs is not None and "details" in runs.get(n, {})}
    done = []

    def report(d):
        done.append(d["case"])
        progress(f"[{len(done)}/{len(names)}] {d['case']} (per-tick details)")
    known = lambda n: None if runs is None or "steps" not in runs.get(n, {}) else {
        "steps": runs[n]["steps"], "status": runs[n]["status"]}
    todo = [n for n in names if n not in ran]
    out = run_tasks(case_details, [(n, str(CASES_DIR), known(n)) for n in todo], workers=workers,
                    scheduler=scheduler, on_done=report, pool=pool)
    by_case = {d["case"]: d for d in out}
    for n, d in ran.items():
        by_case[n] = d
        report(d)
    return {n: by_case[n] for n in names}


# -- verdicts -----------------------------------------------------------------------------------
def _dec(text: str) -> int:
    """Decimals of the finest number in a paper range like '1.3-2' or '0.96'."""
    nums = [p for p in text.replace("%", "").replace("x", "").split("-") if p.strip()]
    return max((len(p.split(".")[1]) if "." in p else 0) for p in nums)


def _fmt(lo: float, hi: float, dec: int) -> str:
    a, b = f"{lo:.{dec}f}", f"{hi:.{dec}f}"
    return a if a == b else f"{a}-{b}"


def range_verdict(ours: Sequence[float], paper: str) -> Tuple[str, str]:
    """(ours as text, verdict) for values against a paper range such as '1.3-2' (its
    numbers may be written high to low); compared at the paper's precision."""
    vals = [float(p) for p in paper.replace("%", "").split("-") if p.strip()]
    p_lo, p_hi = min(vals), max(vals)
    dec = _dec(paper)
    ours = [v for v in ours if np.isfinite(v)]
    if not ours:
        return "n/a", "not measured"
    lo, hi = min(ours), max(ours)
    text = _fmt(lo, hi, dec + 1)          # one digit more than the paper prints
    tol = 0.5 * 10.0 ** -dec
    a, b = round(lo, dec), round(hi, dec)
    if abs(a - p_lo) <= tol and abs(b - p_hi) <= tol:
        return text, "**match**"
    if a >= p_lo - tol and b <= p_hi + tol:
        return text, f"**within** the paper's range (ours spans {text} of {paper})"
    if b < p_lo - tol:
        return text, f"**no match**: ours below ({text} vs {paper})"
    if a > p_hi + tol:
        return text, f"**no match**: ours above ({text} vs {paper})"
    side = ("below" if a < p_lo - tol else "") + (" and " if a < p_lo - tol and b > p_hi + tol else "") \
        + ("above" if b > p_hi + tol else "")
    return text, f"**partly**: the ranges overlap, ours extends {side} ({text} vs {paper})"


def ends_verdict(ours_2: float, ours_5: float, paper: str) -> Tuple[str, str]:
    """A paper range written from 2 m/s to 5 m/s ('12-11%'): both ends compared."""
    vals = [float(p) for p in paper.replace("%", "").split("-") if p.strip()]
    dec = _dec(paper)
    tol = 0.5 * 10.0 ** -dec
    text = f"{ours_2:.{dec + 1}f} -> {ours_5:.{dec + 1}f}"
    res = []
    for o, p, v in ((ours_2, vals[0], "2"), (ours_5, vals[-1], "5")):
        d = round(o, dec) - p
        res.append("equal" if abs(d) <= tol else ("higher" if d > 0 else "lower"))
    if res == ["equal", "equal"]:
        return text, "**match** at 2 and 5 m/s"
    if "equal" in res:
        j = res.index("equal")
        return text, (f"**partly**: equal at {'25'[j]} m/s, ours {res[1 - j]} at "
                      f"{'25'[1 - j]} m/s ({text} vs {paper})")
    if res[0] == res[1]:
        return text, f"**no match**: ours {res[0]} at 2 and 5 m/s ({text} vs {paper})"
    return text, f"**no match**: ours {res[0]} at 2 m/s, {res[1]} at 5 m/s ({text} vs {paper})"


def _count_verdict(n_ok: int, n: int, what: str) -> str:
    if n_ok == n:
        return f"**match**: {what} in {n_ok}/{n}"
    if n_ok == 0:
        return f"**no match**: {what} in 0/{n}"
    return f"**partly**: {what} in {n_ok}/{n}"


# -- the comparison -----------------------------------------------------------------------------
SPEEDS = (2.0, 3.0, 4.0, 5.0)
HEIGHTS = (10, 20, 30, 40)
# Table II: slope [deg] for drop per step (10..40 cm) at 2..5 m/s
TABLE_II = {2.0: (7.2, 12.1, 16.8, 21.5), 3.0: (5.3, 9.0, 12.4, 15.4),
            4.0: (4.4, 7.3, 9.7, 12.4), 5.0: (4.0, 6.6, 8.6, 10.5)}


class _Case:
    """Accessors on one case's details."""

    def __init__(self, d: dict):
        self.d, self.case = d, case_by_name(d["case"])
        self.steps = StepResults(d["steps"])
        self.detail = {int(k): v for k, v in d["detail"].items()}
        self.bw = d["m"] * d["g"]
        self.imp = d["m"] * math.sqrt(d["g"] * d["l0"])      # impulse unit m sqrt(g l0)

    @property
    def level(self) -> StepResult:
        return self.steps[I_SD - 1]

    @property
    def level_d(self) -> dict:
        return self.detail[I_SD - 1]

    @property
    def at(self) -> StepResult:
        """The perturbed step: the drop step, or the periodic downhill gait (last step)."""
        return self.steps[I_SD] if self.case.kind == "step_down" else self.steps[-1]

    @property
    def at_d(self) -> dict:
        return self.detail[self.at.step]


def _offsets_verdict(by_speed) -> str:
    ok = lambda cs: sum(c.d["recovered_without_offsets"] for cs_ in cs for c in cs_)
    n = lambda cs: sum(len(cs_) for cs_ in cs)
    slow, fast = [by_speed[2.0], by_speed[3.0]], [by_speed[4.0], by_speed[5.0]]
    if ok(slow) + ok(fast) == n(slow) + n(fast):
        return "**no match**: every case recovers without the offsets"
    if ok(slow) / n(slow) < ok(fast) / n(fast):
        return "**match**: needed, more at 2-3 m/s than at 4-5 m/s"
    return "**partly**: needed, but not more at 2-3 m/s than at 4-5 m/s"


def _leg_net(r: StepResult) -> float:
    return r.work_spring_pos + r.work_spring_neg + r.work_damper


def _hip_net(r: StepResult) -> float:
    return r.work_hip_pos + r.work_hip_neg


def compare(details: Dict[str, dict]) -> List[dict]:
    """The comparison rows: section, quantity, paper, ours, verdict, note."""
    cs = {n: _Case(d) for n, d in details.items()}
    rows: List[dict] = []

    def add(section, quantity, paper, ours, verdict, note=""):
        rows.append({"section": section, "quantity": quantity, "paper": paper, "ours": ours,
                     "verdict": verdict, "note": note})

    def rng(section, quantity, paper, values, note=""):
        text, v = range_verdict(values, paper)
        add(section, quantity, paper, text, v, note)

    def ends(section, quantity, paper, cases, f, note=""):
        """A quantity the paper gives from 2 to 5 m/s: compared at both ends."""
        c2, c5 = (next(c for c in cases if c.case.speed == v) for v in (2.0, 5.0))
        text, v = ends_verdict(f(c2), f(c5), paper)
        add(section, quantity + " (2 -> 5 m/s)", paper, text, v, note)

    def sd(vp, speed=None, h=None):
        return [c for c in cs.values() if c.case.kind == "step_down" and c.case.vp_type == vp
                and (speed is None or c.case.speed == speed)
                and (h is None or round(c.case.height * 100) == h)]
    dh = sorted([c for c in cs.values() if c.case.kind == "downhill"],
                key=lambda c: (c.case.speed, c.case.height))
    level = {vp: [sd(vp, v, 10)[0] for v in SPEEDS if sd(vp, v, 10)] for vp in ("vp_a", "vp_b")}

    # -- III-D and IV-B: the level gaits ---------------------------------------------------------
    S = "level gaits"
    for vp, paper in (("vp_a", "40-28%"), ("vp_b", "35-25%")):
        ends(S, f"duty factor {vp.upper()} [%]", paper, level[vp], lambda c: 100 * c.level.duty_factor,
             "imposed on the gait solver (library.py): a match by construction")
    lv_b = level["vp_b"]
    ends(S, "peak vertical GRF, VP_B [BW]", "2-2.7", lv_b, lambda c: c.level.peak_grf_y_bw,
         "VP_A: " + " -> ".join(f"{c.level.peak_grf_y_bw:.2f}" for c in level["vp_a"])
         + " BW (2, 3, 4, 5 m/s). In a periodic gait the mean vertical GRF over stance is "
         "1/(2 DF) BW; at the paper's VP_B duty factors the TSLIP leg's near half-sine profile "
         "peaks higher than 2.7 BW")
    ends(S, "peak horizontal GRF magnitude, VP_B [BW]", "0.22-0.56", lv_b,
         lambda c: max(-c.level.min_grf_x_bw, c.level.peak_grf_x_bw))
    for vp in ("vp_b", "vp_a"):
        note = ("the paper states the window for its VP_B gaits (section IV-B)" if vp == "vp_b"
                else "the paper does not name VP_A here; not a match either way")
        ends(S, f"stance starts, {vp.upper()} [% of the step]", "12-11%", level[vp],
             lambda c: c.level.stance_start_pct, note)
        ends(S, f"stance ends, {vp.upper()} [% of the step]", "90-79%", level[vp],
             lambda c: c.level.stance_end_pct)
        ends(S, f"braking interval, {vp.upper()} [% of the step]", "37-27%", level[vp],
             lambda c: c.level_d["brake_pct"])
        ends(S, f"propulsion interval, {vp.upper()} [% of the step]", "40-29%", level[vp],
             lambda c: c.level_d["prop_pct"])
    rng(S, "vertical impulse, VP_B [m sqrt(g l0)]", "0.9-1.1", [c.level.impulse_y / c.imp for c in lv_b],
        "normalisation not stated by the paper; m sqrt(g l0) is our reading (it makes the "
        "paper's trends hold: falls with speed, rises with grade)")
    # hip work pattern over a level stance
    a_ok = sum(c.level_d["hip_cum_max"] > _hip_net(c.level) + 1e-6 and _hip_net(c.level) > 0
               for c in level["vp_a"])
    add(S, "VP_A hip: produces energy early, dissipates after mid-stance, net positive",
        "qualitative", f"cumulative hip work peaks above its net in {a_ok}/{len(level['vp_a'])}",
        _count_verdict(a_ok, len(level["vp_a"]), "the pattern"))
    b_ok = sum(c.level_d["hip_cum_min"] < -1e-6 and _hip_net(c.level) > 0 for c in lv_b)
    add(S, "VP_B hip: dissipates first, then generates more", "qualitative",
        f"cumulative hip work negative before it ends positive in {b_ok}/{len(lv_b)}",
        _count_verdict(b_ok, len(lv_b), "the pattern"))

    # -- IV-A: single step-down ---------------------------------------------------------------------
    S = "single step-down"
    n_sd = len(sd("vp_a")) + len(sd("vp_b"))
    rec = [c for vp in ("vp_a", "vp_b") for c in sd(vp) if c.d["status"] == "completed"]
    add(S, "recovered within 50 steps, 10-40 cm x 2-5 m/s, both VP types", "all",
        f"{len(rec)}/{n_sd} complete their 553 steps (recovery: results/reproduction_table.md)",
        "**match** with one tuned gain set per case; see results/robustness_baseline for "
        "drops, steps and speeds between the cases")
    by_speed = {v: [c for vp in ("vp_a", "vp_b") for c in sd(vp, v)] for v in SPEEDS}
    add(S, "without the offsets the step-down may not recover, at slow speeds in particular "
        "(III-C)", "qualitative",
        "recovered with the offsets off (tuned gains otherwise): " + ", ".join(
            f"{v:.0f} m/s {sum(c.d['recovered_without_offsets'] for c in cs)}/{len(cs)}"
            for v, cs in by_speed.items()) + "; by drop: " + ", ".join(
            f"{h} cm {sum(c.d['recovered_without_offsets'] for vp in ('vp_a', 'vp_b') for c in sd(vp, None, h))}/8"
            for h in HEIGHTS),
        _offsets_verdict(by_speed),
        "the gains were tuned with the offsets on, so this overstates what the offsets alone do")
    df_dev = [abs(c.steps[-1].duty_factor - c.level.duty_factor) for c in rec]
    add(S, "duty factor after the step-down returns to the level value", "same",
        f"largest difference {max(df_dev):.4f} (last step vs before the drop)",
        "**match**" if max(df_dev) < 0.005 else "**no match**")
    facs = [("max leg compression", lambda c: c.at_d["compression"] / c.level_d["compression"],
             {"vp_a": "1.3-2", "vp_b": "1.5-2.2"}),
            ("spring energy stored", lambda c: c.at.work_spring_neg / c.level.work_spring_neg,
             {"vp_a": "1.9-3.8", "vp_b": "1.9-3.8"}),
            ("damper energy", lambda c: c.at.work_damper / c.level.work_damper,
             {"vp_a": "6-11", "vp_b": "7-13"}),
            ("net hip work", lambda c: _hip_net(c.at) / _hip_net(c.level),
             {"vp_a": "5.1-5.2", "vp_b": "6-7.3"}),
            ("peak positive hip work (cumulative)", lambda c: c.at_d["hip_cum_max"] / c.level_d["hip_cum_max"],
             {"vp_a": "3.6-4.6"}),
            ("peak negative hip work (cumulative)", lambda c: c.at_d["hip_cum_min"] / c.level_d["hip_cum_min"],
             {"vp_b": "4.6"})]
    for name, f, papers in facs:
        for vp, paper in papers.items():
            at5, every = [f(c) for c in sd(vp, 5.0)], [f(c) for c in sd(vp)]
            rng(S, f"{name} at the drop step, {vp.upper()}, 5 m/s [x level]", paper, at5,
                f"10-40 cm at 5 m/s, the speed of the paper's Fig. 5; at 2-5 m/s: "
                f"{range_verdict(every, paper)[0]}")
    # why the hip and damper factors are lower: measured decompositions
    for vp in ("vp_a", "vp_b"):
        cs5 = sd(vp, 5.0)
        kin = [(c.at_d["ldot_touchdown"] ** 2 * c.at_d["compression"])
               / (c.level_d["ldot_touchdown"] ** 2 * c.level_d["compression"]) for c in cs5]
        ld_lv = [c.level_d["ldot_touchdown"] for c in cs5]
        ld_sd = [c.at_d["ldot_touchdown"] / c.level_d["ldot_touchdown"] for c in cs5]
        add(S, f"cause: the damper factor, {vp.upper()}, 5 m/s", "-",
            f"(leg compression speed at touch-down)^2 x compression: x{_fmt(min(kin), max(kin), 1)}; "
            f"level compression speed {min(ld_lv):.2f} m/s, x{_fmt(min(ld_sd), max(ld_sd), 2)} at the drop",
            "measured",
            "the damper's loss c l_dot^2 (l0 - l) follows the compression speed at touch-down; "
            "at 5 m/s most of it is the forward speed along the leg, so the drop's extra "
            "vertical speed raises it little (the factor falls with speed: 2-5 m/s in the row above)")
        share = [_hip_net(c.at) / -c.at.work_damper for c in cs5]
        plain = [c.d["plain_drop_step"]["hip"] / _hip_net(c.level) for c in cs5]
        add(S, f"cause: the hip factor, {vp.upper()}, 5 m/s", "-",
            f"the hip returns {_fmt(min(share), max(share), 2)} of the drop step's damper loss "
            f"(all of it on the level step); with the offsets and k_y off at the drop step the hip "
            f"factor is {_fmt(min(plain), max(plain), 2)}",
            "measured",
            "hip factor = (hip / damper at the drop step) x damper factor; the hip's share is set "
            "by the VP command at that step, which the tuner chose for recovery, not for energy")
    for name, f in (("spring energy stored", lambda c: -c.at.work_spring_neg),
                    ("damper energy", lambda c: -c.at.work_damper)):
        n_h = n_ok_h = n_v = n_ok_v = 0
        for vp in ("vp_a", "vp_b"):
            for v in SPEEDS:
                ys = [f(c) for c in sorted(sd(vp, v), key=lambda c: c.case.height)]
                n_h += 1
                n_ok_h += all(b > a for a, b in zip(ys, ys[1:]))
            for h in HEIGHTS:
                ys = [f(c) for c in sorted(sd(vp, None, h), key=lambda c: c.case.speed)]
                n_v += 1
                n_ok_v += all(b > a for a, b in zip(ys, ys[1:]))
        add(S, f"{name} at the drop step grows with the drop and with speed", "qualitative",
            f"with the drop in {n_ok_h}/{n_h} (VP, speed) series; with speed in {n_ok_v}/{n_v} "
            "(VP, drop) series",
            _count_verdict(n_ok_h + n_ok_v, n_h + n_v, "monotone growth"))
    after = [c for c in rec]
    dec = sum(all(-c.steps[I_SD + k].work_damper > -c.steps[I_SD + k + 1].work_damper
                  for k in (1, 2)) for c in after)
    add(S, "net damper energy decreases over the steps after (b2-b4)", "qualitative",
        f"decreasing over steps +1..+3 in {dec}/{len(after)}", _count_verdict(dec, len(after), "decreasing"))
    alt = sum(any(np.sign(_hip_net(c.steps[I_SD + k]) - _hip_net(c.level))
                  != np.sign(_hip_net(c.steps[I_SD + k + 1]) - _hip_net(c.level)) for k in (1, 2))
              for c in after)
    neg = sum(any(_hip_net(c.steps[I_SD + k]) < 0 for k in (1, 2, 3)) for c in after)
    add(S, "net hip work alternates its sign over the steps after (c2-c4)", "qualitative",
        f"the net hip work itself turns negative on a step +1..+3 in {neg}/{len(after)}; its "
        f"change from the level value changes sign in {alt}/{len(after)}",
        _count_verdict(neg, len(after), "a sign change of the net hip work"))
    shift = sum(any(np.sign(c.steps[I_SD + k].stance_start_pct - c.level.stance_start_pct)
                    != np.sign(c.steps[I_SD + k + 1].stance_start_pct - c.level.stance_start_pct)
                    for k in range(1, DETAIL_AFTER - 1)) for c in after)
    add(S, "the stance window shifts, alternating, during the transition", "qualitative",
        f"stance start relative to level changes sign within steps +1..+{DETAIL_AFTER - 1} in "
        f"{shift}/{len(after)}", _count_verdict(shift, len(after), "an alternating shift"))

    # -- III-D and IV-B: downhill ---------------------------------------------------------------------
    S = "downhill (VP_B)"
    for v in SPEEDS:
        ours = {round(c.case.height * 100): math.degrees(math.atan(c.case.height / c.at.step_length))
                for c in dh if c.case.speed == v}
        vals = [ours.get(h, float("nan")) for h in HEIGHTS]
        ok = sum(abs(round(o, 1) - p) <= 0.05 for o, p in zip(vals, TABLE_II[v]))
        close = sum(abs(o - p) <= 0.5 for o, p in zip(vals, TABLE_II[v]))
        lengths = [100 * (math.tan(math.radians(p)) / math.tan(math.radians(o)) - 1)
                   for o, p in zip(vals, TABLE_II[v])]
        add(S, f"Table II slope at {v:.0f} m/s, 10/20/30/40 cm [deg]",
            "/".join(f"{p:.1f}" for p in TABLE_II[v]), "/".join(f"{o:.1f}" for o in vals),
            (f"**match** in {ok}/4" if ok == 4 else f"**{ok}/4 match** to 0.1 deg; {close}/4 within 0.5 deg"),
            "ours: atan(drop / apex-to-apex step length) of the periodic downhill gait; our step "
            f"lengths differ from the paper's implied drop / tan(slope) by "
            f"{min(lengths):+.0f} to {max(lengths):+.0f} %")
    rng(S, "duty factor [%]", "32-20%", [100 * c.at.duty_factor for c in dh])
    ratio = {c.case.name: c.d["c_final"] / c.d["c_level"] for c in dh}
    rng(S, "leg damping increase with the grade [x level]", "5-8", list(ratio.values()),
        "10 cm/step: " + range_verdict([v for n, v in ratio.items() if n.endswith("_10cm")], "5-8")[0]
        + ", 20-40 cm/step: " + range_verdict([v for n, v in ratio.items() if not n.endswith("_10cm")], "5-8")[0])
    c_speed = sum(all(b < a for a, b in zip(ys, ys[1:])) for ys in
                  ([c.d["c_final"] for c in dh if round(c.case.height * 100) == h] for h in HEIGHTS))
    add(S, "damping decreases with speed", "qualitative", f"at {c_speed}/4 grades",
        _count_verdict(c_speed, 4, "decreasing"))
    rng(S, "touch-down leg angle increase with the grade [%]", "4-7%",
        [100 * (c.at.theta_td / c.level.theta_td - 1) for c in dh],
        "angle from +x (CONVENTIONS.md); the paper does not state its zero")
    rng(S, "peak vertical GRF increase with the grade [x level]", "1.2-2.5",
        [c.at.peak_grf_y_bw / c.level.peak_grf_y_bw for c in dh])
    above = [c for c in dh if round(c.at.peak_grf_y_bw, 1) > 5.4]
    add(S, "peak vertical GRF of the downhill gaits [BW]", "up to 5.4",
        f"up to {max(c.at.peak_grf_y_bw for c in dh):.2f}; above 5.4 in {len(above)}/{len(dh)}: "
        + ", ".join(f"{c.case.name[8:]} {c.at.peak_grf_y_bw:.2f}" for c in above),
        "**no match**: above the paper's largest" if above else "**match**")
    window = slice(I_SD, I_SD + DOWNHILL_SLOPE_WINDOW + 10)
    trans = {c.case.name: max(r.peak_grf_y_bw for r in c.steps[window]) for c in dh}
    over = sorted(n for n, v in trans.items() if v > 5.45)
    add(S, "transient peak vertical GRF while the damping ramps [BW]", "bound 5.4 (periodic)",
        f"largest {max(trans.values()):.2f}; above 5.4 in {len(over)}/{len(dh)}: "
        + ", ".join(f"{n[8:]} {trans[n]:.2f}" for n in over),
        "**no match**: above the paper's bound" if over else "**within**",
        f"steps {window.start}-{window.stop - 1}: the damping ramps from the level to the "
        f"downhill value over {DOWNHILL_SLOPE_WINDOW} steps (the controller's damping command "
        "follows its slope estimate, cases.py); the paper reports only periodic gaits")
    for h, paper in ((10, "0.9-1.3"), (40, "1.3-1.6")):
        rng(S, f"vertical impulse at {h} cm/step [m sqrt(g l0)]", paper,
            [c.at.impulse_y / c.imp for c in dh if round(c.case.height * 100) == h])
    skew = [(c.level_d["peak_fy_at_pct"], c.at_d["peak_fy_at_pct"]) for c in dh]
    early = sum(b < a for a, b in skew)
    add(S, "vertical GRF left-skewed, more with the grade", "qualitative",
        f"peak at {min(b for _, b in skew):.0f}-{max(b for _, b in skew):.0f} % of stance "
        f"(level {min(a for a, _ in skew):.0f}-{max(a for a, _ in skew):.0f} %); earlier than "
        f"level in {early}/{len(dh)}",
        _count_verdict(early, len(dh), "an earlier peak") + " (reading 'left-skewed' as the "
        "peak before mid-stance)")
    rng(S, "peak braking force increase [x level]", "1.1-2.2",
        [c.at.min_grf_x_bw / c.level.min_grf_x_bw for c in dh])
    rng(S, "peak propulsive force at 10 cm/step [x level]", "0.96-0.88",
        [c.at.peak_grf_x_bw / c.level.peak_grf_x_bw for c in dh if round(c.case.height * 100) == 10])
    rng(S, "peak propulsive force at 20-40 cm/step [x level]", "1.0-1.3",
        [c.at.peak_grf_x_bw / c.level.peak_grf_x_bw for c in dh if round(c.case.height * 100) > 10])
    rng(S, "braking and propulsive impulses [x level]", "1.0-1.5",
        [f for c in dh for f in (c.at.impulse_braking / c.level.impulse_braking,
                                 c.at.impulse_propulsive / c.level.impulse_propulsive)])
    net_x = max(abs(c.at.impulse_braking + c.at.impulse_propulsive) / c.at.impulse_propulsive for c in dh)
    add(S, "net horizontal impulse", "zero", f"|braking + propulsive| <= {100 * net_x:.2f} % of the propulsive",
        "**match**" if net_x < 0.01 else "**no match**")
    d40 = [c for c in dh if round(c.case.height * 100) == 40]
    rng(S, "stance starts at 40 cm/step [% of the step]", "55-57%", [c.at.stance_start_pct for c in d40])
    add(S, "stance at 40 cm/step runs to the end of the step", "to 100 %",
        f"ends at {min(c.at.stance_end_pct for c in d40):.0f}-{max(c.at.stance_end_pct for c in d40):.0f} %",
        "**no match**: the gaits keep a take-off-to-apex flight (stance ends by 98 %, "
        "library.MAX_STANCE_END_PCT, the paper's damping criterion)")
    for name, key in (("braking", "brake_pct"), ("propulsion", "prop_pct")):
        ok = sum(c.at_d[key] < c.level_d[key] for c in dh)
        add(S, f"{name} interval shortens with the grade", "qualitative",
            f"shorter than level in {ok}/{len(dh)}", _count_verdict(ok, len(dh), "shorter"))
    later = sum(c.at.stance_start_pct > c.level.stance_start_pct for c in dh)
    add(S, "stance shifts towards the end of the step", "qualitative",
        f"starts later than level in {later}/{len(dh)}", _count_verdict(later, len(dh), "later"))
    rng(S, "positive leg work [x level]", "1.5-2.2", [c.at_d["leg_work_pos"] / c.level_d["leg_work_pos"] for c in dh],
        "leg = spring + damper: the positive and negative parts of their summed power")
    rng(S, "negative leg work [x level]", "1.6-6", [c.at_d["leg_work_neg"] / c.level_d["leg_work_neg"] for c in dh])
    rng(S, "net leg work [x level]", "5.5-37", [_leg_net(c.at) / _leg_net(c.level) for c in dh])
    rng(S, "positive hip work [x level]", "1.02-2.4", [c.at.work_hip_pos / c.level.work_hip_pos for c in dh])
    rng(S, "negative hip work, 20-40 cm [x level]", "1.01-1.3",
        [c.at.work_hip_neg / c.level.work_hip_neg for c in dh if round(c.case.height * 100) > 10],
        "the paper excepts 10 cm; ours at 10 cm: " + range_verdict(
            [c.at.work_hip_neg / c.level.work_hip_neg for c in dh if round(c.case.height * 100) == 10],
            "1.01-1.3")[0])
    rng(S, "net hip work [x level]", "1.1-1.5", [_hip_net(c.at) / _hip_net(c.level) for c in dh])
    leg_pct = [100 * _leg_net(c.at) / (_leg_net(c.at) + _hip_net(c.at)) for c in dh]
    add(S, "leg and hip shares of the net work (sum 100 %)", "both decrease with the grade",
        f"leg {min(leg_pct):.0f} to {max(leg_pct):.0f} %, hip {100 - max(leg_pct):.0f} to "
        f"{100 - min(leg_pct):.0f} % (leg share falls with the grade in "
        + f"{sum(all(b < a for a, b in zip(ys, ys[1:])) for ys in ([100 * _leg_net(c.at) / (_leg_net(c.at) + _hip_net(c.at)) for c in dh if c.case.speed == v] for v in SPEEDS))}/4 speeds)",
        "**not comparable**: shares that sum to 100 % cannot both decrease; ours are exact "
        "shares of the net work W_leg + W_hip = -dE_P")
    bal = [-(_leg_net(c.at) + _hip_net(c.at)) / (c.d["m"] * c.d["g"] * c.case.height) for c in dh]
    add(S, "leg + hip dissipate the terrain's dE_P for |dy| <= 30 cm", "equal",
        f"dissipated / dE_P = {min(bal):.4f}-{max(bal):.4f} at every grade",
        "**match** up to 30 cm")
    add(S, "at 40 cm/step the dissipation exceeds dE_P", "exceeds",
        f"{min(b for b, c in zip(bal, dh) if round(c.case.height * 100) == 40):.4f}-"
        f"{max(b for b, c in zip(bal, dh) if round(c.case.height * 100) == 40):.4f} x dE_P",
        "**no match**: a periodic gait's energy balance makes them equal (an excess would "
        "lose energy every step); the paper's 40 cm gaits may not be periodic")
    add(S, "no VP manipulation beyond the damping needed downhill", "none",
        "r_vp -0.3 m at 15 of 16; 3 m/s at 40 cm/step needs -0.25 m",
        "**partly** (library.FALLBACK_R_VP: no periodic gait with -0.3 m there)")
    return rows


COMPARISON_COLUMNS = ["section", "quantity", "paper", "ours", "verdict", "note"]


def write_comparison(rows: Sequence[dict], out: Path) -> List[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "paper_comparison.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COMPARISON_COLUMNS)
        w.writeheader()
        w.writerows(rows)
    lines = ["# The paper's numbers beside ours", "",
             "Generated by `./tslip-vp reproduce` (tslip_vp/gait/comparison.py) from the shipped "
             "case files; conventions in its docstring and in results/README.md.", ""]
    section = None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            lines += ["", f"### {section}", "", "| quantity | paper | ours | verdict | note |",
                      "|---|---|---|---|---|"]
        cells = [str(r[k]).replace("|", "\\|") for k in COMPARISON_COLUMNS[1:]]
        lines.append("| " + " | ".join(cells) + " |")
    table = "\n".join(lines[4:]).strip() + "\n"
    (out / "paper_comparison.md").write_text("\n".join(lines[:4]) + "\n" + table)
    paths = [out / "paper_comparison.csv", out / "paper_comparison.md"]
    from .sweep import write_generated
    return paths + write_generated(out / "README.md", BEGIN, END, table)


# results/README.md holds the generated table between these markers
BEGIN = "<!-- paper comparison: generated by ./tslip-vp reproduce, do not edit -->"
END = "<!-- end of the generated comparison -->"
