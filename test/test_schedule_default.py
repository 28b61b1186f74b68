"""The gain schedule as the default (issue 13 item 1): config/default.yaml is the shipped
schedule's run, `simulate`/`run --schedule` put a scenario on a schedule (saying so when the
file has gains of its own, refusing a speed the schedule does not cover), and the scenario
the nodes get from `run --schedule` is the one simulate runs."""
import dataclasses
from pathlib import Path

import pytest

from tslip_vp import bringup, cli
from tslip_vp.analysis.table import write_csv
from tslip_vp.config import load_scenario, write_scenario
from tslip_vp.core.engine import Engine
from tslip_vp.gait import schedule as S
from tslip_vp.gait.library import gait_key, load_library
from tslip_vp.gait.tuner import CASES_DIR

REPO = Path(__file__).resolve().parents[1]
DEFAULT = REPO / "config" / "default.yaml"
CASE = CASES_DIR / "sd_vp_b_5ms_20cm.yaml"


def test_default_scenario_is_the_shipped_schedules_run():
    d = load_scenario(DEFAULT)
    sched = S.load_schedule(S.SCHEDULE_FILE)
    gains = sched.gains(d.controller.vp_type, d.controller.xdot_des)
    assert S.on_schedule(d, sched) == d, (
        "config/default.yaml is not the shipped schedule's run: ./tslip-vp schedule default")
    for k in S.LAW_GAINS + S.FUNCTIONS + ("slope_window", "slope_estimate"):
        assert getattr(d.controller, k) == getattr(gains, k), k
    gait = load_library()[gait_key(d.controller.vp_type, d.controller.xdot_des)]
    assert d.model.c == gait["c"] and dataclasses.asdict(d.initial) == gait["initial"]
    assert d.controller.theta_des == gait["mean_theta_step"]
    # the main job on its defaults: the step-down recovered and the episode completed
    assert Engine(d).run()[-1].valid


def test_simulate_on_the_schedule_replaces_a_case_files_gains_and_says_so(tmp_path, capsys):
    sc = load_scenario(CASE)
    assert cli.main(["simulate", str(CASE), "--schedule", "--steps", "6",
                     "--csv", str(tmp_path / "s.csv")]) == 0
    err = capsys.readouterr().err
    assert "per-case gain file" in err and "--schedule replaces" in err and "5 m/s" in err
    on = S.on_schedule(dataclasses.replace(sc, n_steps=6))
    gains = S.shipped().gains("vp_b", 5.0)
    assert on.controller.r_vp_offset == gains.r_vp_offset != sc.controller.r_vp_offset
    assert on.controller.leg_damping_offset == gains.leg_damping_offset
    assert on.controller.ground_input == sc.controller.ground_input and on.terrain == sc.terrain
    write_csv(Engine(on).run(), tmp_path / "e.csv")
    assert (tmp_path / "s.csv").read_text() == (tmp_path / "e.csv").read_text()
    # a scenario without gains of its own: no note
    assert cli.main(["simulate", "--schedule", "--steps", "2"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("command", ["simulate", "run"])
def test_a_speed_the_schedule_does_not_cover_is_one_line_and_exit_2(command, tmp_path, capsys,
                                                                    monkeypatch):
    sc = load_scenario(DEFAULT)
    fast = write_scenario(dataclasses.replace(sc, controller=dataclasses.replace(
        sc.controller, xdot_des=6.0)), tmp_path / "fast.yaml")
    monkeypatch.setattr(bringup, "run_args", lambda args: pytest.fail("no run"))
    assert cli.main([command, str(fast), "--schedule"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--schedule" in err[0] and "not 6.0 m/s" in err[0], err


def test_run_on_the_schedule_hands_the_nodes_the_scenario_simulate_runs(monkeypatch, capsys):
    got = {}

    def fake(args):
        got["sc"], got["path"] = load_scenario(args.scenario), Path(args.scenario)
        return 0
    monkeypatch.setattr(bringup, "run_args", fake)
    assert cli.main(["run", str(CASE), "--schedule", "--steps", "4"]) == 0
    assert "per-case gain file" in capsys.readouterr().err
    assert got["sc"] == S.on_schedule(load_scenario(CASE))
    assert not got["path"].exists()                       # a file of the run's own, removed


def test_case_files_take_no_gain_from_the_default_scenario():
    """A case file (an overlay on config/default.yaml, now the schedule's run) sets every
    gain and target the schedule sets: its run is its own gains', whatever the default."""
    from tslip_vp.config import parse_sections, read_yaml, role_overrides
    for p in sorted(CASES_DIR.glob("*.yaml")):
        over = role_overrides(parse_sections(read_yaml(p), str(p)), str(p), "")["controller"]
        assert not set(S.SCHEDULE_FIELDS) - set(over), (p.name, set(S.SCHEDULE_FIELDS) - set(over))
