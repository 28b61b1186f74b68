"""reproduce(): the table (Markdown, CSV) of shipped case files run in-process, its flags
against the ranges the paper states, a case without a file, and the paper figures'
plotted data against the runs."""
import csv
import dataclasses

import numpy as np
import pytest
import yaml

from tslip_vp.analysis import paper_figures
from tslip_vp.config import load_scenario
from tslip_vp.core.engine import Engine
from tslip_vp.core.metrics import StepResult
from tslip_vp.core.params import offset_value
from tslip_vp.gait import sweep
from tslip_vp.gait.cases import I_SD, RECOVER_WITHIN, case_by_name
from tslip_vp.gait.library import gait_key, load_library, save_library
from tslip_vp.gait.tuner import CASES_DIR

# The paper's ranges, from its text (section IV): level duty factor 40-28 % for VP_A and
# 35-25 % for VP_B from 2 to 5 m/s; downhill 32-20 % for VP_B; level peak vertical GRF
# "from 2 to 2.7 body weights as the speed rises from 2 to 5 m/s"; downhill "up to 5.4 body
# weights". The table's own tolerances: 2 duty points on a line, 0.5 points on a range
# (the paper quotes whole percent), 0.1 BW.
LEVEL_DUTY = {"vp_a": (0.40, 0.28), "vp_b": (0.35, 0.25)}
DOWNHILL_DUTY = (0.20, 0.32)
LEVEL_GRF = (2.0, 2.7)
DOWNHILL_GRF_MAX = 5.4

# flagged and unflagged rows of both kinds (results/reproduction.csv)
CASES = ["sd_vp_a_5ms_10cm", "sd_vp_b_5ms_10cm", "dh_vp_b_5ms_10cm", "dh_vp_b_5ms_40cm"]


# the schedule's runs of reproduce (the fixture's), by case
SCHEDULE_RUNS = {}


def on_line(pair, speed):
    return pair[0] + (pair[1] - pair[0]) * (speed - 2.0) / 3.0


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """reproduce() of CASES and its figures, keeping each figure object as it is saved."""
    out = tmp_path_factory.mktemp("reproduce")
    figs = {}
    save = paper_figures._save
    rows, by_case = sweep.reproduce(out, CASES, workers=2, progress=lambda m: None)
    SCHEDULE_RUNS.update({n: r["schedule"] for n, r in by_case.items()})
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(paper_figures, "_save", lambda fig, path, margins: figs.setdefault(
            path.name, fig) and save(fig, path, margins))
        paper_figures.all_figures(rows, by_case, out, sweep.PAPER)     # as the CLI draws them
    runs = {}
    for name in CASES:
        sc = load_scenario(CASES_DIR / f"{name}.yaml")
        runs[name] = (sc, Engine(sc).run())            # the case file, run here
    return out, rows, figs, runs


def perturbed_index(steps):
    """The step-down step: the first step on lower ground."""
    return next(s.step for s in steps if s.ground_height < 0)


def test_table_rows_are_the_case_files_runs(reproduced):
    out, rows, _, runs = reproduced
    assert [r["case"] for r in rows] == CASES
    for r in rows:
        case = case_by_name(r["case"])
        sc, steps = runs[r["case"]]
        claim = yaml.safe_load((CASES_DIR / f"{case.name}.yaml").read_text())["tuning"][
            "ros__parameters"]
        assert r["recovered"] == claim["recovered"] is True
        assert r["steps_to_recover"] == claim["steps_to_recover"]
        # a step-down row shows the level gait (step 0) and the perturbed step; a downhill
        # row the gait reached (the last step)
        ref = steps[0] if case.kind == "step_down" else steps[-1]
        at = steps[perturbed_index(steps)] if case.kind == "step_down" else steps[-1]
        assert r["duty_factor"] == ref.duty_factor
        assert r["stance_end_pct"] == ref.stance_end_pct
        assert r["peak_grf_y_bw"] == at.peak_grf_y_bw
        assert r["net_hip_work_J"] == at.work_hip_pos + at.work_hip_neg
        assert r["delta_E_P_J"] == pytest.approx(sc.model.m * sc.model.g * case.height)
        # downhill: the damping the controller commands on the slope (CONVENTIONS.md)
        assert r["c"] == pytest.approx(
            sc.model.c + offset_value(sc.controller.leg_damping_offset, -case.height)
            if case.kind == "downhill" else sc.model.c, rel=1e-12)
    with open(out / "reproduction.csv") as f:
        table = list(csv.DictReader(f))
    assert [t["case"] for t in table] == CASES and list(table[0]) == sweep.COLUMNS
    for t, r in zip(table, rows):
        assert float(t["duty_factor"]) == r["duty_factor"] and t["flags"] == r["flags"]
    md = (out / "reproduction_table.md").read_text().splitlines()
    assert len(md) == 2 + len(CASES) and md[0].count("|") == len(sweep.COLUMNS) + 1
    assert all(line.startswith(f"| {name} |") for line, name in zip(md[2:], CASES))


