"""The VP_A schedule's offsets by design (gait/schedule_design.py): the deadbeat step
offsets put the apex after a drop back on the level gait, the shipped section is the fit
of the table its provenance holds, and that table is what the engine solves again."""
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
    info = dict(info, deadbeat=D.design_tables(s.provenance("vp_a"))[SPEED])
    return s, info, gait, D._base(s.gains("vp_a", SPEED), gait)


def test_the_deadbeat_offsets_put_the_next_apex_on_the_gait(shipped):
    s, info, gait, base = shipped
    h = 0.215                                                   # off the design grid
    table, worst = D.deadbeat_table(base, gait, heights=(0.1, h))
    assert worst < 1e-6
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
    dead = info["deadbeat"]
    table = np.array([dead[k] for k in D.UNKNOWNS]).T
    coef, err = D.fit(dead["heights"], table)
    cp = s.gains("vp_a", SPEED)
    for k in D.UNKNOWNS:
        np.testing.assert_allclose(getattr(cp, k), coef[k], rtol=1e-4, atol=1e-6 * D.X_SCALE[
            D.UNKNOWNS.index(k)])
    # the fit is close to the solved offsets over the grid (each within a small share)
    for j, k in enumerate(D.UNKNOWNS):
        fitted = [offset_value(getattr(cp, k), -h) for h in dead["heights"]]
        assert np.abs(np.array(fitted) - table[:, j]).max() <= info["fit_error"][k] * 1.001 + 1e-9


def test_the_provenance_table_is_what_the_engine_solves(shipped):
    s, info, gait, base = shipped
    dead = info["deadbeat"]
    j = 7
    table, _ = D.deadbeat_table(base, gait, heights=tuple(dead["heights"][:j + 1]))
    stored = np.array([dead[k][j] for k in D.UNKNOWNS])
    np.testing.assert_allclose(table[-1], stored, rtol=1e-4, atol=1e-7)


def test_between_the_tabulated_speeds_the_offsets_are_designed_on_that_gait(shipped, tmp_path):
    s, info, gait, base = shipped
    assert s.offsets_between == {"vp_a": "design"}
    g = s.gain_set("vp_a", 2.5)
    interp = D.dataclasses.replace(s, offsets_between={}).gain_set("vp_a", 2.5)
    assert g.gains == interp.gains and g.functions != interp.functions
    from tslip_vp.gait.schedule import gait_at
    d = D.design(D.ControllerParams(vp_type="vp_a", **g.gains), gait_at("vp_a", 2.5))
    assert d.solve_residual < 1e-6 and {k: g.functions[k] for k in D.UNKNOWNS} == d.coefficients
    # the file says so, and a word it does not know is refused
    from tslip_vp.gait.schedule import SCHEDULE_FILE, ScheduleError
    bad = tmp_path / "s.yaml"
    bad.write_text(SCHEDULE_FILE.read_text().replace("offsets_between: design",
                                                     "offsets_between: guess"))
    with pytest.raises(ScheduleError, match="offsets_between 'guess'"):
        load_schedule(bad)
