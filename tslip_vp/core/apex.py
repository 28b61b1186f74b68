"""Apex-to-apex control laws: leg angle (eq. 3), VP radius (4a) and angle (4b).

At apex i the laws turn what was measured over step i-1 into the command for
step i. Deterministic; one implementation, compiled (`apex_law`, on a controller's
row of parameters and state, layout.C_*): the controller node and the in-process
engine call it through `ApexLaws`, the batch kernel (kernel.run_members) directly,
so every caller performs the same floating-point operations. Readings of the
paper: CONVENTIONS.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from math import copysign
from typing import Optional

import numpy as np
from numba import njit

from . import layout as L
from .layout import (
    C_THTD0, C_RVP0, C_THVP0, C_FRAME, C_XDOT_DES, C_THETA_DES, C_LEG_C, C_K, C_SG,
    C_OFF_THTD, C_OFF_THTD_SLOPE, C_OFF_RVP, C_OFF_THVP, C_OFF_LD, C_OFF_LD_DROP,
    C_CONSECUTIVE, C_KYREF, C_RVP_MAGNITUDE, C_BAR_STEP, C_VP_STANCE, C_THTD, C_PREV_Y,
    C_PREV_XD, C_PREV_GROUND, C_GROUND_BEFORE_PREV, C_THD0, C_LAST_CHANGE, C_CMD_STEP,
    C_CMD_THTD, C_CMD_RVP, C_CMD_THVP, C_CMD_C, C_WINDOW, C_HEAD, C_CHANGES,
    KY_GROUND_LAST, KY_WORLD, KY_SIGNED,
)
from .params import LAW_GAINS, ControllerParams, offset3, slope_u


@dataclass(frozen=True)
class ApexInfo:
    """What the laws need at apex i (ContactEvent APEX)."""
    step: int                   # i: the step that starts at this apex
    y: float                    # CoM height (world) [m]
    x_dot: float                # [m/s]
    theta: float                # trunk pitch [rad]
    theta_dot: float            # [rad/s]
    ground: float               # ground of step i, under the robot after the apex [m]
    mean_theta_step: float      # mean pitch over step i-1 (apex to apex) [rad]
    mean_theta_stance: float    # mean pitch over the stance of step i-1 [rad]
    theta_dot_takeoff: float    # pitch rate at the take-off of step i-1 [rad/s]


@dataclass(frozen=True)
class Command:
    """TouchdownCommand: what the plant uses for step `step`."""
    step: int
    theta_td: float
    r_vp: float
    theta_vp: float
    vp_frame: int
    # the bilinear leg damping c for this step's stance [N s/m^2]; None: the plant's model
    # value (the gait solver's one-step maps; a controller always sets it)
    leg_damping: Optional[float] = None


class ApexLaws:
    """Eq. 3 integrates theta_td from its own (offset-free) value; eq. 4a averages r_vp
    from the radius in force over the last step; eq. 4b has no memory. The step offsets
    are functions of the ground change perceived at this apex, added to this step's law
    values: theta_td's and theta_vp's act on this step only, r_vp's then relaxes through
    4a's average (halving every step), as in the paper. None accumulates (CONVENTIONS.md).
    The leg damping is commanded from the running estimate of the ground change per step
    (a single drop raises it for a few steps, a downhill for as long as it lasts).

    The parameters and the state live in the row `C` (layout.C_*), which `apex_law`
    advances; this class is its Python face."""

    def __init__(self, cp: ControllerParams, apex0: ApexInfo, leg_damping: float):
        """apex0: the initial apex (t = 0); its pitch rate is the reference of eq. 4a.
        leg_damping: the robot's level damping c (the model's), commanded on level ground."""
        self.cp = cp
        self.leg_damping = leg_damping
        self.C = law_row(cp, leg_damping, apex0)
        self._command = Command(0, cp.theta_td, cp.r_vp, cp.theta_vp, cp.frame,
                                float(self.C[C_CMD_C]))

    @property
    def command(self) -> Command:
        """The command in force: the last one the laws made (or the initial one)."""
        return self._command

    @command.setter
    def command(self, c: Command):
        """Put another command in force (the r_vp that eq. 4a averages from)."""
        self._command = c
        self.C[C_CMD_STEP], self.C[C_CMD_THTD], self.C[C_CMD_RVP], self.C[C_CMD_THVP] = (
            c.step, c.theta_td, c.r_vp, c.theta_vp)
        self.C[C_CMD_C] = math.nan if c.leg_damping is None else c.leg_damping

    def sync(self):
        """The command in force from C, after the batch kernel ran the laws there."""
        c = self.C.tolist()
        if int(c[C_CMD_STEP]) != self._command.step:
            self._command = Command(int(c[C_CMD_STEP]), c[C_CMD_THTD], c[C_CMD_RVP],
                                    c[C_CMD_THVP], self.cp.frame, c[C_CMD_C])

    def reference_ground(self, ground: float):
        """The ground of step 0, for a controller that learns it only at the first
        touch-down (ground_input 'touchdown'): the reference of the first perceived change."""
        self.C[C_PREV_GROUND] = self.C[C_GROUND_BEFORE_PREV] = ground

    @property
    def slope(self) -> float:
        """The estimate of the ground change per step: the mean over the last slope_window
        apexes of the perceived changes ('mean': a downhill ramps it up over that many
        steps, a single drop raises it for that many steps) or of their repeated parts
        ('consecutive': a single drop leaves it at 0, a downhill ramps it up from its
        second apex)."""
        return law_slope(self.C)

    def perceived_drop(self, a: ApexInfo) -> float:
        """The ground change the controller perceives at apex i: the ground of step i (in
        the APEX event) minus that of step i-1 (< 0: a drop)."""
        return a.ground - float(self.C[C_PREV_GROUND])

    def on_apex(self, a: ApexInfo) -> Command:
        theta_td, r_vp, theta_vp, c = apex_law(
            self.C, a.step, a.y, a.x_dot, a.theta, a.ground, a.mean_theta_step,
            a.mean_theta_stance, a.theta_dot_takeoff)
        self._command = Command(a.step, theta_td, r_vp, theta_vp, self.cp.frame, c)
        return self._command


def law_row(cp: ControllerParams, leg_damping: float, apex0: ApexInfo) -> np.ndarray:
    """The row C of a controller's apex laws at its initial apex (layout.C_*)."""
    n = cp.slope_window
    C = np.zeros(C_CHANGES + n)
    C[C_THTD0], C[C_RVP0], C[C_THVP0], C[C_FRAME] = cp.theta_td, cp.r_vp, cp.theta_vp, cp.frame
    C[C_XDOT_DES], C[C_THETA_DES], C[C_LEG_C] = cp.xdot_des, cp.theta_des, leg_damping
    C[C_K:C_K + len(LAW_GAINS)] = [getattr(cp, g) for g in LAW_GAINS]
    C[C_SG:C_SG + len(LAW_GAINS)] = cp.slope_gains
    for j, name in ((C_OFF_THTD, "theta_td_offset"), (C_OFF_THTD_SLOPE, "theta_td_slope_offset"),
                    (C_OFF_RVP, "r_vp_offset"), (C_OFF_THVP, "theta_vp_offset"),
                    (C_OFF_LD, "leg_damping_offset"), (C_OFF_LD_DROP, "leg_damping_drop_offset")):
        C[j:j + 3] = getattr(cp, name)
    C[C_CONSECUTIVE] = cp.slope_estimate == "consecutive"
    C[C_KYREF] = L.KY_REFERENCES[cp.ky_reference]
    C[C_RVP_MAGNITUDE] = cp.r_vp_law == "magnitude"
    C[C_BAR_STEP] = cp.theta_bar_window == "step"
    C[C_VP_STANCE] = cp.theta_vp_window == "stance"
    C[C_THTD] = cp.theta_td
    C[C_PREV_Y], C[C_PREV_XD], C[C_PREV_GROUND] = apex0.y, apex0.x_dot, apex0.ground
    C[C_GROUND_BEFORE_PREV] = apex0.ground
    C[C_THD0] = apex0.theta_dot
    C[C_WINDOW] = n
    C[C_CMD_STEP], C[C_CMD_THTD], C[C_CMD_RVP], C[C_CMD_THVP] = 0, cp.theta_td, cp.r_vp, cp.theta_vp
    C[C_CMD_C] = law_damping(C, 0.0, law_slope(C))
    return C


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _offset(C, j, dy):
    """The offset function whose coefficients are C[j:j+3], at dy."""
    return offset3(C[j], C[j + 1], C[j + 2], dy)


