"""The kernel against an independent solve_ivp implementation of the same equations
(bench/solve_ivp_reference.py): the continuous hip law, the sampled one (torque held per
tick), a step-down, and the hip torque limit."""
import dataclasses
import re
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from bench_core import kernel_apexes  # noqa: E402
from solve_ivp_reference import ReferenceTSLIP, TorqueRefused  # noqa: E402

from tslip_vp.core import layout as L
from tslip_vp.core.engine import Engine, Scenario
from tslip_vp.core.params import ApexState, ControllerParams, ModelParams, SimParams
from tslip_vp.core.terrain import Terrain

APEX = ApexState(y=1.0534, x_dot=5.0, theta=1.4334, theta_dot=0.417)
VPS = [("vp_b", -0.3, 0.0), ("vp_a", 0.3, 0.05)]
STEP_DOWN = Terrain(kind="step_down", step_height=-0.1, i_sd=2)
GROUNDS = [0.0, 0.0, -0.1]          # the same step-down, per step, for the reference


def scenario(vp_type, r_vp, theta_vp, sim=SimParams(), terrain=Terrain(), n_steps=3):
    """Open loop: every gain 0, so each step repeats the initial command."""
    return Scenario(model=ModelParams(c=600.0), sim=sim, initial=APEX, terrain=terrain,
                    n_steps=n_steps, controller=ControllerParams(
                        vp_type=vp_type, r_vp=r_vp, theta_vp=theta_vp, theta_td=1.1738))


def reference(vp_type, r_vp, theta_vp, **kw):
    return ReferenceTSLIP(c=600.0, theta_td=1.1738, r_vp=r_vp, theta_vp=theta_vp,
                          body_frame=(vp_type == "vp_a"), **kw)


def engine_apexes(sc):
    """(x, y, theta, x_dot, theta_dot) at every apex after apex 0, as the engine finds them."""
    out = []

    def on_event(ev):
        if ev.type == L.EV_APEX:
            o = ev.obs
            out.append((o[L.O_X], o[L.O_Y], o[L.O_TH], o[L.O_XD], o[L.O_THD]))
    eng = Engine(sc, on_event=on_event)
    eng.run()
    assert eng.summary.status == "completed"
    return np.array(out)


START = (APEX.x, APEX.y, APEX.theta, APEX.x_dot, APEX.theta_dot)


@pytest.mark.parametrize("vp_type, r_vp, theta_vp", VPS)
def test_kernel_matches_solve_ivp_reference(vp_type, r_vp, theta_vp):
    ours = kernel_apexes(scenario(vp_type, r_vp, theta_vp), 3)
    theirs, _ = reference(vp_type, r_vp, theta_vp).run(START, 3)
    assert np.max(np.abs(ours - np.array(theirs))) <= 1e-8


@pytest.mark.parametrize("vp_type, r_vp, theta_vp", VPS)
def test_step_down_matches_the_reference_in_both_modes(vp_type, r_vp, theta_vp):
    cont = engine_apexes(scenario(vp_type, r_vp, theta_vp, SimParams(mode="continuous"),
                                  STEP_DOWN))
    theirs, _ = reference(vp_type, r_vp, theta_vp).run(START, 3, GROUNDS)
    assert np.max(np.abs(cont - np.array(theirs))) <= 1e-8
    assert cont[2][1] < cont[1][1] - 0.05          # the last apex is over the lower ground
    sampled = engine_apexes(scenario(vp_type, r_vp, theta_vp, SimParams(h_max=2.5e-4),
                                     STEP_DOWN))
    theirs, _ = reference(vp_type, r_vp, theta_vp, rate=1000.0).run(START, 3, GROUNDS)
    assert np.max(np.abs(sampled - np.array(theirs))) <= 2e-9


@pytest.mark.parametrize("vp_type, r_vp, theta_vp", VPS)
def test_sampled_hip_law_matches_the_reference_holding_the_torque_per_tick(
        vp_type, r_vp, theta_vp):
    """At 1 kHz, each tick's VP torque held to the next tick (zero from touch-down to the
    next tick). The kernel's RK4 error is fourth order in h_max: it shrinks about 256
    times from 1 ms to 0.25 ms substeps, down to 1e-9; a difference in the model would
    not."""
    ref = reference(vp_type, r_vp, theta_vp, rate=1000.0)
    theirs, _ = ref.run(START, 3)
    assert len(ref.torques) > 300 and max(abs(t) for _, t in ref.torques) > 100.0
    err = {}
    for h in (1e-3, 2.5e-4):
        ours = engine_apexes(scenario(vp_type, r_vp, theta_vp, SimParams(h_max=h)))
        err[h] = np.max(np.abs(ours - np.array(theirs)))
    assert err[2.5e-4] <= 1e-9 and err[1e-3] / err[2.5e-4] > 100, err
    # ... and the sampled run is not the continuous one (the hold is what is compared)
    cont, _ = reference(vp_type, r_vp, theta_vp).run(START, 3)
    assert np.max(np.abs(np.array(cont) - np.array(theirs))) > 1e3 * err[2.5e-4]


def test_torque_limit_stops_the_run_at_the_tick_the_reference_exceeds_it():
    """tau_max below the law's peak: the engine refuses the first tick whose torque exceeds
    it (status 'error', nothing integrated with it), at the reference's tick and state."""
    vp = VPS[1]
    free = reference(*vp, rate=1000.0)
    free.run(START, 2)
    taus = np.array([abs(t) for _, t in free.torques])
    tau_max = 0.8 * taus.max()
    assert np.min(np.abs(taus - tau_max)) > 1e-5 * tau_max     # no tick near the limit
    with pytest.raises(TorqueRefused) as refused:
        reference(*vp, rate=1000.0, tau_max=tau_max).run(START, 2)
    want = refused.value
    sc = scenario(*vp, SimParams(h_max=2.5e-4, tau_max=tau_max), n_steps=2)
    eng = Engine(sc)
    eng.run()
    assert eng.summary.status == "error" and eng.plant.k == want.tick
    o = eng.plant.observation()
    got = o[[L.O_X, L.O_Y, L.O_TH, L.O_XD, L.O_YD, L.O_THD]]
    assert o[L.O_T] == pytest.approx(want.time, abs=1e-12)
    assert np.max(np.abs(got - want.state)) <= 1e-9
    tau = float(re.search(r"hip torque (\S+) N m exceeds the limit", eng.summary.reason).group(1))
    assert tau == pytest.approx(want.tau, rel=1e-9)
    # just above the peak the same run completes
    high = dataclasses.replace(sc, sim=SimParams(h_max=2.5e-4, tau_max=1.01 * taus.max()))
    assert engine_apexes(high).shape == (2, 5)
