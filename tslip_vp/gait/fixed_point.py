"""Periodic gaits: fixed points of the apex-to-apex return map.

The map takes the apex state (y, x_dot, theta, theta_dot) and the step's
command (theta_td, r_vp, theta_vp) to the next apex, running the same engine
(sampled hip law at the controller's rate by default) for one step. On a
downhill the ground drops by `drop` at every apex, and periodicity is in the
apex height above the ground.

At fixed speed the periodicity conditions alone leave a family of gaits, so
the solver adds conditions, the paper's: the duty factor (which fixes the leg
damping c) and, for VP_A (body frame, free theta_vp), the mean trunk pitch.
With VP_B in the world frame theta_vp is held at 0.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..core import layout as L
from ..core.apex import Command
from ..core.engine import Plant
from ..core.metrics import StepResult
from ..core.params import ApexState, ModelParams, SimParams
from ..core.terrain import Terrain


class NoGait(RuntimeError):
    """The map could not be evaluated (fall, damping limit) or the solver did not converge."""


def apex_map(model: ModelParams, sim: SimParams, apex: ApexState, cmd: Command, drop: float = 0.0):
    """Next apex (height above its ground, x_dot, theta, theta_dot) and the step's result."""
    terrain = Terrain(kind="sequence", heights=(drop,)) if drop else Terrain()
    plant = Plant(model, sim, terrain, apex, cmd)
    ticks = int(sim.t_step_max * sim.control_rate) + 2
    while True:
        if sim.mode == "sampled":
            events, _ = plant.run_sampled(ticks)
        else:
            events = plant.advance_continuous()
        for ev in events:
            if ev.type == L.EV_APEX:
                o = ev.obs
                return (np.array([o[L.O_Y] - drop, o[L.O_XD], o[L.O_TH], o[L.O_THD]]),
                        ev.step_result)
        if plant.done:
            raise NoGait(f"step from {apex} ended: {plant.status} ({plant.reason})")


@dataclass(frozen=True)
class Gait:
    vp_type: str
    speed: float
    drop: float                 # ground change per step (0 level, < 0 downhill)
    apex: ApexState             # apex 0, above the ground of the step before
    command: Command            # theta_td, r_vp, theta_vp of the periodic gait
    model: ModelParams          # with the damping c of this gait
    residual: float             # max |periodicity residual|
    step: StepResult            # one step of it: duty factor, GRF, work, means

    @property
    def duty_factor(self) -> float:
        return self.step.duty_factor


def level_duty_factor(vp_type: str, speed: float) -> float:
    """The paper's level duty factors (Fig. duty a): 40-28 % VP_A, 35-25 % VP_B over 2-5 m/s."""
    lo, hi = (0.40, 0.28) if vp_type == "vp_a" else (0.35, 0.25)
    return lo + (hi - lo) * (speed - 2.0) / 3.0


def downhill_duty_factor(speed: float, drop: float) -> float:
    """Our target downhill duty factor: the level VP_B value lowered 5 % per 10 cm of drop,
    at most the paper's 32 % (its downhill range: 32-20 % over 2-5 m/s and 10-40 cm)."""
    return min(0.32, level_duty_factor("vp_b", speed) * (1.0 - 0.5 * abs(drop)))


# the leg damper dissipates this fraction of the energy the spring stores in a
# level stance: our choice of the level damping (the family of periodic gaits at a
# given speed and duty factor is one-parametric in c)
LEVEL_DAMPING_FRACTION = 0.10


