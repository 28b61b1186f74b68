"""Figures of a recorded run in the paper's style (PNG) and an animation (GIF).

    from tslip_vp.analysis.bagtable import load_run
    from tslip_vp.analysis.figures import write_figures, write_gif
    run = load_run("runs/sim1")
    write_figures(run, "runs/sim1_report")      # -> list of PNG paths
    write_gif(run, "runs/sim1_report/run.gif")

Figures (each names its units; the ground change, e.g. the step-down, is marked):
- com_path.png: the CoM path over the terrain, with the trunk (and the stance
  leg) drawn at intervals, near the ground change; below, the whole run.
- grf.png: vertical and horizontal GRF in body weights over normalised stance
  time, one curve per step, coloured by step.
- apex.png: apex forward speed, apex height above the ground and apex trunk
  pitch over the steps: the recovery after the ground change.
- work.png: leg-spring, leg-damper and hip work per step.
- vp.png: VP radius and angle (and the touch-down leg angle) per step.
The per-step figures of a long run (more than LONG_RUN steps) have two columns: a zoom on
the ground change and its recovery, and the whole run drawn as lines.
Matplotlib runs headless (Agg).

The GIF (write_gif) shows the robot at a fixed simulation-time rate (the slow-motion factor
is written in every frame and in the GIF's comment), from the first state that carries the
controller's first command; by default it covers the ground change from GIF_AROUND[0] steps
before to GIF_AROUND[1] steps after it, whole=True the whole run.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional

import numpy as np

from .bagtable import TAKEOFF_EV, TOUCHDOWN_EV, RunData

HEAD = 0.4          # trunk drawn from the hip to this far above the CoM [m]
DPI = 150
LONG_RUN = 40       # steps: beyond, the per-step figures add a zoom on the ground change
ZOOM = (3, 30)      # the zoom: from 3 steps before the ground change to 30 after it
GIF_FPS = 25.0      # frames per second of the GIF (a GIF frame lasts a multiple of 10 ms)
GIF_SPEED = 0.25    # simulation seconds per second of GIF: 0.25 is 4x slow motion
GIF_AROUND = (2, 4)  # steps before / after the first ground change the GIF covers
GIF_MAX_FRAMES = 6000


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9,
                         "legend.fontsize": 8, "axes.grid": True, "grid.alpha": 0.3,
                         "figure.dpi": DPI, "savefig.dpi": DPI, "axes.spines.top": False,
                         "axes.spines.right": False})
    return plt


# -- what the figures share ---------------------------------------------------------------
def ground_changes(run: RunData):
    """[(step, new ground height, change)] where the ground under the robot changes."""
    out = []
    if run.steps:
        g = [(r.step, r.ground_height) for r in run.steps]
    elif run.has_states:
        s, gh = run.states["step"], run.states["ground_height"]
        idx = np.r_[0, np.nonzero(np.diff(s))[0] + 1]
        g = [(int(s[i]), float(gh[i])) for i in idx]
    else:
        return out
    for (s0, g0), (s1, g1) in zip(g, g[1:]):
        if abs(g1 - g0) > 1e-9:
            out.append((s1, g1, g1 - g0))
    return out


def _change_label(changes) -> str:
    if not changes:
        return ""
    s, _, dh = changes[0]
    if len(changes) == 1:
        word = "step-down" if dh < 0 else "step-up"
        return f"{word} {abs(dh) * 100:.0f} cm at step {s}"
    return f"ground changes from step {s} ({len(changes)} changes)"


def _mark_changes(ax, changes, label=True):
    """Vertical line between the last step on the old ground and the first on the new."""
    for j, (s, _, dh) in enumerate(changes[:1] if len(changes) > 8 else changes):
        ax.axvline(s - 0.5, color="tab:red", ls="--", lw=1.0,
                   label=_change_label(changes) if (label and j == 0) else None)


def _title(run: RunData) -> str:
    name = Path(run.bag.directory or run.bag.path).name
    st = run.status or {}
    end = ""
    if st.get("status"):
        end = f" — {st['status']}" + (f" ({st['reason']})" if st.get("reason") else "")
        end += f" after {st.get('steps', len(run.steps))} steps"
    rec = " [recovered from a cut-short bag]" if run.bag.recovered else ""
    return f"{name}{end}{rec}"


def _steps_axis(ax, steps):
    ax.set_xlabel("step i")
    if len(steps):
        ax.set_xlim(min(steps) - 0.7, max(steps) + 0.7)
        from matplotlib.ticker import MaxNLocator
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def _zoom_range(run: RunData):
    """(first, last) step of the zoom on the ground change, or None for a short run."""
    steps = [r.step for r in run.steps]
    if len(steps) <= LONG_RUN:
        return None
    changes = ground_changes(run)
    s_c = changes[0][0] if changes else steps[0] + ZOOM[0]
    return max(steps[0], s_c - ZOOM[0]), min(steps[-1], s_c + ZOOM[1])


def _step_columns(plt, run: RunData, nrows: int, height: float):
    """(fig, [[ax per column] per row], [(step mask, title, is_zoom) per column]): one
    column for a short run; for a long run a zoom on the ground change, then the whole run."""
    s = np.array([r.step for r in run.steps])
    zoom = _zoom_range(run)
    cols = [(np.ones(len(s), bool), None, False)]
    if zoom is not None:
        cols = [((s >= zoom[0]) & (s <= zoom[1]), f"steps {zoom[0]} to {zoom[1]}: the ground "
                 "change and the recovery", True),
                (np.ones(len(s), bool), f"whole run: {len(s)} steps", False)]
    fig, axes = plt.subplots(nrows, len(cols), figsize=(7.2 if len(cols) == 1 else 12.0, height),
                             sharex="col", squeeze=False,
                             gridspec_kw={"width_ratios": [1] * len(cols)})
    for j, (_, title, _) in enumerate(cols):
        if title:
            axes[0][j].set_title(title, fontsize=9)
    return fig, axes, cols


def _line_style(mask, zoom: bool) -> dict:
    """Markers where the steps can be told apart, lines alone over hundreds of steps."""
    return dict(marker="o", ms=3.5, lw=1.2) if zoom or int(np.sum(mask)) <= 60 else \
        dict(marker=None, lw=0.9)


def _nice_stride(n: int, labels: int = 12) -> int:
    """The smallest of 1, 2, 5, 10, 20, 50, ... giving at most `labels` labels over n."""
    k = 1
    while n / k > labels:
        for f in (2, 2.5, 2):
            k = int(k * f)
            if n / k <= labels:
                break
    return k


def _hip(st, i):
    return (st["foot_x"][i] - st["leg_length"][i] * np.cos(st["leg_angle"][i]),
            st["foot_y"][i] + st["leg_length"][i] * np.sin(st["leg_angle"][i]))


def _ground_polyline(run: RunData):
    """x, ground height as a step function of x (the ground changes at the apex)."""
    st = run.states
    x, g = st["x"], st["ground_height"]
    idx = np.r_[0, np.nonzero(np.diff(g))[0] + 1]
    xs, gs = [], []
    for j, i in enumerate(idx):
        x_end = x[idx[j + 1]] if j + 1 < len(idx) else x[-1]
        xs += [x[i], x_end]
        gs += [g[i], g[i]]
    return np.asarray(xs), np.asarray(gs)


def _draw_ground(ax, xs, gs, depth=0.25):
    lo = float(np.min(gs)) - depth
    ax.fill_between(xs, gs, lo, color="#c8b89a", alpha=0.8, lw=0, zorder=0)
    ax.plot(xs, gs, color="#5b4a2f", lw=1.2, zorder=1)
    return lo


# -- 1: CoM path over the terrain ---------------------------------------------------------
def fig_com_path(run: RunData, path, trunk_dt: float = 0.05):
    plt = _plt()
    st = run.states
    t, x, y = st["t"], st["x"], st["y"]
    changes = ground_changes(run)
    apex = {r.step: r.apex_x for r in run.steps}
    # window: from the apex before the ground change to three steps after it
    s_c = changes[0][0] if changes else int(st["step"][0]) + 1
    s0, s1 = s_c - 1, s_c + 3
    x0 = apex.get(s0, x[0]) if s0 >= st["step"][0] else x[0]
    x1 = apex.get(s1, x[-1])
    win = (x >= x0) & (x <= x1)
    if win.sum() < 2:
        win = np.ones_like(x, dtype=bool)
        x0, x1 = x[0], x[-1]

    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8.0, 6.0), height_ratios=[1.3, 1])
    xs, gs = _ground_polyline(run)
    lo = _draw_ground(ax, xs, gs)
    ax.plot(x[win], y[win], color="k", lw=1.3, label="CoM path", zorder=3)
    # trunk (hip -> head) and, in stance, the leg at fixed intervals of simulation time
    labelled = set()

    def once(name):
        if name in labelled:
            return None
        labelled.add(name)
        return name

    step_i = max(1, int(round(trunk_dt / max(float(np.median(np.diff(t))), 1e-9))))
    for i in np.nonzero(win)[0][::step_i]:
        hx, hy = _hip(st, i)
        th = st["theta"][i]
        ax.plot([hx, x[i] + HEAD * math.cos(th)], [hy, y[i] + HEAD * math.sin(th)],
                color="tab:blue", lw=1.6, alpha=0.8, solid_capstyle="round", zorder=4,
                label=once("trunk (hip to head)"))
        if st["phase"][i] > 0.5:
            ax.plot([hx, st["foot_x"][i]], [hy, st["foot_y"][i]], color="tab:green", lw=0.8,
                    alpha=0.7, zorder=2, label=once("stance leg"))
    td = [e for e in run.events if e.type == TOUCHDOWN_EV and x0 <= e.foot_x <= x1]
    if td:
        ax.plot([e.foot_x for e in td], [e.foot_y for e in td], "^", color="tab:green", ms=6,
                label="touch-down foot point", zorder=5)
    ax_apex = [(r.apex_x, r.apex_y) for r in run.steps if x0 <= r.apex_x <= x1]
    if ax_apex:
        ax.plot(*zip(*ax_apex), "o", color="k", ms=3.5, mfc="white", zorder=5, label="apex")
    ax.set_aspect("equal")
    ax.set_xlim(x0 - 0.1, x1 + 0.1)
    ax.set_ylim(lo, max(float(np.max(y[win])) + HEAD + 0.15, float(np.max(gs)) + 0.5))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"CoM path, trunk every {trunk_dt * 1000:.0f} ms"
                 + (f" — {_change_label(changes)}" if changes else ""))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=5, framealpha=0.9,
              fontsize=7.5)

    # the whole run (not to scale)
    _draw_ground(ax2, xs, gs, depth=0.1)
    ax2.plot(x, y, color="k", lw=0.8, label="CoM")
    ax2.axvspan(x0, x1, color="tab:blue", alpha=0.08, label="window above")
    stride = _nice_stride(len(run.steps))
    for r in run.steps:
        if r.step % stride == 0:
            ax2.annotate(str(r.step), (r.apex_x, r.apex_y), textcoords="offset points",
                         xytext=(0, 4), ha="center", fontsize=7)
    ax2.plot([r.apex_x for r in run.steps], [r.apex_y for r in run.steps], ".", color="k", ms=3)
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("y [m]")
    ax2.set_title(f"whole run (not to scale; numbers: every {stride}th step, at its apex)"
                  if stride > 1 else "whole run (not to scale; numbers: step at its apex)")
    ax2.legend(loc="center right", framealpha=0.9)
    fig.suptitle(_title(run), fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


# -- 2: GRF over normalised stance time ------------------------------------------------------
def stance_curves(run: RunData):
    """{step: (stance % [0..100], F_x/BW, F_y/BW)} from the states and the contact events."""
    st, bw = run.states, run.body_weight
    out = {}
    td = {e.step: e for e in run.events if e.type == TOUCHDOWN_EV}
    to = {e.step: e for e in run.events if e.type == TAKEOFF_EV}
    for s in np.unique(st["step"]).astype(int):
        m = (st["step"] == s) & (st["phase"] > 0.5)
        if not m.any():
            continue
        t, fx, fy = st["t"][m], st["grf_x"][m], st["grf_y"][m]
        if s in td:
            t, fx, fy = np.r_[td[s].time, t], np.r_[td[s].grf_x, fx], np.r_[td[s].grf_y, fy]
        complete = s in to
        if complete:
            t, fx, fy = np.r_[t, to[s].time], np.r_[fx, to[s].grf_x], np.r_[fy, to[s].grf_y]
        span = t[-1] - t[0]
        if span <= 0:
            continue
        out[s] = (100.0 * (t - t[0]) / span, fx / bw, fy / bw, complete)
    return out


def fig_grf(run: RunData, path):
    plt = _plt()
    import matplotlib as mpl
    curves = stance_curves(run)
    changes = ground_changes(run)
    fig, axes = plt.subplots(2, 1, figsize=(7.2, 6.0), sharex=True)
    partial = sorted(s for s, c in curves.items() if not c[3])
    steps = sorted(s for s, c in curves.items() if c[3]) or sorted(curves)
    norm = mpl.colors.Normalize(vmin=min(steps), vmax=max(max(steps), min(steps) + 1))
    cmap = plt.get_cmap("viridis")
    s_c = changes[0][0] if changes else None
    special = {s_c - 1: ("last step before", "k", "--"), s_c: ("first step after", "tab:red", "-"),
               s_c + 1: ("second step after", "tab:orange", "-")} if s_c is not None else {}
    for s in steps:
        pct, fx, fy, complete = curves[s]
        lbl, color, ls = special.get(s, (None, cmap(norm(s)), "-"))
        lw = 2.0 if s in special else 0.8
        kw = dict(color=color, lw=lw, ls=ls, alpha=1.0 if s in special else 0.7,
                  zorder=3 if s in special else 2)
        axes[0].plot(pct, fy, label=f"step {s} ({lbl} the ground change)" if lbl else None, **kw)
        axes[1].plot(pct, fx, **kw)
    axes[0].axhline(1.0, color="0.4", lw=0.8, ls=":")
    axes[0].text(50, 1.08, "1 BW", color="0.4", fontsize=7, ha="center")
    axes[1].axhline(0.0, color="0.4", lw=0.8)
    axes[0].set_ylabel("vertical GRF  $F_y$ / BW")
    axes[1].set_ylabel("horizontal GRF  $F_x$ / BW\n(< 0 braking, > 0 propulsive)")
    axes[1].set_xlabel("stance time [% of stance, touch-down = 0, take-off = 100]")
    axes[1].set_xlim(0, 100)
    if special:
        axes[0].legend(loc="upper left", fontsize=7)
    if partial and steps != partial:
        axes[1].text(0.99, 0.02, f"not shown: step {', '.join(map(str, partial))} "
                     "(stance not completed)", transform=axes[1].transAxes, ha="right",
                     va="bottom", fontsize=7, color="0.3")
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=axes, label="step i", shrink=0.9, pad=0.02)
    axes[0].set_title("ground reaction force over the stance, step by step"
                      + (f" — {_change_label(changes)}" if changes else ""))
    fig.suptitle(_title(run), fontsize=10)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path


# -- 3: apex states over the steps ------------------------------------------------------------
def _per_step(run, field):
    return np.array([r.step for r in run.steps]), np.array([getattr(r, field) for r in run.steps])


def _invalid(ax, run, values, mask=None):
    bad = [(r.step, v) for j, (r, v) in enumerate(zip(run.steps, values))
           if not r.valid and (mask is None or mask[j])]
    if bad:
        ax.plot(*zip(*bad), "x", color="tab:red", ms=8, mew=2, label="invalid step (fall)",
                zorder=5)


def _finish_columns(fig, axes, cols, run, changes, title):
    # the legends go in the last column: the whole run, which leaves room once recovered
    s = np.array([r.step for r in run.steps])
    last = len(cols) - 1
    for j, (mask, _, _) in enumerate(cols):
        for ax in (row[j] for row in axes):
            _mark_changes(ax, changes, label=(ax is axes[0][j] and j == last))
            if j == last:
                ax.legend(loc="best", framealpha=0.9)
        _steps_axis(axes[-1][j], s[mask])
    for row in axes:
        for ax in row[1:]:
            ax.set_ylabel("")
    fig.suptitle(_title(run) + "\n" + title, fontsize=10)
    fig.tight_layout()


def fig_apex(run: RunData, path):
    plt = _plt()
    changes = ground_changes(run)
    ctrl = run.controller()
    fig, axes, cols = _step_columns(plt, run, 3, 7.0)
    s, v = _per_step(run, "apex_x_dot")
    _, h = _per_step(run, "apex_height")
    _, th = _per_step(run, "apex_theta")
    for j, (m, _, zoom) in enumerate(cols):
        kw = _line_style(m, zoom)
        a = [row[j] for row in axes]
        a[0].plot(s[m], v[m], color="tab:blue", label="apex speed", **kw)
        if "xdot_des" in ctrl:
            a[0].axhline(ctrl["xdot_des"], color="0.3", ls=":", lw=1, label="desired speed")
        _invalid(a[0], run, v, m)
        a[1].plot(s[m], h[m], color="tab:green", label="apex height", **kw)
        _invalid(a[1], run, h, m)
        a[2].plot(s[m], np.degrees(th[m]), color="tab:purple", label="trunk pitch at apex", **kw)
        if "theta_des" in ctrl:
            a[2].axhline(math.degrees(ctrl["theta_des"]), color="0.3", ls=":", lw=1,
                         label="desired pitch")
        a[2].axhline(90.0, color="0.6", lw=0.6)
        _invalid(a[2], run, np.degrees(th), m)
    axes[0][0].set_ylabel("forward speed at apex\n$\\dot x$ [m/s]")
    axes[1][0].set_ylabel("apex height above\nthe ground of the step [m]")
    axes[2][0].set_ylabel("trunk pitch at apex\n$\\theta$ [deg] (90 = upright)")
    _finish_columns(fig, axes, cols, run, changes,
                    "apex states over the steps: the recovery after the ground change"
                    if changes else "apex states over the steps")
    fig.savefig(path)
    plt.close(fig)
    return path


# -- 4: work per step -----------------------------------------------------------------------
def fig_work(run: RunData, path):
    """Bars where the steps can be told apart; over hundreds of steps (bars would alias into
    a moire) lines of the positive, negative and net work."""
    plt = _plt()
    changes = ground_changes(run)
    s = np.array([r.step for r in run.steps])
    g = lambda f: np.array([getattr(r, f) for r in run.steps])  # noqa: E731
    fig, axes, cols = _step_columns(plt, run, 3, 7.0)
    w = 0.38
    rows = [("leg spring", "work_spring_pos", "work_spring_neg", "tab:blue"),
            ("leg damper", None, "work_damper", "tab:brown"),
            ("hip (VP torque)", "work_hip_pos", "work_hip_neg", "tab:purple")]
    for i, (name, pos, neg, color) in enumerate(rows):
        for j, (m, _, zoom) in enumerate(cols):
            ax = axes[i][j]
            bars = zoom or int(np.sum(m)) <= 60
            pos_v = g(pos)[m] if pos else None
            neg_v = g(neg)[m]
            neg_label = "negative work" if pos else "dissipated (negative) work"
            if bars:
                if pos:
                    ax.bar(s[m] - w / 2, pos_v, w, color=color, alpha=0.9, label="positive work")
                ax.bar(s[m] + (w / 2 if pos else 0), neg_v, w, color=color, alpha=0.45,
                       label=neg_label)
            else:
                if pos:
                    ax.plot(s[m], pos_v, color=color, lw=0.9, label="positive work")
                ax.plot(s[m], neg_v, color=color, lw=0.9, alpha=0.55, label=neg_label)
            if pos:
                ax.plot(s[m], pos_v + neg_v, color="k", lw=1,
                        **({"marker": "o", "ms": 3} if bars else {}), label="net work")
            ax.axhline(0, color="0.3", lw=0.7)
        axes[i][0].set_ylabel(f"{name}\nwork per step [J]")
    _finish_columns(fig, axes, cols, run, changes,
                    "work per step: leg spring, leg damper and hip")
    fig.savefig(path)
    plt.close(fig)
    return path


# -- 5: VP per step ---------------------------------------------------------------------------
def fig_vp(run: RunData, path):
    plt = _plt()
    changes = ground_changes(run)
    fig, axes, cols = _step_columns(plt, run, 3, 6.5)
    s, r = _per_step(run, "r_vp")
    _, a = _per_step(run, "theta_vp")
    _, td = _per_step(run, "theta_td")
    frames = {c.get("vp_frame") for c in run.commands.values()}
    kind = {0: "VP_A (body frame)", 1: "VP_B (world frame)"}
    r_label = "r_VP" + (f", {kind[next(iter(frames))]}" if len(frames) == 1 and
                        frames <= {0, 1} else "")
    for j, (m, _, zoom) in enumerate(cols):
        kw = _line_style(m, zoom)
        axes[0][j].plot(s[m], r[m], color="tab:orange", label=r_label, **kw)
        axes[0][j].axhline(0, color="0.5", lw=0.6)
        axes[1][j].plot(s[m], np.degrees(a[m]), color="tab:red", label="θ_VP", **kw)
        axes[2][j].plot(s[m], np.degrees(td[m]), color="tab:green", label="θ_TD", **kw)
    axes[0][0].set_ylabel("VP radius $r_{VP}$ [m]\n(> 0 above, < 0 below the CoM)")
    axes[1][0].set_ylabel("VP angle $\\theta_{VP}$ [deg]")
    axes[2][0].set_ylabel("touch-down leg angle\n$\\theta_{TD}$ [deg]")
    _finish_columns(fig, axes, cols, run, changes,
                    "virtual point and leg angle commanded for each step")
    fig.savefig(path)
    plt.close(fig)
    return path


FIGURES = {"com_path": fig_com_path, "grf": fig_grf, "apex": fig_apex, "work": fig_work,
           "vp": fig_vp}
NEEDS_STATES = {"com_path", "grf"}


def write_figures(run: RunData, out_dir, which=None) -> List[Path]:
    """Write the PNG figures into out_dir; returns their paths (figures without data skipped)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fn in FIGURES.items():
        if which is not None and name not in which:
            continue
        if name in NEEDS_STATES and not run.has_states:
            continue
        if not run.steps:
            continue
        paths.append(fn(run, out_dir / f"{name}.png"))
    return paths