@njit(cache=True, error_model="numpy", _nrt=False)
def law_slope(C):
    """ApexLaws.slope: the mean of the last slope_window changes, oldest first (as the sum
    of a deque of them, from 0)."""
    n = int(C[C_WINDOW])
    h = int(C[C_HEAD])
    s = 0.0
    for j in range(n):
        s += C[C_CHANGES + (h + j) % n]
    return s / n


@njit(cache=True, error_model="numpy", _nrt=False)
def law_damping(C, dy, slope):
    """c + the slope's damping at the running estimate + the drop's at dy, the change the
    step offsets answer at this apex (this step only), clipped at 0."""
    v = C[C_LEG_C] + _offset(C, C_OFF_LD, slope) + _offset(C, C_OFF_LD_DROP, dy)
    return v if v > 0.0 else 0.0


@njit(cache=True, error_model="numpy", _nrt=False)
def apex_law(C, step, y, x_dot, theta, ground, mean_theta_step, mean_theta_stance,
             theta_dot_takeoff):
    """The command for step `step` from apex `step` (ApexInfo's fields; theta_dot is not
    read): advances the laws' state in C; returns (theta_td, r_vp, theta_vp, leg damping).
    max(0, x) and min(a, b) are written as Python's builtins evaluate them."""
    # the perceived change, split into the part the step offsets answer and the slope's
    d = ground - C[C_PREV_GROUND]
    n = int(C[C_WINDOW])
    h = int(C[C_HEAD])
    if C[C_CONSECUTIVE] > 0.5:
        last = C[C_LAST_CHANGE]
        rep = 0.0
        if d * last > 0.0:
            a_d, a_l = abs(d), abs(last)
            rep = copysign(a_l if a_l < a_d else a_d, d)
        C[C_CHANGES + h] = rep
        dy = d - rep
    else:
        C[C_CHANGES + h] = d
        dy = d
    C[C_HEAD] = (h + 1) % n
    C[C_LAST_CHANGE] = d
    slope = law_slope(C)
    # the gains at the slope estimate: each plus its slope gain times u(s), k_r >= 0
    u = slope_u(slope)
    k_y = C[C_K] + C[C_SG] * u
    k_xdot0 = C[C_K + 1] + C[C_SG + 1] * u
    k_xdot = C[C_K + 2] + C[C_SG + 2] * u
    k_theta = C[C_K + 3] + C[C_SG + 3] * u
    k_theta_bar = C[C_K + 4] + C[C_SG + 4] * u
    k_r = C[C_K + 5] + C[C_SG + 5] * u
    k_r = k_r if k_r > 0.0 else 0.0
    k_theta_vp = C[C_K + 6] + C[C_SG + 6] * u
    # eq. 3's height change
    ref = int(C[C_KYREF])
    py, pg = C[C_PREV_Y], C[C_PREV_GROUND]
    if ref == KY_WORLD:
        dh = y - py
    elif ref == KY_SIGNED:           # eq. 3 literally, dy_GND signed (< 0 for a drop)
        dh = (y - py) + (ground - pg)
    elif ref == KY_GROUND_LAST:      # height above the ground the robot last stood on
        dh = (y - pg) - (py - C[C_GROUND_BEFORE_PREV])
    else:                            # above the ground of the coming step
        dh = (y - ground) - (py - pg)
    theta_des = C[C_THETA_DES]
    mean_bar = mean_theta_step if C[C_BAR_STEP] > 0.5 else mean_theta_stance
    C[C_THTD] = (C[C_THTD]
                 + k_y * dh
                 + k_xdot0 * (C[C_XDOT_DES] - x_dot)
                 + k_xdot * (x_dot - C[C_PREV_XD])
                 + k_theta * abs(theta_des - theta)
                 + k_theta_bar * (theta_des - mean_bar))
    theta_td = C[C_THTD] + _offset(C, C_OFF_THTD, dy) + _offset(C, C_OFF_THTD_SLOPE, slope)

    # the offsets are exactly zero where the ground does not change
    d_rate = abs(theta_dot_takeoff - C[C_THD0])
    r0 = C[C_RVP0]
    if C[C_RVP_MAGNITUDE] > 0.5:
        # max(0, .) acts on the radius magnitude; the side (above/below) is kept; an
        # offset larger than the magnitude moves the VP across the CoM, as 4a's sum would
        v = abs(r0) - k_r * d_rate
        mag = 0.5 * (abs(C[C_CMD_RVP]) + (v if v > 0.0 else 0.0))
        r_vp = copysign(1.0, r0) * (mag + _offset(C, C_OFF_RVP, dy))
    else:
        v = r0 - k_r * d_rate
        r_vp = 0.5 * (C[C_CMD_RVP] + (v if v > 0.0 else 0.0)) + _offset(C, C_OFF_RVP, dy)

    mean_vp = mean_theta_stance if C[C_VP_STANCE] > 0.5 else mean_theta_step
    theta_vp = C[C_THVP0] + k_theta_vp * (theta_des - mean_vp) + _offset(C, C_OFF_THVP, dy)

    C[C_GROUND_BEFORE_PREV] = pg
    C[C_PREV_Y], C[C_PREV_XD], C[C_PREV_GROUND] = y, x_dot, ground
    c = law_damping(C, dy, slope)
    C[C_CMD_STEP], C[C_CMD_THTD], C[C_CMD_RVP], C[C_CMD_THVP], C[C_CMD_C] = (
        step, theta_td, r_vp, theta_vp, c)
    return theta_td, r_vp, theta_vp, c
