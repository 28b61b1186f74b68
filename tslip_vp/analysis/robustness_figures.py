"""Figures of the robustness benchmark (gait/robustness.py's table), PNG, matplotlib Agg."""
from __future__ import annotations

from pathlib import Path
from typing import List, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..gait.robustness import RANDOM_STEPS, largest_recoverable  # noqa: E402

VP_COLORS = {"vp_a": "#2166ac", "vp_b": "#b2182b"}
VP_MARKERS = {"vp_a": "o", "vp_b": "s"}
KIND_STYLE = {"single": "-", "double": "--"}


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _axes(rows, kind):
    sub = [r for r in rows if r["kind"] == kind]
    return sub, sorted({r["speed"] for r in sub}), sorted({r["drop"] for r in sub})


def _cells(sub, vp, speeds, drops, value):
    z = np.full((len(speeds), len(drops)), np.nan)
    for i, v in enumerate(speeds):
        for j, d in enumerate(drops):
            sel = [r for r in sub if r["vp"] == vp and r["speed"] == v and r["drop"] == d]
            if sel:
                z[i, j] = value(sel)
    return z


def _heatmap(ax, z, speeds, drops, fmt, **kw):
    im = ax.imshow(z, origin="lower", aspect="auto", **kw)
    ax.set_xticks(range(len(drops)), [f"{100 * d:.0f}" for d in drops])
    ax.set_yticks(range(len(speeds)), [f"{v:g}" for v in speeds])
    ax.set(xlabel="drop [cm]", ylabel="speed [m/s]")
    for (i, j), val in np.ndenumerate(z):
        if np.isfinite(val):
            ax.text(j, i, fmt(val), ha="center", va="center", fontsize=8,
                    color="white" if kw.get("cmap") == "viridis" and val < 0.5 * kw.get("vmax", 1) else "black")
    return im


def recovered_map(rows: Sequence[dict], out: Path) -> List[Path]:
    kinds = [k for k in ("single", "double") if any(r["kind"] == k for r in rows)]
    vps = sorted({r["vp"] for r in rows if r["kind"] in kinds})
    if not kinds or not vps:
        return []
    fig, ax = plt.subplots(len(kinds), len(vps), figsize=(5.6 * len(vps), 3.6 * len(kinds)),
                           squeeze=False, layout="constrained")
    for i, kind in enumerate(kinds):
        sub, speeds, drops = _axes(rows, kind)
        for j, vp in enumerate(vps):
            z = _cells(sub, vp, speeds, drops, lambda s: np.mean([r["recovered"] for r in s]))
            im = _heatmap(ax[i, j], z, speeds, drops, lambda x: f"{100 * x:.0f}", cmap="RdYlGn",
                          vmin=0, vmax=1)
            n = len({(r["step"], r["gap"]) for r in sub if r["vp"] == vp})
            what = "drop steps" if kind == "single" else "(step, gap) pairs"
            ax[i, j].set_title(f"{vp.upper()}, {kind}: % of {n} {what} recovered", fontsize=9)
    fig.colorbar(im, ax=ax, shrink=0.8, label="fraction recovered")
    fig.suptitle("Recovered (from 50 steps after the last drop: speed within 1 %, "
                 "mean pitch within 1 deg, for 500 steps)", fontsize=10)
    path = out / "robustness_recovered.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def largest_drop(rows: Sequence[dict], out: Path) -> List[Path]:
    kinds = [k for k in ("single", "double") if any(r["kind"] == k for r in rows)]
    if not kinds:
        return []
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for a, frac, title in ((ax[0], 1.0, "every run"), (ax[1], 0.5, "at least half the runs")):
        for kind in kinds:
            sub, speeds, drops = _axes(rows, kind)
            for vp in sorted({r["vp"] for r in sub}):
                y = [100 * largest_recoverable(rows, vp, v, kind, frac) for v in speeds]
                shift = 0.03 * (1 if vp == "vp_b" else -1)       # keep equal lines apart
                a.plot(np.array(speeds) + shift, np.array(y) + 0.3 * shift / 0.03,
                       VP_MARKERS.get(vp, "o") + KIND_STYLE[kind], color=VP_COLORS.get(vp), ms=5,
                       label=f"{vp.upper()} {kind}")
        a.set(xlabel="speed [m/s]", title=f"largest drop recovered in {title}\n"
              "(at every drop of the grid up to it)")
        a.axhline(40, color="gray", lw=0.8, ls=":")
    ax[0].set_ylabel("drop [cm]")
    ax[0].legend(fontsize=8)
    return [_save(fig, out / "robustness_largest_drop.png")]


