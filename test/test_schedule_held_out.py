"""The shipped schedule on a held-out grid (issue 13): drops, steps and speeds the design
never ran, judged by the robustness benchmark's own run and criterion (from 50 steps after
the last drop, 500 steps within 1 % of the speed and 1 deg of the mean pitch). It fails if
the schedule is good only at its training points. VP_B's sets are at 2, 3, 4, 5 m/s
(config/schedule.yaml); 2.1-4.5 m/s off those have no gain set of their own: their gains
are interpolated, their gaits solved and their drop-step offsets designed here. The heights are off the design's drop grid
(multiples of 2.5 cm) and off the training draw."""
import pytest

from tslip_vp.gait import robustness as R
from tslip_vp.gait.schedule import gait_at, load_schedule
from tslip_vp.gait import schedule_design as D
from tslip_vp.gait.schedule_tune import distribution_of

HELD_OUT = [R.Spec("vp_b", 2.5, "single", 0.12, 7), R.Spec("vp_b", 3.5, "single", 0.28, 17),
            R.Spec("vp_b", 4.5, "double", 0.18, 4, gap=12), R.Spec("vp_b", 4.5, "single", 0.37, 26),
            # where VP_B's earlier design (no drop damping) failed: a second drop 11 steps
            # after the first (off target: a lightly damped pitch mode), large drops at 2-2.5
            # m/s (a fall: the drop's energy left in the gait)
            R.Spec("vp_b", 3.9, "double", 0.31, 6, gap=11), R.Spec("vp_b", 2.3, "single", 0.36, 9),
            R.Spec("vp_b", 2.1, "double", 0.34, 4, gap=14)]


@pytest.mark.parametrize("spec", HELD_OUT, ids=lambda s: f"{s.kind}-{100 * s.drop:g}cm-{s.speed:g}ms")
def test_the_shipped_schedule_recovers_off_its_training_points(spec):
    sched = load_schedule()
    assert spec.speed not in sched.speeds("vp_b")
    assert all(abs(spec.drop - d) > 0.004 for d in D.RECIPES["vp_b"].drops)
    # not one of the design's training terrains (its draw, from the schedule's provenance)
    recovers_off_training(sched, spec)


def recovers_off_training(sched, spec):
    """spec is none of the design's training terrains (its draw, from the schedule's
    provenance), and the schedule recovers it."""
    prov = sched.provenance(spec.vp)
    train = distribution_of(prov).sample(prov["seed"], spec.vp, f"train {spec.speed:g}")
    assert not any(t.kind == spec.kind and t.step == spec.step
                   and abs(t.drops[0] - spec.drop) < 0.01 for t in train)
    gains = R.schedule_gains(sched, spec.vp, spec.speed, spec.drop)
    row = R.run_spec(spec, gait_at(spec.vp, spec.speed), gains)
    assert row["recovered"], row
    assert row["fall_step"] == -1 and 0 <= row["steps_to_recover"] <= R.RECOVER_WITHIN


def test_the_shipped_schedule_reaches_a_downhill_gait_it_never_ran():
    """A downhill of 27 cm per step from apex 6 at 3.5 m/s (gains interpolated, gait
    solved): the damping and touch-down angle come from the slope laws, the run holds the
    level gait's speed and mean pitch (the downhill gaits keep both) for 500 steps."""
    from tslip_vp.gait.cases import HOLD_FOR
    from tslip_vp.gait.distribution import Sample
    from tslip_vp.gait.schedule_tune import evaluate_sets
    sched = load_schedule()
    vp, v = "vp_b", 3.5
    assert v not in sched.speeds(vp) and sched.slope_estimate[vp] == "consecutive"
    smp = Sample("downhill", 6, (0.27,))
    prov = sched.provenance(vp)
    train = distribution_of(prov).sample(prov["seed"], vp, f"train {v:g}")
    assert not any(t.kind == "downhill" and abs(t.drops[0] - 0.27) < 0.01 for t in train)
    res = evaluate_sets([sched.gain_set(vp, v)], vp, gait_at(vp, v), [smp],
                        sched.slope_window[vp], HOLD_FOR, estimate="consecutive")[0]
    sc = res["scores"][0]
    assert sc.recovered and not sc.fell, sc


# VP_A (its section designed by gait/schedule_design.py's deadbeat recipe: offsets on a grid of drop
# heights every 2.5 cm at apex 1, law gains tuned on a training draw at 2, 3, 4, 5 m/s):
# heights off that grid, other apexes, and 2.5 / 3.5 / 4.5 m/s, speeds it has no gain set
# for (gains interpolated, gait and offsets solved there: offsets_between 'design'; with
# interpolated offsets the 2.5 m/s run falls)
HELD_OUT_VP_A = [R.Spec("vp_a", 2.5, "single", 0.23, 11), R.Spec("vp_a", 3.5, "single", 0.385, 23),
                 R.Spec("vp_a", 4.5, "double", 0.215, 6, gap=17),
                 R.Spec("vp_a", 2.0, "single", 0.335, 19)]


@pytest.mark.parametrize("spec", HELD_OUT_VP_A,
                         ids=lambda s: f"{s.kind}-{100 * s.drop:g}cm-{s.speed:g}ms")
def test_the_vp_a_schedule_recovers_off_its_design_and_training_points(spec):
    sched = load_schedule()
    tuning = sched.provenance("vp_a")
    assert sched.speeds("vp_a") == tuple(tuning["speeds"]) == (2.0, 3.0, 4.0, 5.0)
    design_heights = D.design_tables(tuning)[2.0]["heights"]
    assert not any(abs(spec.drop - h) < 0.004 for h in design_heights)
    recovers_off_training(sched, spec)


@pytest.mark.parametrize("speed, drop, start", [(2.25, 0.33, 2), (4.75, 0.39, 10)])
def test_the_shipped_schedule_runs_downhill_off_its_training_runs(speed, drop, start):
    """Downhills the slope-law search never ran (gait/slope_design.py: 15/25/35/42.5 cm per
    step from apex 3 at 2, 3, 4, 5 m/s), at speeds with no gain set of their own, judged as
    the paper's downhill cases are: 500 steps at the level gait's speed and mean pitch (the
    periodic downhill gaits keep both). The schedule before the slope laws fell in both."""
    from tslip_vp.gait import slope_design as SL
    sched = load_schedule()
    assert speed not in sched.speeds("vp_b") and start != SL.TRAIN_START
    assert all(abs(drop - h) > 0.01 for h in SL.TRAIN_GRADES)
    row = SL.runs_judged(sched, "held-out", [(speed, drop, start)])[0]
    assert row["recovered"] and not row["fell"], row
