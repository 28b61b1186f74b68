"""A batch of runs (core.batch.simulate) equals the same runs one by one, bit for bit.

The batch kernel runs its members one after the other on the code the plant node
uses; these tests would catch anything that makes a member's floats depend on the
batch: shared scratch state, vectorised arithmetic (a vectorised sin/cos can
differ from the scalar one in the last bit), a different operation order, rows
mixed up between members.
"""
import dataclasses
import math
import pickle

import numpy as np
import pytest

from tslip_vp.config import load_scenario
from tslip_vp.core import layout as L
from tslip_vp.core.batch import BatchResult, simulate
from tslip_vp.core.engine import Controller, Engine, Plant, Scenario
from tslip_vp.core.metrics import FIELDS
from tslip_vp.core.params import ApexState, ControllerParams, ModelParams, SimParams
from tslip_vp.core.terrain import Terrain

CASES = "config/cases"


def case(name, n):
    return dataclasses.replace(load_scenario(f"{CASES}/{name}.yaml"), n_steps=n)


def mixed():
    """Both VP types, several speeds, step-downs and downhill (damping ramp), falls, the
    damping limit, a refused torque, continuous mode, and two runs that differ only in
    the leg damping (same flight, same first touch-down)."""
    sd = case("sd_vp_b_3ms_30cm", 30)
    no_gains = dataclasses.replace(sd.controller, k_y=0.0, k_xdot0=0.0, k_xdot=0.0, k_theta=0.0,
                                   k_theta_bar=0.0, k_r=0.0, k_theta_vp=0.0,
                                   r_vp_offset=(0.0, 0.0, 0.0), theta_vp_offset=(0.0, 0.0, 0.0))
    default = load_scenario("config/default.yaml")
    out = {
        "sd_vp_a_2ms_10cm": case("sd_vp_a_2ms_10cm", 25),
        "sd_vp_a_4ms_40cm": case("sd_vp_a_4ms_40cm", 25),
        "sd_vp_b_5ms_20cm": case("sd_vp_b_5ms_20cm", 25),
        "sd_vp_b_3ms_30cm": sd,
        "dh_vp_b_2ms_30cm": case("dh_vp_b_2ms_30cm", 25),
        "dh_vp_b_5ms_40cm": case("dh_vp_b_5ms_40cm", 25),
        "fall_60cm_no_gains": dataclasses.replace(
            sd, controller=no_gains, terrain=Terrain(kind="step_down", step_height=-0.6, i_sd=2)),
        "fall_pitch_step0": dataclasses.replace(
            default, initial=dataclasses.replace(default.initial, theta_dot=6.0), n_steps=5),
        "damping_limit": Scenario(model=ModelParams(c=16000.0, d_hip=0.0),
                                  initial=ApexState(y=1.05, x_dot=2.0),
                                  controller=ControllerParams(theta_td=1.3, r_vp=-0.3), n_steps=3),
        "torque_refused": dataclasses.replace(default, sim=dataclasses.replace(default.sim,
                                                                               tau_max=20.0)),
        "continuous": dataclasses.replace(default, n_steps=8,
                                          sim=dataclasses.replace(default.sim, mode="continuous")),
        "rate_700_substeps": dataclasses.replace(default, n_steps=8, sim=dataclasses.replace(
            default.sim, control_rate=700.0, h_max=4e-4)),
        "c_low": dataclasses.replace(default, n_steps=6,
                                     model=dataclasses.replace(default.model, c=400.0)),
        "c_high": dataclasses.replace(default, n_steps=6,
                                      model=dataclasses.replace(default.model, c=900.0)),
    }
    return out


SCENARIOS = mixed()
NAMES = list(SCENARIOS)


def rows_of(results):
    return np.array([[float(getattr(r, f)) for f in FIELDS] for r in results]).reshape(-1, len(FIELDS))


def bits(a) -> bytes:
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


@pytest.fixture(scope="module")
def singles():
    out = {}
    for name, sc in SCENARIOS.items():
        eng = Engine(sc)
        out[name] = (rows_of(eng.run()), eng.summary, eng.plant.S.copy())
    return out


@pytest.fixture(scope="module")
def batch():
    return simulate(list(SCENARIOS.values()))


def test_the_mix_covers_what_it_claims(singles):
    status = {n: s.status for n, (_, s, _) in singles.items()}
    assert status["fall_60cm_no_gains"] == "fall" and status["fall_pitch_step0"] == "fall"
    assert status["damping_limit"] == "damping_limit"
    assert status["torque_refused"] == "error"
    assert sum(s == "completed" for s in status.values()) >= 9


