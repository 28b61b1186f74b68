"""Paper-style figures of the reproduction sweeps (PNG, matplotlib Agg).

The figure functions take the step index of the drop (i_sd, gait.cases.I_SD, which
figure_jobs passes) rather than importing gait/: a process that only draws (the CLI's
figure process) then loads matplotlib, not the kernel. Matplotlib is imported when the
first figure is drawn (`_plt`): a process that only makes the jobs does not load it."""
from __future__ import annotations

import functools
import io
import math
from pathlib import Path
from typing import Dict, List

import numpy as np


@functools.lru_cache(maxsize=1)
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt

SPEED_COLORS = {2.0: "#1b9e77", 3.0: "#d95f02", 4.0: "#7570b3", 5.0: "#e7298a"}
HEIGHT_COLORS = {10: "#fdcc8a", 20: "#fc8d59", 30: "#e34a33", 40: "#b30000"}
VP_COLORS = {"vp_a": "#2166ac", "vp_b": "#b2182b"}


RECOVERY_STEPS = 120     # the recovery figures: steps after the step-down
WORK_STEPS = 30          # the work figure: steps from step 0 to this many after the step-down

# subplot margins per figure: what tight_layout gives for them, a little wider (tight_layout
# measured every tick label again and took half of the drawing time)
_MARGINS = {
    "recovery": dict(left=0.05, right=0.985, bottom=0.095, top=0.885, wspace=0.2, hspace=0.12),
    "step_down_work": dict(left=0.075, right=0.985, bottom=0.095, top=0.88, wspace=0.21,
                           hspace=0.11),
    "row": dict(left=0.055, right=0.99, bottom=0.15, top=0.9, wspace=0.27),
    "row_titled": dict(left=0.055, right=0.99, bottom=0.15, top=0.815, wspace=0.27),
}


def _save(fig, path: Path, margins: str):
    fig.subplots_adjust(**_MARGINS[margins])
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


def duty_and_damping(rows: List[dict], out: Path, paper) -> List[Path]:
    fig, ax = _plt().subplots(1, 3, figsize=(13, 3.8))
    for vp in ("vp_a", "vp_b"):
        lv = sorted([r for r in rows if r["kind"] == "step_down" and r["vp"] == vp
                     and r["height_cm"] == 10 and "duty_factor" in r], key=lambda r: r["speed"])
        if lv:
            ax[0].plot([r["speed"] for r in lv], [100 * r["duty_factor"] for r in lv], "o-",
                       color=VP_COLORS[vp], label=f"{vp.upper()} (ours)")
        a, b = paper["level_duty"][vp]
        ax[0].plot([2, 5], [100 * a, 100 * b], "--", color=VP_COLORS[vp], alpha=0.6,
                   label=f"{vp.upper()} (paper)")
    ax[0].set(xlabel="speed [m/s]", ylabel="duty factor [%]", title="level duty factor")
    ax[0].legend(fontsize=8)
    for h in (10, 20, 30, 40):
        dh = sorted([r for r in rows if r["kind"] == "downhill" and r["height_cm"] == h
                     and "duty_factor" in r], key=lambda r: r["speed"])
        if dh:
            ax[1].plot([r["speed"] for r in dh], [100 * r["duty_factor"] for r in dh], "o-",
                       color=HEIGHT_COLORS[h], label=f"-{h} cm/step")
            ax[2].plot([r["speed"] for r in dh], [r["c"] for r in dh], "o-",
                       color=HEIGHT_COLORS[h], label=f"-{h} cm/step")
    lv = sorted([r for r in rows if r["kind"] == "step_down" and r["vp"] == "vp_b"
                 and r["height_cm"] == 10 and "c" in r], key=lambda r: r["speed"])
    if lv:
        ax[2].plot([r["speed"] for r in lv], [r["c"] for r in lv], "o-", color="gray", label="level")
    lo, hi = paper["downhill_duty"]
    ax[1].axhspan(100 * lo, 100 * hi, color="green", alpha=0.1, label="paper's range")
    ax[1].set(xlabel="speed [m/s]", ylabel="duty factor [%]", title="downhill duty factor (VP_B)")
    ax[1].legend(fontsize=8)
    ax[2].set(xlabel="speed [m/s]", ylabel="c [N s/m$^2$]", title="leg damping (VP_B)")
    ax[2].legend(fontsize=8)
    return [_save(fig, out / "duty_factor_damping.png", "row")]


