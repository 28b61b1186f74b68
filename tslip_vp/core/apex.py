"""Apex-to-apex control laws: leg angle (eq. 3), VP radius (4a) and angle (4b).

At apex i the laws turn what was measured over step i-1 into the command for
step i. Pure Python, deterministic; the controller node and the in-process
engine both use this class. Readings of the paper: CONVENTIONS.md.
"""
from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass
from typing import Optional

from .params import LAW_GAINS, ControllerParams, offset_value, slope_fraction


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
    (a single drop raises it for a few steps, a downhill for as long as it lasts)."""

    def __init__(self, cp: ControllerParams, apex0: ApexInfo, leg_damping: float):
        """apex0: the initial apex (t = 0); its pitch rate is the reference of eq. 4a.
        leg_damping: the robot's level damping c (the model's), commanded on level ground."""
        self.cp = cp
        self.leg_damping = leg_damping
        self._gains_u, self._gains_k = None, None      # _gains' last u and its gains
        self._changes = deque([0.0] * cp.slope_window, maxlen=cp.slope_window)
        self._last_change = 0.0             # dy of the apex before (slope_estimate 'consecutive')
        self.command = Command(0, cp.theta_td, cp.r_vp, cp.theta_vp, cp.frame,
                               self._damping())
        self._theta_td = cp.theta_td        # eq. 3's state: the law's value without offsets
        self._prev = apex0
        self._ground_before_prev = apex0.ground
        self._theta_dot0 = apex0.theta_dot

    def reference_ground(self, ground: float):
        """The ground of step 0, for a controller that learns it only at the first
        touch-down (ground_input 'touchdown'): the reference of the first perceived change."""
        self._prev = dataclasses.replace(self._prev, ground=ground)
        self._ground_before_prev = ground

    @property
    def slope(self) -> float:
        """The estimate of the ground change per step: the mean over the last slope_window
        apexes of the perceived changes ('mean': a downhill ramps it up over that many
        steps, a single drop raises it for that many steps) or of their repeated parts
        ('consecutive': a single drop leaves it at 0, a downhill ramps it up from its
        second apex)."""
        return sum(self._changes) / len(self._changes)

    def _split(self, dy: float) -> float:
        """The part of dy the step offsets answer (the rest is the slope's)."""
        if self.cp.slope_estimate == "consecutive":
            last = self._last_change
            rep = math.copysign(min(abs(dy), abs(last)), dy) if dy * last > 0.0 else 0.0
            self._changes.append(rep)
            step = dy - rep
        else:
            self._changes.append(dy)
            step = dy
        self._last_change = dy
        return step

    def _gains(self, slope: float) -> dict:
        """The apex laws' gains at the slope estimate: each plus its slope gain times u(s)
        (k_r kept >= 0); on level ground, after a single drop, the gains themselves. Kept
        for the last u (most apexes have the one before's: on level ground u = 0)."""
        cp, u = self.cp, slope_fraction(slope)
        if u == self._gains_u:          # u >= 0, never -0.0 or NaN (slope_fraction)
            return self._gains_k
        k = {n: getattr(cp, n) + g * u for n, g in zip(LAW_GAINS, cp.slope_gains)}
        k["k_r"] = max(0.0, k["k_r"])
        self._gains_u, self._gains_k = u, k
        return k

    def _damping(self, dy: float = 0.0, slope: Optional[float] = None) -> float:
        """c + the slope's damping at the running estimate (slope, if given) + the drop's at
        dy, the change the step offsets answer at this apex (this step only), clipped at 0."""
        s = self.slope if slope is None else slope
        return max(0.0, self.leg_damping + offset_value(self.cp.leg_damping_offset, s)
                   + offset_value(self.cp.leg_damping_drop_offset, dy))

    def perceived_drop(self, a: ApexInfo) -> float:
        """The ground change the controller perceives at apex i: the ground of step i (in
        the APEX event) minus that of step i-1 (< 0: a drop)."""
        return a.ground - self._prev.ground

    def _height_change(self, a: ApexInfo) -> float:
        p = self._prev
        ref = self.cp.ky_reference
        if ref == "world":
            return a.y - p.y
        if ref == "signed":          # eq. 3 literally, dy_GND signed (< 0 for a drop)
            return (a.y - p.y) + (a.ground - p.ground)
        if ref == "ground_last":     # height above the ground the robot last stood on
            return (a.y - p.ground) - (p.y - self._ground_before_prev)
        return (a.y - a.ground) - (p.y - p.ground)   # above the ground of the coming step

    def on_apex(self, a: ApexInfo) -> Command:
        cp, c = self.cp, self.command
        dy = self._split(self.perceived_drop(a))     # the change the step offsets answer
        slope = self.slope
        mean_bar = a.mean_theta_step if cp.theta_bar_window == "step" else a.mean_theta_stance
        k = self._gains(slope)
        self._theta_td = (self._theta_td
                          + k["k_y"] * self._height_change(a)
                          + k["k_xdot0"] * (cp.xdot_des - a.x_dot)
                          + k["k_xdot"] * (a.x_dot - self._prev.x_dot)
                          + k["k_theta"] * abs(cp.theta_des - a.theta)
                          + k["k_theta_bar"] * (cp.theta_des - mean_bar))
        theta_td = (self._theta_td + offset_value(cp.theta_td_offset, dy)
                    + offset_value(cp.theta_td_slope_offset, slope))

        # the offsets are exactly zero where the ground does not change
        d_rate = abs(a.theta_dot_takeoff - self._theta_dot0)
        if cp.r_vp_law == "magnitude":
            # max(0, .) acts on the radius magnitude; the side (above/below) is kept; an
            # offset larger than the magnitude moves the VP across the CoM, as 4a's sum would
            mag = 0.5 * (abs(c.r_vp) + max(0.0, abs(cp.r_vp) - k["k_r"] * d_rate))
            r_vp = math.copysign(1.0, cp.r_vp) * (mag + offset_value(cp.r_vp_offset, dy))
        else:
            r_vp = (0.5 * (c.r_vp + max(0.0, cp.r_vp - k["k_r"] * d_rate))
                    + offset_value(cp.r_vp_offset, dy))

        mean_vp = a.mean_theta_stance if cp.theta_vp_window == "stance" else a.mean_theta_step
        theta_vp = (cp.theta_vp + k["k_theta_vp"] * (cp.theta_des - mean_vp)
                    + offset_value(cp.theta_vp_offset, dy))

        self._ground_before_prev = self._prev.ground
        self._prev = a
        self.command = Command(a.step, theta_td, r_vp, theta_vp, cp.frame,
                               self._damping(dy, slope))
        return self.command
