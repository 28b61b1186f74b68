"""The gaits the paper's cases start from, computed once and stored in config/gaits.yaml.

Level (VP_A and VP_B, 2-5 m/s): duty factor on the paper's level line and the
leg damper dissipating LEVEL_DAMPING_FRACTION of the spring energy (that fixes c,
which the duty factor alone does not). Downhill (VP_B, 2-5 m/s, 10-40 cm per
step): the level gait's mean trunk pitch (what the trunk laws hold at steady
state), the duty factor as close below the downhill target as a periodic gait
allows, and c from the solve; reached by continuation in the drop.
All are solved with the continuous hip law (smooth map) and then polished for
the sampled law at the controller rate, which every run uses.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Dict, Tuple

import numpy as np
import yaml

from ..config import SAFE_LOADER
from ..core.apex import Command
from ..core.params import ApexState, ModelParams, SimParams
from .fixed_point import (LEVEL_DAMPING_FRACTION, Gait, NoGait, downhill_duty_factor, find_gait,
                          level_duty_factor, polished)

SPEEDS = (2.0, 3.0, 4.0, 5.0)
DROPS = (-0.1, -0.2, -0.3, -0.4)
R_VP = {"vp_a": 0.3, "vp_b": -0.3}
SAMPLED_TOL = 1e-3          # residual floor of the sampled map (kinks at tick crossings)
# the paper's second damping criterion, with a margin: a downhill gait must keep a
# take-off-to-apex flight of at least 2 % of the step (stance ends by 98 %; the
# paper's -40 cm gaits have their stance run to the end of the step)
MAX_STANCE_END_PCT = 98.0
GAITS_FILE = Path(__file__).resolve().parents[2] / "config" / "gaits.yaml"


def gait_key(vp_type: str, speed: float, drop: float = 0.0) -> str:
    """The library's key: the speed with one decimal (the library's speeds), or with the
    digits it has (a speed between them is its own gait: 4.05 m/s is not 4.0 m/s)."""
    v = f"{speed:.1f}" if abs(speed - round(speed, 1)) < 1e-9 else f"{speed:.6g}"
    return f"{vp_type}_{v}" + (f"_dh{abs(drop) * 100:.0f}" if drop else "")


def level_gait(vp_type: str, speed: float, sim: SimParams, guess=None) -> Tuple[Gait, dict]:
    """The level gait at `speed`; guess: the solver's start (find_gait), e.g. from the
    gaits at the neighbouring speeds."""
    cond = dict(duty_factor=level_duty_factor(vp_type, speed),
                damping_fraction=LEVEL_DAMPING_FRACTION)
    g = find_gait(ModelParams(), dataclasses.replace(sim, mode="continuous"), speed, vp_type,
                  R_VP[vp_type], tol=1e-8, guess=guess, **cond)
    return polished(g, sim, tol=SAMPLED_TOL, **cond), cond


def downhill_gaits(speed: float, level: Gait, sim: SimParams, r_vp: float = R_VP["vp_b"],
                   start: Gait = None, drops=DROPS):
    """Downhill VP_B gaits for every drop, by continuation from the level gait.

    The drop grows in increments that halve (to 1 cm) when no gait is found; at
    each one the duty factor starts at the target (or just above the last one)
    and is lowered until a periodic gait exists that keeps the margin to the
    damping limit.
    """
    cont = dataclasses.replace(sim, mode="continuous")
    theta_mean = level.step.mean_theta_step
    g0 = start or level
    guess = [g0.apex.y, g0.apex.theta, g0.apex.theta_dot, g0.command.theta_td,
             g0.model.c / 1000.0]
    out = {}
    d_now, df_prev, inc = g0.drop, g0.duty_factor, 0.05
    for drop in drops:
        while d_now > drop + 1e-12:
            d = max(drop, d_now - inc)
            g = _downhill_at(level, cont, speed, d, theta_mean, guess, df_prev, r_vp)
            if g is None:
                if inc <= 0.01 + 1e-12:
                    out[drop] = NoGait(f"no downhill gait at {speed} m/s beyond a drop of "
                                       f"{d_now:.2f} m (duty factor >= 0.12, stance ending by "
                                       f"{MAX_STANCE_END_PCT:.0f} % of the step)")
                    return out
                inc /= 2
                continue
            guess = [g.apex.y, g.apex.theta, g.apex.theta_dot, g.command.theta_td,
                     g.model.c / 1000.0]
            d_now, df_prev, inc = d, g.duty_factor, min(0.05, inc * 2)
        cond = dict(duty_factor=float(g.duty_factor), theta_mean=theta_mean)
        out[drop] = (polished(g, sim, tol=SAMPLED_TOL, **cond), cond)
    return out


def _downhill_at(level, cont, speed, d, theta_mean, guess, df_prev, r_vp):
    target = min(downhill_duty_factor(speed, d), df_prev + 0.005)
    for df in np.arange(target, 0.12, -0.01):
        try:
            g = find_gait(level.model, cont, speed, "vp_b", r_vp, duty_factor=float(df),
                          theta_mean=theta_mean, drop=float(d), guess=guess, tol=1e-8)
        except NoGait:
            continue
        if g.step.stance_end_pct <= MAX_STANCE_END_PCT:
            return g
    return None


def gait_record(g: Gait, cond: dict, sim: SimParams = SimParams()) -> dict:
    from .linear import linearise
    s = g.step
    eig = linearise(g, sim).open_loop_eigs
    return {
        "open_loop_eigenvalues": sorted((float(abs(e)) for e in eig), reverse=True),
        "vp_type": g.vp_type, "speed": g.speed, "drop": g.drop,
        "initial": {k: float(v) for k, v in dataclasses.asdict(g.apex).items()},
        "theta_td": float(g.command.theta_td), "r_vp": float(g.command.r_vp),
        "theta_vp": float(g.command.theta_vp), "c": float(g.model.c),
        "duty_factor": float(s.duty_factor), "mean_theta_step": float(s.mean_theta_step),
        "mean_theta_stance": float(s.mean_theta_stance), "peak_grf_y_bw": float(s.peak_grf_y_bw),
        "residual": float(g.residual), "conditions": {k: float(v) for k, v in cond.items()},
    }


def compute_library(sim: SimParams = SimParams(), progress=print) -> Dict[str, dict]:
    lib = {}
    for vp in ("vp_b", "vp_a"):
        for v in SPEEDS:
            g, cond = level_gait(vp, v, sim)
            lib[gait_key(vp, v)] = gait_record(g, cond)
            progress(f"level {vp} {v} m/s: c = {g.model.c:.0f}, duty {g.duty_factor:.3f}, "
                     f"residual {g.residual:.1e}")
            if vp == "vp_b":
                for drop, found in downhill_family(v, g, sim).items():
                    if isinstance(found, NoGait):
                        lib[gait_key(vp, v, drop)] = {"error": str(found)}
                        progress(f"  downhill {drop:+.1f} m: {found}")
                        continue
                    gd, cd = found
                    lib[gait_key(vp, v, drop)] = gait_record(gd, cd)
                    progress(f"  downhill {drop:+.1f} m: c = {gd.model.c:.0f}, duty "
                             f"{gd.duty_factor:.3f}, r_vp {gd.command.r_vp:+.2f}, "
                             f"residual {gd.residual:.1e}")
    return lib


# the smallest change where no downhill gait exists with the paper's VP_B radius:
# the VP 5 cm (then 10 cm) closer to the CoM, for those drops only
FALLBACK_R_VP = (-0.25, -0.2)


def downhill_family(speed: float, level: Gait, sim: SimParams) -> dict:
    """Downhill gaits for every drop; drops without one at r_vp = -0.3 m are retried,
    continuing from the last gait found, with the VP closer to the CoM."""
    out = downhill_gaits(speed, level, sim)
    missing = [d for d in DROPS if not isinstance(out.get(d), tuple)]
    if not missing:
        return out
    found = [d for d in DROPS if isinstance(out.get(d), tuple)]
    start = out[found[-1]][0] if found else None
    for r in FALLBACK_R_VP:
        more = downhill_gaits(speed, level, sim, r_vp=r, start=start, drops=missing)
        if all(isinstance(more.get(d), tuple) for d in missing):
            out.update(more)
            return out
    return out


def save_library(lib: Dict[str, dict], path=GAITS_FILE, header=""):
    text = yaml.safe_dump({k: _plain(v) for k, v in lib.items()}, sort_keys=False)
    Path(path).write_text(header + text)


def _plain(d):
    if isinstance(d, dict):
        return {k: _plain(v) for k, v in d.items()}
    if isinstance(d, (np.floating, np.integer)):
        return d.item()
    return d


def load_library(path=GAITS_FILE) -> Dict[str, dict]:
    return yaml.load(Path(path).read_text(), Loader=SAFE_LOADER)
