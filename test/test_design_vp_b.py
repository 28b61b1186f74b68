"""The physics design of the schedule's offsets (gait/design_vp_b.py)."""
import dataclasses

import numpy as np
import pytest

from tslip_vp.core.params import offset_value
from tslip_vp.gait import design_vp_b as D
from tslip_vp.gait.library import load_library
from tslip_vp.gait.schedule import FUNCTIONS, GainSet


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


def test_a_solved_drop_brings_the_apexes_back_closer_than_no_offsets():
    """One solve at a drop no case file was tuned at: the solved offsets' residual (speed and
    pitch errors of the 14 apexes after the drop) is below the residual without offsets."""
    lib = load_library()
    gait = lib["vp_b_5.0"]
    laws = D.candidates("vp_b", 5.0)["sd_vp_b_5ms_20cm"]["laws"]
    gs = GainSet(5.0, laws, {n: (0.0, 0.0, 0.0) for n in FUNCTIONS})
    drop = 0.27
    x, rms, _ = D.solve_drop(gs, "vp_b", gait, drop, np.zeros(3), 5, iterations=4)
    sc = D._scenario(D._with_values(gs, drop, np.zeros(3)), "vp_b", gait, (0.0, -drop),
                     D.SOLVE_STEPS, 5)
    r0 = D.residuals(D.simulate([sc], fields=D.FIELDS), 0, D.SOLVE_STEPS, 5.0,
                     gait["mean_theta_step"])
    rms0 = float(np.sqrt(np.mean(r0 ** 2)))
    assert rms < 0.5 * rms0, (rms, rms0, x)