def expected_flags(case, steps):
    """The flags a row must carry, from the paper's ranges (not the sweep's constants)."""
    kinds = []
    if case.kind == "step_down":
        ref = steps[0]
        if abs(ref.duty_factor - on_line(LEVEL_DUTY[case.vp_type], case.speed)) > 0.02:
            kinds.append("level duty")
        if abs(ref.peak_grf_y_bw - on_line(LEVEL_GRF, case.speed)) > 0.1:
            kinds.append("level peak GRF")
    else:
        last = steps[-1]
        if not DOWNHILL_DUTY[0] - 0.005 <= last.duty_factor <= DOWNHILL_DUTY[1] + 0.005:
            kinds.append("downhill duty")
        if last.peak_grf_y_bw > DOWNHILL_GRF_MAX + 0.1:
            kinds.append("downhill peak GRF")
    return kinds


def test_flags_are_the_departures_from_the_papers_ranges(reproduced):
    _, rows, _, runs = reproduced
    flagged = 0
    for r in rows:
        want = expected_flags(case_by_name(r["case"]), runs[r["case"]][1])
        got = [f for f in r["flags"].split("; ") if f]
        assert [f for f in got if any(f.startswith(k) for k in want)] == got, r
        assert len(got) == len(want), (r["case"], got, want)
        flagged += bool(got)
    assert 0 < flagged < len(rows)            # the sample has rows of both sorts


def test_flag_thresholds_sit_at_the_papers_lines(reproduced):
    """One run's step data moved to either side of each bound gives the flag or not."""
    out, rows, _, _ = reproduced
    sd = sweep.run_case("sd_vp_b_5ms_10cm")
    dh = sweep.run_case("dh_vp_b_5ms_10cm")

    def flags(name, run, index, **fields):
        steps = [dict(s) for s in run["steps"]]
        steps[index].update(fields)
        return sweep.row_of(case_by_name(name), dict(run, steps=steps))["flags"]
    duty_line = on_line(LEVEL_DUTY["vp_b"], 5.0)
    grf_line = on_line(LEVEL_GRF, 5.0)
    level_ok = dict(peak_grf_y_bw=grf_line)
    assert flags("sd_vp_b_5ms_10cm", sd, 0, duty_factor=duty_line + 0.019, **level_ok) == ""
    assert flags("sd_vp_b_5ms_10cm", sd, 0, duty_factor=duty_line - 0.021,
                 **level_ok).startswith("level duty")
    assert flags("sd_vp_b_5ms_10cm", sd, 0, duty_factor=duty_line,
                 peak_grf_y_bw=grf_line + 0.11).startswith("level peak GRF")
    assert flags("dh_vp_b_5ms_10cm", dh, -1, duty_factor=0.196) == ""
    assert flags("dh_vp_b_5ms_10cm", dh, -1, duty_factor=0.194).startswith("downhill duty")
    assert flags("dh_vp_b_5ms_10cm", dh, -1, duty_factor=0.326).startswith("downhill duty")
    assert flags("dh_vp_b_5ms_10cm", dh, -1, peak_grf_y_bw=5.49) == ""
    assert flags("dh_vp_b_5ms_10cm", dh, -1, peak_grf_y_bw=5.51).startswith("downhill peak")
    bad = dict(dh, outcome=dict(dh["outcome"], recovered=False))
    assert sweep.row_of(case_by_name("dh_vp_b_5ms_10cm"), bad)["flags"] == "NOT periodic"


