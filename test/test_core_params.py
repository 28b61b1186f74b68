"""Parameter validation, scenario files and the apex laws."""
import dataclasses
import math

import pytest

from tslip_vp.config import ConfigError, load_scenario, scenario_to_doc, write_scenario
from tslip_vp.core import layout as L
from tslip_vp.core.apex import ApexInfo, ApexLaws
from tslip_vp.core.engine import Scenario
from tslip_vp.core.params import (ApexState, ControllerParams, ModelParams, ParameterError,
                                  SimParams)
from tslip_vp.core.terrain import Terrain

BAD_NUMBERS = [float("nan"), float("inf"), "1.0", None]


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
    ({"i_sd": 2.5}, "i_sd"), ({"i_sd": -2}, "i_sd"), ({"ky_reference": "sky"}, "ky_reference"),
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
                  controller=ControllerParams(k_xdot0=0.1, i_sd=3), n_steps=7)
    p = write_scenario(sc, tmp_path / "s.yaml")
    assert load_scenario(p) == sc
    # unknown keys are refused by name, bad values name the parameter and the file
    for section, key, value, needle in [("plant", "bogus", 1, "'bogus'"),
                                        ("controller", "k_yy", 1.0, "'k_yy'"),
                                        ("/**", "model", {"k": -5.0}, "'k' = -5.0")]:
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
    laws = ApexLaws(cp, _apex(0))
    for i in range(1, 4):
        c = laws.on_apex(_apex(i))
        assert (c.step, c.theta_td, c.r_vp, c.theta_vp) == (i, 1.17, -0.3, 0.0)
    # downhill periodic gait: apex and ground drop together -> no k_y action
    laws = ApexLaws(cp, _apex(0))
    for i in range(1, 4):
        c = laws.on_apex(_apex(i, y=1.0 - 0.1 * i, ground=-0.1 * i))
        assert c.theta_td == 1.17
    # ... while the world-frame reading reacts to every drop
    laws = ApexLaws(dataclasses.replace(cp, ky_reference="world"), _apex(0))
    assert laws.on_apex(_apex(1, y=0.9, ground=-0.1)).theta_td == pytest.approx(1.17 - 0.03)


def test_apex_law_terms_and_signs():
    base = ControllerParams(theta_td=1.2, r_vp=-0.3, xdot_des=5.0, theta_des=1.5)
    def one(**gains):
        laws = ApexLaws(dataclasses.replace(base, **gains), _apex(0))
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


def test_step_down_offsets_apply_at_apex_i_sd_only():
    cp = ControllerParams(theta_td=1.2, r_vp=-0.3, theta_vp=0.01, i_sd=2, r_vp_offset=0.1,
                          theta_vp_offset=0.05, k_theta_vp=1.0, theta_des=1.5)
    laws = ApexLaws(cp, _apex(0))
    c1 = laws.on_apex(_apex(1))
    c2 = laws.on_apex(_apex(2))
    c3 = laws.on_apex(_apex(3))
    assert c1.r_vp == -0.3 and c1.theta_vp == 0.01
    assert c2.r_vp == pytest.approx(-0.4) and c2.theta_vp == pytest.approx(0.06)
    assert c3.r_vp == pytest.approx(-0.35) and c3.theta_vp == pytest.approx(0.01)
    assert c3.vp_frame == L.FRAME_WORLD
