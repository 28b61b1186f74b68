"""Physics invariants of the kernel: energy, flight in closed form, events, VP geometry."""
import dataclasses
import math

import numpy as np
import pytest

from tslip_vp.core import kernel as K
from tslip_vp.core import layout as L
from tslip_vp.core.apex import Command
from tslip_vp.core.engine import Controller, Engine, Plant, Scenario
from tslip_vp.core.metrics import mechanical_energy
from tslip_vp.core.params import ApexState, ControllerParams, ModelParams, SimParams
from tslip_vp.core.terrain import Terrain
from tslip_vp.core.vp import vp_position

MODEL = ModelParams()
CMD = Command(0, 1.15, -0.3, 0.0, L.FRAME_WORLD)
APEX = ApexState(y=1.1, x_dot=5.0)


def energy(obs, model=MODEL):
    return mechanical_energy(obs, model.m, model.J, model.g, model.k, model.l0)


def run_ticks(plant, n_apex, tau_fn, on_tick=None, on_event=None):
    """Drive a plant tick by tick; re-issue the same command at every apex."""
    seen = 0
    while seen < n_apex and not plant.done:
        obs = plant.observation()
        evs = plant.tick(tau_fn(obs))
        if on_tick:
            on_tick(plant.observation())
        for ev in evs:
            if on_event:
                on_event(ev)
            if ev.type == L.EV_APEX:
                seen += 1
                plant.apply_command(Command(plant.step, CMD.theta_td, CMD.r_vp, CMD.theta_vp,
                                            CMD.vp_frame))
    return seen


@pytest.mark.parametrize("d_hip, n_apex", [(0.0, 6), (0.1, 2)])
def test_energy_conserved_without_damping_and_torque(d_hip, n_apex):
    # d_hip = 0 is the plain SLIP (the GRF passes through the CoM); with the hip
    # offset and no torque the trunk tips over after a few steps, so fewer steps
    model = ModelParams(d_hip=d_hip)
    sim = SimParams(theta_min=0.05, theta_max=math.pi - 0.05)
    plant = Plant(model, sim, Terrain(), APEX, CMD)
    e0 = energy(plant.observation(), model)
    worst = []
    apex_energies = []

    def on_tick(obs):
        worst.append(abs(energy(obs, model) - e0) / e0)

    def on_event(ev):
        if ev.type == L.EV_APEX:
            apex_energies.append(ev.step_result.energy)

    assert run_ticks(plant, n_apex, lambda o: 0.0, on_tick, on_event) == n_apex
    assert max(worst) <= 1e-9
    rel = [abs(e - e0) / e0 for e in apex_energies]
    assert len(rel) == n_apex and max(rel) <= 1e-9


def test_flight_matches_closed_form_and_apex_time():
    plant = Plant(MODEL, SimParams(), Terrain(), ApexState(y=1.1, x_dot=5.0, theta_dot=0.4), CMD)
    o0 = plant.observation()
    g = MODEL.g
    # descending flight from apex 0: every tick before touch-down is the parabola
    while True:
        evs = plant.tick(0.0)
        o = plant.observation()
        if evs:
            td = evs[0]
            assert td.type == L.EV_TOUCHDOWN
            break
        t = o[L.O_T]
        assert o[L.O_X] == pytest.approx(o0[L.O_X] + o0[L.O_XD] * t, abs=1e-12)
        assert o[L.O_Y] == pytest.approx(o0[L.O_Y] - 0.5 * g * t * t, abs=1e-12)
        assert o[L.O_YD] == pytest.approx(-g * t, abs=1e-12)
        assert o[L.O_TH] == pytest.approx(o0[L.O_TH] + o0[L.O_THD] * t, abs=1e-12)
    # touch-down time from the closed form: foot height hits 0
    t_td = td.time
    f = (o0[L.O_Y] - 0.5 * g * t_td ** 2 - MODEL.d_hip * math.sin(o0[L.O_TH] + o0[L.O_THD] * t_td)
         - MODEL.l0 * math.sin(CMD.theta_td))
    assert abs(f) <= 1e-12
    assert td.tick == plant.k and (plant.k - 1) * 1e-3 < t_td <= plant.k * 1e-3
    # take-off, then the apex exactly y_dot_TO / g later
    to = None
    while True:
        for ev in plant.tick(0.0):
            if ev.type == L.EV_TAKEOFF:
                to = ev
            if ev.type == L.EV_APEX:
                assert to is not None
                assert ev.time == pytest.approx(to.time + to.obs[L.O_YD] / g, abs=1e-12)
                y_ap = to.obs[L.O_Y] + to.obs[L.O_YD] ** 2 / (2 * g)
                assert ev.obs[L.O_Y] == pytest.approx(y_ap, abs=1e-12)
                return