def test_a_case_without_a_file_is_a_row_with_its_reason(tmp_path):
    lib = load_library()
    lib["vp_b_3.0_dh40"] = {"error": "no downhill gait at 3.0 m/s beyond a drop of 0.35 m"}
    save_library(lib, tmp_path / "gaits.yaml")
    kw = dict(cases_dir=str(tmp_path), gaits_file=str(tmp_path / "gaits.yaml"))
    no_gait = sweep.run_case("dh_vp_b_3ms_40cm", **kw)
    assert no_gait == {"case": "dh_vp_b_3ms_40cm",
                       "missing": "no case file: no downhill gait at 3.0 m/s beyond a drop "
                                  "of 0.35 m"}
    untuned = sweep.run_case("sd_vp_a_2ms_10cm", **kw)
    assert untuned["missing"] == "sd_vp_a_2ms_10cm.yaml does not exist (not tuned)"
    for run in (no_gait, untuned):
        row = sweep.row_of(case_by_name(run["case"]), run)
        assert row["recovered"] is False and row["flags"] == run["missing"]


def lines(ax):
    """The labelled lines of an axes (not the reference lines axvline draws)."""
    return {ln.get_label(): (list(ln.get_xdata()), list(ln.get_ydata())) for ln in ax.lines
            if not ln.get_label().startswith("_")}


def test_paper_figures_plot_the_rows_and_the_runs(reproduced):
    out, rows, figs, runs = reproduced
    assert set(figs) == {"duty_factor_damping.png", "recovery_vp_a.png", "recovery_vp_b.png",
                         "step_down_work_5ms.png", "downhill.png"}
    assert all((out / name).stat().st_size > 10_000 for name in figs)
    row = {r["case"]: r for r in rows}
    # duty factor and damping: ours at 10 cm against the paper's level lines and range
    duty, dh_duty, damping = figs["duty_factor_damping.png"].axes
    got = lines(duty)
    for vp in ("vp_a", "vp_b"):
        assert got[f"{vp.upper()} (ours)"] == ([5.0], [100 * row[f"sd_{vp}_5ms_10cm"]["duty_factor"]])
        assert np.allclose(got[f"{vp.upper()} (paper)"], ([2, 5], [100 * d for d in LEVEL_DUTY[vp]]))
    got = lines(dh_duty)
    for h in (10, 40):
        assert got[f"-{h} cm/step"] == ([5.0], [100 * row[f"dh_vp_b_5ms_{h}cm"]["duty_factor"]])
    band = [p for p in dh_duty.patches if p.get_label() == "paper's range"][0]
    ys = band.get_path().transformed(band.get_patch_transform()).vertices[:, 1]
    assert np.allclose([ys.min(), ys.max()], [100 * d for d in DOWNHILL_DUTY])
    got = lines(damping)
    assert got["-40 cm/step"] == ([5.0], [row["dh_vp_b_5ms_40cm"]["c"]])
    assert got["level"] == ([5.0], [row["sd_vp_b_5ms_10cm"]["c"]])
    # recovery: apex speed and mean pitch per step after the step-down, 120 steps of it
    for vp in ("vp_a", "vp_b"):
        sc, steps = runs[f"sd_{vp}_5ms_10cm"]
        k0 = perturbed_index(steps)
        n = k0 + 121
        speed_ax, pitch_ax = figs[f"recovery_{vp}.png"].axes[3], figs[f"recovery_{vp}.png"].axes[7]
        x, y = lines(speed_ax)["-10 cm"]
        assert x == [s.step - k0 for s in steps[:n]] and y == [s.apex_x_dot for s in steps[:n]]
        x, y = lines(pitch_ax)["-10 cm"]
        assert np.allclose(y, np.degrees([s.mean_theta_step for s in steps[:n]]), rtol=1e-15)
        assert all(not lines(ax) for i, ax in enumerate(figs[f"recovery_{vp}.png"].axes)
                   if i not in (3, 7))          # no data for the speeds not run
    # work per step around the step-down at 5 m/s
    spring, damper, hip = figs["step_down_work_5ms.png"].axes[3:]
    sc, steps = runs["sd_vp_b_5ms_10cm"]
    k0 = perturbed_index(steps)
    part = steps[:k0 + 30]
    assert lines(spring)["-10 cm"] == ([s.step - k0 for s in part],
                                       [s.work_spring_pos for s in part])
    assert lines(damper)["-10 cm"][1] == [s.work_damper for s in part]
    assert lines(hip)["-10 cm"][1] == [s.work_hip_pos + s.work_hip_neg for s in part]
    # downhill: peak GRF, braking and propulsion, and work against the potential energy
    grf, horiz, work = figs["downhill.png"].axes
    dh = [row["dh_vp_b_5ms_10cm"], row["dh_vp_b_5ms_40cm"]]
    assert lines(grf)["5 m/s"] == ([10, 40], [r["peak_grf_y_bw"] for r in dh])
    assert [list(ln.get_ydata()) for ln in horiz.lines] == [
        [r["peak_brake_bw"] for r in dh], [r["peak_prop_bw"] for r in dh]]
    assert lines(grf)["paper max 5.4 BW"][1] == [DOWNHILL_GRF_MAX] * 2
    ep = dict(zip(*lines(work)["$-\\Delta E_P$"]))
    assert [ep[10], ep[40]] == pytest.approx([-r["delta_E_P_J"] for r in dh], rel=1e-12)



