"""Bag -> per-step table (CSV), paper-style PNG figures and the GIF, from an in-process
engine run written as the node suite would record it (real messages, real bag). The figures
are checked by what they plot: the artists' arrays against the step results and the recorded
states, whatever the style."""
import csv
import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import record_harness as H

from tslip_vp.analysis.bagtable import TOUCHDOWN_EV, load_run, step_results, write_table  # noqa: E402
from tslip_vp.analysis.figures import FIGURES, ground_changes, stance_curves  # noqa: E402
from tslip_vp.analysis.report import make_report  # noqa: E402
from tslip_vp.analysis.table import csv_field, write_csv  # noqa: E402
from tslip_vp.core.engine import Engine  # noqa: E402
from tslip_vp.core.metrics import FIELDS  # noqa: E402
from tslip_vp.ros.engine_bag import record_engine  # noqa: E402

I_SD = 3


@pytest.fixture(scope="module")
def run_bag(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("figures")
    sc = H.short_scenario(n_steps=8, kind="step_down", step_height=-0.2, i_sd=I_SD)
    summary, counts = record_engine(sc, tmp / "run", namespace="/sim")
    return tmp / "run", sc, Engine(sc).run(), summary


def test_step_table_from_the_bag_equals_the_engine(run_bag, tmp_path):
    bag, sc, results, _ = run_bag
    rows = step_results(bag)
    assert [r.as_dict() for r in rows] == [r.as_dict() for r in results]   # every float
    write_csv(results, tmp_path / "engine.csv")
    write_table(bag, tmp_path / "bag.csv")
    assert (tmp_path / "bag.csv").read_text() == (tmp_path / "engine.csv").read_text()
    with open(tmp_path / "bag.csv") as f:
        table = list(csv.DictReader(f))
    assert [csv_field(c) for c in table[0]] == FIELDS and len(table) == sc.n_steps
    units = dict(zip(FIELDS, table[0]))
    assert units["apex_x_dot"] == "apex_x_dot [m/s]" and units["energy"] == "energy [J]"
    assert all("[" in c for f, c in units.items() if f not in ("step", "valid", "takeoff_reason"))


@pytest.fixture(scope="module")
def report(run_bag, tmp_path_factory):
    """make_report of the bag (with the GIF), keeping each figure object as it is saved."""
    import matplotlib.figure
    bag, *_ = run_bag
    figs, save = {}, matplotlib.figure.Figure.savefig
    out = io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(matplotlib.figure.Figure, "savefig", lambda fig, path, **kw: (
            figs.setdefault(Path(path).stem, fig), save(fig, path, **kw))[1])
        rep = make_report(bag, tmp_path_factory.mktemp("rep"), gif=True, out=out)
    return rep, figs, out.getvalue(), load_run(bag)


def series(fig):
    """Every data series a figure draws, whatever its style: (x, y) of each line (markers
    included) and of each group of bars (x at the bar's centre, y its height)."""
    out = []
    for ax in fig.axes:
        out += [(np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float))
                for ln in ax.lines]
        out += [(np.array([p.get_x() + p.get_width() / 2 for p in c]),
                 np.array([p.get_height() for p in c])) for c in ax.containers]
    return out