# -- the animation ------------------------------------------------------------------------------
# Drawn with Pillow directly (twice the size, then downsampled for antialiasing):
# a matplotlib frame costs ~50 ms here, this one ~5 ms, so a whole run stays quick.
_RGB = {"ground": (200, 184, 154), "edge": (91, 74, 47), "trunk": (31, 119, 180),
        "stance": (44, 160, 44), "flight": (140, 140, 140), "com": (0, 0, 0),
        "foot": (50, 50, 50), "grf": (214, 39, 40), "vp": (255, 127, 14), "path": (150, 150, 150),
        "grid": (232, 232, 232), "text": (30, 30, 30)}


def _palette():
    """A fixed GIF palette: the drawing colours blended with the white and ground backgrounds."""
    from PIL import Image
    cols = []
    for c in _RGB.values():
        for bg in ((255, 255, 255), _RGB["ground"]):
            for a in (1.0, 0.75, 0.5, 0.25):
                cols.append(tuple(int(round(a * ci + (1 - a) * bi)) for ci, bi in zip(c, bg)))
    cols += [(g, g, g) for g in range(0, 256, 16)] + [(255, 255, 255)]
    cols = list(dict.fromkeys(cols))[:256]
    pal = Image.new("P", (1, 1))
    pal.putpalette([v for c in cols for v in c] + [0] * (3 * (256 - len(cols))))
    return pal


