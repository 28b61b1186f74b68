"""The kernel against an independent solve_ivp implementation of the same equations."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from solve_ivp_reference import ReferenceTSLIP  # noqa: E402

from tslip_vp.core import layout as L
from tslip_vp.core.apex import Command
from tslip_vp.core.engine import Plant
from tslip_vp.core.params import ApexState, ModelParams, SimParams
from tslip_vp.core.terrain import Terrain


def kernel_apexes(model, apex, cmd, n):
    plant = Plant(model, SimParams(mode="continuous"), Terrain(), apex, cmd)
    out = []
    while len(out) < n:
        for ev in plant.advance_continuous():
            if ev.type == L.EV_APEX:
                o = ev.obs
                out.append((o[L.O_X], o[L.O_Y], o[L.O_TH], o[L.O_XD], o[L.O_THD]))
                plant.apply_command(Command(plant.step, cmd.theta_td, cmd.r_vp, cmd.theta_vp,
                                            cmd.vp_frame))
        assert not plant.done, plant.reason
    return np.array(out)


@pytest.mark.parametrize("vp_type, r_vp, theta_vp", [("vp_b", -0.3, 0.0), ("vp_a", 0.3, 0.05)])
def test_kernel_matches_solve_ivp_reference(vp_type, r_vp, theta_vp):
    model = ModelParams(c=600.0)
    apex = ApexState(y=1.0534, x_dot=5.0, theta=1.4334, theta_dot=0.417)
    frame = L.FRAME_BODY if vp_type == "vp_a" else L.FRAME_WORLD
    cmd = Command(0, 1.1738, r_vp, theta_vp, frame)
    ours = kernel_apexes(model, apex, cmd, 3)
    ref = ReferenceTSLIP(c=600.0, theta_td=1.1738, r_vp=r_vp, theta_vp=theta_vp,
                         body_frame=(vp_type == "vp_a"))
    theirs, _ = ref.run((apex.x, apex.y, apex.theta, apex.x_dot, apex.theta_dot), 3)
    assert np.max(np.abs(ours - np.array(theirs))) <= 1e-8
