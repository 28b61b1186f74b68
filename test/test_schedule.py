"""The gain schedule's machinery (tslip_vp.gait.schedule): interpolation between the
tabulated speeds, the file's checks, the gait solved between speeds."""
import math

import pytest
import yaml

from tslip_vp.gait import schedule as S
from tslip_vp.gait.library import load_library


def _set(speed, k):
    """A gain set whose every value is a known function of k."""
    return S.GainSet(speed, {g: 0.01 * (j + 1) * k for j, g in enumerate(S.LAW_GAINS)},
                     {f: (0.1 * k * (j + 1), -0.02 * k, 0.003 * k) for j, f in enumerate(S.FUNCTIONS)},
                     tuple(-0.005 * (j + 1) * k for j in range(len(S.LAW_GAINS))))


def _schedule():
    return S.Schedule({"vp_b": (_set(2.0, 1.0), _set(3.0, 3.0), _set(5.0, 4.0)),
                       "vp_a": (_set(2.0, 2.0), _set(5.0, 1.0))},
                      {"vp_b": 5, "vp_a": 3})


def test_tabulated_speeds_give_their_set_and_between_them_the_linear_mix():
    s = _schedule()
    assert s.gain_set("vp_b", 3.0) == _set(3.0, 3.0)
    # every gain and coefficient is linear in k, so the mix at 2.5 is the set of k = 2
    mid = s.gain_set("vp_b", 2.5)
    want = _set(2.5, 2.0)
    assert mid.gains == pytest.approx(want.gains, rel=1e-12)
    for f in S.FUNCTIONS:
        assert mid.functions[f] == pytest.approx(want.functions[f], rel=1e-12)
    assert mid.slope_gains == pytest.approx(want.slope_gains, rel=1e-12)
    assert s.gains("vp_b", 2.5).slope_gains == pytest.approx(want.slope_gains, rel=1e-12)
    assert s.gain_set("vp_b", 4.0).gains == pytest.approx(_set(4.0, 3.5).gains, rel=1e-12)
    cp = s.gains("vp_a", 2.0)
    assert cp.vp_type == "vp_a" and cp.slope_window == 3 and cp.k_y == _set(2.0, 2.0).gains["k_y"]


@pytest.mark.parametrize("speed", [1.9, 5.01, math.nan, math.inf])
def test_speeds_outside_the_schedule_are_refused(speed):
    with pytest.raises(S.ScheduleError, match="covers vp_b at 2-5 m/s"):
        _schedule().gain_set("vp_b", speed)


@pytest.mark.parametrize("speed", [9.0, math.inf])
def test_a_run_outside_the_schedule_is_refused_before_any_gait_is_solved(speed):
    """controller() (what on_schedule and `--schedule` call) refuses the speed itself: no gait
    solve at a speed the schedule never served, no solver traceback for a careless scenario."""
    with pytest.raises(S.ScheduleError, match="covers vp_b at 2-5 m/s"):
        _schedule().controller("vp_b", speed)


def test_file_round_trip_is_exact(tmp_path):
    s = _schedule()
    path = S.save_schedule(s, tmp_path / "s.yaml", header="# test\n")
    back = S.load_schedule(path)
    assert back.sets == s.sets and back.slope_window == s.slope_window
    assert S.is_schedule_file(path) and not S.is_schedule_file(tmp_path / "none.yaml")


@pytest.mark.parametrize("edit, words", [
    (lambda d: d.pop("format"), "is not a gain schedule"),
    (lambda d: d["vp_b"]["gains"][0].pop("k_y"), "missing k_y"),
    (lambda d: d["vp_b"]["gains"][0].update(k_ky=1.0), "unknown gain 'k_ky'"),
    (lambda d: d["vp_b"]["gains"][1].update(k_xdot=float("nan")), "k_xdot"),
    (lambda d: d["vp_b"]["gains"][1].update(r_vp_offset=[1.0, 2.0]), "r_vp_offset"),
    (lambda d: d["vp_b"]["gains"][1].update(slope_gains=[1.0, 2.0, 3.0]), "slope_gains"),
    (lambda d: d["vp_b"]["gains"][2].update(speed=2.5), "must be one or more, increasing"),
    (lambda d: d["vp_b"].update(slope_window=0), "slope_window"),
    (lambda d: (d.pop("vp_a"), d.pop("vp_b")), "holds no gains"),
])
def test_a_bad_file_is_refused_by_name(tmp_path, edit, words):
    path = S.save_schedule(_schedule(), tmp_path / "s.yaml")
    doc = yaml.safe_load(path.read_text())
    edit(doc)
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(S.ScheduleError, match=words):
        S.load_schedule(path)


def test_the_gait_between_tabulated_speeds_is_solved_from_its_neighbours():
    lib = load_library()
    assert S.gait_at("vp_b", 3.0, lib) is lib["vp_b_3.0"]
    g = S.gait_at("vp_b", 3.5, lib)
    lo, hi = lib["vp_b_3.0"], lib["vp_b_4.0"]
    # periodic (the library's sampled tolerance), at its speed, between its neighbours
    assert g["speed"] == 3.5 and g["initial"]["x_dot"] == 3.5 and g["residual"] < 1e-3
    for k in ("theta_td", "c"):
        assert min(lo[k], hi[k]) < g[k] < max(lo[k], hi[k])
    guess = S.neighbour_guess(lib, "vp_b", 3.5)
    assert guess[3] == pytest.approx(0.5 * (lo["theta_td"] + hi["theta_td"]))