@pytest.mark.parametrize("name", NAMES)
def test_batched_run_equals_the_single_run_bit_for_bit(name, singles, batch):
    b = NAMES.index(name)
    rows, summary, S = singles[name]
    assert batch.n_rows[b] == len(rows)
    assert bits(batch.rows[b, :batch.n_rows[b]]) == bits(rows)
    assert np.isnan(batch.rows[b, batch.n_rows[b]:]).all()
    assert dataclasses.asdict(batch.summaries[b]) == dataclasses.asdict(summary)


def test_a_batch_in_another_order_and_chunked_gives_the_same_runs(batch):
    order = [5, 11, 0, 13, 2, 9, 12, 1, 6, 10, 3, 8, 7, 4]
    assert sorted(order) == list(range(len(NAMES)))
    shuffled = simulate([SCENARIOS[NAMES[i]] for i in order])
    for j, i in enumerate(order):
        assert bits(shuffled.rows[j, :shuffled.n_rows[j]]) == bits(batch.rows[i, :batch.n_rows[i]])
    parts = [simulate(list(SCENARIOS.values())[a:b]) for a, b in ((0, 5), (5, 6), (6, 14))]
    joined = BatchResult.concatenate(parts)
    assert bits(joined.rows) == bits(batch.rows) and list(joined.n_rows) == list(batch.n_rows)
    again = pickle.loads(pickle.dumps(batch))          # what a process pool or Dask returns
    assert bits(again.rows) == bits(batch.rows) and again.summaries == batch.summaries


@pytest.mark.parametrize("name", ["sd_vp_a_4ms_40cm", "dh_vp_b_2ms_30cm", "fall_pitch_step0",
                                  "rate_700_substeps"])
def test_batched_run_equals_the_plant_node_path_tick_by_tick(name, batch):
    """What the nodes do over DDS, in one process: Plant.tick per tick, the controller's
    hip law on each published state, its apex laws on each apex event."""
    sc = SCENARIOS[name]
    n = min(sc.n_steps, 8)
    plant = Plant.from_scenario(sc)
    ctrl = Controller(sc.controller, sc.model.d_hip, plant.observation(), sc.model.c)
    plant.apply_command(ctrl.command)
    results = []
    while len(results) < n and not plant.done:
        obs = plant.observation()
        tau = ctrl.hip_torque(obs)
        for ev in plant.tick(tau):
            if ev.step_result is not None:
                results.append(ev.step_result)
            if ev.type == L.EV_APEX and len(results) < n:
                plant.apply_command(ctrl.on_apex(ev.apex))
    b = NAMES.index(name)
    assert len(results) == min(n, batch.n_rows[b])
    assert bits(rows_of(results)) == bits(batch.rows[b, :len(results)])


def test_stop_rule_ends_a_run_where_it_says_and_changes_nothing_before(batch):
    def stop(b, rows):       # the tuner's kind of rule: give up once a run looks hopeless
        return rows.shape[0] >= 4 + b % 3
    names = ["sd_vp_b_5ms_20cm", "dh_vp_b_5ms_40cm", "continuous"]
    out = simulate([SCENARIOS[n] for n in names], stop=stop)
    for j, name in enumerate(names):
        b = NAMES.index(name)
        assert out.summaries[j].status == "stopped" and out.n_rows[j] == 4 + j % 3
        assert out.summaries[j].steps == 4 + j % 3
        assert bits(out.rows[j, :out.n_rows[j]]) == bits(batch.rows[b, :out.n_rows[j]])


def test_kept_fields_are_the_columns_of_the_full_rows(batch):
    fields = ["apex_x_dot", "valid", "mean_theta_step", "step"]
    out = simulate(list(SCENARIOS.values()), fields=fields)
    assert list(out.n_rows) == list(batch.n_rows)
    for f in fields:
        assert bits(out.column(f)) == bits(batch.column(f))
    with pytest.raises(ValueError, match="unknown result field"):
        simulate([SCENARIOS["c_low"]], fields=["apex_speed"])
    with pytest.raises(ValueError, match="every field"):
        out.results(0)


def test_results_objects_are_the_engines():
    sc = SCENARIOS["fall_60cm_no_gains"]
    out = simulate([sc])
    assert [r.as_dict() for r in out.results(0)] == [r.as_dict() for r in Engine(sc).run()]
    assert out.results(0)[-1].valid is False and math.isfinite(out.results(0)[-1].energy)
    assert len(simulate([])) == 0