def find_gait(model: ModelParams, sim: SimParams, speed: float, vp_type: str, r_vp: float,
              duty_factor: Optional[float] = None, damping_fraction: Optional[float] = None,
              theta_mean: Optional[float] = None, drop: float = 0.0,
              guess: Optional[Sequence[float]] = None, tol: float = 1e-9) -> Gait:
    """Solve for a periodic gait at apex speed `speed`.

    Unknowns: apex height y, pitch theta, pitch rate, theta_td; c when a duty
    factor is imposed; theta_vp for VP_A. Conditions: periodicity (next apex =
    this one, heights above the ground), and each of duty_factor,
    damping_fraction (-W_damper / W_spring+), theta_mean (mean pitch over the
    step) that is given. guess: (y, theta, theta_dot, theta_td[, c][, theta_vp]).
    """
    frame = L.FRAME_BODY if vp_type == "vp_a" else L.FRAME_WORLD
    free_c = duty_factor is not None
    free_vp = vp_type == "vp_a"
    if guess is None:
        guess = [1.10 - 0.01 * speed, 1.4, 0.4 if vp_type == "vp_b" else -0.23,
                 1.42 - 0.05 * speed]
        if free_c:
            guess.append(1.0)          # c / 1000
        if free_vp:
            guess.append(0.1)
    z0 = np.array(guess, dtype=float)
    scale = np.array([1.0, 1.0, 1.0, 1.0] + ([1000.0] if free_c else []) + ([1.0] if free_vp else []))

    def unpack(z):
        z = z * scale
        c = z[4] if free_c else model.c
        tvp = z[-1] if free_vp else 0.0
        m = dataclasses.replace(model, c=max(float(c), 0.0))
        return (m, ApexState(y=z[0], x_dot=speed, theta=z[1], theta_dot=z[2]),
                Command(0, z[3], r_vp, tvp, frame))

    n_res = 4 + sum(x is not None for x in (duty_factor, damping_fraction, theta_mean))

    def resid(zs):
        try:
            m, apex, cmd = unpack(zs)
            nxt, res = apex_map(m, sim, apex, cmd, drop)
        except (NoGait, ValueError):
            return np.full(n_res, 10.0)
        r = list(nxt - np.array([apex.y, apex.x_dot, apex.theta, apex.theta_dot]))
        if duty_factor is not None:
            r.append(res.duty_factor - duty_factor)
        if damping_fraction is not None:
            r.append(-res.work_damper / res.work_spring_pos - damping_fraction)
        if theta_mean is not None:
            r.append(res.mean_theta_step - theta_mean)
        return np.array(r)

    from scipy.optimize import least_squares     # here: a sweep needs no scipy
    sol = least_squares(resid, z0 / scale, xtol=1e-15, ftol=1e-15, gtol=1e-15, diff_step=1e-8,
                        max_nfev=400)
    m, apex, cmd = unpack(sol.x)
    nxt, res = apex_map(m, sim, apex, cmd, drop)
    residual = float(np.max(np.abs(resid(sol.x))))
    if residual > tol:
        raise NoGait(f"no periodic {vp_type} gait at {speed} m/s (drop {drop} m): residual "
                     f"{residual:.1e} after {sol.nfev} evaluations")
    return Gait(vp_type, speed, drop, apex, cmd, m, residual, res)


def polished(gait: Gait, sim: SimParams, tol: float = 1e-3, **conditions) -> Gait:
    """The gait (solved with the smooth continuous law) re-solved for the sampled hip law.

    The sampled map has kinks where events cross ticks, so its residual floor is
    about 1e-5; if the solver cannot improve on the continuous solution (or
    diverges), the continuous solution is kept, with its sampled residual.
    """
    guess = [gait.apex.y, gait.apex.theta, gait.apex.theta_dot, gait.command.theta_td]
    if conditions.get("duty_factor") is not None:
        guess.append(gait.model.c / 1000.0)
    if gait.vp_type == "vp_a":
        guess.append(gait.command.theta_vp)
    base_res = periodicity_residual(gait, sim)
    try:
        g = find_gait(gait.model, sim, gait.speed, gait.vp_type, gait.command.r_vp,
                      drop=gait.drop, guess=guess, tol=tol, **conditions)
        if g.residual < base_res:
            return g
    except NoGait:
        pass
    if base_res > tol:
        raise NoGait(f"{gait.vp_type} {gait.speed} m/s gait: sampled residual {base_res:.1e}")
    _, res = apex_map(gait.model, sim, gait.apex, gait.command, gait.drop)
    return dataclasses.replace(gait, residual=base_res, step=res)


def periodicity_residual(gait: Gait, sim: SimParams) -> float:
    nxt, _ = apex_map(gait.model, sim, gait.apex, gait.command, gait.drop)
    a = gait.apex
    return float(np.max(np.abs(nxt - np.array([a.y, a.x_dot, a.theta, a.theta_dot]))))