def test_event_conditions_hold_at_events():
    model = ModelParams(c=800.0)
    sc = Scenario(model=model, sim=SimParams(), initial=APEX,
                  controller=ControllerParams(theta_td=1.15, r_vp=-0.3), n_steps=6)
    events = []
    Engine(sc, on_event=events.append).run()
    reasons = set()
    for ev in events:
        o = ev.obs
        if ev.type == L.EV_TOUCHDOWN:
            assert abs(o[L.O_FY] - o[L.O_GROUND]) <= 1e-12
            assert abs(o[L.O_L] - MODEL.l0) <= 1e-9
        if ev.type == L.EV_TAKEOFF:
            reasons.add(ev.reason)
            if ev.reason == L.R_LEG_LENGTH:
                assert abs(o[L.O_L] - MODEL.l0) <= 1e-9
            else:
                assert ev.reason == L.R_GRF_ZERO
                assert abs(o[L.O_GY]) <= 1e-9 * MODEL.m * MODEL.g
                assert o[L.O_L] < MODEL.l0
        if ev.type == L.EV_APEX:
            assert o[L.O_YD] == 0.0
    assert L.R_GRF_ZERO in reasons      # the held torque / damper make the GRF vanish first


def test_grf_passes_through_vp_in_continuous_mode():
    for vp_type, r in (("vp_a", 0.3), ("vp_b", -0.3)):
        sim = SimParams(mode="continuous")
        frame = L.FRAME_BODY if vp_type == "vp_a" else L.FRAME_WORLD
        plant = Plant(ModelParams(c=500.0), sim, Terrain(), APEX,
                      Command(0, 1.15, r, 0.05, frame))
        S, P, Q, E = plant.S, plant.P, plant.Q, plant.E
        obs = np.zeros(L.N_O)
        worst, n = 0.0, 0
        t = 0.0
        while S[L.STEP] < 1 and not S[L.DONE] > 0.5:
            t += 1.7e-3
            K.advance(S, P, Q, E, plant.W, t, True)
            K.observe(S, P, obs)
            if obs[L.O_PHASE] > 0.5 and obs[L.O_GY] > 1.0:
                vx, vy = vp_position(obs[L.O_X], obs[L.O_Y], obs[L.O_TH], r, 0.05, frame)
                fx, fy = obs[L.O_GX], obs[L.O_GY]
                wx, wy = vx - obs[L.O_FX], vy - obs[L.O_FY]
                dist = abs(fx * wy - fy * wx) / math.hypot(fx, fy)
                worst = max(worst, dist)
                n += 1
        assert n > 50
        assert worst <= 1e-9