def draws(fig, x, y, x_atol=0.0):
    """The figure has a series of exactly these values (at these x, within x_atol: bars side
    by side sit off the step's number)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    return any(len(sx) == len(x) and np.allclose(sy, y, rtol=1e-12, atol=0)
               and np.allclose(sx, x, rtol=0, atol=x_atol + 1e-12) for sx, sy in series(fig))


def test_report_writes_the_table_and_every_figure(run_bag, report):
    bag, sc, results, summary = run_bag
    rep, figs, text, _ = report
    assert rep["csv"].read_text() == (rep["dir"] / "steps.csv").read_text()
    assert "apex y[m]" in text and f"{summary.status} after {summary.steps} steps" in text
    assert sorted(p.stem for p in rep["figures"]) == sorted(FIGURES) == sorted(figs)
    for p in rep["figures"]:
        with Image.open(p) as im:
            assert im.format == "PNG" and im.width >= 900 and im.height >= 700
    with Image.open(rep["gif"]) as gif:
        assert gif.format == "GIF" and gif.n_frames >= 40 and gif.width >= 500


def test_per_step_figures_plot_the_engines_step_results(run_bag, report):
    bag, sc, results, _ = run_bag
    _, figs, _, _ = report
    steps = [r.step for r in results]
    col = lambda f: np.array([getattr(r, f) for r in results])   # noqa: E731
    # apex states over the steps
    assert draws(figs["apex"], steps, col("apex_x_dot"))
    assert draws(figs["apex"], steps, col("apex_height"))
    assert draws(figs["apex"], steps, np.degrees(col("apex_theta")))
    # work per step of the spring, the damper and the hip (positive, negative, net)
    for f in ("work_spring_pos", "work_spring_neg", "work_damper", "work_hip_pos", "work_hip_neg"):
        assert draws(figs["work"], steps, col(f), x_atol=0.5), f
    assert draws(figs["work"], steps, col("work_spring_pos") + col("work_spring_neg"), 0.5)
    assert draws(figs["work"], steps, col("work_hip_pos") + col("work_hip_neg"), 0.5)
    # the VP and the touch-down angle commanded for each step
    assert draws(figs["vp"], steps, col("r_vp"))
    assert draws(figs["vp"], steps, np.degrees(col("theta_vp")))
    assert draws(figs["vp"], steps, np.degrees(col("theta_td")))


def test_grf_and_com_path_figures_plot_the_recorded_states(run_bag, report):
    bag, sc, results, _ = run_bag
    _, figs, _, run = report
    bw = sc.model.m * sc.model.g
    st = run.states
    # one curve per stance over 0..100 % of it, in body weights: the ticks in stance between
    # the touch-down and the take-off events
    for s in range(sc.n_steps):
        m = (st["step"] == s) & (st["phase"] > 0.5)
        for grf in ("grf_y", "grf_x"):
            want = st[grf][m] / bw
            got = [(x, y) for x, y in series(figs["grf"]) if len(y) == len(want) + 2
                   and np.allclose(y[1:-1], want, rtol=1e-12, atol=0)]
            assert len(got) == 1, (s, grf)
            x, y = got[0]
            assert x[0] == 0.0 and abs(x[-1] - 100.0) < 1e-9 and np.all(np.diff(x) > 0)
    assert max(max(y) for x, y in series(figs["grf"])[:sc.n_steps]) == pytest.approx(
        max(r.peak_grf_y_bw for r in results), rel=0.02)                 # sampled vs substeps
    # the CoM path of the whole run, the apexes, the touch-down foot points near the step
    assert draws(figs["com_path"], st["x"], st["y"])
    assert draws(figs["com_path"], [r.apex_x for r in results], [r.apex_y for r in results])
    td = [(e.foot_x, e.foot_y) for e in run.events if e.type == TOUCHDOWN_EV]
    feet = [(x, y) for x, y in series(figs["com_path"]) if len(x) >= 4
            and all(any(p == q for q in td) for p in zip(x, y))]
    assert feet and np.any(np.abs(feet[0][1] + 0.2) < 1e-9), "no touch-down on the lower ground"


def test_run_data_sees_the_step_down_and_normalised_stances(run_bag):
    bag, sc, results, _ = run_bag
    run = load_run(bag)
    assert run.namespace == "/sim" and run.body_weight == sc.model.m * sc.model.g
    assert ground_changes(run) == [(I_SD, -0.2, -0.2)]
    curves = stance_curves(run)
    assert set(curves) >= set(range(sc.n_steps))
    for s, (pct, fx, fy, complete) in curves.items():
        assert complete and pct[0] == 0.0 and abs(pct[-1] - 100.0) < 1e-9
        peak = max(fy)
        assert abs(peak - results[s].peak_grf_y_bw) < 0.02 * peak    # sampled vs substep peak
    ticks = run.states["tick"]
    assert (ticks == range(len(ticks))).all()        # a state every tick, none missing


GROUND = (200, 184, 154)       # figures._RGB["ground"], drawn without dithering


def _com_pixel(rgb):
    """(row, column) of the CoM disc: the only pure-black pixels of a frame."""
    import numpy as np
    rows, cols = np.nonzero((rgb == 0).all(axis=2))
    assert len(rows), "no CoM drawn"
    return int(np.median(rows)), int(np.median(cols))


def test_gif_draws_the_ground_in_every_frame_at_a_fixed_rate_from_the_first_command(
        run_bag, tmp_path):
    import numpy as np
    from tslip_vp.analysis.figures import GIF_AROUND, GIF_FPS, GIF_SPEED, gif_frame_times, \
        write_gif
    bag, sc, results, _ = run_bag
    run = load_run(bag)
    path = write_gif(run, tmp_path / "run.gif")
    times = gif_frame_times(run)
    with Image.open(path) as gif:
        assert gif.n_frames == len(times) and gif.info["duration"] == round(1000 / GIF_FPS)
        assert f"slow motion {1 / GIF_SPEED:g}x" in gif.info["comment"].decode()
        for j in range(gif.n_frames):
            gif.seek(j)
            rgb = np.asarray(gif.convert("RGB"))
            r, c = _com_pixel(rgb)
            below = rgb[r:, c]
            assert (below == GROUND).all(axis=1).any(), f"frame {j}: no ground below the CoM"
    # a fixed simulation-time step; the first frame carries the first command; the default
    # window: from GIF_AROUND[0] steps before the step-down to GIF_AROUND[1] after it
    assert np.allclose(np.diff(times), GIF_SPEED / GIF_FPS)
    st = run.states
    first = st["t"][st["tick"] > run.commands[0]["tick"]][0]
    step_at = st["step"][np.minimum(np.searchsorted(st["t"], times - 1e-9), len(st["t"]) - 1)]
    assert step_at[0] == I_SD - GIF_AROUND[0] and step_at[-1] == I_SD + GIF_AROUND[1]
    every = gif_frame_times(run, whole=True)
    assert every[0] == first and st["leg_angle"][st["t"] == first][0] == sc.controller.theta_td
    assert every[-1] > st["t"][-1] - GIF_SPEED / GIF_FPS
    assert np.allclose(np.diff(every), GIF_SPEED / GIF_FPS)
