"""The kernel against an independent solve_ivp implementation of the same equations."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from bench_core import kernel_apexes  # noqa: E402
from solve_ivp_reference import ReferenceTSLIP  # noqa: E402

from tslip_vp.core.engine import Scenario
from tslip_vp.core.params import ApexState, ControllerParams, ModelParams


@pytest.mark.parametrize("vp_type, r_vp, theta_vp", [("vp_b", -0.3, 0.0), ("vp_a", 0.3, 0.05)])
def test_kernel_matches_solve_ivp_reference(vp_type, r_vp, theta_vp):
    model = ModelParams(c=600.0)
    apex = ApexState(y=1.0534, x_dot=5.0, theta=1.4334, theta_dot=0.417)
    sc = Scenario(model=model, initial=apex, controller=ControllerParams(
        vp_type=vp_type, r_vp=r_vp, theta_vp=theta_vp, theta_td=1.1738))
    ours = kernel_apexes(sc, 3)
    ref = ReferenceTSLIP(c=600.0, theta_td=1.1738, r_vp=r_vp, theta_vp=theta_vp,
                         body_frame=(vp_type == "vp_a"))
    theirs, _ = ref.run((apex.x, apex.y, apex.theta, apex.x_dot, apex.theta_dot), 3)
    assert np.max(np.abs(ours - np.array(theirs))) <= 1e-8