@pytest.mark.parametrize("mode", ["sampled", "continuous"])
def test_energy_balance_with_damping_and_hip_torque(mode):
    """E(apex i+1) - E(apex i) = damper work + hip work + net spring work, where the spring
    returns what it stored when the leg takes off at full length and keeps 1/2 k dl^2 (lost
    with the massless leg) when the GRF vanishes first. VP_B (sampled) takes off on the
    GRF, VP_A on the leg length: both rules are checked."""
    reasons = set()
    for vp_type, r_vp in (("vp_b", -0.3), ("vp_a", 0.3)):
        events = []
        sc = Scenario(model=ModelParams(c=800.0), sim=SimParams(mode=mode), initial=APEX,
                      controller=ControllerParams(vp_type=vp_type, theta_td=1.15, r_vp=r_vp),
                      n_steps=5)
        res = Engine(sc, on_event=events.append).run()
        takeoffs = [ev for ev in events if ev.type == L.EV_TAKEOFF]
        assert len(res) == len(takeoffs) == 5
        e_prev = energy(np.array([0, 0, 0, 0, APEX.y, APEX.x_dot, 0, APEX.theta,
                                  APEX.theta_dot] + [0] * (L.N_O - 9), dtype=float))
        for r, to in zip(res, takeoffs):
            assert r.work_damper < 0 and r.work_hip_pos > 0
            spring = r.work_spring_pos + r.work_spring_neg
            tol = 1e-9 * r.work_spring_pos
            assert r.takeoff_reason == to.reason
            reasons.add(r.takeoff_reason)
            if r.takeoff_reason == L.R_LEG_LENGTH:
                assert abs(spring) <= tol
            else:
                assert r.takeoff_reason == L.R_GRF_ZERO
                kept = 0.5 * MODEL.k * (MODEL.l0 - to.obs[L.O_L]) ** 2
                assert kept > 10 * tol and abs(spring + kept) <= tol
            w = r.work_damper + r.work_hip_pos + r.work_hip_neg + spring
            assert (r.energy - e_prev) == pytest.approx(w, abs=1e-9 * r.energy)
            e_prev = r.energy
    if mode == "sampled":
        assert reasons == {L.R_LEG_LENGTH, L.R_GRF_ZERO}


def test_damping_limit_is_terminal_and_reported():
    # heavy damping at low speed: the CoM stops rising before the leg extends
    sc = Scenario(model=ModelParams(c=16000.0, d_hip=0.0), initial=ApexState(y=1.05, x_dot=2.0),
                  controller=ControllerParams(theta_td=1.3, r_vp=-0.3), n_steps=3)
    events = []
    eng = Engine(sc, on_event=events.append)
    res = eng.run()
    assert eng.summary.status == "damping_limit"
    last = events[-1]
    assert last.type == L.EV_DAMPING and last.reason == L.R_DAMPING
    assert abs(last.obs[L.O_YD]) <= 1e-9 and last.obs[L.O_PHASE] == 1.0
    assert res[-1].valid is False


def test_pitch_fall_located_at_the_bound():
    sim = SimParams(theta_min=math.radians(80), theta_max=math.radians(100))
    plant = Plant(MODEL, sim, Terrain(), ApexState(y=1.1, x_dot=5.0, theta_dot=2.0), CMD)
    evs = []
    run_ticks(plant, 10, lambda o: 0.0, on_event=evs.append)
    assert plant.status == "fall" and plant.reason == "pitch"
    th = evs[-1].obs[L.O_TH]
    assert min(abs(th - sim.theta_min), abs(th - sim.theta_max)) <= 1e-9


def test_step_down_and_step_up_ground():
    # step-down: the touch-down of step 2 lands 0.1 m lower
    terr = Terrain(kind="sequence", heights=(0.0, 0.0, -0.1))
    sc = Scenario(terrain=terr, initial=APEX, model=ModelParams(c=800.0),
                  controller=ControllerParams(theta_td=1.15, r_vp=-0.3), n_steps=3)
    evs = []
    Engine(sc, on_event=evs.append).run()
    tds = [e.obs[L.O_FY] for e in evs if e.type == L.EV_TOUCHDOWN]
    assert tds[-1] == pytest.approx(-0.1, abs=1e-12) and tds[0] == pytest.approx(0.0, abs=1e-12)
    # a small step-up is landed on; one above the foot's path is a trip, not tunnelling
    for rise, expect in ((0.05, "running"), (0.5, "trip")):
        terr = Terrain(kind="sequence", heights=(0.0, 0.0, rise))
        sc = Scenario(terrain=terr, initial=APEX, model=ModelParams(c=800.0),
                      controller=ControllerParams(theta_td=1.15, r_vp=-0.3), n_steps=3)
        evs = []
        eng = Engine(sc, on_event=evs.append)
        eng.run()
        if expect == "trip":
            assert eng.summary.status == "fall" and eng.summary.reason == "trip"
            assert evs[-1].obs[L.O_FY] < rise
        else:
            td = [e for e in evs if e.type == L.EV_TOUCHDOWN]
            assert td[-1].obs[L.O_FY] == pytest.approx(rise, abs=1e-12)


