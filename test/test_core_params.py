"""Parameter validation, scenario files and the apex laws."""
import dataclasses
import math
import random

import pytest

from tslip_vp.config import ConfigError, load_scenario, scenario_to_doc, write_scenario
from tslip_vp.core import layout as L
from tslip_vp.core.apex import ApexInfo, ApexLaws
from tslip_vp.core.engine import Scenario
from tslip_vp.core.params import (ApexState, ControllerParams, ModelParams, ParameterError,
                                  SimParams)
from tslip_vp.core.terrain import Terrain

BAD_NUMBERS = [float("nan"), float("inf"), "1.0", None]
C0 = 1000.0                 # the level leg damping the apex laws command [N s/m^2]


def _numeric_fields(cls):
    return [f.name for f in dataclasses.fields(cls) if f.type in ("float", "int")]


@pytest.mark.parametrize("cls", [ModelParams, SimParams, ApexState, ControllerParams, Terrain])
def test_every_numeric_parameter_refuses_non_finite_values(cls):
    names = _numeric_fields(cls)
    assert names
    for name in names:
        for bad in BAD_NUMBERS:
            with pytest.raises(ParameterError) as e:
                cls(**{name: bad})
            assert f"'{name}'" in str(e.value) and repr(bad) in str(e.value)


@pytest.mark.parametrize("name", ["m", "J", "l0", "k", "g"])
def test_physical_parameters_must_be_positive(name):
    for bad in (0.0, -1.0):
        with pytest.raises(ParameterError, match=f"'{name}' = {bad}"):
            ModelParams(**{name: bad})


@pytest.mark.parametrize("kwargs, name", [
    ({"c": -1.0}, "c"), ({"d_hip": -0.1}, "d_hip"), ({"d_hip": 1.0}, "d_hip"),
])
def test_model_ranges(kwargs, name):
    with pytest.raises(ParameterError, match=f"'{name}'"):
        ModelParams(**kwargs)


@pytest.mark.parametrize("kwargs, name", [
    ({"mode": "fast"}, "mode"), ({"control_rate": 0.0}, "control_rate"),
    ({"h_max": -1e-3}, "h_max"), ({"y_min": 2.0, "y_max": 1.0}, "y_min"),
    ({"theta_min": 2.0, "theta_max": 1.0}, "theta_min"), ({"tau_max": 0.0}, "tau_max"),
    ({"t_step_max": 0.0}, "t_step_max"),
])
def test_sim_ranges(kwargs, name):
    with pytest.raises(ParameterError, match=f"'{name}'"):
        SimParams(**kwargs)


@pytest.mark.parametrize("kwargs, name", [
    ({"vp_type": "vp_c"}, "vp_type"), ({"r_vp": 0.0}, "r_vp"), ({"theta_td": 4.0}, "theta_td"),
    ({"r_vp_offset": (0.1, 0.0)}, "r_vp_offset"), ({"theta_vp_offset": 0.1}, "theta_vp_offset"),
    ({"theta_td_offset": (0.0, float("nan"), 0.0)}, r"theta_td_offset\[1\]"),
    ({"ky_reference": "sky"}, "ky_reference"),
    ({"r_vp_law": "x"}, "r_vp_law"), ({"theta_bar_window": "x"}, "theta_bar_window"),
])
def test_controller_ranges(kwargs, name):
    with pytest.raises(ParameterError, match=f"'{name}'"):
        ControllerParams(**kwargs)


def test_terrain_kinds_and_heights():
    with pytest.raises(ParameterError, match="'kind'"):
        Terrain(kind="stairs")
    with pytest.raises(ParameterError, match="'heights'"):
        Terrain(kind="sequence")
    with pytest.raises(ParameterError, match=r"'heights\[1\]'"):
        Terrain(kind="sequence", heights=(0.0, float("nan")))
    sd = Terrain(kind="step_down", step_height=-0.3, i_sd=4)
    assert [sd.ground(i) for i in range(6)] == [0, 0, 0, 0, -0.3, -0.3]
    dh = Terrain(kind="downhill", drop_per_step=-0.1, i_start=2)
    assert [dh.ground(i) for i in range(5)] == pytest.approx([0, 0, -0.1, -0.2, -0.3])
    seq = Terrain(kind="sequence", heights=(0.0, 0.1, -0.2))
    assert [seq.ground(i) for i in range(5)] == [0.0, 0.1, -0.2, -0.2, -0.2]


