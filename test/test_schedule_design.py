"""The schedule by design (gait/schedule_design.py): the deadbeat drop-step offsets put
the apex after a drop back on the level gait (VP_B with its slope laws on: the drop's
damping takes its energy out at once), the shipped section is the fit of the table its
provenance holds and that table is what the engine solves again; VP_B's slope laws go
through the downhill gaits; designing one VP type's section keeps the other's whole."""
import json

import numpy as np
import pytest

from tslip_vp.core.params import offset_value
from tslip_vp.gait import schedule_design as D
from tslip_vp.gait.library import gait_key, load_library
from tslip_vp.gait.schedule import load_schedule

SPEED = 3.0


@pytest.fixture(scope="module")
def shipped():
    s = load_schedule()
    info = next(p for p in s.provenance("vp_a")["per_speed"] if p["speed"] == SPEED)
    gait = load_library()[gait_key("vp_a", SPEED)]
    info = dict(info, table=D.design_tables(s.provenance("vp_a"))[SPEED])
    return s, info, gait, D.deadbeat_base("vp_a", s.gain_set("vp_a", SPEED), gait)


def test_the_deadbeat_offsets_put_the_next_apex_on_the_gait(shipped):
    s, info, gait, base = shipped
    h = 0.215                                                   # off the design grid
    table, res = D.deadbeat_table(base, gait, heights=(0.1, h))
    assert max(res) < 1e-6
    rs = D.drop_step(base, gait, h, table[-1])
    height = D.drop_step(base, gait, h, np.zeros(4), n_steps=1)[0].apex_height
    a, r = gait["initial"], rs[2]
    assert rs[1].ground_height == -h and rs[1].leg_damping > gait["c"]
    assert abs(r.apex_height - height) < 1e-7 and abs(r.apex_x_dot - gait["speed"]) < 1e-7
    assert abs(r.apex_theta - a["theta"]) < 1e-7 and abs(r.apex_theta_dot - a["theta_dot"]) < 1e-6
    # without the offsets the same drop does not come back in one step
    r0 = D.drop_step(base, gait, h, np.zeros(4))[2]
    assert abs(r0.apex_height - height) > 1e-3 or abs(r0.apex_x_dot - gait["speed"]) > 1e-2


def test_the_shipped_offsets_are_the_fit_of_their_provenance_table(shipped):
    s, info, gait, base = shipped
    dead = info["table"]
    names = D.UNKNOWNS
    table = np.array([dead[k] for k in names]).T
    coef, err = D.fit_table(dead["heights"], table, names)
    cp = s.gains("vp_a", SPEED)
    for j, k in enumerate(names):
        np.testing.assert_allclose(getattr(cp, k), coef[k], rtol=1e-4, atol=1e-6 * D.X_SCALE[j])
    # the fit is close to the solved offsets over the grid (each within a small share)
    for j, k in enumerate(names):
        fitted = [offset_value(getattr(cp, k), -h) for h in dead["heights"]]
        assert np.abs(np.array(fitted) - table[:, j]).max() <= info["fit_error"][k] * 1.001 + 1e-9


def test_the_provenance_table_is_what_the_engine_solves(shipped):
    s, info, gait, base = shipped
    dead = info["table"]
    j = 7
    table, _ = D.deadbeat_table(base, gait, heights=tuple(dead["heights"][:j + 1]))
    stored = np.array([dead[k][j] for k in D.UNKNOWNS])
    np.testing.assert_allclose(table[-1], stored, rtol=1e-4, atol=1e-7)


def test_between_the_tabulated_speeds_the_offsets_are_designed_on_that_gait(shipped, tmp_path):
    s, info, gait, base = shipped
    assert s.offsets_between == {"vp_a": "design", "vp_b": "design"}
    g = s.gain_set("vp_a", 2.5)
    interp = D.dataclasses.replace(s, offsets_between={}).gain_set("vp_a", 2.5)
    assert g.gains == interp.gains and g.functions != interp.functions
    from tslip_vp.gait.schedule import gait_at
    d = D.design_offsets("vp_a", g, gait_at("vp_a", 2.5), keep_slope_laws=True)
    assert d.solve_residual < 1e-6 and {k: g.functions[k] for k in D.UNKNOWNS} == d.coefficients
    # the file says so, and a word it does not know is refused
    from tslip_vp.gait.schedule import SCHEDULE_FILE, ScheduleError
    bad = tmp_path / "s.yaml"
    bad.write_text(SCHEDULE_FILE.read_text().replace("offsets_between: design",
                                                     "offsets_between: guess"))
    with pytest.raises(ScheduleError, match="offsets_between 'guess'"):
        load_schedule(bad)


