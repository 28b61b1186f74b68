"""Gaits, the linearised return map and the shipped case files (the tuner: test_tuner.py)."""
import dataclasses

import numpy as np
import pytest
import yaml

from tslip_vp.config import load_scenario
from tslip_vp.core import layout as L
from tslip_vp.core.apex import Command
from tslip_vp.core.params import ApexState, ModelParams, SimParams
from tslip_vp.gait.cases import all_cases, case_by_name, controller_for, score, target_record
from tslip_vp.gait.fixed_point import Gait, apex_map, periodicity_residual
from tslip_vp.gait.library import (SAMPLED_TOL, downhill_gaits, gait_key, gait_record,
                                   level_gait, load_library)
from tslip_vp.gait.linear import closed_loop_matrices, linearise, step_outputs
from tslip_vp.gait.tuner import CASES_DIR, gait_of

LIB = load_library()


@pytest.mark.parametrize("key", sorted(k for k in LIB if "error" not in LIB[k]))
def test_library_gaits_are_periodic_and_meet_their_conditions(key):
    rec = LIB[key]
    g = gait_of(rec)
    res = periodicity_residual(g, SimParams())
    assert res <= 1.01 * rec["residual"] + 1e-6
    _, step = apex_map(g.model, SimParams(), g.apex, g.command, g.drop)
    cond = rec["conditions"]
    assert step.duty_factor == pytest.approx(cond["duty_factor"], abs=2e-3)
    if "damping_fraction" in cond:
        assert -step.work_damper / step.work_spring_pos == pytest.approx(cond["damping_fraction"],
                                                                         abs=2e-3)
    if "theta_mean" in cond:
        assert step.mean_theta_step == pytest.approx(cond["theta_mean"], abs=1e-3)
    assert step.stance_end_pct <= 98.0 + 1e-6 or g.drop == 0.0


def _same_record(got, stored, rel=1e-6):
    for k in ("theta_td", "r_vp", "theta_vp", "c", "duty_factor", "mean_theta_step",
              "mean_theta_stance", "peak_grf_y_bw"):
        assert got[k] == pytest.approx(stored[k], rel=rel, abs=1e-9), k
    for k, v in stored["initial"].items():
        assert got["initial"][k] == pytest.approx(v, rel=rel, abs=1e-9), k


@pytest.mark.parametrize("vp, speed, duty", [("vp_a", 2.0, 0.40), ("vp_b", 5.0, 0.25)])
def test_gait_solver_reproduces_the_library_on_the_papers_level_line(vp, speed, duty):
    """`./tslip-vp gaits`, one level gait: solved again from scratch it is the stored one,
    periodic, with the paper's duty factor (40-28 % VP_A, 35-25 % VP_B over 2-5 m/s, here
    the end points) and the damper taking 10 % of the spring's energy."""
    g, cond = level_gait(vp, speed, SimParams())
    got = gait_record(g, cond)
    _same_record(got, LIB[gait_key(vp, speed)])
    assert got["residual"] <= SAMPLED_TOL and periodicity_residual(g, SimParams()) <= SAMPLED_TOL
    assert g.step.duty_factor == pytest.approx(duty, abs=1e-4)
    assert -g.step.work_damper / g.step.work_spring_pos == pytest.approx(0.10, abs=1e-4)


def test_downhill_continuation_reproduces_the_library():
    """The first downhill gait of a speed, by continuation from the level one: the stored
    record, the level gait's mean pitch, a duty factor in the paper's 32-20 % and a flight
    after the stance (stance ends by 98 % of the step)."""
    level, _ = level_gait("vp_b", 4.0, SimParams())
    found = downhill_gaits(4.0, level, SimParams(), drops=(-0.1,))
    g, cond = found[-0.1]
    got = gait_record(g, cond)
    _same_record(got, LIB[gait_key("vp_b", 4.0, -0.1)])
    assert g.step.mean_theta_step == pytest.approx(level.step.mean_theta_step, abs=1e-4)
    assert 0.20 <= g.step.duty_factor <= 0.32 and g.step.stance_end_pct <= 98.0
    assert g.drop == -0.1 and periodicity_residual(g, SimParams()) <= SAMPLED_TOL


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


def test_linearisation_of_plain_slip_has_the_analytic_structure():
    """No hip offset, no damping, the VP at the CoM (r_vp = 0), no pitch rate: the trunk
    cannot rotate and the CoM conserves its energy, so every column but d/d|r_vp| is known:
    theta' = theta + theta_dot T, theta_dot' = theta_dot, the pitch means likewise, nothing
    depends on theta_vp, and g dy' + x_dot' dx_dot' = g dy + x_dot dx_dot."""
    for mode in ("sampled", "continuous"):
        sim = SimParams(mode=mode)
        g = Gait("vp_b", 5.0, 0.0, ApexState(y=1.05, x_dot=5.0, theta=1.4, theta_dot=0.0),
                 Command(0, 1.17, 0.0, 0.3, L.FRAME_WORLD), ModelParams(c=0.0, d_hip=0.0),
                 0.0, None)
        lin = linearise(g, sim)
        A = lin.A
        _, step = apex_map(g.model, sim, g.apex, g.command)
        T = step.step_time
        t_mid_stance = step.stance_start_pct / 100 * T + step.stance_time / 2
        e = np.eye(7)
        want = {2: e[2] + T * e[3], 3: e[3], 4: e[2] + T / 2 * e[3], 5: e[2] + t_mid_stance * e[3]}
        tol = 1e-6 * np.linalg.norm(A, 2)
        cols = [0, 1, 2, 3, 4, 6]            # d/d|r_vp| has no closed form
        for row, w in want.items():
            assert np.abs(A[row, cols] - w[cols]).max() <= tol, (mode, row, A[row])
        assert np.abs(A[:2, [2, 3, 6]]).max() <= tol            # pitch does not act on the CoM
        assert np.abs(A[:, 6]).max() <= tol                      # VP angle at r_vp = 0: nothing
        G, xd0, xd1 = g.model.g, lin.z0[1], lin.w0[1]
        energy = G * A[0] + xd1 * A[1] - (G * e[0] + xd0 * e[1])
        assert np.abs(energy[[0, 1, 2, 3, 4, 6]]).max() <= tol * G, (mode, energy)
        assert np.abs(A[2:4, 5]).max() > 0.1      # ... while moving the VP turns the trunk


