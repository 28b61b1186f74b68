"""Lockstep over real DDS (separate plant and controller processes) equals the in-process
engine bit for bit: every float of every State, ContactEvent and StepSummary."""
import os
import re
from pathlib import Path

import pytest

from ros_harness import LEVEL, STEP_DOWN, Sim, assert_bit_equal, reference, scenario


@pytest.mark.parametrize("name,terrain,steps", [("level", LEVEL, 8), ("step_down", STEP_DOWN, 6)])
def test_lockstep_equals_in_process_engine(tmp_path, name, terrain, steps):
    path = scenario(tmp_path, name, n_steps=steps, terrain=terrain)
    ref = reference(path)
    assert ref.summary.status == "completed" and ref.summary.steps == steps
    with Sim(tmp_path, path, f"lock_{name}") as sim:
        final = sim.wait_final()
        assert final.status == "completed", final.reason
        assert sim.wait_exit(sim.plant) == 0
        assert sim.wait_exit(sim.controller) == 0
        assert_bit_equal(sim, ref)
        assert final.commands_refused == 0 and final.hip_torques_missing == 0
        # every tick's hip torque and every step's touch-down command counted once (the
        # answers to the last state come after the end)
        assert final.commands_received == final.ticks + steps, \
            (final.commands_received, final.ticks, steps)
    if name == "step_down":
        grounds = {r.step: r.ground_height for r in ref.results}
        assert grounds[2] == 0.0 and grounds[3] == -0.2


def test_two_namespaced_simulations_do_not_interfere(tmp_path):
    a = scenario(tmp_path, "a_level", n_steps=6, terrain=LEVEL)
    b = scenario(tmp_path, "b_step", n_steps=6, terrain=STEP_DOWN)
    ref_a, ref_b = reference(a), reference(b)
    with Sim(tmp_path, a, "twin_a") as sa, Sim(tmp_path, b, "twin_b") as sb:
        fa, fb = sa.wait_final(), sb.wait_final()
        assert fa.status == fb.status == "completed"
        assert_bit_equal(sa, ref_a)
        assert_bit_equal(sb, ref_b)
        assert sa.wait_exit(sa.plant) == 0 and sb.wait_exit(sb.plant) == 0


def test_ros2_run_lookup_finds_and_runs_the_executables(tmp_path):
    # what `ros2 run tslip_vp plant` does: the ament index gives the package prefix,
    # the executable is <prefix>/lib/tslip_vp/<name>; both pinned to one CPU
    # (transport.cpu, as `./tslip-vp run --cpu N`): the same run, bit for bit
    from ament_index_python.packages import get_package_prefix
    lib = Path(get_package_prefix("tslip_vp")) / "lib" / "tslip_vp"
    for exe in ("plant", "controller"):
        assert (lib / exe).is_file() and os.access(lib / exe, os.X_OK), lib / exe
    path = scenario(tmp_path, "lookup", n_steps=3, terrain=LEVEL)
    ref = reference(path)
    cpu = {"transport.cpu": sorted(os.sched_getaffinity(0))[-1]}
    with Sim(tmp_path, path, "lookup", exe=lambda name: [str(lib / name)], plant_params=cpu,
             controller_params=cpu) as sim:
        assert sim.plant.cmd[0] == str(lib / "plant")
        assert sim.controller.cmd[0] == str(lib / "controller")
        final = sim.wait_final()
        assert final.status == "completed"
        assert_bit_equal(sim, ref)
        assert sim.wait_exit(sim.plant) == 0
        for name in ("plant", "controller"):
            # DDS's threads (started with the participant) as well as the node's own
            m = re.search(r"transport.cpu: (\d+) threads run on CPU (\d+)", sim.log(name))
            assert m and int(m[1]) > 1 and int(m[2]) == cpu["transport.cpu"], sim.log(name)
