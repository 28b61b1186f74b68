"""Gaits, the linearised return map, the tuner and the shipped case files."""
import dataclasses
import math
import pickle

import numpy as np
import pytest
import yaml

from tslip_vp.config import load_scenario
from tslip_vp.core import layout as L
from tslip_vp.core.apex import Command
from tslip_vp.core.params import ApexState, ModelParams, SimParams
from tslip_vp.gait import sweep
from tslip_vp.gait.cases import (I_SD, all_cases, case_by_name, controller_for, score,
                                 target_record)
from tslip_vp.gait.fixed_point import apex_map, find_gait, periodicity_residual
from tslip_vp.gait.library import GAITS_FILE, load_library
from tslip_vp.gait.linear import closed_loop_matrices, linearise, step_outputs
from tslip_vp.gait.tuner import CASES_DIR, CaseTuner, gait_of

LIB = load_library()


@pytest.mark.parametrize("key", sorted(k for k in LIB if "error" not in LIB[k]))
def test_library_gaits_are_periodic_and_meet_their_conditions(key):
    rec = LIB[key]
    g = gait_of(rec)
    res = periodicity_residual(g, SimParams())
    assert res <= max(1e-3, 1.01 * rec["residual"])
    _, step = apex_map(g.model, SimParams(), g.apex, g.command, g.drop)
    cond = rec["conditions"]
    assert step.duty_factor == pytest.approx(cond["duty_factor"], abs=2e-3)
    if "damping_fraction" in cond:
        assert -step.work_damper / step.work_spring_pos == pytest.approx(cond["damping_fraction"],
                                                                         abs=2e-3)
    if "theta_mean" in cond:
        assert step.mean_theta_step == pytest.approx(cond["theta_mean"], abs=1e-3)
    assert step.stance_end_pct <= 98.0 + 1e-6 or g.drop == 0.0


def test_vp_b_periodic_gait_has_theta_vp_zero():
    """The reported hypothesis: with VP_B in the world frame theta_vp = 0 exactly."""
    sim = SimParams(mode="continuous")
    rec = LIB["vp_b_5.0"]
    from scipy.optimize import least_squares
    g = gait_of(rec)

    def resid(z):
        y, th, thd, ttd, tvp = z
        nxt, res = apex_map(g.model, sim, ApexState(y=y, x_dot=5.0, theta=th, theta_dot=thd),
                            Command(0, ttd, -0.3, tvp, L.FRAME_WORLD))
        return np.r_[nxt - [y, 5.0, th, thd], res.mean_theta_step - (rec["mean_theta_step"] - 0.02)]
    z0 = [g.apex.y, g.apex.theta, g.apex.theta_dot, g.command.theta_td, 0.05]
    sol = least_squares(resid, z0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.max(np.abs(sol.fun)) < 1e-9
    assert abs(sol.x[4]) < 1e-8          # theta_vp back at 0; the pitch moved the apex instead


def test_linearisation_matches_the_nonlinear_map():
    g = gait_of(LIB["vp_b_4.0"])
    sim = SimParams()
    lin = linearise(g, sim)
    sign, frame = -1.0, L.FRAME_WORLD
    for j, d in ((1, 2e-4), (2, 2e-4), (4, 5e-5), (6, 5e-5)):
        dz = np.zeros(7)
        dz[j] = d
        w = step_outputs(g.model, sim, list(lin.z0 + dz) + [sign, frame])
        assert np.allclose((w - lin.w0) / d, lin.A[:, j], rtol=0.05, atol=0.02)


def test_closed_loop_matrix_predicts_one_step_of_the_closed_loop():
    from tslip_vp.core.apex import ApexInfo, ApexLaws
    case = case_by_name("sd_vp_b_4ms_10cm")
    gains = dict(k_xdot0=0.02, k_xdot=-0.1, k_theta_bar=0.02, k_theta_vp=-0.02, k_y=0.05)
    cp = controller_for(case, LIB, gains)
    g = gait_of(target_record(case, LIB))
    lin = linearise(g, SimParams())
    M = closed_loop_matrices(lin, cp)[0]

    def closed_loop_step(z):
        """One step of plant + apex laws from closed-loop state z (apex 0 = z)."""
        nxt, res = apex_map(g.model, SimParams(), ApexState(y=z[0], x_dot=z[1], theta=z[2],
                                                            theta_dot=z[3]),
                            Command(0, z[4], -z[5], z[6], L.FRAME_WORLD))
        a0 = ApexInfo(0, z[0], z[1], z[2], lin.z0[3], 0.0, 0.0, 0.0, 0.0)
        laws = ApexLaws(dataclasses.replace(cp, theta_td=z[4], r_vp=-lin.z0[5]), a0)
        c1 = laws.on_apex(ApexInfo(1, nxt[0], nxt[1], nxt[2], nxt[3], 0.0,
                                   res.mean_theta_step, res.mean_theta_stance, nxt[3]))
        return np.r_[nxt, c1.theta_td, abs(c1.r_vp), c1.theta_vp]

    base = closed_loop_step(lin.z0)
    for j, d in ((1, 1e-4), (2, 1e-4), (4, 2e-5)):
        dz = np.zeros(7)
        dz[j] = d
        got = closed_loop_step(lin.z0 + dz) - base
        # the |.| of eq. 4a is taken on its '+' branch (theta_dot_TO above theta_dot(0))
        want = min((Mb @ dz for Mb in closed_loop_matrices(lin, cp)),
                   key=lambda v: np.abs(v - got).max())
        assert np.allclose(got, want, rtol=0.05, atol=0.05 * d)


def test_tuner_is_seeded_and_resumes_from_its_checkpoint(tmp_path):
    case = case_by_name("sd_vp_b_5ms_10cm")
    kw = dict(generations=2, popsize=4, log=lambda m: None)
    a = CaseTuner(case, LIB, seed=7, **kw).run(tmp_path / "a.pkl")
    # one generation, stop, then resume to two
    t = CaseTuner(case, LIB, seed=7, generations=1, popsize=4, log=lambda m: None)
    t.run(tmp_path / "b.pkl")
    assert pickle.loads((tmp_path / "b.pkl").read_bytes())["gen"] == 1
    b = CaseTuner(case, LIB, seed=7, **kw).run(tmp_path / "b.pkl")
    assert a["gains"] == b["gains"] and a["cost"] == b["cost"]
    c = CaseTuner(case, LIB, seed=8, **kw).run(tmp_path / "c.pkl")
    assert c["gains"] != a["gains"]


SHIPPED = sorted(p for p in CASES_DIR.glob("*.yaml"))


def test_every_case_has_a_shipped_parameter_file_or_a_recorded_reason():
    """A case ships tuned, unless its gait does not exist (a finding kept in the library)."""
    names = {p.stem for p in SHIPPED}
    for c in all_cases():
        if c.name in names:
            continue
        with pytest.raises(KeyError):
            target_record(c, LIB)
    assert len(names) == len(all_cases())


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_case_files_still_do_what_they_claim(path):
    """Re-simulate a shipped file (as the nodes load it) and check its provenance claims."""
    case = case_by_name(path.stem)
    doc = yaml.safe_load(path.read_text())
    claim = doc["tuning"]["ros__parameters"]
    out = score(case, load_scenario(path), target_record(case, LIB), full=True)
    assert out.recovered == claim["recovered"]
    assert out.steps_to_recover == claim["steps_to_recover"]
    assert claim["seed"] and claim["git_revision"] and claim["objective"]