def test_recording_switched_off_and_on_changes_nothing_and_records_what_it_says():
    """Engine.record: ticks only for some steps (the comparison's way), the run unchanged."""
    sc = SCENARIOS["sd_vp_a_4ms_40cm"]
    full, part = [], []
    eng = Engine(sc, on_ticks=full.append)
    whole = rows_of(eng.run(9))
    eng = Engine(sc, on_ticks=part.append)
    got = eng.run(3)
    eng.record(None)
    got += eng.run(4)
    eng.record(part.append)
    got += eng.run(2)
    assert bits(rows_of(got)) == bits(whole) and eng.summary.steps == 9
    full, part = np.concatenate(full), np.concatenate(part)
    step = full[:, L.O_STEP]
    # ticks of the calls for steps 0-2 (up to the tick holding apex 3, whose state is
    # step 3's) and for steps 7-8 (from the tick after the one holding apex 7)
    k3 = int(np.argmax(step == 3))
    k7 = int(np.argmax(step == 7))
    want = np.concatenate([full[:k3 + 1], full[k7 + 1:]])
    assert bits(part) == bits(want)


def law_variants():
    """Runs whose apex laws take every branch of apex.apex_law: each ky_reference, both
    r_vp laws and pitch windows, both slope estimates, slope gains, every offset function
    (the schedule's, 2 % off); downhill and step-down runs; a command the plant refuses."""
    from tslip_vp.gait.cases import case_by_name, schedule_scenario
    from tslip_vp.gait.library import load_library
    from tslip_vp.gait.schedule import shipped
    lib, sched = load_library(), shipped()
    out = {}
    for name, steps in (("dh_vp_b_4ms_20cm", 14), ("sd_vp_a_3ms_30cm", 10)):
        base = dataclasses.replace(schedule_scenario(case_by_name(name), lib, sched),
                                   n_steps=steps)
        c = base.controller
        off = {k: tuple(1.02 * v for v in getattr(c, k)) for k in (
            "theta_td_offset", "theta_td_slope_offset", "r_vp_offset", "theta_vp_offset",
            "leg_damping_offset", "leg_damping_drop_offset")}
        cp = dataclasses.replace(c, slope_gains=(0.002, 0.0004, -0.0006, 0.0008, 0.001, 0.04,
                                                 -0.002), **off)
        for ref in ("ground_next", "ground_last", "world", "signed"):
            out[f"{name}_{ref}"] = dataclasses.replace(
                base, controller=dataclasses.replace(cp, ky_reference=ref))
        out[f"{name}_window_2"] = dataclasses.replace(
            base, controller=dataclasses.replace(cp, slope_window=2))
        out[f"{name}_literal_windows"] = dataclasses.replace(base, controller=dataclasses.replace(
            cp, r_vp_law="literal", theta_bar_window="stance", theta_vp_window="step"))
    mean = case("dh_vp_b_5ms_40cm", 14)                   # slope_estimate 'mean', window 5
    assert mean.controller.slope_estimate == "mean" and mean.controller.slope_window == 5
    for ref in ("ground_last", "signed"):
        out[f"dh_mean_{ref}"] = dataclasses.replace(mean, controller=dataclasses.replace(
            mean.controller, ky_reference=ref, leg_damping_drop_offset=(200.0, -50.0, 10.0)))
    default = load_scenario("config/default.yaml")
    out["refused_theta_td"] = dataclasses.replace(      # eq. 3 takes theta_td past pi
        default, n_steps=6, controller=dataclasses.replace(default.controller, k_xdot0=-40.0,
                                                           xdot_des=9.0))
    return out


def _python_laws(b, sc, obs):
    """The scenario's own controller, given as a factory: simulate's Python loop."""
    return Controller(sc.controller, sc.model.d_hip, obs, sc.model.c)


def _same_batches(a, b):
    assert list(a.n_rows) == list(b.n_rows)
    assert bits(a.rows) == bits(b.rows)
    assert [dataclasses.asdict(s) for s in a.summaries] == [dataclasses.asdict(s) for s in b.summaries]


