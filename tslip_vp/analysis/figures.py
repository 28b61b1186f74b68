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
Matplotlib runs headless (Agg).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional

import numpy as np

from .bagtable import TAKEOFF_EV, TOUCHDOWN_EV, RunData

HEAD = 0.4          # trunk drawn from the hip to this far above the CoM [m]
DPI = 150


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
    for r in run.steps:
        if r.step % 5 == 0:
            ax2.annotate(str(r.step), (r.apex_x, r.apex_y), textcoords="offset points",
                         xytext=(0, 4), ha="center", fontsize=7)
    ax2.plot([r.apex_x for r in run.steps], [r.apex_y for r in run.steps], ".", color="k", ms=3)
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("y [m]")
    ax2.set_title("whole run (not to scale; numbers: step at its apex)")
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


def _invalid(ax, run, values):
    bad = [(r.step, v) for r, v in zip(run.steps, values) if not r.valid]
    if bad:
        ax.plot(*zip(*bad), "x", color="tab:red", ms=8, mew=2, label="invalid step (fall)",
                zorder=5)


def fig_apex(run: RunData, path):
    plt = _plt()
    changes = ground_changes(run)
    ctrl = run.controller()
    fig, axes = plt.subplots(3, 1, figsize=(7.2, 7.0), sharex=True)
    s, v = _per_step(run, "apex_x_dot")
    axes[0].plot(s, v, "o-", ms=3.5, lw=1.2, color="tab:blue", label="apex speed")
    if "xdot_des" in ctrl:
        axes[0].axhline(ctrl["xdot_des"], color="0.3", ls=":", lw=1, label="desired speed")
    _invalid(axes[0], run, v)
    axes[0].set_ylabel("forward speed at apex\n$\\dot x$ [m/s]")
    s, v = _per_step(run, "apex_height")
    axes[1].plot(s, v, "o-", ms=3.5, lw=1.2, color="tab:green", label="apex height")
    _invalid(axes[1], run, v)
    axes[1].set_ylabel("apex height above\nthe ground of the step [m]")
    s, v = _per_step(run, "apex_theta")
    axes[2].plot(s, np.degrees(v), "o-", ms=3.5, lw=1.2, color="tab:purple",
                 label="trunk pitch at apex")
    if "theta_des" in ctrl:
        axes[2].axhline(math.degrees(ctrl["theta_des"]), color="0.3", ls=":", lw=1,
                        label="desired pitch")
    axes[2].axhline(90.0, color="0.6", lw=0.6)
    _invalid(axes[2], run, np.degrees(v))
    axes[2].set_ylabel("trunk pitch at apex\n$\\theta$ [deg] (90 = upright)")
    for ax in axes:
        _mark_changes(ax, changes, label=ax is axes[0])
        ax.legend(loc="best", framealpha=0.9)
    _steps_axis(axes[-1], s)
    axes[0].set_title("apex states over the steps: the recovery after the ground change"
                      if changes else "apex states over the steps")
    fig.suptitle(_title(run), fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


# -- 4: work per step -----------------------------------------------------------------------
def fig_work(run: RunData, path):
    plt = _plt()
    changes = ground_changes(run)
    s = np.array([r.step for r in run.steps])
    g = lambda f: np.array([getattr(r, f) for r in run.steps])  # noqa: E731
    fig, axes = plt.subplots(3, 1, figsize=(7.2, 7.0), sharex=True)
    w = 0.38
    rows = [("leg spring", "work_spring_pos", "work_spring_neg", "tab:blue"),
            ("leg damper", None, "work_damper", "tab:brown"),
            ("hip (VP torque)", "work_hip_pos", "work_hip_neg", "tab:purple")]
    for ax, (name, pos, neg, color) in zip(axes, rows):
        net = np.zeros(len(s))
        if pos:
            ax.bar(s - w / 2, g(pos), w, color=color, alpha=0.9, label="positive work")
            net += g(pos)
        ax.bar(s + (w / 2 if pos else 0), g(neg), w, color=color, alpha=0.45,
               label="negative work" if pos else "dissipated (negative) work")
        net += g(neg)
        if pos:
            ax.plot(s, net, "o-", color="k", ms=3, lw=1, label="net work")
        ax.axhline(0, color="0.3", lw=0.7)
        ax.set_ylabel(f"{name}\nwork per step [J]")
        _mark_changes(ax, changes, label=ax is axes[0])
        ax.legend(loc="best", ncol=2, framealpha=0.9)
    _steps_axis(axes[-1], s)
    axes[0].set_title("work per step: leg spring, leg damper and hip")
    fig.suptitle(_title(run), fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


# -- 5: VP per step ---------------------------------------------------------------------------
def fig_vp(run: RunData, path):
    plt = _plt()
    changes = ground_changes(run)
    fig, axes = plt.subplots(3, 1, figsize=(7.2, 6.5), sharex=True)
    s, r = _per_step(run, "r_vp")
    frames = {c.get("vp_frame") for c in run.commands.values()}
    kind = {0: "VP_A (body frame)", 1: "VP_B (world frame)"}
    axes[0].plot(s, r, "o-", ms=3.5, color="tab:orange",
                 label="r_VP" + (f", {kind[frames.pop()]}" if len(frames) == 1 and
                                 frames <= {0, 1} else ""))
    axes[0].axhline(0, color="0.5", lw=0.6)
    axes[0].set_ylabel("VP radius $r_{VP}$ [m]\n(> 0 above, < 0 below the CoM)")
    s, a = _per_step(run, "theta_vp")
    axes[1].plot(s, np.degrees(a), "o-", ms=3.5, color="tab:red", label="θ_VP")
    axes[1].set_ylabel("VP angle $\\theta_{VP}$ [deg]")
    s, td = _per_step(run, "theta_td")
    axes[2].plot(s, np.degrees(td), "o-", ms=3.5, color="tab:green", label="θ_TD")
    axes[2].set_ylabel("touch-down leg angle\n$\\theta_{TD}$ [deg]")
    for ax in axes:
        _mark_changes(ax, changes, label=ax is axes[0])
        ax.legend(loc="best", framealpha=0.9)
    _steps_axis(axes[-1], s)
    axes[0].set_title("virtual point and leg angle commanded for each step")
    fig.suptitle(_title(run), fontsize=10)
    fig.tight_layout()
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


def write_gif(run: RunData, path, fps: float = 20.0, speed: float = 1.0,
              max_frames: int = 600, window=(-1.5, 2.5), width_px: int = 560,
              grf_scale: float = 0.1) -> Optional[Path]:
    """GIF of the robot over the terrain: a frame every speed/fps seconds of simulation
    (a long run is sampled to at most max_frames frames, so it plays faster)."""
    if not run.has_states:
        return None
    from PIL import Image, ImageDraw, ImageFont
    st = run.states
    t = st["t"]
    times = np.arange(t[0], t[-1] + 1e-12, speed / fps)
    if len(times) > max_frames:
        times = np.linspace(t[0], t[-1], max_frames)
    idx = np.minimum(np.searchsorted(t, times), len(t) - 1)
    xs, gs = _ground_polyline(run)
    bw = run.body_weight
    y_lo = float(np.min(gs)) - 0.2
    y_hi = float(np.max(st["y"])) + HEAD + 0.3
    k = 2                                            # supersampling
    ppm = k * width_px / (window[1] - window[0])     # pixels per metre
    margin_l, margin_b = k * 44, k * 26
    W = k * width_px + margin_l
    H = int(round((y_hi - y_lo) * ppm)) + margin_b
    try:
        font = ImageFont.load_default(size=11 * k)
    except TypeError:                                # Pillow without FreeType
        font = ImageFont.load_default()
    trail = int(round(2.0 / max(float(np.median(np.diff(t))) if len(t) > 1 else 1.0, 1e-6)))
    frames = []
    palette = _palette()
    for i in idx:
        x, y, th = st["x"][i], st["y"][i], st["theta"][i]
        left = x + window[0]
        P = lambda px, py: (margin_l + (px - left) * ppm, (y_hi - py) * ppm)  # noqa: E731
        im = Image.new("RGB", (W, H), "white")
        d = ImageDraw.Draw(im)
        for gx in np.arange(math.floor(left * 2) / 2, left + window[1] - window[0] + 0.5, 0.5):
            d.line([P(gx, y_lo), P(gx, y_hi)], fill=_RGB["grid"], width=k)
        for gy in np.arange(math.ceil(y_lo * 2) / 2, y_hi, 0.5):
            d.line([P(left, gy), P(left + 10, gy)], fill=_RGB["grid"], width=k)
        sel = (xs >= left - 1) & (xs <= left + window[1] - window[0] + 1)
        if sel.any():
            j = np.nonzero(sel)[0]
            j = np.arange(max(j[0] - 1, 0), min(j[-1] + 2, len(xs)))
            pts = [P(xs[m], gs[m]) for m in j]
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
        # axes: y ticks on the left margin, x ticks along the bottom
        d.rectangle([0, 0, margin_l - 1, H], fill="white")
        d.rectangle([0, H - margin_b, W, H], fill="white")
        for gy in np.arange(math.ceil(y_lo * 2) / 2, y_hi, 0.5):
            d.text((margin_l - 4 * k, P(left, gy)[1]), f"{gy:.1f}", fill=_RGB["text"], font=font,
                   anchor="rm")
        for gx in np.arange(math.ceil(left), left + window[1] - window[0], 1.0):
            d.text((P(gx, 0)[0], H - margin_b + 3 * k), f"{gx:.0f}", fill=_RGB["text"], font=font,
                   anchor="ma")
        d.text((4 * k, H - 4 * k), "x, y [m]", fill=_RGB["text"], font=font, anchor="ld")
        d.text((margin_l + 6 * k, 5 * k),
               f"t = {t[i]:5.2f} s   step {int(st['step'][i])}   {'stance' if stance else 'flight'}"
               f"      red arrow: GRF ({grf_scale:g} m per body weight), orange: VP",
               fill=_RGB["text"], font=font)
        frames.append(im.reduce(k).quantize(palette=palette, dither=Image.Dither.NONE))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(path, save_all=True, append_images=frames[1:], loop=0,
                   duration=int(round(1000 / fps)), optimize=False)
    return path
