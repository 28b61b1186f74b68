"""Bag -> per-step table (CSV), paper-style PNG figures and the GIF, from an in-process
engine run written as the node suite would record it (real messages, real bag)."""
import csv
import io

import pytest
from PIL import Image

import record_harness as H

from tslip_vp.analysis.bagtable import load_run, step_results, write_table  # noqa: E402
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


def test_report_writes_readable_figures_and_the_gif(run_bag, tmp_path):
    bag, sc, results, summary = run_bag
    out = io.StringIO()
    report = make_report(bag, tmp_path / "rep", gif=True, out=out)
    text = out.getvalue()
    assert report["csv"].read_text() == open(tmp_path / "rep" / "steps.csv").read()
    assert "apex y[m]" in text and f"{summary.status} after {summary.steps} steps" in text
    names = sorted(p.stem for p in report["figures"])
    assert names == sorted(FIGURES)
    for p in report["figures"]:
        with Image.open(p) as im:
            assert im.format == "PNG" and im.width >= 900 and im.height >= 700
            small = im.convert("RGB").resize((64, 64))
            assert len(small.getcolors(64 * 64)) > 20                          # not blank
    with Image.open(report["gif"]) as gif:
        assert gif.format == "GIF" and gif.n_frames >= 40 and gif.width >= 500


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