def recovery(runs: Dict[str, dict], out: Path, i_sd: int, vps=("vp_a", "vp_b")) -> List[Path]:
    """Apex speed and mean trunk pitch over the steps after each step-down (the drop at
    step i_sd); RECOVERY_STEPS of them."""
    paths = []
    for vp in vps:
        fig, ax = _plt().subplots(2, 4, figsize=(15, 6), sharex=True)
        for j, v in enumerate((2.0, 3.0, 4.0, 5.0)):
            for h in (10, 20, 30, 40):
                run = runs.get(f"sd_{vp}_{v:.0f}ms_{h}cm")
                if not run or "steps" not in run:
                    continue
                st = run["steps"]
                k = np.array([s["step"] for s in st]) - i_sd
                sel = k <= RECOVERY_STEPS
                xd = np.array([s["apex_x_dot"] for s in st])
                th = np.degrees([s["mean_theta_step"] for s in st])
                ax[0, j].plot(k[sel], xd[sel], color=HEIGHT_COLORS[h], label=f"-{h} cm")
                ax[1, j].plot(k[sel], th[sel], color=HEIGHT_COLORS[h], label=f"-{h} cm")
            ax[0, j].axhspan(0.99 * v, 1.01 * v, color="green", alpha=0.1)
            ax[0, j].set_title(f"{vp.upper()}  {v:.0f} m/s")
            ax[1, j].set_xlabel("steps after the step-down")
            ax[0, j].axvline(50, color="gray", lw=0.8, ls=":")
            ax[1, j].axvline(50, color="gray", lw=0.8, ls=":")
        ax[0, 0].set_ylabel("apex speed [m/s]")
        ax[1, 0].set_ylabel("mean trunk pitch [deg]")
        ax[0, 0].legend(fontsize=8)
        fig.suptitle(f"Recovery after a single step-down ({vp.upper()}); green: 1 % band, "
                     f"dotted: the 50-step mark")
        paths.append(_save(fig, out / f"recovery_{vp}.png", "recovery"))
    return paths


def step_down_work(runs: Dict[str, dict], out: Path, i_sd: int, speed: float = 5.0) -> List[Path]:
    """Spring, damper and hip work per step around the step-down (paper Fig. 'work'), up
    to WORK_STEPS after it (the drop at step i_sd)."""
    fig, ax = _plt().subplots(2, 3, figsize=(13, 6), sharex=True)
    for i, vp in enumerate(("vp_a", "vp_b")):
        for h in (10, 20, 30, 40):
            run = runs.get(f"sd_{vp}_{speed:.0f}ms_{h}cm")
            if not run or "steps" not in run:
                continue
            st = run["steps"][: i_sd + WORK_STEPS]
            k = np.array([s["step"] for s in st]) - i_sd
            spring = [s["work_spring_pos"] for s in st]
            damper = [s["work_damper"] for s in st]
            hip = [s["work_hip_pos"] + s["work_hip_neg"] for s in st]
            for a, y in zip(ax[i], (spring, damper, hip)):
                a.plot(k, y, "o-", ms=3, color=HEIGHT_COLORS[h], label=f"-{h} cm")
        ax[i, 0].set_ylabel(f"{vp.upper()}\nwork per step [J]")
    for a, t in zip(ax[0], ("leg spring (stored)", "leg damper (net)", "hip (net)")):
        a.set_title(t)
    for a in ax[1]:
        a.set_xlabel("step (0 = the step-down)")
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(f"Work per step around the step-down at {speed:.0f} m/s")
    return [_save(fig, out / "step_down_work_5ms.png", "step_down_work")]


