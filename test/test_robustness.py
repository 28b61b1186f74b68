"""`./tslip-vp robustness` on a small grid: it writes the table, the summary and the figures,
and its recovered flags agree with an independent rerun of its rows through
`./tslip-vp simulate` (judged here from simulate's per-step CSV, not by the tool's code)."""
import contextlib
import csv
import io
import math
import subprocess
import sys

import pytest
import yaml

from tslip_vp.gait import robustness as R
from tslip_vp.gait.cases import HOLD_FOR, RECOVER_WITHIN


def cli(*args, timeout=600):
    p = subprocess.run([sys.executable, "-m", "tslip_vp.cli", *args], capture_output=True,
                       text=True, timeout=timeout)
    return p


def in_process(*args):
    """The command line run in this process (the same code as `./tslip-vp ...`, without a
    Python start-up per call): (exit code, stdout, stderr)."""
    from tslip_vp.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    return subprocess.CompletedProcess(args, code, out.getvalue(), err.getvalue())


def judged_by_simulate(tmp_path, out, index):
    """Rerun row `index` with `./tslip-vp simulate` and judge it from the CSV alone."""
    scen = tmp_path / f"row{index}.yaml"
    p = in_process("robustness", "--out", str(out), "--scenario-of", str(index), "--write",
                   str(scen))
    assert p.returncode == 0, p.stdout + p.stderr
    from tslip_vp.config import section
    doc = yaml.safe_load(scen.read_text())
    ctrl = section(doc, "controller")
    heights = section(doc, "plant")["terrain"]["heights"]
    n_steps = section(doc, "plant")["n_steps"]
    last = max(i for i in range(1, len(heights)) if heights[i] != heights[i - 1])
    assert n_steps == last + RECOVER_WITHIN + HOLD_FOR
    steps = tmp_path / f"row{index}.csv"
    p = in_process("simulate", str(scen), "--every", "1000", "--csv", str(steps))
    rows = list(csv.DictReader(open(steps)))
    if p.returncode != 0:                       # a fall: never recovered
        assert "completed" not in p.stdout.splitlines()[-1]
        return False
    assert len(rows) == n_steps
    v, th = ctrl["xdot_des"], ctrl["theta_des"]
    late = rows[last + RECOVER_WITHIN:]
    return all(abs(float(r["apex_x_dot [m/s]"]) - v) <= 0.01 * v
               and abs(float(r["mean_theta_step [rad]"]) - th) <= math.radians(1.0) for r in late)


def test_robustness_writes_table_and_figures_and_agrees_with_simulate(tmp_path):
    out = tmp_path / "rob"
    p = cli("robustness", "--out", str(out), "--vp", "vp_b", "--speeds", "3.5,5",
            "--drops", "10,25", "--steps", "4", "--kinds", "single", "double",
            "--double-steps", "2", "--gaps", "10", "--workers", "2")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "solved the level gait vp_b_3.5" in p.stdout          # a speed the library lacks
    assert "[8/8] runs" in p.stdout                               # progress, to the end
    rows = list(csv.DictReader(open(out / "robustness.csv")))
    assert len(rows) == 8
    for col in ("vp", "speed", "drop", "step", "kind", "recovered", "steps_to_recover", "fall_step"):
        assert col in rows[0]
    assert {r["kind"] for r in rows} == {"single", "double"}
    summary = (out / "robustness.md").read_text()
    assert "| single |" in summary and "| double |" in summary
    for fig in ("robustness_recovered.png", "robustness_largest_drop.png",
                "robustness_steps_to_recover.png"):
        assert (out / fig).stat().st_size > 10_000, fig
    recovered = [i for i, r in enumerate(rows) if r["recovered"] == "True"]
    failed = [i for i, r in enumerate(rows) if r["recovered"] == "False"]
    assert recovered and failed, [(r["speed"], r["drop"], r["kind"], r["status"]) for r in rows]
    # rows of both speeds (one solved here), recovered and failed, single and double, rerun
    # from scratch through the simulate command
    check = [i for i, r in enumerate(rows) if r["kind"] == "single"] + [len(rows) - 1]
    assert {rows[i]["recovered"] for i in check} == {"True", "False"}
    for i in check:
        assert judged_by_simulate(tmp_path, out, i) == (rows[i]["recovered"] == "True"), rows[i]
    # the recovered run took as many steps as its scenario; steps_to_recover is inside it
    r = rows[recovered[0]]
    assert int(r["fall_step"]) == -1 and 0 <= int(r["steps_to_recover"]) <= RECOVER_WITHIN


