"""The command line's exit codes and what it prints, in-process (cli.main) on short runs:
`simulate` 0 on a completed run, 1 on a fall and on the damping limit, `--mode continuous`
in force; `tune` and `reproduce` 2 for an unknown case (before any work) and 1 when a case is
not recovered; no command 2 with the help. (Unusable scenario files: test_scenario_files.py.)"""
import dataclasses
from pathlib import Path

import pytest

from tslip_vp import cli
from tslip_vp.analysis.table import write_csv
from tslip_vp.config import load_scenario, write_scenario
from tslip_vp.core.engine import Engine, Scenario
from tslip_vp.core.params import ApexState, ControllerParams, ModelParams
from tslip_vp.gait import sweep, tuner
from tslip_vp.gait.tuner import CASES_DIR

DEFAULT = Path(__file__).resolve().parents[1] / "config" / "default.yaml"


def short(tmp_path, name, **kw):
    """config/default.yaml cut to 3 steps (and kw replaced), written to tmp_path."""
    sc = dataclasses.replace(load_scenario(DEFAULT), n_steps=3, **kw)
    return sc, write_scenario(sc, tmp_path / f"{name}.yaml")


def engine_csv(sc, path):
    write_csv(Engine(sc).run(), path)
    return path.read_text()


def test_simulate_is_0_on_a_completed_run_and_writes_the_engines_table(tmp_path, capsys):
    sc, path = short(tmp_path, "ok")
    assert sc.sim.mode == "sampled"
    assert cli.main(["simulate", str(path), "--csv", str(tmp_path / "s.csv")]) == 0
    out = capsys.readouterr().out
    assert "completed after 3 steps" in out and "(sampled mode)" in out
    assert (tmp_path / "s.csv").read_text() == engine_csv(sc, tmp_path / "e.csv")


def test_simulate_mode_continuous_is_the_continuous_run(tmp_path, capsys):
    sc, path = short(tmp_path, "cont")
    assert cli.main(["simulate", str(path), "--mode", "continuous",
                     "--csv", str(tmp_path / "c.csv")]) == 0
    assert "(continuous mode)" in capsys.readouterr().out
    cont = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, mode="continuous"))
    got = (tmp_path / "c.csv").read_text()
    assert got == engine_csv(cont, tmp_path / "e.csv")
    assert got != engine_csv(sc, tmp_path / "s.csv")        # the option changed the run


def test_simulate_is_1_on_a_fall(tmp_path, capsys):
    # a narrow pitch window: the trunk leaves it in the first step
    base = load_scenario(DEFAULT)
    sc, path = short(tmp_path, "fall", sim=dataclasses.replace(base.sim, theta_min=1.40,
                                                                theta_max=1.47))
    assert cli.main(["simulate", str(path)]) == 1
    out = capsys.readouterr().out
    assert "fall: pitch" in out and Engine(sc).run()[-1].valid is False


def test_simulate_is_1_at_the_damping_limit(tmp_path, capsys):
    # heavy damping at low speed: the CoM stops rising before the leg extends
    sc = Scenario(model=ModelParams(c=16000.0, d_hip=0.0), initial=ApexState(y=1.05, x_dot=2.0),
                  controller=ControllerParams(theta_td=1.3, r_vp=-0.3), n_steps=3)
    path = write_scenario(sc, tmp_path / "damped.yaml")
    assert cli.main(["simulate", str(path)]) == 1
    assert "damping_limit" in capsys.readouterr().out


def test_no_command_is_2_with_the_help(capsys):
    assert cli.main([]) == 2
    out = capsys.readouterr().out
    assert out.startswith("usage: tslip-vp") and all(
        c in out for c in ("simulate", "run", "tune", "reproduce"))


