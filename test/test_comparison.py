"""The paper comparison: its verdicts say what they compare, and the quantities it derives
from ticks agree with the kernel's exact integrals."""
import pickle

import pytest

from tslip_vp.gait.cases import I_SD
from tslip_vp.gait.comparison import (DETAIL_AFTER, case_details, ends_verdict, range_verdict,
                                      run_details)
from tslip_vp.gait.parallel import Workers
from tslip_vp.gait.sweep import run_cases, with_steps


@pytest.fixture(scope="module")
def sd_details():
    return case_details("sd_vp_b_5ms_20cm")


@pytest.mark.parametrize("ours, paper, word", [
    ([1.31, 1.96], "1.3-2", "**match**"),           # equal at the paper's precision
    ([1.5, 1.8], "1.3-2", "**within**"),
    ([1.1, 2.9], "5.1-7.3", "**no match**: ours below"),
    ([8.0, 9.0], "5.1-7.3", "**no match**: ours above"),
    ([2.8, 8.6], "6-13", "**partly**: the ranges overlap, ours extends below"),
    ([5.3, 9.95], "5-8", "**partly**: the ranges overlap, ours extends above"),
    ([0.86, 0.95], "0.96-0.88", "**partly**"),       # written high to low
    ([27.6, 31.9], "32-20%", "**within**"),
])
def test_range_verdicts(ours, paper, word):
    text, verdict = range_verdict(ours, paper)
    assert verdict.startswith(word), verdict


def test_range_verdict_shows_one_digit_more_than_the_paper():
    assert range_verdict([1.234, 2.346], "1.3-2")[0] == "1.23-2.35"
    assert range_verdict([5.34, 10.2], "5-8")[0] == "5.3-10.2"
    assert range_verdict([0.96, 0.96], "4.6")[0] == "0.96"


@pytest.mark.parametrize("o2, o5, paper, word", [
    (12.3, 10.6, "12-11%", "**match** at 2 and 5 m/s"),
    (16.2, 25.6, "12-11%", "**no match**: ours higher at 2 and 5 m/s"),
    (11.2, 22.6, "12-11%", "**no match**: ours lower at 2 m/s, higher at 5 m/s"),
    (91.2, 78.6, "90-79%", "**partly**: equal at 5 m/s, ours higher at 2 m/s"),
])
def test_end_verdicts_compare_both_speeds(o2, o5, paper, word):
    assert ends_verdict(o2, o5, paper)[1].startswith(word)


def test_tick_quantities_agree_with_the_kernels_integrals(sd_details):
    d = sd_details
    assert d["status"] == "completed"
    for step, m in d["detail"].items():
        r = d["steps"][step]
        hip = r["work_hip_pos"] + r["work_hip_neg"]
        leg = r["work_spring_pos"] + r["work_spring_neg"] + r["work_damper"]
        # the cumulative hip work over the ticks ends at the exact net hip work, the leg's
        # positive and negative parts add up to the exact net leg work (1 kHz sampling)
        assert m["hip_cum_end"] == pytest.approx(hip, rel=2e-3, abs=0.05), step
        assert m["leg_work_pos"] + m["leg_work_neg"] == pytest.approx(leg, rel=5e-3, abs=0.2), step
        assert m["hip_cum_min"] <= min(0.0, m["hip_cum_end"]) and m["hip_cum_max"] >= max(0.0, m["hip_cum_end"])
        assert 0 < m["brake_pct"] + m["prop_pct"] <= 100 * r["stance_time"] / r["step_time"] + 0.2
        assert 0 < m["compression"] < 0.5