def test_a_row_that_runs_the_library_speed_uses_the_case_file_as_it_is(tmp_path):
    """At a case's own speed and height the benchmark runs exactly the shipped case file's
    controller and gait (re-targeting changes nothing there)."""
    from tslip_vp.config import load_scenario
    from tslip_vp.gait.library import gait_key, load_library
    files = R.load_gain_files()
    g = R.nearest_gains(files, "vp_b", 4.0, 0.2)
    assert g.name == "sd_vp_b_4ms_20cm"
    assert R.nearest_gains(files, "vp_b", 3.5, 0.25).name == "sd_vp_b_3ms_30cm"   # ties: lower speed, larger drop
    case = load_scenario(R.CASES_DIR / "sd_vp_b_4ms_20cm.yaml")
    spec = R.Spec("vp_b", 4.0, "single", 0.2, 3)
    sc = R.scenario_of(spec, load_library()[gait_key("vp_b", 4.0)], g.controller)
    assert sc.controller == case.controller
    assert (sc.initial, sc.model) == (case.initial, case.model)
    assert [sc.terrain.ground(i) for i in range(8)] == [case.terrain.ground(i) for i in range(8)]


def test_random_terrain_is_seeded_and_in_range():
    a, b = R.random_terrain(3), R.random_terrain(3)
    assert a == b and a != R.random_terrain(4)
    steps = [i for i in range(1, len(a)) if a[i] != a[i - 1]]
    gaps = [j - i for i, j in zip(steps, steps[1:])]
    assert min(gaps) >= 8 and max(gaps) <= 30 and steps[0] <= 30
    assert all(0.0 < a[i - 1] - a[i] <= 0.2 for i in steps)


def test_grid_kinds_and_their_terrain():
    g = R.Grid(vps=("vp_a",), speeds=(3.0,), drops=(0.2,), steps=(5,), double_steps=(2,),
               gaps=(10,), step_ups=(0.03,), errors=(0.02,), error_drops=(0.2,), aux_steps=(4,),
               seeds=2)
    specs = g.specs()
    assert sorted({s.kind for s in specs}) == sorted(R.KINDS)
    dbl = next(s for s in specs if s.kind == "double")
    t = dbl.heights()
    assert t[1] == 0.0 and t[2] == -0.2 and t[11] == -0.2 and t[12] == -0.4
    assert dbl.n_steps == 12 + RECOVER_WITHIN + HOLD_FOR
    up = next(s for s in specs if s.kind == "step_up")
    assert up.heights()[-1] == pytest.approx(0.03)