@pytest.mark.parametrize("command", ["tune", "reproduce"])
def test_an_unknown_case_is_2_naming_it_before_any_work(command, monkeypatch, capsys):
    def never(*a, **k):
        raise AssertionError("work started for an unknown case")
    monkeypatch.setattr(tuner, "tune", never)
    monkeypatch.setattr(sweep, "reproduce", never)
    assert cli.main([command, "sd_vp_a_5ms_10cm", "sd_vp_c_9ms_10cm"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"tslip-vp {command}: ") and "sd_vp_c_9ms_10cm" in err


def fake_tune(recovered, calls):
    """tuner.tune as the CLI sees it: one result per case (the tuner's own tests:
    test_tuner.py); the arguments it was called with are kept."""
    def tune(cases, **kw):
        calls.append(([c.name for c in cases], kw))
        return [{"case": c.name, "recovered": ok, "steps_to_recover": 7 if ok else -1,
                 "cost": 0.5 if ok else 2e4, "rho": 0.4, "wall_s": 1.0}
                for c, ok in zip(cases, recovered)]
    return tune


@pytest.mark.parametrize("recovered, code", [((True, True), 0), ((True, False), 1)])
def test_tune_is_1_when_a_case_is_not_recovered(recovered, code, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(tuner, "tune", fake_tune(recovered, calls))
    names = ["sd_vp_a_5ms_10cm", "sd_vp_a_5ms_20cm"]
    assert cli.main(["tune", *names, "--seed", "7", "--generations", "3", "--popsize", "4",
                     "--workers", "1"]) == code
    assert calls == [(names, {"seed": 7, "generations": 3, "popsize": 4, "workers": 1,
                              "scheduler": None})]
    out = capsys.readouterr().out
    assert f"{sum(recovered)}/2 cases recovered" in out
    assert ("NOT recovered" in out) == (code == 1)


def test_reproduce_is_1_when_a_case_file_does_not_recover(tmp_path, monkeypatch, capsys):
    """Two shipped case files, one of them with its apex-law gains zeroed, reproduced from a
    copy of config/cases: that one falls or does not recover, the other recovers."""
    good, bad = "sd_vp_a_5ms_10cm", "sd_vp_b_5ms_10cm"
    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / f"{good}.yaml").write_text((CASES_DIR / f"{good}.yaml").read_text())
    sc = load_scenario(CASES_DIR / f"{bad}.yaml")
    zero = {f.name: 0.0 for f in dataclasses.fields(sc.controller) if f.name.startswith("k_")}
    write_scenario(dataclasses.replace(sc, controller=dataclasses.replace(sc.controller, **zero)),
                   cases / f"{bad}.yaml")
    # the pool's workers are forked from this process: they read the case files from there too
    monkeypatch.setattr(sweep.run_cases, "__defaults__",
                        (str(cases),) + sweep.run_cases.__defaults__[1:])
    out = tmp_path / "out"
    assert cli.main(["reproduce", good, "--out", str(out), "--no-figures", "--workers", "1"]) == 0
    assert "1/1 cases recovered" in capsys.readouterr().out
    assert cli.main(["reproduce", good, bad, "--out", str(out), "--no-figures",
                     "--workers", "1"]) == 1
    printed = capsys.readouterr().out
    assert "1/2 cases recovered" in printed
    # beside them the schedule, which does not read the case files: both recover
    assert "2/2 recovered or periodic with the gain schedule" in printed
    assert "0 still need their own gains" in printed
    table = (out / "reproduction_table.md").read_text()
    assert good in table and bad in table


def test_reproduce_refuses_a_schedule_that_is_no_schedule_before_any_run(capsys):
    assert cli.main(["reproduce", "sd_vp_a_5ms_10cm", "--schedule", str(DEFAULT),
                     "--no-figures", "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--schedule" in err[0] and "is not a gain schedule" in err[0]


def test_schedule_slope_refuses_vp_a_before_any_work(tmp_path, capsys):
    # the paper runs downhill with VP_B only: VP_A's section has no slope laws to tune
    assert cli.main(["schedule", "slope", "--vp", "vp_a", "--out", str(tmp_path / "o")]) == 2
    assert "vp_a has no slope laws" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("args, words", [
    (["--drop", "10", "--steps", "2"], "the run ends before its step_down at apex 3"),
    (["--downhill", "nan"], "'drop_per_step' = nan is not finite"),
    (["--drop", "10", "--step", "-2"], "is not an integer >= 0"),
])
def test_schedule_scenario_refuses_a_careless_request_in_one_line(tmp_path, capsys, args, words):
    out = tmp_path / "s.yaml"
    try:
        rc = cli.main(["schedule", "scenario", "--speed", "3", *args, "--write", str(out)])
    except SystemExit as e:        # argparse's refusal of an argument
        rc = e.code
    assert rc == 2 and not out.exists()
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err


def test_robustness_at_a_speed_without_a_gait_is_refused_in_one_line(tmp_path, capsys):
    # the case files' gains at 9 m/s: no level gait exists there to run them on
    assert cli.main(["robustness", "--quick", "--vp", "vp_a", "--speeds", "9",
                     "--out", str(tmp_path / "r"), "--workers", "1", "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert "no level vp_a gait at 9 m/s" in err and "Traceback" not in err


def test_run_refuses_a_cpu_it_may_not_use_before_any_node_starts(capsys):
    # the nodes would refuse it each in turn, and bringup could only say that they exited
    # without a final status
    assert cli.main(["run", "--cpu", "4096", "--steps", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--cpu" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
