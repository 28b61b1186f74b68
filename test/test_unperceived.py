"""Unperceived drops (issue 13 item 4): a plant without ground sensing reports NaN as the
ground, and a controller with ground_input 'touchdown' or 'none' reads no ground field."""
import dataclasses
import math

import pytest

from tslip_vp.config import load_scenario
from tslip_vp.core import layout as L
from tslip_vp.core.engine import Engine
from tslip_vp.core.terrain import Terrain
from tslip_vp.gait.tuner import CASES_DIR

I_DROP, DROP = 4, 0.2


def _scenario(sensing, ground_input, n_steps=30):
    sc = load_scenario(CASES_DIR / "sd_vp_b_5ms_20cm.yaml")
    return dataclasses.replace(
        sc, n_steps=n_steps, terrain=Terrain(kind="step_down", step_height=-DROP, i_sd=I_DROP),
        sim=dataclasses.replace(sc.sim, ground_sensing=sensing),
        controller=dataclasses.replace(sc.controller, ground_input=ground_input))


def _run(sc):
    events, ticks, commands = [], [], []
    eng = Engine(sc, on_event=events.append, on_ticks=ticks.append)
    on_apex = eng.controller.laws.on_apex
    eng.controller.laws.on_apex = lambda a: commands.append(on_apex(a)) or commands[-1]
    return eng, eng.run(), events, ticks, commands


def test_a_plant_without_ground_sensing_reports_no_ground():
    eng, res, events, ticks, _ = _run(_scenario(False, "touchdown"))
    assert eng.summary.status == "completed"
    assert all(math.isnan(e.obs[L.O_GROUND]) for e in events)
    assert all(math.isnan(e.apex.ground) for e in events if e.apex is not None)
    assert all(math.isnan(g) for t in ticks for g in t[:, L.O_GROUND])
    assert math.isnan(eng.plant.observation()[L.O_GROUND])
    # the physics and the plant's own step table keep the true ground
    assert [r.ground_height for r in res] == [0.0] * I_DROP + [-DROP] * (len(res) - I_DROP)


def test_a_controller_that_needs_the_ground_field_fails_without_it():
    eng, res, _, _, _ = _run(_scenario(False, "apex"))
    assert eng.summary.status == "error" and "not finite" in eng.summary.reason


@pytest.mark.parametrize("ground_input", ["touchdown", "none"])
def test_the_controller_reads_no_ground_field(ground_input):
    # the same run, bit for bit, whether the plant reports the ground or NaN
    a = _run(_scenario(True, ground_input))
    b = _run(_scenario(False, ground_input))
    assert b[0].summary.status == "completed"
    assert [r.as_dict() for r in a[1]] == [r.as_dict() for r in b[1]]
    assert a[4] == b[4]


def _perceived(sc):
    """The ground change the apex laws perceive at each apex, by step."""
    eng = Engine(sc)
    laws = eng.controller.laws
    on_apex, out = laws.on_apex, {}

    def spy(a):
        out[a.step] = laws.perceived_drop(a)
        return on_apex(a)
    laws.on_apex = spy
    eng.run()
    assert eng.summary.status == "completed"
    return out


def test_touchdown_input_perceives_a_drop_one_step_late_and_none_never():
    now = _perceived(_scenario(True, "apex"))
    late = _perceived(_scenario(False, "touchdown"))
    never = _perceived(_scenario(False, "none"))
    assert {k: v for k, v in now.items() if v} == {I_DROP: pytest.approx(-DROP, abs=1e-15)}
    # the later, lower touch-down of the drop's step is seen at the apex after it
    # (the touch-down is located to the event tolerance: the level steps differ by < 1e-12)
    assert {k: v for k, v in late.items() if abs(v) > 1e-12} == {
        I_DROP + 1: pytest.approx(-DROP, abs=1e-12)}
    assert set(never.values()) == {0.0}


def test_the_robustness_benchmark_runs_unperceived_drops_on_a_blind_plant():
    from tslip_vp.gait import robustness as R
    from tslip_vp.gait.library import gait_key, load_library
    with pytest.raises(ValueError, match="ground_input"):
        R.Grid(ground_input="foot")
    with pytest.raises(ValueError, match="misperceived"):
        R.Grid(ground_input="touchdown")
    g = R.nearest_gains(R.load_gain_files(), "vp_b", 5.0, 0.2)
    gait = load_library()[gait_key("vp_b", 5.0)]
    spec = R.Spec("vp_b", 5.0, "single", 0.2, 3)
    seen = R.scenario_of(spec, gait, g.controller)
    blind = R.scenario_of(spec, gait, g.controller, "touchdown")
    assert (seen.sim.ground_sensing, seen.controller.ground_input) == (True, "apex")
    assert (blind.sim.ground_sensing, blind.controller.ground_input) == (False, "touchdown")
    assert dataclasses.replace(blind.controller, ground_input="apex") == seen.controller