def test_the_compiled_batch_equals_the_python_loop_of_the_laws(monkeypatch):
    """simulate's one kernel call (kernel.run_members: the laws, the command checks and the
    terrain in the compiled loop) against its Python loop (each run's Controller between
    kernel calls), bit for bit, on the mix and on every branch of the laws; ~3 s."""
    from tslip_vp.core import batch as B
    calls = []
    compiled = B._compiled
    monkeypatch.setattr(B, "_compiled", lambda *a: calls.append(1) or compiled(*a))
    scs = list(SCENARIOS.values()) + list(law_variants().values())
    fast, slow = simulate(scs), simulate(scs, controller=_python_laws)
    assert calls == [1]                       # the first went through the kernel's loop
    _same_batches(fast, slow)
    status = [s.status for s in fast.summaries]
    assert status[-1] == "error" and "theta_td" in fast.summaries[-1].reason
    assert status.count("completed") >= 15 and {"fall", "damping_limit"} <= set(status)
    # every run past the perturbation (its apex laws' ground terms at work)
    assert min(s.steps for s in fast.summaries[len(SCENARIOS):-1]) >= 4


def test_a_bounds_stop_rule_stops_the_compiled_batch_where_the_python_loop_does(monkeypatch):
    """distribution's stop rule (off its bounds from a step on), applied in the kernel
    (StopBounds) and called from the Python loop: the same stops, the same rows."""
    from tslip_vp.core import batch as B
    from tslip_vp.gait.distribution import _Stop
    from tslip_vp.gait.robustness import RUN_FIELDS
    names = ["sd_vp_a_2ms_10cm", "sd_vp_b_5ms_20cm", "dh_vp_b_2ms_30cm", "fall_60cm_no_gains",
             "continuous", "c_low"]
    scs = [SCENARIOS[n] for n in names]
    # tight bounds around 2.0 m/s and pi/2 from step 3 (most runs are off them), loose ones
    rule = _Stop([3, 5, 2], 2.0, math.pi / 2, margin=1)
    calls = []
    compiled = B._compiled
    monkeypatch.setattr(B, "_compiled", lambda *a: calls.append(1) or compiled(*a))
    fast = simulate(scs, fields=RUN_FIELDS, stop=rule)
    assert calls == [1]
    slow = simulate(scs, fields=RUN_FIELDS, stop=lambda b, rows: rule(b, rows))
    _same_batches(fast, slow)
    status = [s.status for s in fast.summaries]
    assert status.count("stopped") >= 3 and "fall" in status, status
    for j, s in enumerate(fast.summaries):
        if s.status == "stopped":
            assert fast.n_rows[j] - 1 >= rule.bounds(j).first


def test_engine_run_in_one_kernel_call_equals_its_steps():
    """Engine.run (nothing recorded: one kernel call, engine.run_compiled) against
    Engine.steps (its Python loop), bit for bit, in two calls each (the command of the
    apex between them given at the second); ~2 s."""
    from tslip_vp.core.engine import compilable
    for name, sc in list(SCENARIOS.items()) + list(law_variants().items()):
        a, b = Engine(sc), Engine(sc)
        assert compilable(a._m), name
        ra = a.run(4) + a.run()
        rb = list(b.steps(4)) + list(b.steps())
        assert bits(rows_of(ra)) == bits(rows_of(rb)), name
        assert dataclasses.asdict(a.summary) == dataclasses.asdict(b.summary), name
        assert a.controller.command == b.controller.command, name


@pytest.mark.parametrize("change, says", [
    (dict(theta_td=math.nan), "theta_td = nan is not finite"),
    (dict(r_vp=math.inf), "r_vp = inf is not finite"),
    (dict(theta_vp=-math.inf), "theta_vp = -inf is not finite"),
    (dict(theta_td=3.2), "theta_td = 3.2 is outside (0, pi)"),
    (dict(r_vp=0.0), "r_vp = 0.0 puts the VP on the CoM"),
    (dict(leg_damping=-1.0), "leg_damping = -1.0 is not a finite value >= 0"),
    (dict(vp_frame=2), "vp_frame = 2 is unknown"),
    (dict(step=1), "is for step 1, the plant is at step 0"),
    (dict(step=0.5), "is for step 0.5, the plant is at step 0"),
    (dict(theta_td="1.2x"), "has a field that is not a number"),
    (dict(step=math.nan), "has a field that is not a number"),
])
def test_each_refused_command_says_why(change, says):
    """The plant's command rule (kernel.command_fault, which the batch kernel applies to
    the laws' commands) in words, one case per rule."""
    sc = SCENARIOS["c_low"]
    plant = Plant.from_scenario(sc)
    good = Controller(sc.controller, sc.model.d_hip, plant.observation(), sc.model.c).command
    plant.validate_command(good)
    from tslip_vp.core.engine import CommandRefused
    with pytest.raises(CommandRefused, match=None) as e:
        plant.apply_command(dataclasses.replace(good, **change))
    assert says in str(e.value) and plant.awaiting_command