def gif_frame_times(run: RunData, whole: bool = False, around=GIF_AROUND,
                    speed: float = GIF_SPEED, fps: float = GIF_FPS) -> np.ndarray:
    """Simulation times of the GIF's frames: one every speed/fps s, from the first state that
    carries the controller's first command (the state it answers shows the leg before any
    command) or, without whole, from `around[0]` steps before the first ground change (the
    first steps if there is none) to `around[1]` steps after it."""
    st = run.states
    t, tick, step = st["t"], st["tick"], st["step"]
    if run.commands:
        first = run.commands[min(run.commands)]
        after = np.nonzero(tick > first["tick"])[0]
    else:                                            # no commands recorded: a set leg angle
        after = np.nonzero(st["leg_angle"] != 0.0)[0]
    t0 = float(t[after[0]]) if len(after) else float(t[0])
    t1 = float(t[-1])
    if not whole:
        changes = ground_changes(run)
        s_c = changes[0][0] if changes else int(step[0]) + around[0]
        s_lo, s_hi = s_c - around[0], s_c + around[1]
        into = np.nonzero(step >= s_lo)[0]
        t0 = max(t0, float(t[into[0]])) if len(into) else t0
        past = np.nonzero(step > s_hi)[0]
        t1 = float(t[past[0] - 1]) if len(past) and past[0] > 0 else t1
    return t0 + np.arange(0, max(t1 - t0, 0.0) + 1e-9, speed / fps)


