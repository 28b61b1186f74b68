"""A shipped step-down case and a downhill with the shipped gain schedule over DDS, recorded
to a bag: the bag's per-step numbers equal the in-process engine's, every float. Downhill, the
leg damping is the controller's command (the plant's scenario holds no damping schedule):
each step ran with the damping its TouchdownCommand carried; the schedule's slope laws
(slope_gains among them) reach the controller node as its parameters."""
import dataclasses
import subprocess
import sys

import pytest

import record_harness as H

from tslip_vp.analysis.bagtable import TOUCHDOWN, decoded, step_results, topic_of
from tslip_vp.bag import open_bag
from tslip_vp.config import load_scenario, write_scenario
from tslip_vp.core.engine import Engine
from tslip_vp.gait.tuner import CASES_DIR


def _scenario(case, n_steps):
    if case.startswith("schedule_dh"):      # the schedule at 5 m/s, 30 cm per step from apex 3
        # (a set with slope gains: at 3 and 4 m/s the slope laws' search kept none)
        from tslip_vp.core.terrain import Terrain
        from tslip_vp.gait.schedule import scenario
        sc = scenario("vp_b", 5.0, Terrain(kind="downhill", drop_per_step=-0.3, i_start=3),
                      n_steps)
        assert any(sc.controller.slope_gains)
        return sc
    return dataclasses.replace(load_scenario(CASES_DIR / f"{case}.yaml"), n_steps=n_steps)


@pytest.mark.parametrize("case, n_steps", [("sd_vp_b_5ms_20cm", 10), ("schedule_dh_5ms_30cm", 12)])
def test_shipped_case_over_dds_recorded_equals_in_process(case, n_steps, tmp_path):
    sc = _scenario(case, n_steps)
    path = write_scenario(sc, tmp_path / f"{case}.yaml")
    bag = tmp_path / "bag"
    p = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "run", str(path), "--record",
                        str(bag), "--namespace", H.unique_ns(case), "--quiet"],
                       capture_output=True, text=True, timeout=240, env=H.dds_env())
    assert p.returncode == 0, p.stdout + p.stderr
    over_dds = [r.as_dict() for r in step_results(bag)]
    in_process = [r.as_dict() for r in Engine(sc).run()]
    assert len(in_process) == n_steps
    assert over_dds == in_process
    # the perturbation is in it: the ground changed under the run
    assert {r["ground_height"] for r in in_process} != {0.0}
    # the damping of every step is the one its touch-down command carried over DDS
    assert "damping" not in sc.__dataclass_fields__
    b = open_bag(bag)
    commanded = {m.step: m.leg_damping for _, m in decoded(b, topic_of(b, TOUCHDOWN, required=True))}
    assert [r["leg_damping"] for r in over_dds] == [commanded[r["step"]] for r in over_dds]
    if "dh_" in case:                   # downhill: commanded up from the level value
        c = [r["leg_damping"] for r in over_dds]
        assert c[0] == sc.model.c and c[-1] > 5 * sc.model.c