def test_the_command_line_is_light_and_refuses_unknown_kinds():
    # every ./tslip-vp command builds the whole parser: the robustness command must not
    # import the physics for that (a `run --record` refusal has 5 s)
    code = ("import sys, io, contextlib\n"
            "from tslip_vp import cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try: cli.main(['robustness', '--help'])\n"
            "    except SystemExit: pass\n"
            "print(sorted(m for m in ('numba', 'numpy', 'tslip_vp.gait', 'tslip_vp.core') if m in sys.modules))\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.strip() == "[]", p.stdout + p.stderr
    p = cli("robustness", "--kinds", "single", "stairs", "--out", "/nonexistent/x")
    assert p.returncode == 2 and "stairs" in p.stderr and "step_up" in p.stderr, p.stderr


def test_dask_gives_the_process_pool_table():
    distributed = pytest.importorskip("distributed")
    from tslip_vp.gait.library import load_library
    grid = R.Grid(vps=("vp_b",), speeds=(5.0,), drops=(0.1, 0.25), steps=(2,), kinds=("single",))
    files, gaits = R.load_gain_files(), R.gaits_for(grid.vps, grid.speeds, load_library())
    pool = R.run_grid(grid.specs(), files, gaits, workers=2, progress=lambda m: None)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        on_dask = R.run_grid(grid.specs(), files, gaits, scheduler=cluster.scheduler_address,
                             progress=lambda m: None)
    assert on_dask == pool and len(pool) == 2


# -- one definition of "recovered" -----------------------------------------------------------
# The project's criterion, written out here on its own: from 50 steps after the last drop,
# 500 steps with the apex speed within 1 % and the mean trunk pitch within 1 deg of the level
# gait, the run standing all along. The benchmark (robustness.judge) and the tuner's score
# (distribution.score_run) must both say exactly this.
SPEED, THETA = 3.0, -0.02


def recovered_by_definition(x_dot, theta, valid, status, last):
    if status in ("fall", "damping_limit", "error") or not all(valid):
        return False
    held = range(last + 50, last + 50 + 500)
    return len(x_dot) >= last + 550 and all(
        abs(x_dot[i] - SPEED) <= 0.01 * SPEED and abs(theta[i] - THETA) <= math.radians(1.0)
        for i in held)


def both_judges(spec, x_dot, theta, valid, status):
    from tslip_vp.gait.distribution import Sample, score_run
    row = R.judge(spec, {"mean_theta_step": THETA}, x_dot, theta, valid, status)
    gap = (spec.gap,) if spec.kind == "double" else ()
    smp = Sample(spec.kind, spec.step, (spec.drop,) * (1 + len(gap)), gap=spec.gap)
    sc = score_run(smp, HOLD_FOR, SPEED, THETA, x_dot, theta, valid, status)
    return (row["recovered"], row["steps_to_recover"]), (sc.recovered, sc.steps_to_recover)


def off(x_dot, theta, i, speed=0.0, pitch=0.0):
    """Step i off by `speed` times the 1 % bound and `pitch` times the 1 deg bound."""
    x_dot[i] = SPEED * (1 + 0.01 * speed)
    theta[i] = THETA + math.radians(pitch)


@pytest.mark.parametrize("kind", ["single", "double"])
def test_recovered_is_one_criterion_for_the_benchmark_and_the_tuner(kind):
    spec = R.Spec("vp_b", SPEED, kind, 0.2, 7, gap=12 if kind == "double" else 0)
    last, n = spec.last_change, spec.n_steps
    assert (RECOVER_WITHIN, HOLD_FOR, n) == (50, 500, last + 550)

    def case(edit=None, length=n, status="completed"):
        x, th = [SPEED] * length, [THETA] * length
        for i in range(min(last, length)):                      # the drop's own steps: way off
            off(x, th, i, speed=0.5 * (i % 3), pitch=0.3)
        off(x, th, last, speed=-7.0, pitch=4.0)
        if edit:
            edit(x, th)
        valid = [True] * length
        if status == "fall":                                     # the plant's terminal row
            x, th, valid = x + [0.0], th + [0.0], valid + [False]
        return x, th, valid, status
    cases = {
        "on target": (case(), True, 1),
        "off at the step before the recovery point": (
            case(lambda x, th: off(x, th, last + 49, speed=1.01)), True, 50),
        "off at the recovery point": (case(lambda x, th: off(x, th, last + 50, speed=1.01)), False, -1),
        "off at the last held step": (case(lambda x, th: off(x, th, n - 1, pitch=-1.01)), False, -1),
        "just inside at the last held step": (
            case(lambda x, th: off(x, th, n - 1, speed=-0.99, pitch=0.99)), True, 1),
        "pitch just out in the middle": (case(lambda x, th: off(x, th, last + 300, pitch=1.01)), False, -1),
        "speed just out in the middle": (case(lambda x, th: off(x, th, last + 300, speed=-1.01)), False, -1),
        "one step short": (case(length=n - 1, status="stopped"), False, -1),
        "a fall after the last held step": (case(status="fall"), False, -1),
    }
    for name, ((x, th, valid, status), want, steps_to) in cases.items():
        assert recovered_by_definition(x, th, valid, status, last) == want, name
        bench, tuner = both_judges(spec, x, th, valid, status)
        assert bench == tuner == (want, steps_to), name


def test_recovered_agrees_on_random_runs_and_the_stop_rule_never_stops_a_recovery():
    import numpy as np
    rng = np.random.default_rng(13)
    spec = R.Spec("vp_b", SPEED, "single", 0.3, 4)
    stop = R.off_target([spec], SPEED, {"mean_theta_step": THETA})
    seen = set()
    for k in range(300):
        n = spec.n_steps - (rng.integers(0, 3) if k % 4 == 0 else 0)
        x, th = [SPEED] * n, [THETA] * n
        # a few steps off by 0.9-1.1 of a bound, mostly near the recovery point and the end
        for i in rng.choice(np.r_[np.arange(40, 70), np.arange(n - 20, n)], rng.integers(0, 3)):
            off(x, th, int(i), **{("speed", "pitch")[k % 2]: float(rng.uniform(-1.1, 1.1))})
        status = "fall" if k % 9 == 0 else "completed" if n == spec.n_steps else "stopped"
        valid = [True] * n
        want = recovered_by_definition(x, th, valid, status, spec.last_change)
        bench, tuner = both_judges(spec, x, th, valid, status)
        assert bench[0] == tuner[0] == want and bench == tuner, k
        seen.add(want)
        rows = np.c_[x, th, valid]
        stopped = any(stop(0, rows[:i + 1]) for i in range(n))
        assert not (stopped and want), k            # a stopped run could not have recovered
    assert seen == {True, False}


def test_the_stop_rule_decides_as_the_error_it_stands_for():
    """distribution._Stop (the benchmark's and the tuner's stop rule) computes the latest
    step's error in Python floats: it must stop exactly where errors(...) > 1, NaN included
    (a NaN never stops), at and next to the bounds too."""
    import numpy as np
    from tslip_vp.gait.cases import PITCH_TOL, SPEED_TOL
    from tslip_vp.gait.distribution import _Stop, errors
    rng = np.random.default_rng(7)
    stop = _Stop([0], SPEED, THETA, 0)
    def around(a):           # a and its 2 neighbouring floats on each side
        lo = [np.nextafter(a, -np.inf)]
        hi = [np.nextafter(a, np.inf)]
        return [np.nextafter(lo[0], -np.inf), lo[0], a, hi[0], np.nextafter(hi[0], np.inf)]
    xs = [v for s in (-1, 1) for v in around(SPEED + s * SPEED * SPEED_TOL)]
    xs += list(SPEED + 0.05 * rng.normal(size=40)) + [np.nan]
    ths = [v for s in (-1, 1) for v in around(THETA + s * PITCH_TOL)]
    ths += list(THETA + 0.03 * rng.normal(size=40)) + [np.nan]
    decided = set()
    for x in xs:
        for th in ths:
            want = bool(errors(x, th, SPEED, THETA) > 1.0)
            assert stop(0, np.array([[x, th, 1.0]])) == want, (x, th)
            decided.add(want)
    assert decided == {True, False}