def _ground_points(xs, gs, left: float, right: float):
    """The ground (a step function of x) between left and right, as a polyline; the first
    and the last level extend beyond the recorded states."""
    xs = np.asarray(xs, float).copy()
    xs[0], xs[-1] = min(xs[0], left), max(xs[-1], right)
    pts = []
    for j in range(0, len(xs), 2):
        a, b = max(xs[j], left), min(xs[j + 1], right)
        if a <= b:
            pts += [(a, gs[j]), (b, gs[j])]
    return pts


def _ground_min(xs, gs, left: float, right: float) -> float:
    return min(g for _, g in _ground_points(xs, gs, left, right))


def _running(v: np.ndarray, half: int, fn) -> np.ndarray:
    n = len(v)
    return np.array([fn(v[max(0, i - half):i + half + 1]) for i in range(n)])


def write_gif(run: RunData, path, whole: bool = False, speed: float = GIF_SPEED,
              fps: float = GIF_FPS, around=GIF_AROUND, window=(-1.5, 2.5), width_px: int = 560,
              grf_scale: float = 0.1, max_frames: int = GIF_MAX_FRAMES) -> Optional[Path]:
    """GIF of the robot over the terrain, the camera following it: a frame every speed/fps
    seconds of simulation (gif_frame_times), the ground drawn in every frame."""
    if not run.has_states:
        return None
    from PIL import Image, ImageDraw, ImageFont
    st = run.states
    t = st["t"]
    times = gif_frame_times(run, whole, around, speed, fps)
    if len(times) > max_frames:
        raise ValueError(f"the GIF would have {len(times)} frames at {speed:g} s of simulation "
                         f"per second (more than {max_frames}): choose a larger speed "
                         f"(--gif-speed) or the default window around the ground change")
    idx = np.minimum(np.searchsorted(t, times - 1e-9), len(t) - 1)
    xs, gs = _ground_polyline(run)
    bw = run.body_weight
    # the camera: the lowest ground in view, 0.2 m below; a running minimum then a running
    # mean over +-0.5 s keeps it smooth and never above that lowest ground
    raw = np.array([_ground_min(xs, gs, st["x"][i] + window[0], st["x"][i] + window[1])
                    for i in idx]) - 0.2
    half = max(1, int(round(0.5 * fps / speed)))
    bottom = _running(_running(raw, half, np.min), half, np.mean)
    span = float(np.max(st["y"][idx] + HEAD + 0.25 - bottom))
    k = 2                                            # supersampling
    ppm = k * width_px / (window[1] - window[0])     # pixels per metre
    margin_l, margin_b, margin_t = k * 44, k * 26, k * 30
    W = k * width_px + margin_l
    H = int(round(span * ppm)) + margin_b + margin_t
    try:
        font = ImageFont.load_default(size=11 * k)
    except TypeError:                                # Pillow without FreeType
        font = ImageFont.load_default()
    trail = int(round(2.0 / max(float(np.median(np.diff(t))) if len(t) > 1 else 1.0, 1e-6)))
    frame_ms = 1000.0 / fps
    slow = (f"slow motion {1 / speed:g}x" if speed < 1 else "real time" if speed == 1
            else f"fast forward {speed:g}x")
    rate = f"{slow}: {1000 * speed / fps:g} ms of simulation per frame, {fps:g} frames/s"
    frames = []
    palette = _palette()
    for i, y_lo in zip(idx, bottom):
        x, y, th = st["x"][i], st["y"][i], st["theta"][i]
        left, right = x + window[0], x + window[1]
        y_hi = y_lo + span
        P = lambda px, py: (margin_l + (px - left) * ppm,             # noqa: E731
                            margin_t + (y_hi - py) * ppm)
        im = Image.new("RGB", (W, H), "white")
        d = ImageDraw.Draw(im)
        for gx in np.arange(math.floor(left * 2) / 2, right + 0.5, 0.5):
            d.line([P(gx, y_lo), P(gx, y_hi)], fill=_RGB["grid"], width=k)
        for gy in np.arange(math.ceil(y_lo * 2) / 2, y_hi, 0.5):
            d.line([P(left, gy), P(right, gy)], fill=_RGB["grid"], width=k)
        pts = [P(a, b) for a, b in _ground_points(xs, gs, left - 0.2, right + 0.2)]
        d.polygon(pts + [(pts[-1][0], H), (pts[0][0], H)], fill=_RGB["ground"])
        d.line(pts, fill=_RGB["edge"], width=2 * k)
        j0 = max(0, i - trail)
        d.line([P(a, b) for a, b in zip(st["x"][j0:i + 1:5], st["y"][j0:i + 1:5])],
               fill=_RGB["path"], width=k)
        hx, hy = _hip(st, i)
        fx, fy = st["foot_x"][i], st["foot_y"][i]
        stance = st["phase"][i] > 0.5
        d.line([P(hx, hy), P(fx, fy)], fill=_RGB["stance" if stance else "flight"], width=3 * k)
        cmd = run.commands.get(int(st["step"][i]))
        if stance and cmd is not None:
            a = (th + cmd["theta_vp"]) if cmd["vp_frame"] == 0 else (math.pi / 2 + cmd["theta_vp"])
            v = P(x + cmd["r_vp"] * math.cos(a), y + cmd["r_vp"] * math.sin(a))
            d.line([P(fx, fy), v], fill=_RGB["vp"], width=k)
            d.regular_polygon((v[0], v[1], 6 * k), 5, fill=_RGB["vp"])
        if stance:
            tip = P(fx + grf_scale * st["grf_x"][i] / bw, fy + grf_scale * st["grf_y"][i] / bw)
            base = P(fx, fy)
            d.line([base, tip], fill=_RGB["grf"], width=2 * k)
            ang = math.atan2(tip[1] - base[1], tip[0] - base[0])
            h = 7 * k
            d.polygon([tip, (tip[0] - h * math.cos(ang - 0.4), tip[1] - h * math.sin(ang - 0.4)),
                       (tip[0] - h * math.cos(ang + 0.4), tip[1] - h * math.sin(ang + 0.4))],
                      fill=_RGB["grf"])
        d.line([P(hx, hy), P(x + HEAD * math.cos(th), y + HEAD * math.sin(th))],
               fill=_RGB["trunk"], width=6 * k)
        c = P(x, y)
        d.ellipse([c[0] - 5 * k, c[1] - 5 * k, c[0] + 5 * k, c[1] + 5 * k], fill=_RGB["com"])
        f = P(fx, fy)
        d.ellipse([f[0] - 3 * k, f[1] - 3 * k, f[0] + 3 * k, f[1] + 3 * k], fill=_RGB["foot"])
        # axes: y ticks on the left margin, x ticks along the bottom, the caption on top
        d.rectangle([0, 0, margin_l - 1, H], fill="white")
        d.rectangle([0, H - margin_b, W, H], fill="white")
        d.rectangle([0, 0, W, margin_t - 1], fill="white")
        for gy in np.arange(math.ceil(y_lo * 2) / 2, y_hi, 0.5):
            d.text((margin_l - 4 * k, P(left, gy)[1]), f"{gy:.1f}", fill=_RGB["text"], font=font,
                   anchor="rm")
        for gx in np.arange(math.ceil(left), right, 1.0):
            d.text((P(gx, 0)[0], H - margin_b + 3 * k), f"{gx:.0f}", fill=_RGB["text"], font=font,
                   anchor="ma")
        d.text((4 * k, H - 4 * k), "x, y [m]", fill=_RGB["text"], font=font, anchor="ld")
        d.text((margin_l + 6 * k, 2 * k),
               f"t = {t[i]:6.3f} s   step {int(st['step'][i])}   {'stance' if stance else 'flight'}"
               f"      red arrow: GRF ({grf_scale:g} m per body weight), orange: VP",
               fill=_RGB["text"], font=font)
        d.text((margin_l + 6 * k, 15 * k), rate, fill=_RGB["text"], font=font)
        frames.append(im.reduce(k).quantize(palette=palette, dither=Image.Dither.NONE))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(path, save_all=True, append_images=frames[1:], loop=0,
                   duration=int(round(frame_ms)), optimize=False,
                   comment=f"tslip_vp run, {rate}, t = {times[0]:.3f} to {times[-1]:.3f} s")
    return path