def steps_to_recover_map(rows: Sequence[dict], out: Path) -> List[Path]:
    sub, speeds, drops = _axes(rows, "single")
    vps = sorted({r["vp"] for r in sub})
    if not vps:
        return []
    fig, ax = plt.subplots(1, len(vps), figsize=(5.6 * len(vps), 3.6), squeeze=False,
                           layout="constrained")

    def median(s):
        ok = [r["steps_to_recover"] for r in s if r["recovered"]]
        return float(np.median(ok)) if ok else np.nan
    for j, vp in enumerate(vps):
        z = _cells(sub, vp, speeds, drops, median)
        im = _heatmap(ax[0, j], z, speeds, drops, lambda x: f"{x:.0f}", cmap="viridis",
                      vmin=0, vmax=50)
        ax[0, j].set_title(f"{vp.upper()}: median steps to recover\n(recovered single drops; "
                           "blank: none recovered)", fontsize=9)
    fig.colorbar(im, ax=ax, shrink=0.8, label="steps after the drop")
    path = out / "robustness_steps_to_recover.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def survival(rows: Sequence[dict], out: Path) -> List[Path]:
    rnd = [r for r in rows if r["kind"] == "random"]
    vps = sorted({r["vp"] for r in rnd})
    if not vps:
        return []
    speeds = sorted({r["speed"] for r in rnd})
    cmap = plt.get_cmap("plasma")
    fig, ax = plt.subplots(1, len(vps), figsize=(5.5 * len(vps), 3.8), squeeze=False, sharey=True)
    steps = np.arange(RANDOM_STEPS + 1)
    for j, vp in enumerate(vps):
        for k, v in enumerate(speeds):
            sel = [r for r in rnd if r["vp"] == vp and r["speed"] == v]
            falls = np.array([r["fall_step"] if r["fall_step"] >= 0 else RANDOM_STEPS + 1
                              for r in sel])
            alive = (falls[None, :] > steps[:, None]).mean(axis=1)
            ax[0, j].step(steps, alive, where="post", color=cmap(k / max(1, len(speeds) - 1) * 0.85),
                          label=f"{v:g} m/s ({int((falls > RANDOM_STEPS).sum())}/{len(sel)})")
        ax[0, j].set(xlabel="step", title=f"{vp.upper()}: random drops of 0-20 cm every 8-30 steps",
                     ylim=(-0.02, 1.02))
        ax[0, j].legend(fontsize=8, title="survived all", title_fontsize=8)
    ax[0, 0].set_ylabel("fraction of sequences still running")
    return [_save(fig, out / "robustness_survival.png")]


def step_ups_and_perception(rows: Sequence[dict], out: Path) -> List[Path]:
    up = [r for r in rows if r["kind"] == "step_up"]
    mis = [r for r in rows if r["kind"] == "misperceived"]
    if not up and not mis:
        return []
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    for vp in sorted({r["vp"] for r in up}):
        hs = sorted({-r["drop"] for r in up})
        y = [np.mean([r["recovered"] for r in up if r["vp"] == vp and -r["drop"] == h]) for h in hs]
        ax[0].plot([100 * h for h in hs], y, "o-", color=VP_COLORS.get(vp), label=vp.upper())
    ax[0].set(xlabel="step-up [cm]", ylabel="fraction recovered",
              title="step-ups (all speeds and steps)", ylim=(-0.02, 1.02))
    for vp in sorted({r["vp"] for r in mis}):
        drops = {r["drop"] for r in mis if r["vp"] == vp}
        errs = sorted({r["error"] for r in mis})
        y = [np.mean([r["recovered"] for r in mis if r["vp"] == vp and r["error"] == e]) for e in errs]
        exact = [r["recovered"] for r in rows if r["kind"] == "single" and r["vp"] == vp
                 and r["drop"] in drops]
        pts = sorted(zip([100 * e for e in errs], y))
        if exact:
            pts = sorted(pts + [(0.0, float(np.mean(exact)))])
        ax[1].plot(*zip(*pts), "o-", color=VP_COLORS.get(vp), label=vp.upper())
    ax[1].set(xlabel="perceived minus true drop height [cm] (0: the single-drop runs)",
              ylabel="fraction recovered", title="misperceived drops", ylim=(-0.02, 1.02))
    for a in ax:
        a.legend(fontsize=8)
    return [_save(fig, out / "robustness_step_ups_perception.png")]


def all_figures(rows: Sequence[dict], out: Path) -> List[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return (recovered_map(rows, out) + largest_drop(rows, out) + steps_to_recover_map(rows, out)
            + survival(rows, out) + step_ups_and_perception(rows, out))
