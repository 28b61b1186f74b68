"""Periodic gaits: fixed points of the apex-to-apex return map.

The map takes the apex state (y, x_dot, theta, theta_dot) and the step's
command (theta_td, r_vp, theta_vp) to the next apex, running the same engine
(sampled hip law at the controller's rate by default) for one step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional, Sequence

import numpy as np
from scipy.optimize import least_squares

from ..core import layout as L
from ..core.apex import Command
from ..core.engine import Plant
from ..core.params import ApexState, ModelParams, SimParams
from ..core.terrain import Terrain


class NoGait(RuntimeError):
    """The map could not be evaluated (fall, damping limit) or the solver did not converge."""


def apex_map(model: ModelParams, sim: SimParams, apex: ApexState, cmd: Command):
    """Next apex (y, x_dot, theta, theta_dot) and the step's result after one step on level ground."""
    plant = Plant(model, sim, Terrain(), apex, cmd)
    ticks = int(sim.t_step_max * sim.control_rate) + 2
    while True:
        if sim.mode == "sampled":
            events, _ = plant.run_sampled(ticks)
        else:
            events = plant.advance_continuous()
        for ev in events:
            if ev.type == L.EV_APEX:
                o = ev.obs
                return np.array([o[L.O_Y], o[L.O_XD], o[L.O_TH], o[L.O_THD]]), ev.step_result
        if plant.done:
            raise NoGait(f"step from {apex} ended: {plant.status} ({plant.reason})")


@dataclass(frozen=True)
class Gait:
    apex: ApexState
    command: Command
    residual: float
    duty_factor: float
    model: ModelParams


def find_gait(model: ModelParams, sim: SimParams, x_dot: float, vp_type: str, r_vp: float,
              theta_vp: float = 0.0, guess: Sequence[float] = (1.1, math.pi / 2, 0.0, 1.2),
              free: str = "theta") -> Gait:
    """Solve for a periodic apex at speed x_dot.

    Unknowns: apex height y, trunk pitch theta (or, with free='theta_vp', the
    VP angle while the pitch is fixed at guess[1]), pitch rate and theta_td;
    equations: the next apex equals this one in (y, x_dot, theta, theta_dot).
    """
    frame = L.FRAME_BODY if vp_type == "vp_a" else L.FRAME_WORLD

    def unpack(z):
        y, a, thd, ttd = z
        th, tvp = (a, theta_vp) if free == "theta" else (guess[1], a)
        return ApexState(y=y, x_dot=x_dot, theta=th, theta_dot=thd), Command(0, ttd, r_vp, tvp, frame)

    def resid(z):
        apex, cmd = unpack(z)
        try:
            nxt, _ = apex_map(model, sim, apex, cmd)
        except (NoGait, ValueError):
            return np.full(4, 10.0)
        return (nxt - np.array([apex.y, apex.x_dot, apex.theta, apex.theta_dot])) * [1, 1, 1, 0.1]

    z0 = list(guess)
    if free != "theta":
        z0[1] = theta_vp
    sol = least_squares(resid, z0, xtol=1e-14, ftol=1e-14, gtol=1e-14, diff_step=1e-7)
    apex, cmd = unpack(sol.x)
    _, res = apex_map(model, sim, apex, cmd)
    return Gait(apex, cmd, float(np.max(np.abs(sol.fun))), res.duty_factor, model)