def test_a_speed_next_to_a_library_speed_is_its_own_gait():
    """4.05 m/s is not the library's 4.0 m/s gait (a key of one decimal made it that: every
    run at 4.05 m/s started and steered at 4.0 and was judged off target at 4.05)."""
    lib = load_library()
    g = S.gait_at("vp_b", 4.05, lib)
    assert g["speed"] == 4.05 and g["initial"]["x_dot"] == 4.05 and g["residual"] < 1e-3
    assert S.gait_at("vp_b", 4.05, lib) is g and S.gait_at("vp_b", 4.0, lib) is lib["vp_b_4.0"]


def test_the_held_out_draw_shares_no_terrain_with_the_training_draw():
    from tslip_vp.gait.distribution import Distribution
    d = Distribution()
    train = d.sample(1, "vp_b", "train 3")
    held = d.sample(1001, "vp_b", "held-out 3")
    assert train == d.sample(1, "vp_b", "train 3")            # seeded: the same draw again
    assert len(train) == len(held) == 20 and not set(train) & set(held)
    assert not {s.drops[0] for s in train} & {s.drops[0] for s in held}
    # stratified: each of the 12 bins of 0-45 cm holds one single drop of each draw
    for draw in (train, held):
        singles = sorted(s.drops[0] for s in draw if s.kind == "single")
        assert [int(h / (0.45 / 12)) for h in singles] == list(range(12))
    assert all(s.kind != "downhill" for s in d.sample(1, "vp_a", "train 3"))


def test_validation_draws_the_training_terrains_from_the_schedules_provenance(tmp_path):
    import dataclasses
    from tslip_vp.gait import schedule_tune as T
    from tslip_vp.gait.distribution import Distribution
    d = Distribution(counts=(("single", 3), ("double", 1), ("downhill", 0)))
    s = dataclasses.replace(_schedule(), tuning={"distribution": dataclasses.asdict(d), "seed": 7})
    back = S.load_schedule(S.save_schedule(s, tmp_path / "s.yaml"))
    assert T.distribution_of(back.tuning) == d
    assert T.distribution_of({}) == Distribution()


def test_runs_spread_over_the_pool_score_as_run_in_one_process():
    from tslip_vp.gait import schedule_tune as T
    from tslip_vp.gait.distribution import Sample
    lib = load_library()
    starts = T.case_starts("vp_b", 5.0)[-2:]     # two case files' gains, level damping
    # 8 runs in 6 chunks of the 2 workers: the chunks interleave, two of them hold two runs
    samples = [Sample("single", 2, (0.2,)), Sample("double", 1, (0.1, 0.3), gap=10),
               Sample("single", 4, (0.05,)), Sample("single", 3, (0.4,))]
    one = T.evaluate_sets(starts, "vp_b", lib["vp_b_5.0"], samples, 5, hold=5)
    two = T.evaluate_sets(starts, "vp_b", lib["vp_b_5.0"], samples, 5, hold=5, workers=2)
    costs = [[s.cost for s in r["scores"]] for r in one]
    assert len({c for row in costs for c in row}) == 8          # every run tells itself apart
    assert [[s.cost for s in r["scores"]] for r in two] == costs
    assert [r["cost"] for r in one] == [r["cost"] for r in two]


def test_a_scenario_between_the_speeds_is_written_and_read_back(tmp_path):
    from tslip_vp.config import load_scenario, write_scenario
    from tslip_vp.core.terrain import Terrain
    sc = S.scenario("vp_b", 3.5, Terrain(kind="step_down", step_height=-0.25, i_sd=3), 10,
                    schedule=_schedule())
    assert sc.controller.k_y == pytest.approx(S.Schedule.gain_set(_schedule(), "vp_b", 3.5)
                                              .gains["k_y"], rel=1e-12)
    assert sc.initial.x_dot == 3.5 and sc.controller.xdot_des == 3.5
    back = load_scenario(write_scenario(sc, tmp_path / "s.yaml"))
    assert back == sc


def test_each_vp_sections_provenance_is_its_own_else_the_files():
    whole = {"seed": 7, "per_speed": [{"vp": "vp_b"}]}
    s = S.Schedule(_schedule().sets, _schedule().slope_window, whole)
    assert s.provenance("vp_b") is whole and s.provenance("vp_a") is whole
    own = {"vp_b": {"seed": 3}, "vp_a": {"seed": 4}}
    s = S.Schedule(_schedule().sets, _schedule().slope_window, own)
    assert s.provenance("vp_b")["seed"] == 3 and s.provenance("vp_a")["seed"] == 4


def test_a_format_1_file_is_read_with_the_slope_laws_off(tmp_path):
    path = S.save_schedule(_schedule(), tmp_path / "s.yaml")
    doc = yaml.safe_load(path.read_text())
    assert doc["format"] == S.FORMAT and doc["vp_b"]["slope_estimate"] == "mean"
    doc["format"] = "tslip_vp gain schedule 1"
    for vp in ("vp_a", "vp_b"):
        doc[vp].pop("slope_estimate")
        for g in doc[vp]["gains"]:
            g.pop("theta_td_slope_offset")
            g.pop("slope_gains")            # the test sets have slope gains
            g.pop("leg_damping_drop_offset")
    path.write_text(yaml.safe_dump(doc))
    back = S.load_schedule(path)
    assert back.gain_set("vp_b", 3.0).slope_gains == (0.0,) * len(S.LAW_GAINS)
    assert back.gains("vp_b", 2.0).slope_estimate == "mean"
    assert back.gain_set("vp_b", 3.0).functions["theta_td_slope_offset"] == (0.0, 0.0, 0.0)
    assert back.gain_set("vp_b", 3.0).functions["leg_damping_drop_offset"] == (0.0, 0.0, 0.0)
    assert back.gain_set("vp_b", 3.0).gains == _set(3.0, 3.0).gains