def test_schedule_columns_are_the_schedules_runs_judged_by_the_cases_criterion(reproduced,
                                                                              tmp_path):
    """reproduce's schedule columns: each case run with the shipped schedule's gains (not
    its own file's: a run that fell back to them would be the case file's run, bit for
    bit), judged as cases.score judges a run of the engine and, a step-down, as the
    robustness benchmark judges the same drop (same verdict, same steps to recover),
    marked needs_own_gains where only its own file recovers it. The fixture's cases and
    two whose schedule runs take steps to recover (an off-by-some judging shows)."""
    from tslip_vp.gait import robustness as R
    from tslip_vp.gait.cases import schedule_scenario, score, target_record
    from tslip_vp.gait.schedule import SCHEDULE_FILE, load_schedule
    out, rows, _, own = reproduced
    more, by_case = sweep.reproduce(tmp_path, ["sd_vp_b_5ms_40cm", "dh_vp_b_3ms_20cm"],
                                    workers=1, progress=lambda m: None)
    runs = dict(SCHEDULE_RUNS, **{n: r["schedule"] for n, r in by_case.items()})
    own = dict({n: [s.apex_x_dot for s in steps] for n, (_, steps) in own.items()},
               **{n: [s["apex_x_dot"] for s in r["steps"]] for n, r in by_case.items()})
    lib, sched = load_library(), load_schedule(SCHEDULE_FILE)
    for r in rows + more:
        case = case_by_name(r["case"])
        sc = schedule_scenario(case, lib, sched)
        ran = [s for s in Engine(sc).run() if s.valid]
        got = list(runs[r["case"]]["apex_x_dot"])
        assert got == [s.apex_x_dot for s in ran[:len(got)]], r["case"]
        assert got != own[r["case"]][:len(got)]           # not its own gains' run
        want = score(case, sc, target_record(case, lib), full=True)
        assert (r["schedule_recovered"], r["schedule_steps_to_recover"]) == (
            want.recovered, want.steps_to_recover), r["case"]
        assert r["needs_own_gains"] == (r["recovered"] and not want.recovered)
        assert (r["schedule_status"] == "recovered") == want.recovered
        if case.kind == "step_down":
            spec = R.Spec(case.vp_type, case.speed, "single", case.height, I_SD)
            bench = R.run_spec(spec, lib[gait_key(case.vp_type, case.speed)],
                               R.schedule_gains(sched, case.vp_type, case.speed, case.height))
            assert (bench["recovered"], bench["steps_to_recover"]) == (
                r["schedule_recovered"], r["schedule_steps_to_recover"]), r["case"]
    assert any(r["schedule_steps_to_recover"] > 0 for r in rows + more if r["kind"] == "step_down")
    table = (out / "reproduction_table.md").read_text()
    for r in rows:
        line = next(ln for ln in table.splitlines() if ln.startswith(f"| {r['case']} |"))
        assert ("**yes**" in line) == r["needs_own_gains"]