def test_scenario_file_round_trip_and_errors(tmp_path):
    sc = Scenario(model=ModelParams(c=321.0), terrain=Terrain(kind="sequence", heights=(0, -0.1)),
                  controller=ControllerParams(k_xdot0=0.1, r_vp_offset=(-0.1, 0.02, 0.0)),
                  n_steps=7)
    p = write_scenario(sc, tmp_path / "s.yaml")
    assert load_scenario(p) == sc
    # unknown keys are refused by name, bad values name the parameter and the file
    for section, key, value, needle in [("/**/plant", "bogus", 1, "'bogus'"),
                                        ("/**/controller", "k_yy", 1.0, "'k_yy'"),
                                        ("/**", "model", {"k": -5.0}, "'model.k' = -5.0")]:
        doc = scenario_to_doc(sc)
        doc[section]["ros__parameters"][key] = value
        import yaml
        bad = tmp_path / "bad.yaml"
        bad.write_text(yaml.safe_dump(doc))
        with pytest.raises(ConfigError) as e:
            load_scenario(bad)
        assert needle in str(e.value) and "bad.yaml" in str(e.value)
    with pytest.raises(ConfigError, match="does not exist"):
        load_scenario(tmp_path / "missing.yaml")
    (tmp_path / "junk.yaml").write_text("plant: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_scenario(tmp_path / "junk.yaml")


def _apex(step, y=1.0, x_dot=5.0, theta=1.5, theta_dot=0.4, ground=0.0, mean=1.5, mean_st=1.5,
          thd_to=0.4):
    return ApexInfo(step, y, x_dot, theta, theta_dot, ground, mean, mean_st, thd_to)


def test_apex_laws_hold_a_periodic_gait():
    cp = ControllerParams(theta_td=1.17, r_vp=-0.3, theta_vp=0.0, xdot_des=5.0, theta_des=1.5,
                          k_y=0.3, k_xdot0=0.05, k_xdot=0.02, k_theta=0.0, k_theta_bar=0.4,
                          k_r=0.1, k_theta_vp=0.7)
    laws = ApexLaws(cp, _apex(0), C0)
    for i in range(1, 4):
        c = laws.on_apex(_apex(i))
        assert (c.step, c.theta_td, c.r_vp, c.theta_vp) == (i, 1.17, -0.3, 0.0)
    # downhill periodic gait: apex and ground drop together -> no k_y action
    laws = ApexLaws(cp, _apex(0), C0)
    for i in range(1, 4):
        c = laws.on_apex(_apex(i, y=1.0 - 0.1 * i, ground=-0.1 * i))
        assert c.theta_td == 1.17
    # ... while the world-frame reading reacts to every drop
    laws = ApexLaws(dataclasses.replace(cp, ky_reference="world"), _apex(0), C0)
    assert laws.on_apex(_apex(1, y=0.9, ground=-0.1)).theta_td == pytest.approx(1.17 - 0.03)


def test_apex_law_terms_and_signs():
    base = ControllerParams(theta_td=1.2, r_vp=-0.3, xdot_des=5.0, theta_des=1.5)
    def one(**gains):
        laws = ApexLaws(dataclasses.replace(base, **gains), _apex(0), C0)
        return laws.on_apex(_apex(1, y=1.05, x_dot=4.9, theta=1.45, mean=1.46, mean_st=1.44,
                                  thd_to=0.6))
    assert one(k_y=2.0).theta_td == pytest.approx(1.2 + 2.0 * 0.05)
    assert one(k_xdot0=0.1).theta_td == pytest.approx(1.2 + 0.1 * 0.1)
    assert one(k_xdot=0.1).theta_td == pytest.approx(1.2 - 0.1 * 0.1)
    assert one(k_theta=1.0).theta_td == pytest.approx(1.2 + 0.05)
    assert one(k_theta_bar=1.0).theta_td == pytest.approx(1.2 + 0.04)
    assert one(k_theta_bar=1.0, theta_bar_window="stance").theta_td == pytest.approx(1.2 + 0.06)
    # eq. 4a on the magnitude: VP_B stays below the CoM
    assert one(k_r=0.5).r_vp == pytest.approx(-(0.3 + (0.3 - 0.5 * 0.2)) / 2)
    assert one(k_r=5.0).r_vp == pytest.approx(-0.15)
    assert one(k_r=0.5, r_vp_law="literal").r_vp == pytest.approx((-0.3 + 0.0) / 2)
    assert one(k_theta_vp=2.0).theta_vp == pytest.approx(2.0 * 0.06)
    assert one(k_theta_vp=2.0, theta_vp_window="step").theta_vp == pytest.approx(2.0 * 0.04)


def test_controller_parameters_hold_no_step_index():
    # the controller learns of a drop from the APEX event, never from a step number
    # (the one integer, slope_window, is a number of apexes to average over: a length)
    names = {f.name: f.type for f in dataclasses.fields(ControllerParams)}
    assert not [n for n, t in names.items() if (t == "int" and n != "slope_window")
                or "i_sd" in n or "step" in n]


OFFSETS = dict(r_vp_offset=(-0.08, 0.03, -0.01), theta_vp_offset=(0.02, -0.01, 0.004),
               theta_td_offset=(0.01, 0.002, -0.003))


def _f(coef, dy):
    u = -dy / 0.4
    return coef[0] * u + coef[1] * u * abs(u) + coef[2] * u ** 3


def test_offsets_fire_where_the_ground_changes_each_relative_to_its_steps_law_value():
    # k_r = 0: the law's radius is |r_des|; its offsets relax by half per step (eq. 4a)
    cp = ControllerParams(theta_td=1.2, r_vp=-0.3, theta_vp=0.01, k_theta_vp=1.0, theta_des=1.5,
                          k_xdot0=0.1, xdot_des=5.0, **OFFSETS)
    law = dataclasses.replace(cp, r_vp_offset=(0, 0, 0), theta_vp_offset=(0, 0, 0),
                              theta_td_offset=(0, 0, 0))
    ground = [0.0] * 4 + [-0.2] * 5 + [-0.25] * 4 + [-0.17]      # drops at 4, 9; step-up at 13
    rng = random.Random(3)
    apexes = [_apex(i, x_dot=5.0 + 0.01 * rng.uniform(-1, 1), mean_st=1.5 + 0.01 * rng.uniform(-1, 1),
                    ground=g) for i, g in enumerate(ground)]
    with_off, without = ApexLaws(cp, apexes[0], C0), ApexLaws(law, apexes[0], C0)
    r_expect = 0.3
    for i in range(1, len(ground)):
        a, b = with_off.on_apex(apexes[i]), without.on_apex(apexes[i])
        dy = ground[i] - ground[i - 1]
        # theta_td and theta_vp: exactly that step's law value plus f(dy), no memory of
        # earlier offsets (eq. 3 integrates its offset-free value)
        assert a.theta_td == pytest.approx(b.theta_td + _f(OFFSETS["theta_td_offset"], dy), abs=1e-15)
        assert a.theta_vp == pytest.approx(b.theta_vp + _f(OFFSETS["theta_vp_offset"], dy), abs=1e-15)
        # r_vp: the law's average of the radius commanded the step before, plus f(dy)
        r_expect = 0.5 * (r_expect + 0.3) + _f(OFFSETS["r_vp_offset"], dy)
        assert a.r_vp == pytest.approx(-r_expect, abs=1e-15)
        assert (a.theta_td == b.theta_td and a.theta_vp == b.theta_vp) == (dy == 0.0)
    # the two drops got offsets scaled by their own heights, the step-up the mirrored one
    assert _f(OFFSETS["theta_vp_offset"], -0.05) != 0.0
    assert _f(OFFSETS["r_vp_offset"], 0.08) == -_f(OFFSETS["r_vp_offset"], -0.08)


def test_downhill_offsets_do_not_accumulate():
    cp = ControllerParams(theta_td=1.2, r_vp=-0.3, theta_des=1.5, k_y=0.5, **OFFSETS)
    law = dataclasses.replace(cp, r_vp_offset=(0, 0, 0), theta_vp_offset=(0, 0, 0),
                              theta_td_offset=(0, 0, 0))
    a, b = ApexLaws(cp, _apex(0), C0), ApexLaws(law, _apex(0), C0)
    for i in range(1, 60):        # a periodic downhill gait: apex and ground drop together
        ap = _apex(i, y=1.0 - 0.1 * i, ground=-0.1 * i)
        ca, cb = a.on_apex(ap), b.on_apex(ap)
        assert ca.theta_td == pytest.approx(cb.theta_td + _f(OFFSETS["theta_td_offset"], -0.1), abs=1e-14)
        assert ca.theta_vp == pytest.approx(cb.theta_vp + _f(OFFSETS["theta_vp_offset"], -0.1), abs=1e-15)
    # r'_vp(dy) every step: 4a's average settles 2 r' from the law's radius, bounded
    assert abs(ca.r_vp) == pytest.approx(0.3 + 2 * _f(OFFSETS["r_vp_offset"], -0.1), abs=1e-12)
    assert cb.theta_td == 1.2


def test_offset_function_form():
    from tslip_vp.core.params import OFFSET_DROP_SCALE, offset_value
    assert OFFSET_DROP_SCALE == 0.4
    c = (0.3, -0.2, 0.1)
    for dy in (-0.45, -0.4, -0.2, -0.05, 0.0, 0.03, 0.1):
        assert offset_value(c, dy) == pytest.approx(_f(c, dy), abs=1e-15)
    assert offset_value(c, -0.4) == pytest.approx(sum(c))
    assert offset_value(c, 0.0) == 0.0
