"""Parameters of the model, the simulation and the controller, validated.

Every value is checked when the object is built: a bad value raises
ParameterError naming the parameter and the value. Units: SI, angles in rad.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, asdict, replace
from typing import Optional, Tuple

import numpy as np
from numba import njit

from . import layout as L


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter."""


def _check(name, value, *, positive=False, nonneg=False, lo=None, hi=None, choices=None,
           integer=False):
    if choices is not None:
        if value not in choices:
            raise ParameterError(f"parameter '{name}' = {value!r} is not one of {sorted(choices)}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"parameter '{name}' = {value!r} is not a number")
    if not math.isfinite(value):
        raise ParameterError(f"parameter '{name}' = {value!r} is not finite")
    if integer and int(value) != value:
        raise ParameterError(f"parameter '{name}' = {value!r} is not an integer")
    if positive and not value > 0:
        raise ParameterError(f"parameter '{name}' = {value!r} must be > 0")
    if nonneg and not value >= 0:
        raise ParameterError(f"parameter '{name}' = {value!r} must be >= 0")
    if lo is not None and value < lo:
        raise ParameterError(f"parameter '{name}' = {value!r} must be >= {lo}")
    if hi is not None and value > hi:
        raise ParameterError(f"parameter '{name}' = {value!r} must be <= {hi}")


@dataclass(frozen=True)
class ModelParams:
    """TSLIP model: literature defaults (Drama et al. 2019); c is set per gait."""
    m: float = 80.0          # trunk mass [kg]
    J: float = 4.58          # trunk moment of inertia about the CoM [kg m^2]
    l0: float = 1.0          # leg rest length [m]
    k: float = 20000.0       # leg stiffness [N/m]
    d_hip: float = 0.1       # hip below the CoM along the trunk axis [m]
    g: float = 9.81          # gravity [m/s^2]
    c: float = 0.0           # bilinear leg damping [N s/m^2]: F_dp = c * ldot * (l - l0)

    def __post_init__(self):
        for n in ("m", "J", "l0", "k", "g"):
            _check(n, getattr(self, n), positive=True)
        _check("d_hip", self.d_hip, nonneg=True)
        if not self.d_hip < self.l0:
            raise ParameterError(f"parameter 'd_hip' = {self.d_hip!r} must be < l0 = {self.l0!r}")
        _check("c", self.c, nonneg=True)


@dataclass(frozen=True)
class SimParams:
    """How the plant is integrated and when an episode ends."""
    mode: str = "sampled"            # 'sampled' (hip torque held per tick) | 'continuous'
    control_rate: float = 1000.0     # controller rate [Hz] (sampled mode)
    h_max: float = 1e-3              # sampled mode: largest RK4 substep [s] (one per 1 kHz tick)
    h_cont: float = 2e-2             # continuous mode: step of the order-10 extrapolation integrator [s]
    y_min: float = 0.5               # fall: CoM height above ground below this [m]
    y_max: float = 5.0               # fall: CoM height above ground above this [m]
    theta_min: float = math.radians(30.0)    # fall: trunk pitch below this [rad]
    theta_max: float = math.radians(150.0)   # fall: trunk pitch above this [rad]
    t_step_max: float = 5.0          # fall: a step longer than this [s]
    tau_max: float = 5000.0          # hip torque limit [N m]; a larger command is refused
    # the plant reports the ground height (State.ground_height, the APEX event's ground);
    # false: NaN there, a robot that does not perceive the terrain (CONVENTIONS.md)
    ground_sensing: bool = True

    def __post_init__(self):
        _check("mode", self.mode, choices={"sampled", "continuous"})
        if not isinstance(self.ground_sensing, bool):
            raise ParameterError(f"parameter 'ground_sensing' = {self.ground_sensing!r} is not "
                                 "true or false")
        for n in ("control_rate", "h_max", "h_cont", "y_max", "t_step_max", "tau_max"):
            _check(n, getattr(self, n), positive=True)
        _check("y_min", self.y_min, nonneg=True)
        _check("theta_min", self.theta_min, lo=0.0, hi=math.pi)
        _check("theta_max", self.theta_max, lo=0.0, hi=math.pi)
        if not self.y_min < self.y_max:
            raise ParameterError(f"parameter 'y_min' = {self.y_min!r} must be < y_max = {self.y_max!r}")
        if not self.theta_min < self.theta_max:
            raise ParameterError(
                f"parameter 'theta_min' = {self.theta_min!r} must be < theta_max = {self.theta_max!r}")

    @property
    def period(self) -> float:
        return 1.0 / self.control_rate


@dataclass(frozen=True)
class ApexState:
    """Initial apex (the state at t = 0, vertical velocity zero)."""
    x: float = 0.0
    y: float = 1.0           # CoM height [m] (world frame; ground of step 0 at terrain.ground(0))
    x_dot: float = 5.0
    theta: float = math.pi / 2
    theta_dot: float = 0.0

    def __post_init__(self):
        for f_ in fields(self):
            _check(f_.name, getattr(self, f_.name))


# the drop at which the offset functions' variable u is 1: the paper's largest step
OFFSET_DROP_SCALE = 0.4     # [m]
OFFSETS = ("r_vp_offset", "theta_vp_offset", "theta_td_offset")
# the apex laws' gains (eqs. 3, 4a, 4b), in the order of ControllerParams.slope_gains
LAW_GAINS = ("k_y", "k_xdot0", "k_xdot", "k_theta", "k_theta_bar", "k_r", "k_theta_vp")


def _coefficients(name, value, n: int = 3) -> Tuple[float, ...]:
    """n finite coefficients (an offset function's three by default), as a tuple of floats."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != n:
        what = "three coefficients [a1, a2, a3]" if n == 3 else \
            f"{n} numbers (one per {', '.join(LAW_GAINS)})"
        raise ParameterError(f"parameter '{name}' = {value!r} must be a list of {what}")
    for j, v in enumerate(value):
        _check(f"{name}[{j}]", v)
    return tuple(float(v) for v in value)


@njit(cache=True, error_model="numpy", _nrt=False)
def slope_u(s):
    """slope_fraction, compiled (the apex laws' own)."""
    u = -s / OFFSET_DROP_SCALE
    return u if u > 0.0 else 0.0         # max(0.0, u): 0.0 for -0.0 and NaN too


@njit(cache=True, error_model="numpy", _nrt=False)
def offset3(a1, a2, a3, dy):
    """offset_value, compiled (the apex laws' own)."""
    u = -dy / OFFSET_DROP_SCALE
    return a1 * u + a2 * u * abs(u) + a3 * u * u * u


def slope_fraction(s: float) -> float:
    """u of a slope estimate s (ground change per step, < 0 downhill) for the slope gains:
    -s / OFFSET_DROP_SCALE downhill (1 at 40 cm per step), 0 level or uphill."""
    return slope_u(float(s))


def offset_value(coefficients, dy: float) -> float:
    """An offset function at the perceived ground change dy (< 0: a drop):
    a1 u + a2 u |u| + a3 u^3 with u = -dy / OFFSET_DROP_SCALE. Odd in dy, zero at dy = 0."""
    a1, a2, a3 = coefficients
    return offset3(float(a1), float(a2), float(a3), float(dy))


@dataclass(frozen=True)
class ControllerParams:
    """VP control: the apex laws (eqs. 3, 4a, 4b) and the VP hip law (eq. 1).

    The leg-angle law (eq. 3), applied at every apex i >= 1:
      theta_td_i = theta_td_{i-1} + k_y dh + k_xdot0 (xdot_des - xdot_i)
                   + k_xdot (xdot_i - xdot_{i-1}) + k_theta |theta_des - theta_i|
                   + k_theta_bar (theta_des - mean theta over step i-1)
    """
    vp_type: str = "vp_b"            # 'vp_a' (body frame) | 'vp_b' (world frame)
    r_vp: float = -0.3               # desired VP radius r_vp^DES [m]: > 0 above, < 0 below the CoM
    theta_vp: float = 0.0            # desired VP angle theta_vp^DES [rad]
    theta_td: float = 1.2            # leg angle at touch-down of step 0 [rad]
    xdot_des: float = 5.0            # target apex speed [m/s]
    theta_des: float = math.pi / 2   # target trunk pitch [rad] (use the gait's own mean)
    k_y: float = 0.0                 # [rad/m]
    k_xdot0: float = 0.0             # [rad s/m]
    k_xdot: float = 0.0              # [rad s/m]
    k_theta: float = 0.0             # [1]
    k_theta_bar: float = 0.0         # [1]
    k_r: float = 0.0                 # k_rVP [m s/rad]
    k_theta_vp: float = 0.0          # [1]
    # step offsets (paper III-C, r'_vp and theta'_vp; theta_td's is an extension): closed-form
    # functions of the ground change dy the controller perceives at an apex, each the three
    # coefficients (a1, a2, a3) of  a1 u + a2 u |u| + a3 u^3,  u = -dy / OFFSET_DROP_SCALE
    # (u = 1 for a 40 cm drop). Added to that step's nominal law value (CONVENTIONS.md).
    r_vp_offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)      # on |r_vp| [m]
    theta_vp_offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)  # [rad]
    theta_td_offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)  # [rad]
    # the leg damping the controller commands for a step (TouchdownCommand.leg_damping):
    # max(0, c + f(s)) with c the model's (the robot's level damping) and f of the same form
    # at the controller's estimate s of the ground change per step: the mean of the ground
    # changes perceived at the last slope_window apexes (CONVENTIONS.md, "Leg damping")
    leg_damping_offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)  # [N s/m^2]
    slope_window: int = 1            # apexes [1]
    # what the slope estimate s averages: 'mean' every perceived change dy (a single drop
    # counts), 'consecutive' only the part of dy the change before it repeats (same sign,
    # the smaller magnitude): a slope, not a single drop; the step offsets then act on the
    # rest, dy minus that part (CONVENTIONS.md, "Leg damping")
    slope_estimate: str = "mean"
    # the touch-down angle a slope needs, a function of s of the offsets' form [rad]
    theta_td_slope_offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    # the apex laws' gains on a slope: each of LAW_GAINS plus its entry times u(s) (u = 1 at
    # 40 cm per step, the offsets' u), k_r clipped at 0 (CONVENTIONS.md, "Leg damping")
    slope_gains: Tuple[float, ...] = (0.0,) * 7
    # the damping a drop's own step adds, a function of the offsets' form at the change the
    # step offsets answer (dy, less a slope's repeated part); that step only [N s/m^2]
    leg_damping_drop_offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    # readings where the paper is loose (CONVENTIONS.md, "Readings")
    ky_reference: str = "ground_next"   # 'ground_next' | 'ground_last' | 'world' | 'signed'
    r_vp_law: str = "magnitude"         # 'magnitude' (sign kept) | 'literal'
    theta_bar_window: str = "step"      # k_theta_bar mean over: 'step' (apex-apex) | 'stance'
    theta_vp_window: str = "stance"     # VP-angle law mean over: 'stance' | 'step'
    # where the controller's ground comes from (CONVENTIONS.md, "Unperceived drops"):
    # 'apex' the APEX event's ground (perceived before the step), 'touchdown' the foot
    # height at the last touch-down (no ground field read; a drop is seen one step late),
    # 'none' no ground at all (the laws on the body state alone)
    ground_input: str = "apex"

    def __post_init__(self):
        _check("vp_type", self.vp_type, choices={"vp_a", "vp_b"})
        for n in ("r_vp", "theta_vp", "theta_td", "xdot_des", "theta_des", "k_y", "k_xdot0",
                  "k_xdot", "k_theta", "k_theta_bar", "k_r", "k_theta_vp"):
            _check(n, getattr(self, n))
        _check("theta_td", self.theta_td, lo=0.0, hi=math.pi)
        for n in OFFSETS + ("leg_damping_offset", "theta_td_slope_offset",
                            "leg_damping_drop_offset"):
            object.__setattr__(self, n, _coefficients(n, getattr(self, n)))
        object.__setattr__(self, "slope_gains", _coefficients("slope_gains", self.slope_gains,
                                                              len(LAW_GAINS)))
        _check("slope_window", self.slope_window, integer=True, lo=1)
        object.__setattr__(self, "slope_window", int(self.slope_window))
        _check("slope_estimate", self.slope_estimate, choices={"mean", "consecutive"})
        if self.r_vp == 0.0:
            raise ParameterError("parameter 'r_vp' = 0.0: the VP must not sit on the CoM")
        _check("ky_reference", self.ky_reference, choices={"ground_next", "ground_last", "world",
                                                           "signed"})
        _check("r_vp_law", self.r_vp_law, choices={"magnitude", "literal"})
        _check("theta_bar_window", self.theta_bar_window, choices={"step", "stance"})
        _check("theta_vp_window", self.theta_vp_window, choices={"step", "stance"})
        _check("ground_input", self.ground_input, choices={"apex", "touchdown", "none"})

    @property
    def frame(self) -> int:
        return L.FRAME_BODY if self.vp_type == "vp_a" else L.FRAME_WORLD


