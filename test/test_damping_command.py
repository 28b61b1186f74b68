"""The leg damping is a command of the controller (issue 13): the plant puts the commanded
value in force for the step's stance and holds no damping schedule of its own; the
controller's law sets it from its estimate of the ground change per step."""
import dataclasses
import math

import pytest

from tslip_vp.config import ConfigError, load_scenario, scenario_to_doc
from tslip_vp.core import layout as L
from tslip_vp.core.apex import ApexInfo, ApexLaws, Command
from tslip_vp.core.engine import CommandRefused, Engine, Plant, Scenario
from tslip_vp.core.params import (ApexState, ControllerParams, ModelParams, ParameterError,
                                  SimParams, offset_value)
from tslip_vp.core.terrain import Terrain
from tslip_vp.gait.tuner import CASES_DIR

C0 = 700.0


def _apex(i, ground=0.0):
    return ApexInfo(i, 1.05 + ground, 5.0, 1.43, 0.42, ground, 1.43, 1.43, 0.42)


def _laws(**kw):
    cp = ControllerParams(theta_td=1.17, r_vp=-0.3, xdot_des=5.0, theta_des=1.43, **kw)
    return ApexLaws(cp, _apex(0), C0)


def test_plant_applies_the_commanded_damping_for_the_stance():
    sc = load_scenario(CASES_DIR / "sd_vp_b_5ms_20cm.yaml")
    plant = Plant(sc.model, sc.sim, Terrain(), sc.initial)
    g = sc.controller
    out = []
    for i, c in enumerate((0.0, 2500.0, 900.0)):
        plant.apply_command(Command(i, g.theta_td, g.r_vp, g.theta_vp, g.frame, c))
        while True:
            evs, _ = plant.run_sampled(10000)
            apex = [e for e in evs if e.type == L.EV_APEX]
            if apex:
                out.append(apex[0].step_result)
                break
            assert not plant.done
    # each step reports the damping it ran with, and the damper did work only where c > 0
    assert [r.leg_damping for r in out] == [0.0, 2500.0, 900.0]
    assert out[0].work_damper == 0.0 and out[1].work_damper < out[2].work_damper < 0.0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -1.0])
def test_invalid_damping_command_is_refused(bad):
    sc = load_scenario(CASES_DIR / "sd_vp_b_5ms_20cm.yaml")
    plant = Plant(sc.model, sc.sim, Terrain(), sc.initial)
    g = sc.controller
    with pytest.raises(CommandRefused, match="leg_damping"):
        plant.apply_command(Command(0, g.theta_td, g.r_vp, g.theta_vp, g.frame, bad))
    assert plant.awaiting_command


def test_the_scenario_holds_no_damping_schedule(tmp_path):
    assert "damping" not in {f.name for f in dataclasses.fields(Scenario)}
    doc = scenario_to_doc(Scenario())
    assert "damping" not in doc["/**/plant"]["ros__parameters"]
    import yaml
    doc["/**/plant"]["ros__parameters"]["damping"] = {"steps": [2, 7], "values": [600.0, 5000.0]}
    path = tmp_path / "old.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError, match="unknown plant parameters 'damping.steps'"):
        load_scenario(path)
    for p in CASES_DIR.glob("*.yaml"):           # the shipped files follow
        assert "damping" not in yaml.safe_load(p.read_text())["/**/plant"]["ros__parameters"]


def test_damping_law_level_downhill_single_drop_and_step_up():
    coef = (4000.0, -1000.0, 300.0)
    n = 4
    # level: the model's c at every apex, the initial command included
    laws = _laws(leg_damping_offset=coef, slope_window=n)
    assert laws.command.leg_damping == C0
    assert {laws.on_apex(_apex(i)).leg_damping for i in range(1, 6)} == {C0}
    # downhill of 10 cm per step from apex 1: a linear ramp over n steps, then held
    laws = _laws(leg_damping_offset=coef, slope_window=n)
    got = [laws.on_apex(_apex(i, -0.1 * i)).leg_damping for i in range(1, 9)]
    want = [C0 + offset_value(coef, -0.1 * min(i, n) / n) for i in range(1, 9)]
    assert got == pytest.approx(want, rel=1e-12)
    assert got[n - 1:] == pytest.approx([got[n - 1]] * (9 - n), rel=1e-12)
    # a single 30 cm drop at apex 3: f(dy / n) for n steps from the drop's own, then c again
    laws = _laws(leg_damping_offset=coef, slope_window=n)
    ground = [0.0, 0.0, 0.0] + [-0.3] * 10
    got = [laws.on_apex(_apex(i, ground[i])).leg_damping for i in range(1, 12)]
    boost = C0 + offset_value(coef, -0.3 / n)
    assert got == pytest.approx([C0, C0] + [boost] * n + [C0] * (11 - 2 - n), rel=1e-12)
    # a step-up lowers it, never below zero
    laws = _laws(leg_damping_offset=(1e5, 0.0, 0.0), slope_window=1)
    assert laws.on_apex(_apex(1, 0.05)).leg_damping == 0.0


def test_slope_window_must_be_a_whole_number_of_apexes():
    for bad in (0, -2, 1.5, math.nan):
        with pytest.raises(ParameterError, match="slope_window"):
            ControllerParams(slope_window=bad)


def test_a_downhill_run_commands_the_damping_the_steps_report():
    # the shipped downhill case: the damping rises over the window, the plant runs with it
    sc = dataclasses.replace(load_scenario(CASES_DIR / "dh_vp_b_5ms_20cm.yaml"), n_steps=12)
    commands = []
    eng = Engine(sc)
    laws = eng.controller.laws
    on_apex = laws.on_apex
    laws.on_apex = lambda a: commands.append(on_apex(a)) or commands[-1]
    res = eng.run()
    assert [r.leg_damping for r in res[1:]] == [c.leg_damping for c in commands[:len(res) - 1]]
    c = [r.leg_damping for r in res]
    w = sc.controller.slope_window
    assert c[:3] == [sc.model.c] * 3 and c[3] < c[4] < c[3 + w - 1] == c[-1]
    assert c[-1] == pytest.approx(sc.model.c + offset_value(sc.controller.leg_damping_offset,
                                                             sc.terrain.drop_per_step))