def test_the_fit_recovers_a_function_of_the_schedules_form():
    coef = (0.03, -0.02, 0.011)
    drops = np.linspace(0.02, 0.45, 12)
    got = D.fit_function(drops, [offset_value(coef, -d) for d in drops])
    assert np.allclose(got, coef, atol=1e-12)


def test_the_damping_law_goes_through_the_downhill_gaits():
    lib = load_library()
    for v in (2.0, 5.0):
        pts = D.downhill_damping("vp_b", v, lib)
        assert len(pts) == 4 and all(dc > 0 for _, dc in pts)
        fc = D.damping_law("vp_b", v, lib)
        # within 8 % of each downhill gait's extra damping (three coefficients, four gaits)
        for drop, dc in pts:
            assert abs(offset_value(fc, -drop) - dc) <= 0.08 * dc, (v, drop)


def test_vp_b_takes_a_drops_energy_out_on_its_step():
    """VP_B, shipped section, 3.5 m/s (gains interpolated, offsets designed there) and a
    drop off the design grid: the apex after the drop step is back at the gait's height
    above the new ground (the deadbeat damping took m g h out); with the drop's damping
    zeroed it stays centimetres high, as VP_B's earlier design left it."""
    from tslip_vp.gait.schedule import gait_at
    s = load_schedule()
    v, h = 3.5, 0.265
    g = s.gain_set("vp_b", v)
    gait = gait_at("vp_b", v)
    base = D.deadbeat_base("vp_b", g, gait, keep_slope_laws=True)
    vals = [offset_value(g.functions[k], -h) for k in D.UNKNOWNS]
    assert vals[3] > 0.5 * gait["c"]                           # the drop step's extra damping
    height = D.drop_step(base, gait, h, np.zeros(4), n_steps=1)[0].apex_height
    rs = D.drop_step(base, gait, h, vals)
    assert rs[1].leg_damping == pytest.approx(gait["c"] + vals[3], rel=1e-9)
    assert abs(rs[2].apex_height - height) < 0.01 and abs(rs[2].apex_x_dot - v) < 0.01 * v
    undamped = D.drop_step(base, gait, h, vals[:3] + [0.0])
    assert undamped[2].apex_height - height > 0.03


def test_a_recipe_refuses_a_slope_mode_it_does_not_take():
    with pytest.raises(ValueError, match="vp_a's design takes --slope off"):
        D.recipe("vp_a", "consecutive")
    assert D.recipe("vp_b", None)[1] == "consecutive"


def test_designing_one_vp_section_keeps_the_others_whole(tmp_path):
    """design_schedule for VP_B (one speed, read back from its finished-speed record) rewrites
    only VP_B's section: VP_A's gains, slope window and estimate, offsets_between and
    provenance stay as they were; a record designed from other inputs is not read back."""
    from tslip_vp.gait.schedule import SCHEDULE_FILE
    old = load_schedule()
    out = tmp_path / "schedule.yaml"
    out.write_text(SCHEDULE_FILE.read_text())
    rc, slope = D.recipe("vp_b")
    new = D.dataclasses.replace(old.gain_set("vp_b", SPEED),
                                gains=dict(old.gain_set("vp_b", SPEED).gains, k_y=0.0123))
    rec = {"vp": "vp_b", "speed": SPEED, "set": new.as_dict(), "laws_from": "a test",
           "cost": 1.0, "recovered": 1, "fell": 0, "n": 1, "kinds": {}, "recovered_by_error": {},
           "table": {"heights": []}, "fit_error": {}, "tuned": None, "candidates": {},
           "wall_s": 0.0, "inputs": D._inputs("vp_b", rc, slope, 1, rc.generations, rc.popsize)}
    runs = tmp_path / "runs"
    (runs / "vp_b" / slope).mkdir(parents=True)
    (runs / "vp_b" / slope / f"{SPEED:g}.json").write_text(json.dumps(rec))
    said = []
    got = D.design_schedule("vp_b", speeds=(SPEED,), out=out, runs_dir=runs,
                            design_file=tmp_path / "vp_b_design.json", progress=said.append)
    assert any("read back" in m for m in said), said
    back = load_schedule(out)
    assert back.sets["vp_b"] == (new,) == got.sets["vp_b"]
    assert back.sets["vp_a"] == old.sets["vp_a"]
    assert back.offsets_between == old.offsets_between and back.offsets_between["vp_a"] == "design"
    assert back.slope_window == old.slope_window and back.slope_estimate == old.slope_estimate
    assert back.provenance("vp_a") == old.provenance("vp_a")
    assert back.provenance("vp_b")["per_speed"][0]["laws_from"] == "a test"
    # inputs that differ (another seed) are designed again, never read back
    assert rec["inputs"] != D._inputs("vp_b", rc, slope, 2, rc.generations, rc.popsize)
