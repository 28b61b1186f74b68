"""Linearised apex-to-apex return map, open loop and with the VP controller.

The plant part of the map does not depend on the gains: one finite-difference
Jacobian of (apex, command) -> (next apex, step means) serves every gain set,
and the closed loop follows by composing it with the (linear) apex laws.

Closed-loop state at apex i, after the laws ran:
    z = (y, x_dot, theta, theta_dot, theta_td, |r_vp|, theta_vp)
The |.| terms of the laws have a kink at the fixed point; the map is evaluated
on both branches of each and the larger spectral radius is the margin.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ..core.apex import Command
from ..core.params import ApexState, ControllerParams, ModelParams, SimParams
from .fixed_point import Gait, apex_map

N_Z = 7
# plant outputs: next apex (y, x_dot, theta, theta_dot), mean pitch over the step
# and over the stance (theta_dot at take-off equals the next apex's: no torque in flight)
N_W = 6


def step_outputs(model: ModelParams, sim: SimParams, z, drop: float = 0.0) -> np.ndarray:
    y, xd, th, thd, ttd, rmag, tvp, sign, frame = z
    nxt, res = apex_map(model, sim, ApexState(y=y, x_dot=xd, theta=th, theta_dot=thd),
                        Command(0, ttd, sign * rmag, tvp, frame), drop)
    return np.r_[nxt, res.mean_theta_step, res.mean_theta_stance]


@dataclass(frozen=True)
class PlantLinearisation:
    z0: np.ndarray       # fixed point (y, x_dot, theta, theta_dot, theta_td, |r|, theta_vp)
    w0: np.ndarray       # outputs at the fixed point
    A: np.ndarray        # d w / d z (N_W x N_Z)
    open_loop_eigs: np.ndarray   # apex map with commands held


def linearise(gait: Gait, sim: SimParams, rel_step: float = 1e-6) -> PlantLinearisation:
    c = gait.command
    sign = 1.0 if c.r_vp > 0 else -1.0
    z0 = np.array([gait.apex.y, gait.apex.x_dot, gait.apex.theta, gait.apex.theta_dot,
                   c.theta_td, abs(c.r_vp), c.theta_vp])
    f = lambda z: step_outputs(gait.model, sim, list(z) + [sign, c.vp_frame], gait.drop)
    w0 = f(z0)
    A = np.zeros((N_W, N_Z))
    for j in range(N_Z):
        h = rel_step * max(1.0, abs(z0[j]))
        zp, zm = z0.copy(), z0.copy()
        zp[j] += h
        zm[j] -= h
        A[:, j] = (f(zp) - f(zm)) / (2 * h)
    open_loop = np.linalg.eigvals(A[:4, :4])
    return PlantLinearisation(z0, w0, A, open_loop)


def closed_loop_matrices(lin: PlantLinearisation, cp: ControllerParams):
    """Closed-loop Jacobians, one per branch of the |.| kinks of eqs. 3 and 4a, keyed by
    (s_theta, s_r): the signs of theta_des - theta (eq. 3) and of theta_dot_TO - theta_dot(0)
    (eq. 4a) on that branch. A theta_des away from the fixed point's pitch fixes s_theta."""
    A = lin.A
    th_star = lin.w0[2]
    mats = {}
    s_theta_opts = [np.sign(cp.theta_des - th_star)] if cp.theta_des != th_star else [1.0, -1.0]
    bar_row = 4 if cp.theta_bar_window == "step" else 5
    vp_row = 5 if cp.theta_vp_window == "stance" else 4
    for s_th, s_r in itertools.product(s_theta_opts, (1.0, -1.0)):
        M = np.zeros((N_Z, N_Z))
        M[:4] = A[:4]
        e = np.eye(N_Z)
        ky = cp.k_y * (A[0] - e[0])                       # level: ground terms vanish
        M[4] = (e[4] + ky - cp.k_xdot0 * A[1] + cp.k_xdot * (A[1] - e[1])
                - cp.k_theta * s_th * A[2] - cp.k_theta_bar * A[bar_row])
        M[5] = 0.5 * (e[5] - cp.k_r * s_r * A[3])         # |theta_dot_TO - theta_dot_0|
        M[6] = -cp.k_theta_vp * A[vp_row]
        mats[(float(s_th), s_r)] = M
    return mats


def spectral_radius(lin: PlantLinearisation, cp: ControllerParams) -> float:
    return max(float(np.max(np.abs(np.linalg.eigvals(M)))) for M in closed_loop_matrices(lin, cp).values())