@pytest.mark.parametrize("key", ["vp_b_4.0", "vp_a_3.0"])
def test_linearisation_predicts_the_nonlinear_map_in_every_direction(key):
    """Taylor test: |f(z0 + eps d) - f(z0) - eps A d| is second order in eps, for random
    directions d over all seven inputs; in the sampled mode (kinks where events cross
    ticks) at small eps the remainder stays below 0.2 % of eps |A|."""
    g = gait_of(LIB[key])
    sign, frame = (-1.0, L.FRAME_WORLD) if key.startswith("vp_b") else (1.0, L.FRAME_BODY)
    rng = np.random.default_rng(0)
    dirs = [d / np.linalg.norm(d) for d in rng.normal(size=(3, 7))] + list(np.eye(7))
    for mode in ("continuous", "sampled"):
        sim = SimParams(mode=mode)
        lin = linearise(g, sim)
        norm_a = np.linalg.norm(lin.A, 2)
        f = lambda z: step_outputs(g.model, sim, list(z) + [sign, frame])
        rem = lambda eps, d: np.linalg.norm(f(lin.z0 + eps * d) - lin.w0 - eps * lin.A @ d) / (
            eps * norm_a)
        for d in dirs:
            if mode == "continuous":
                big, small = rem(1e-3, d), rem(2.5e-4, d)
                assert small <= 2e-3 and small <= big / 3.0 + 1e-6, (d, big, small)
            else:
                assert rem(1e-5, d) <= 2e-3, d


def test_closed_loop_matrix_of_the_realised_branch_predicts_one_step():
    """One step of plant + apex laws against the closed-loop Jacobian of the branch that the
    step's own signs select; the other branch of eq. 4a's |.| is measurably wrong."""
    from tslip_vp.core.apex import ApexInfo, ApexLaws
    case = case_by_name("sd_vp_b_4ms_10cm")
    gains = dict(k_xdot0=0.02, k_xdot=-0.1, k_theta=0.1, k_theta_bar=0.2, k_r=0.2,
                 k_theta_vp=-0.5, k_y=0.05)
    cp = controller_for(case, LIB, gains)
    g = gait_of(target_record(case, LIB))
    lin = linearise(g, SimParams())
    mats = closed_loop_matrices(lin, cp)
    signs = []
    # eq. 4a's reference theta_dot(0): the take-off rate of the unperturbed step, which puts
    # its kink exactly at z0 (the gait's residual leaves it ~1e-7 off the stored rate)
    thd_to = apex_map(g.model, SimParams(), g.apex, g.command)[0][3]

    def closed_loop_step(z):
        """One step of plant + apex laws from closed-loop state z (apex 0 = z)."""
        nxt, res = apex_map(g.model, SimParams(), ApexState(y=z[0], x_dot=z[1], theta=z[2],
                                                            theta_dot=z[3]),
                            Command(0, z[4], -z[5], z[6], L.FRAME_WORLD))
        a0 = ApexInfo(0, z[0], z[1], z[2], thd_to, 0.0, 0.0, 0.0, 0.0)
        # eq. 3 integrates from theta_td of step 0; eq. 4a averages the radius of step 0
        laws = ApexLaws(dataclasses.replace(cp, theta_td=z[4]), a0, 0.0)
        laws.command = Command(0, z[4], -z[5], z[6], cp.frame)
        c1 = laws.on_apex(ApexInfo(1, nxt[0], nxt[1], nxt[2], nxt[3], 0.0,
                                   res.mean_theta_step, res.mean_theta_stance, nxt[3]))
        signs.append((float(np.sign(cp.theta_des - nxt[2])), float(np.sign(nxt[3] - thd_to))))
        return np.r_[nxt, c1.theta_td, abs(c1.r_vp), c1.theta_vp]

    base = closed_loop_step(lin.z0)
    branches = set()
    for j, d in ((0, 1e-5), (1, 1e-5), (2, 1e-5), (3, 1e-5), (4, 1e-5), (5, 1e-5), (6, 1e-5)):
        for sgn in (1.0, -1.0):
            dz = np.zeros(7)
            dz[j] = sgn * d
            got = closed_loop_step(lin.z0 + dz) - base
            s = signs[-1]
            branches.add(s)
            want, other = mats[s] @ dz, mats[(s[0], -s[1])] @ dz
            # row by row, against the size of that row's terms (the law rows are small)
            scale = np.abs(mats[s]).sum(axis=1) * d
            err = np.abs(got - want) / scale
            assert err.max() <= 2e-3, (j, sgn, err)
            assert (np.abs(got - other) / scale).max() > 10 * err.max(), (j, sgn, got, other)
    assert {s[1] for s in branches} == {1.0, -1.0}     # both branches of eq. 4a exercised


SHIPPED = sorted(p for p in CASES_DIR.glob("*.yaml"))


def test_every_case_ships_a_parameter_file():
    """All 48 cases have a gait and a tuned file (a case without one is a table row with
    its reason: test_reproduce.py)."""
    assert {p.stem for p in SHIPPED} == {c.name for c in all_cases()}
    for c in all_cases():
        target_record(c, LIB)          # no KeyError: every gait exists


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
