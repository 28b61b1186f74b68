"""The schedule's slope laws (gait/slope_design.py): they act on a slope only, and the shipped
ones make the downhill gaits the drop laws cannot hold linearly stable."""
import dataclasses

import numpy as np
import pytest

from tslip_vp.core.batch import simulate
from tslip_vp.gait import slope_design as SD
from tslip_vp.gait.distribution import Sample
from tslip_vp.gait.schedule import gait_at, load_schedule
from tslip_vp.gait.schedule_tune import scenarios_for


def _rows(gs, samples, hold=40):
    sched = load_schedule()
    scs = scenarios_for([gs], "vp_b", gait_at("vp_b", gs.speed), samples,
                        sched.slope_window["vp_b"], hold, "consecutive")
    out = simulate(scs)
    return [out.rows[j, :out.n_rows[j]] for j in range(len(scs))]


def test_the_slope_laws_change_nothing_a_drop_sees():
    """A single drop, a double drop and a step-up run bit for bit the same whatever the slope
    laws (the consecutive estimate leaves s = 0); a downhill does not."""
    gs = load_schedule().gain_set("vp_b", 3.0)
    other = SD.with_slope_laws(gs, [0.05, -0.02, 0.1, 0.01, -0.03, 0.04, 0.02, -0.5, 3.0],
                               SD.gait_laws("vp_b", 3.0))
    assert other.slope_gains != gs.slope_gains and SD.drop_part(other) == SD.drop_part(gs)
    drops = [Sample("single", 4, (0.25,)), Sample("double", 2, (0.12, 0.2), gap=11),
             Sample("single", 3, (-0.01,))]
    for a, b in zip(_rows(gs, drops), _rows(other, drops)):
        assert a.shape == b.shape and np.array_equal(a, b)
    hill = [Sample("downhill", 3, (0.2,))]
    a, b = _rows(gs, hill, 5)[0], _rows(other, hill, 5)[0]
    assert not np.array_equal(a[:6], b[:6])


def test_the_shipped_slope_gains_hold_the_2ms_downhill_gaits():
    """The drop laws at 2 m/s are linearly unstable on the 20-40 cm per step gaits; with the
    shipped slope gains every library gait at 2 m/s (level, 10-40 cm) is stable."""
    gs = load_schedule().gain_set("vp_b", 2.0)
    rho = SD.rho_on_gaits(gs, "vp_b")
    assert sorted(rho) == [0.0, 0.1, 0.2, 0.3, 0.4]
    assert max(rho.values()) < 1.0, rho
    bare = SD.rho_on_gaits(dataclasses.replace(gs, slope_gains=(0.0,) * 7), "vp_b")
    assert bare[0.0] == pytest.approx(rho[0.0], abs=1e-12)        # level: u = 0
    assert min(bare[h] for h in (0.2, 0.3, 0.4)) > 1.0, bare