def downhill(rows: List[dict], out: Path, paper) -> List[Path]:
    fig, ax = _plt().subplots(1, 3, figsize=(13, 3.8))
    for v in (2.0, 3.0, 4.0, 5.0):
        dh = sorted([r for r in rows if r["kind"] == "downhill" and r["speed"] == v
                     and "peak_grf_y_bw" in r], key=lambda r: r["height_cm"])
        if not dh:
            continue
        h = [r["height_cm"] for r in dh]
        ax[0].plot(h, [r["peak_grf_y_bw"] for r in dh], "o-", color=SPEED_COLORS[v], label=f"{v:.0f} m/s")
        ax[1].plot(h, [r["peak_brake_bw"] for r in dh], "v-", color=SPEED_COLORS[v])
        ax[1].plot(h, [r["peak_prop_bw"] for r in dh], "^-", color=SPEED_COLORS[v])
        ax[2].plot(h, [r["net_leg_work_J"] for r in dh], "o-", color=SPEED_COLORS[v])
        ax[2].plot(h, [r["net_hip_work_J"] for r in dh], "s--", color=SPEED_COLORS[v])
    hh = np.array([10, 20, 30, 40])
    ax[2].plot(hh, -80 * 9.81 * hh / 100, "k-", lw=2, alpha=0.5, label="$-\\Delta E_P$")
    ax[0].axhline(paper["downhill_peak_grf_max"], color="green", ls="--", label="paper max 5.4 BW")
    ax[0].set(xlabel="drop per step [cm]", ylabel="peak vertical GRF [BW]", title="peak vertical GRF")
    ax[1].set(xlabel="drop per step [cm]", ylabel="GRF$_x$ [BW]",
              title="peak braking (v) / propulsive (^)")
    ax[2].set(xlabel="drop per step [cm]", ylabel="net work per step [J]",
              title="leg (o) and hip (s) vs potential energy")
    ax[0].legend(fontsize=8)
    ax[2].legend(fontsize=8)
    fig.suptitle("Downhill running with VP_B, at the periodic gait reached")
    return [_save(fig, out / "downhill.png", "row_titled")]


def figure_jobs(rows: List[dict], runs: Dict[str, dict], out: Path, paper) -> List[tuple]:
    """The figures as independent jobs (for `draw`, e.g. on a process pool), each with
    only the runs it plots, and of those only the steps it plots; the largest first."""
    from ..gait.cases import I_SD
    out.mkdir(parents=True, exist_ok=True)

    def sd(n, vp=None, speed=None):
        return {k: {"steps": r["steps"][:I_SD + n]} for k, r in runs.items()
                if k.startswith("sd_") and "steps" in r
                and (vp is None or k.startswith(f"sd_{vp}_"))
                and (speed is None or f"_{speed:.0f}ms_" in k)}
    n = RECOVERY_STEPS + 1
    return [(recovery, sd(n, "vp_a"), out, I_SD, ("vp_a",)),
            (recovery, sd(n, "vp_b"), out, I_SD, ("vp_b",)),
            (duty_and_damping, rows, out, paper),
            (step_down_work, sd(WORK_STEPS, speed=5.0), out, I_SD, 5.0),
            (downhill, rows, out, paper)]


def figure_cases(names) -> List[List[str]]:
    """The cases each job of figure_jobs plots, of `names` (in the jobs' order): a job can
    be drawn once their runs are done."""
    sd = [n for n in names if n.startswith("sd_")]
    return [[n for n in sd if n.startswith("sd_vp_a_")], [n for n in sd if n.startswith("sd_vp_b_")],
            list(names), [n for n in sd if "_5ms_" in n], list(names)]


def warm_up():
    """Draw a small figure with the fonts and the mathtext the figures use, to memory:
    matplotlib's first text layout and mathtext parse happen here (a figure process does
    this while the runs start), not in the first figure. Changes no figure (caches only)."""
    fig, ax = _plt().subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1], "o-", label="$-\\Delta E_P$")
    ax.set(xlabel="c [N s/m$^2$]", title="t")
    ax.legend(fontsize=8)
    fig.savefig(io.BytesIO(), dpi=110, format="png")
    _plt().close(fig)


def draw(job: tuple) -> List[Path]:
    fn, *args = job
    return fn(*args)


def all_figures(rows: List[dict], runs: Dict[str, dict], out: Path, paper) -> List[Path]:
    return [p for job in figure_jobs(rows, runs, out, paper) for p in draw(job)]