@pytest.mark.parametrize("name", ["sd_vp_b_5ms_20cm", "dh_vp_b_3ms_20cm"])
def test_details_from_the_sweeps_run_are_the_details_of_a_run_of_their_own(name, sd_details):
    """reproduce hands the sweep's (batched) runs to the comparison, which then runs only
    the steps it measures: the same details, and a sweep's run that differs is refused."""
    own = sd_details if name == "sd_vp_b_5ms_20cm" else case_details(name)
    run = with_steps(run_cases([name])[0])
    known = {"steps": run["steps"], "status": run["status"]}
    got = case_details(name, known=known)
    if name.startswith("sd_"):          # the last steps' ticks are measured for downhill only
        assert sorted(got["detail"]) == list(range(I_SD + DETAIL_AFTER + 1))
        own = dict(own, detail={k: own["detail"][k] for k in got["detail"]})
    assert pickle.dumps(got) == pickle.dumps(own)
    steps = [dict(s) for s in run["steps"]]
    steps[4]["apex_x_dot"] = steps[4]["apex_x_dot"] * (1 + 2.2e-16)     # one bit
    assert steps[4]["apex_x_dot"] != run["steps"][4]["apex_x_dot"]
    with pytest.raises(RuntimeError, match="differ"):
        case_details(name, known={"steps": steps, "status": run["status"]})


def test_run_details_as_reproduce_calls_it_gives_each_cases_own_details(sd_details):
    """reproduce runs a downhill case once, by case_details (run_cases(details=True)), the
    step-downs in the batch: in the order of the names, each what case_details gives for it
    alone; the downhill run is the batch's, bit for bit (a step-down's run that differs
    from the sweep's is refused)."""
    names = ["dh_vp_b_3ms_20cm", "sd_vp_b_5ms_20cm"]
    runs = {r["case"]: with_steps(r) for r in run_cases(names, details=True)}
    assert "details" in runs[names[0]] and "details" not in runs[names[1]]
    batch = {r["case"]: with_steps(r) for r in run_cases(names)}
    assert pickle.dumps(runs[names[0]]["steps"]) == pickle.dumps(batch[names[0]]["steps"])
    assert runs[names[0]]["outcome"] == batch[names[0]]["outcome"]
    with Workers(1) as pool:
        got = run_details(names, pool=pool, runs=runs, progress=lambda m: None)
        assert list(got) == names
        assert pickle.dumps(got["dh_vp_b_3ms_20cm"]) == pickle.dumps(case_details(names[0]))
        assert got["sd_vp_b_5ms_20cm"]["steps"] == sd_details["steps"]
        runs[names[1]]["steps"][2]["energy"] += 1e-9
        with pytest.raises(RuntimeError, match="differ"):
            run_details(names, pool=pool, runs=runs, progress=lambda m: None)


def test_the_sweep_makes_the_comparisons_runs_and_the_comparison_runs_none(sd_details,
                                                                          monkeypatch):
    """reproduce's sweep (run_cases(compare=True)) makes every case's details, a
    step-down's two other runs (its plain drop step, the case without the step offsets:
    one recovers that way, one does not) batched beside the case files': each what
    case_details gives for the case alone, bit for bit; run_details then runs nothing."""
    from tslip_vp.gait import comparison
    names = ["sd_vp_b_5ms_20cm", "sd_vp_a_2ms_10cm", "dh_vp_b_3ms_20cm"]
    runs = {r["case"]: with_steps(r) for r in run_cases(names, compare=True)}
    alone = {"sd_vp_b_5ms_20cm": sd_details, **{n: case_details(n) for n in names[1:]}}
    assert [alone[n]["recovered_without_offsets"] for n in names] == [True, False, None]
    for n in names[:2]:
        got, own = runs[n]["details"], alone[n]
        own = dict(own, detail={k: own["detail"][k] for k in got["detail"]})  # its first steps
        assert pickle.dumps(got) == pickle.dumps(own), n
        assert got["steps"] is runs[n]["steps"]
    assert pickle.dumps(runs[names[2]]["details"]) == pickle.dumps(alone[names[2]])
    monkeypatch.setattr(comparison, "case_details", lambda *a, **k: pytest.fail("ran again"))
    with Workers(1) as pool:
        got = run_details(names, pool=pool, runs=runs, progress=lambda m: None)
    assert list(got) == names and all(got[n] is runs[n]["details"] for n in names)
