"""The per-step table: printed to a terminal, written as CSV or Markdown."""
from __future__ import annotations

import csv
import math
from typing import Iterable, List, TextIO

from ..core.layout import REASON_NAMES
from ..core.metrics import FIELDS, StepResult

# (header, field, format) of the terminal table; angles shown in degrees
COLUMNS = [
    ("step", "step", "{:>4d}"),
    ("apex y[m]", "apex_height", "{:>9.4f}"),
    ("xdot[m/s]", "apex_x_dot", "{:>9.4f}"),
    ("theta[deg]", "apex_theta", "deg"),
    ("theta_td[deg]", "theta_td", "deg"),
    ("r_vp[m]", "r_vp", "{:>7.3f}"),
    ("th_vp[deg]", "theta_vp", "deg"),
    ("duty", "duty_factor", "{:>6.3f}"),
    ("GRFy[BW]", "peak_grf_y_bw", "{:>8.3f}"),
    ("W_dp[J]", "work_damper", "{:>8.1f}"),
    ("W_hip[J]", "_w_hip", "{:>8.1f}"),
    ("E[J]", "energy", "{:>9.1f}"),
    ("take-off", "takeoff_reason", "reason"),
]


def _cell(r: StepResult, field: str, fmt: str, width: int) -> str:
    if field == "_w_hip":
        v = r.work_hip_pos + r.work_hip_neg
    else:
        v = getattr(r, field)
    if fmt == "deg":
        return f"{math.degrees(v):>{width}.2f}"
    if fmt == "reason":
        txt = REASON_NAMES.get(int(v), str(v)) if r.valid else "INVALID"
        return f"{txt:>{width}s}"
    return fmt.format(v).rjust(width)


def header() -> str:
    return "  ".join(h.rjust(max(len(h), 6)) for h, _, _ in COLUMNS)


def row(r: StepResult) -> str:
    return "  ".join(_cell(r, f, fmt, max(len(h), 6)) for h, f, fmt in COLUMNS)


def print_table(results: Iterable[StepResult], out: TextIO, every: int = 1) -> List[StepResult]:
    """Print rows as results stream in (every n-th row, and always invalid ones)."""
    kept = []
    out.write(header() + "\n")
    for r in results:
        kept.append(r)
        if r.step % every == 0 or not r.valid:
            out.write(row(r) + "\n")
            out.flush()
    return kept


# the CSV's column units ("[1]": a ratio or a count; step, valid, takeoff_reason carry none)
UNITS = {"t_apex": "s", "step_time": "s", "step_length": "m", "stance_time": "s",
         "stance_start_pct": "%", "stance_end_pct": "%", "duty_factor": "1",
         "apex_x": "m", "apex_y": "m", "apex_height": "m", "apex_x_dot": "m/s",
         "apex_theta": "rad", "apex_theta_dot": "rad/s", "theta_td": "rad", "r_vp": "m",
         "theta_vp": "rad", "mean_theta_step": "rad", "mean_theta_stance": "rad",
         "peak_grf_y_bw": "BW", "peak_grf_x_bw": "BW", "min_grf_x_bw": "BW",
         "mean_grf_y_bw": "BW", "impulse_y": "N s", "impulse_braking": "N s",
         "impulse_propulsive": "N s", "work_spring_pos": "J", "work_spring_neg": "J",
         "work_damper": "J", "work_hip_pos": "J", "work_hip_neg": "J", "energy": "J",
         "ground_height": "m", "leg_damping": "N s/m^2"}


def csv_column(field: str) -> str:
    """The CSV header of a StepResult field: 'apex_x_dot [m/s]'."""
    return f"{field} [{UNITS[field]}]" if field in UNITS else field


def csv_field(column: str) -> str:
    """The StepResult field of a CSV header (inverse of csv_column)."""
    return column.split(" [", 1)[0]


def write_csv(results: Iterable[StepResult], path) -> None:
    with CsvRows(path) as rows:
        for r in results:
            rows.write(r)


class CsvRows:
    """The per-step CSV written row by row as the steps come (flushed: a crash keeps them)."""

    def __init__(self, path):
        self._f = open(path, "w", newline="")
        self._w = csv.writer(self._f)
        self._w.writerow([csv_column(f) for f in FIELDS])

    def write(self, r: StepResult):
        d = r.as_dict()
        self._w.writerow([d[f] for f in FIELDS])
        self._f.flush()

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
