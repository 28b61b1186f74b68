"""Unperceived drops over DDS (issue 13 item 4): the plant publishes NaN in every ground
field, the controller (ground_input 'touchdown') reads none of them and still runs the
drop to the end, equal to the in-process run bit for bit."""
import dataclasses
import math
import subprocess
import sys

import record_harness as H

from tslip_vp.analysis.bagtable import CONTACT, STATE, decoded, step_results, topic_of
from tslip_vp.bag import open_bag
from tslip_vp.config import load_scenario, write_scenario
from tslip_vp.core.engine import Engine
from tslip_vp.core.terrain import Terrain
from tslip_vp.gait.tuner import CASES_DIR


def test_blind_plant_and_touchdown_controller_over_dds_equal_in_process(tmp_path):
    sc = load_scenario(CASES_DIR / "sd_vp_b_5ms_20cm.yaml")
    sc = dataclasses.replace(
        sc, n_steps=12, terrain=Terrain(kind="step_down", step_height=-0.2, i_sd=4),
        sim=dataclasses.replace(sc.sim, ground_sensing=False),
        controller=dataclasses.replace(sc.controller, ground_input="touchdown"))
    path = write_scenario(sc, tmp_path / "blind.yaml")
    bag = tmp_path / "bag"
    p = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "run", str(path), "--record",
                        str(bag), "--namespace", "/blind", "--quiet"],
                       capture_output=True, text=True, timeout=240, env=H.dds_env())
    assert p.returncode == 0, p.stdout + p.stderr
    over_dds = [r.as_dict() for r in step_results(bag)]
    in_process = [r.as_dict() for r in Engine(sc).run()]
    assert len(in_process) == 12 and over_dds == in_process
    # the drop happened (the plant's own table knows it) ...
    assert [r["ground_height"] for r in in_process][3:5] == [0.0, -0.2]
    # ... and nothing the controller receives carried it
    b = open_bag(bag)
    states = [m.ground_height for _, m in decoded(b, topic_of(b, STATE, required=True))]
    contacts = [m.state.ground_height for _, m in decoded(b, topic_of(b, CONTACT, required=True))]
    assert len(states) > 1000 and len(contacts) >= 3 * 12
    assert all(math.isnan(g) for g in states + contacts)