def pack_params(model: ModelParams, sim: SimParams) -> np.ndarray:
    """The kernel's parameter array P."""
    P = np.zeros(L.N_P)
    P[L.P_M], P[L.P_J], P[L.P_L0], P[L.P_K] = model.m, model.J, model.l0, model.k
    P[L.P_C], P[L.P_DH], P[L.P_G] = model.c, model.d_hip, model.g
    P[L.P_HMAX] = sim.h_max
    P[L.P_YMIN], P[L.P_YMAX] = sim.y_min, sim.y_max
    P[L.P_THMIN], P[L.P_THMAX] = sim.theta_min, sim.theta_max
    P[L.P_TSTEPMAX] = sim.t_step_max
    P[L.P_CONT] = 1.0 if sim.mode == "continuous" else 0.0
    P[L.P_TAUMAX] = sim.tau_max
    P[L.P_HCONT] = sim.h_cont
    P[L.P_PERIOD] = sim.period
    return P


def from_mapping(cls, data: dict, where: str = ""):
    """Build a params dataclass from a mapping, refusing unknown keys by name."""
    names = {f_.name for f_ in fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ParameterError(f"unknown parameter{'s' if len(unknown) > 1 else ''} "
                             f"{', '.join(repr(u) for u in unknown)}{' in ' + where if where else ''}")
    return cls(**data)


__all__ = ["ParameterError", "ModelParams", "SimParams", "ApexState", "ControllerParams",
           "OFFSET_DROP_SCALE", "OFFSETS", "offset_value",
           "pack_params", "from_mapping", "asdict", "replace"]