def test_sampled_converges_to_continuous_first_order():
    ctrl = ControllerParams(theta_td=1.15, r_vp=-0.3, theta_vp=0.02)
    base = dict(model=ModelParams(c=800.0), initial=APEX, controller=ctrl, n_steps=2)
    ref = Engine(Scenario(sim=SimParams(mode="continuous", h_max=2.5e-5), **base)).run()
    errs = []
    rates = (250.0, 500.0, 1000.0, 2000.0, 4000.0)
    for rate in rates:
        res = Engine(Scenario(sim=SimParams(control_rate=rate, h_max=2.5e-5), **base)).run()
        errs.append(abs(res[-1].energy - ref[-1].energy) + abs(
            res[-1].apex_x_dot - ref[-1].apex_x_dot) * 100)
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(len(errs) - 1)]
    assert all(e1 > e2 for e1, e2 in zip(errs, errs[1:]))
    assert 0.8 <= np.mean(orders[-2:]) <= 1.2, (errs, orders)


def test_identical_inputs_give_bit_identical_outputs():
    sc = Scenario(model=ModelParams(c=800.0), initial=APEX,
                  terrain=Terrain(kind="step_down", step_height=-0.1, i_sd=3),
                  controller=ControllerParams(theta_td=1.15, r_vp=-0.3, k_xdot0=0.05), n_steps=6)
    a = [r.as_dict() for r in Engine(sc).run()]
    b = [r.as_dict() for r in Engine(sc).run()]
    assert a == b


def test_compiled_engine_equals_tick_by_tick_plant_and_controller():
    """The engine's compiled loop does exactly what the two nodes do over DDS."""
    cp = ControllerParams(theta_td=1.15, r_vp=-0.3, k_xdot0=0.05, k_r=0.01, k_theta_vp=0.5)
    sc = Scenario(model=ModelParams(c=800.0), initial=APEX,
                  terrain=Terrain(kind="step_down", step_height=-0.1, i_sd=3),
                  controller=cp, n_steps=6)
    eng = Engine(sc)
    fast = [r.as_dict() for r in eng.steps()]

    plant = Plant(sc.model, sc.sim, sc.terrain, sc.initial,
                  Command(0, cp.theta_td, cp.r_vp, cp.theta_vp, cp.frame))
    ctrl = Controller(cp, sc.model.d_hip, plant.observation(), sc.model.c)
    slow = []
    while len(slow) < sc.n_steps and not plant.done:
        for ev in plant.tick(ctrl.hip_torque(plant.observation())):
            if ev.type == L.EV_APEX:
                slow.append(ev.step_result.as_dict())
                plant.apply_command(ctrl.on_apex(ev.apex))
            elif ev.terminal:
                slow.append(ev.step_result.as_dict())
    assert plant.k == eng.plant.k
    assert slow == fast
    assert np.array_equal(plant.S, eng.plant.S)


def test_long_runs_stream_without_growing_memory():
    """Per-step results stream out of the engine; nothing accumulates with the step count."""
    import tracemalloc
    from tslip_vp.config import load_scenario
    sc = load_scenario("config/cases/sd_vp_b_5ms_20cm.yaml")

    def peak(n):
        eng = Engine(dataclasses.replace(sc, n_steps=n))
        tracemalloc.start()
        for _ in eng.steps():
            pass
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        assert eng.summary.steps == n
        return top

    small, large = peak(100), peak(1000)
    assert large < small + 64 * 1024, (small, large)
