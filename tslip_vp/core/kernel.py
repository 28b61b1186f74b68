"""The one simulation kernel: TSLIP hybrid dynamics with located events (numba).

Flight is ballistic and evaluated in closed form; stance is integrated with
classical RK4 on substeps of at most P[P_HMAX] together with the step's
work/impulse integrals. Every event (apex, touch-down, take-off, damping limit,
fall) is located inside its substep by regula falsi (Illinois) on the same
integrator, so event times are not rounded to a tick or a substep.

Entry points, all on the same code:
- `observe` and `tick`: one control tick, what the plant node calls;
- `run_sampled`: plant + sampled VP law in a compiled loop, until an event;
- `advance`: integrate to a time or the next apex (continuous mode);
- `run_batch`: each member of a batch to its next apex (or its end), with the
  sampled VP law per tick or the continuous one, and the step's result row
  (metrics.step_row). The engine is a batch of one.
- `run_members`: each member of a batch to the end of its run, its apexes answered
  by the apex laws (apex.apex_law) in the same loop (batch.simulate).
Same functions, same floating-point operations in every caller (nothing is
vectorised across ticks or members): results are bit-identical across callers.

Speed: hot paths take the scratch array W and row indices, never array
views (a view costs an allocation and a reference count per call), and the
stance right-hand side takes the state as scalars.
Conventions (frames, angles, signs): CONVENTIONS.md.
"""
from math import atan2, cos, sin, sqrt, ceil

import numpy as np
from numba import njit

from .layout import (
    T, X, Y, TH, XD, YD, THD, PHASE, FOOT_X, FOOT_Y, GROUND, GROUND_NEXT, STEP, TAU,
    THTD, RVP, THVP, VPFRAME, MID, AWAIT, DONE, DESC, T_APEX, T_TD, T_TO, THD_TO,
    TO_REASON, ACC0, N_ACC, N_S, I_TH_FLIGHT, PEAK_FY, PEAK_FX, MIN_FX, VP_C, VP_S, TD_S,
    P_M, P_J, P_L0, P_K, P_C, P_DH, P_G, P_HMAX, P_YMIN, P_YMAX, P_THMIN, P_THMAX,
    P_TSTEPMAX, P_CONT, P_TAUMAX, P_HCONT, P_PERIOD,
    O_T, O_PHASE, O_STEP, O_X, O_Y, O_XD, O_YD, O_TH, O_THD, O_FX, O_FY, O_L, O_LD,
    O_LA, O_FAX, O_GX, O_GY, O_TAU, O_GROUND, N_O,
    E_TYPE, E_REASON, E_TICK, E_OBS, MAX_EVENTS,
    I_ACTIVE, I_CODE, I_TICKS, I_NEV, I_NREC, I_MAXTICKS, I_APEX, I_TERMINAL, I_EACH,
    EV_TOUCHDOWN, EV_TAKEOFF, EV_APEX, EV_FALL, EV_DAMPING,
    R_NONE, R_LEG_LENGTH, R_GRF_ZERO, R_DAMPING, R_COM_LOW, R_COM_HIGH, R_PITCH,
    R_TRIP, R_TIME,
    RUN_APEX, RUN_END, RUN_FLUSH, RUN_TORQUE, RUN_AWAIT, RUN_IDLE,
)
from .apex import apex_law
from .layout import C_FRAME, FRAME_BODY, FRAME_WORLD
from .metrics import N_R, R_APEX_X_DOT, R_MEAN_THETA_STEP, R_MEAN_THETA_STANCE, step_row
from .vp import leg_vector, vp_direction, vp_hip_torque, vp_torque_on_leg

NZ = 6 + N_ACC          # stance ODE: 6 states + the step integrals
# root-finding stops once |g| is below these (m, N, m/s, m, m, rad, rad): far
# inside what the tests demand (|l - l0| <= 1e-9 m, |F_y| <= 1e-9 BW)
_G_TOL = (1e-13, 1e-10, 1e-13, 1e-13, 1e-13, 1e-13, 1e-13)
N_G_STANCE = 7          # stance event functions (see _stance_g)
N_G_FLIGHT = 5          # flight event functions (see _flight_g)
_ROOT_ITERS = 200

# rows of the scratch array W (work_arrays)
_ZA, _ZB, _KA, _KB = 0, 1, 2, 3          # substep start/end state and derivative
_K2, _K3, _K4 = 4, 5, 6                  # RK4 stages
_OUT, _KT = 8, 9                         # root search: state at the root, its derivative
_GA, _GB = 10, 11                        # event functions at the substep ends
_GF = 13                                 # flight event functions
# Gragg-Bulirsch-Stoer: modified midpoint with these substep counts, then
# polynomial (Aitken-Neville) extrapolation in h^2: order 10, 31 evaluations.
_GBS_N = (2, 4, 6, 8, 10)
_GBS_K = 5
_W_GBS = 14                 # first row of the extrapolation table (K x K rows, then 3)
_W_ROOT = _W_GBS + _GBS_K * _GBS_K + 3   # root search: base state, its derivative, best state
_BASE, _KBASE, _BEST = _W_ROOT, _W_ROOT + 1, _W_ROOT + 2
_GK, _GV = _W_ROOT + 3, _W_ROOT + 4      # geometry kept from the last stance tick (see _geometry)
N_WORK = _W_ROOT + 5


def work_arrays():
    """Scratch rows for the kernel: allocated once by each caller, not per tick."""
    return np.zeros((N_WORK, NZ))


# --------------------------------------------------------------------------
# stance
# --------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _stance_geometry(x, y, th, xd, yd, thd, S, P):
    """The torque-independent part of stance at (x, ..., theta_dot): pitch cos/sin,
    hip, leg length, unit foot -> hip, leg rate, compression, axial force, leg
    angular rate."""
    dh = P[P_DH]
    c_, s_, hx, hy, l, ux, uy = leg_vector(x, y, th, S[FOOT_X], S[FOOT_Y], dh)
    hxd = xd + dh * s_ * thd
    hyd = yd - dh * c_ * thd
    ld = ux * hxd + uy * hyd
    comp = P[P_L0] - l
    fax = comp * (P[P_K] - P[P_C] * ld)          # spring + bilinear damper, on the body along u
    lrate = (ux * hyd - uy * hxd) / l            # angular rate of u
    return c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _stance_loads(x, y, thd, c_, s_, l, ux, uy, ld, comp, fax, lrate, S, P):
    """Hip torque, GRF and powers from the stance geometry."""
    if P[P_CONT] > 0.5:
        ex, ey = vp_direction(c_, s_, S[VP_C], S[VP_S], S[VPFRAME])
        tau = vp_torque_on_leg(x, y, S[FOOT_X], S[FOOT_Y], ux, uy, l, fax, S[RVP], ex, ey)
    else:
        tau = S[TAU]
    ft = tau / l                                  # massless leg: tau = l * F_t
    fx = fax * ux - ft * uy
    fy = fax * uy + ft * ux
    p_sp = P[P_K] * comp * ld                     # power of the spring into the body
    p_dp = -P[P_C] * ld * ld * comp               # damper power (<= 0 while compressed)
    p_hip = tau * (lrate - thd)                   # tau * (leg rate - trunk rate)
    return tau, fx, fy, p_sp, p_dp, p_hip


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _stance_forces(x, y, th, xd, yd, thd, S, P):
    """Leg geometry, forces and powers in stance for the state (x, ..., theta_dot)."""
    c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate = _stance_geometry(x, y, th, xd, yd, thd, S, P)
    tau, fx, fy, p_sp, p_dp, p_hip = _stance_loads(x, y, thd, c_, s_, l, ux, uy, ld, comp, fax,
                                                   lrate, S, P)
    return l, ld, fax, tau, fx, fy, p_sp, p_dp, p_hip, hx, hy


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _rhs_from(W, rd, x, y, th, xd, yd, thd, l, ux, uy, ld, comp, fax, lrate, c_, s_, S, P):
    """Stance ODE right-hand side into row rd, from the geometry; returns (l, fx, fy)."""
    tau, fx, fy, p_sp, p_dp, p_hip = _stance_loads(x, y, thd, c_, s_, l, ux, uy, ld, comp, fax,
                                                   lrate, S, P)
    m = P[P_M]
    W[rd, 0] = xd
    W[rd, 1] = yd
    W[rd, 2] = thd
    W[rd, 3] = fx / m
    W[rd, 4] = fy / m - P[P_G]
    # J thdd = (r_CF x F): moment of the GRF about the CoM (paper eq. 2)
    W[rd, 5] = ((S[FOOT_X] - x) * fy - (S[FOOT_Y] - y) * fx) / P[P_J]
    W[rd, 6] = th
    W[rd, 7] = fy
    W[rd, 8] = min(fx, 0.0)
    W[rd, 9] = max(fx, 0.0)
    W[rd, 10] = max(p_sp, 0.0)
    W[rd, 11] = min(p_sp, 0.0)
    W[rd, 12] = p_dp
    W[rd, 13] = max(p_hip, 0.0)
    W[rd, 14] = min(p_hip, 0.0)
    return l, fx, fy


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _rhs(W, rd, x, y, th, xd, yd, thd, S, P):
    """Stance ODE right-hand side at (x, ..., theta_dot) into row rd; returns (l, fx, fy)."""
    c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate = _stance_geometry(x, y, th, xd, yd, thd, S, P)
    return _rhs_from(W, rd, x, y, th, xd, yd, thd, l, ux, uy, ld, comp, fax, lrate, c_, s_, S, P)


# The stance geometry at the end of a tick is the geometry at the start of the next
# one (same state, same operations): kept in rows _GK (valid flag, key) and _GV
# (values) of W, so a stance tick evaluates it 4 times (3 RK4 stages, the end), not 7.
# Valid only within one kernel call (W is shared by the members of a batch) and
# until the next event; used only if the state, foot and damping equal the key.
@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _geometry(W, x, y, th, xd, yd, thd, S, P):
    if (W[_GK, 0] == 1.0 and W[_GK, 1] == x and W[_GK, 2] == y and W[_GK, 3] == th
            and W[_GK, 4] == xd and W[_GK, 5] == yd and W[_GK, 6] == thd
            and W[_GK, 7] == S[FOOT_X] and W[_GK, 8] == S[FOOT_Y] and W[_GK, 9] == P[P_C]):
        return (W[_GV, 0], W[_GV, 1], W[_GV, 2], W[_GV, 3], W[_GV, 4], W[_GV, 5], W[_GV, 6],
                W[_GV, 7], W[_GV, 8], W[_GV, 9], W[_GV, 10])
    return _stance_geometry(x, y, th, xd, yd, thd, S, P)


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _keep_geometry(W, x, y, th, xd, yd, thd, c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate,
                   S, P):
    W[_GK, 0] = 1.0
    W[_GK, 1], W[_GK, 2], W[_GK, 3], W[_GK, 4], W[_GK, 5], W[_GK, 6] = x, y, th, xd, yd, thd
    W[_GK, 7], W[_GK, 8], W[_GK, 9] = S[FOOT_X], S[FOOT_Y], P[P_C]
    W[_GV, 0], W[_GV, 1], W[_GV, 2], W[_GV, 3], W[_GV, 4], W[_GV, 5] = c_, s_, hx, hy, l, ux
    W[_GV, 6], W[_GV, 7], W[_GV, 8], W[_GV, 9], W[_GV, 10] = uy, ld, comp, fax, lrate


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _forget_geometry(W):
    W[_GK, 0] = 0.0


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _deriv(W, rz, rd, S, P):
    """_rhs at the state in row rz."""
    return _rhs(W, rd, W[rz, 0], W[rz, 1], W[rz, 2], W[rz, 3], W[rz, 4], W[rz, 5], S, P)


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _rk4(W, ra, rk1, h, S, P, rout):
    """One classical RK4 step of length h from row ra, whose derivative (row rk1) is
    given, into row rout.

    The step integrals (entries 6..) do not feed back into the dynamics, so the
    intermediate stages carry only the 6 mechanical states.
    """
    # stages 2, 3, 4: k(j+1) = f(z_a + c_j h k_j), c = 1/2, 1/2, 1 (one call site: one
    # compiled copy of the right-hand side)
    src = rk1
    for j in range(3):
        a = 0.5 * h if j < 2 else h
        _rhs(W, _K2 + j, W[ra, 0] + a * W[src, 0], W[ra, 1] + a * W[src, 1],
             W[ra, 2] + a * W[src, 2], W[ra, 3] + a * W[src, 3], W[ra, 4] + a * W[src, 4],
             W[ra, 5] + a * W[src, 5], S, P)
        src = _K2 + j
    b = h / 6.0
    for i in range(NZ):
        W[rout, i] = W[ra, i] + b * (W[rk1, i] + 2.0 * W[_K2, i] + 2.0 * W[_K3, i] + W[_K4, i])


@njit(cache=True, error_model="numpy", _nrt=False)
def _midpoint(W, ra, rka, H, n, S, P, rout, rzm, rzn, rkk):
    h = H / n
    for i in range(NZ):
        W[rzm, i] = W[ra, i]
        W[rzn, i] = W[ra, i] + h * W[rka, i]
    for _ in range(1, n):
        _deriv_call(W, rzn, rkk, S, P)
        for i in range(NZ):
            t = W[rzm, i] + 2.0 * h * W[rkk, i]
            W[rzm, i] = W[rzn, i]
            W[rzn, i] = t
    _deriv_call(W, rzn, rkk, S, P)
    for i in range(NZ):
        W[rout, i] = 0.5 * (W[rzn, i] + W[rzm, i] + h * W[rkk, i])


@njit(cache=True, error_model="numpy", _nrt=False)
def _gbs(W, ra, rka, H, S, P, rout):
    """One extrapolated step of length H from row ra (derivative in row rka given)."""
    K2 = _GBS_K * _GBS_K
    for j in range(_GBS_K):
        nj = _GBS_N[j]
        _midpoint(W, ra, rka, H, nj, S, P, _W_GBS + _GBS_K * j, _W_GBS + K2,
                  _W_GBS + K2 + 1, _W_GBS + K2 + 2)
        for k in range(1, j + 1):
            r = (nj / _GBS_N[j - k]) ** 2 - 1.0
            cur = _W_GBS + _GBS_K * j + k
            a = _W_GBS + _GBS_K * j + k - 1
            b = _W_GBS + _GBS_K * (j - 1) + k - 1
            for i in range(NZ):
                W[cur, i] = W[a, i] + (W[a, i] - W[b, i]) / r
    fin = _W_GBS + K2 - 1
    for i in range(NZ):
        W[rout, i] = W[fin, i]


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _step(W, ra, rka, h, S, P, rout):
    """The stance stepper: RK4 (sampled mode) or order-10 extrapolation (continuous)."""
    if P[P_CONT] > 0.5:
        _gbs(W, ra, rka, h, S, P, rout)
    else:
        _rk4(W, ra, rka, h, S, P, rout)


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _stance_g(W, rg, y, th, yd, l, fy, S, P):
    """Stance event functions into row rg; each event is a sign change of one entry."""
    hgt = y - S[GROUND]
    W[rg, 0] = l - P[P_L0]          # take-off: leg back at rest length (crosses to >= 0)
    W[rg, 1] = fy                   # take-off: vertical GRF zero (crosses to <= 0)
    W[rg, 2] = yd                   # damping limit: ydot back to zero after mid-stance
    W[rg, 3] = hgt - P[P_YMIN]      # falls (cross to < 0)
    W[rg, 4] = P[P_YMAX] - hgt
    W[rg, 5] = th - P[P_THMIN]
    W[rg, 6] = P[P_THMAX] - th


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _stance_g_at(W, rz, l, fy, rg, S, P):
    _stance_g(W, rg, W[rz, 1], W[rz, 2], W[rz, 4], l, fy, S, P)


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _falsi_point(lo, hi, flo, fhi):
    """The regula falsi point of a bracket (its middle if that falls outside)."""
    x = (lo * fhi - hi * flo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
    if not (lo < x < hi):
        x = 0.5 * (lo + hi)
    return x


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _illinois(x, f, lo, hi, flo, fhi, side):
    """Shrink the bracket to the side of x that keeps the sign change; halve the value
    of an end kept twice in a row (Illinois), so both ends converge."""
    if (f > 0.0) == (fhi > 0.0):
        hi, fhi = x, f
        if side == 1:
            flo *= 0.5
        side = 1
    else:
        lo, flo = x, f
        if side == -1:
            fhi *= 0.5
        side = -1
    return lo, hi, flo, fhi, side


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _hermite_g(j, s, W, h, S, P):
    """Event function j on the cubic Hermite interpolant of the substep (no integration)."""
    t = s / h
    t2 = t * t
    t3 = t2 * t
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = (t3 - 2.0 * t2 + t) * h
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = (t3 - t2) * h
    z0 = h00 * W[_ZA, 0] + h10 * W[_KA, 0] + h01 * W[_ZB, 0] + h11 * W[_KB, 0]
    z1 = h00 * W[_ZA, 1] + h10 * W[_KA, 1] + h01 * W[_ZB, 1] + h11 * W[_KB, 1]
    z2 = h00 * W[_ZA, 2] + h10 * W[_KA, 2] + h01 * W[_ZB, 2] + h11 * W[_KB, 2]
    z3 = h00 * W[_ZA, 3] + h10 * W[_KA, 3] + h01 * W[_ZB, 3] + h11 * W[_KB, 3]
    z4 = h00 * W[_ZA, 4] + h10 * W[_KA, 4] + h01 * W[_ZB, 4] + h11 * W[_KB, 4]
    z5 = h00 * W[_ZA, 5] + h10 * W[_KA, 5] + h01 * W[_ZB, 5] + h11 * W[_KB, 5]
    l, ld, fax, tau, fx, fy, p_sp, p_dp, p_hip, hx, hy = _stance_forces(z0, z1, z2, z3, z4, z5, S, P)
    _stance_g(W, 12, z1, z2, z4, l, fy, S, P)
    return W[12, j]


# The root search runs about once per step: it calls these (one compiled copy each)
# instead of inlining the integrator and the interpolant at each of its call sites.
@njit(cache=True, error_model="numpy", _nrt=False)
def _step_call(W, ra, rka, h, S, P, rout):
    _step(W, ra, rka, h, S, P, rout)


@njit(cache=True, error_model="numpy", _nrt=False)
def _rk4_call(W, ra, rk1, h, S, P, rout):
    _rk4(W, ra, rk1, h, S, P, rout)


@njit(cache=True, error_model="numpy", _nrt=False)
def _deriv_call(W, rz, rd, S, P):
    return _deriv(W, rz, rd, S, P)


@njit(cache=True, error_model="numpy", _nrt=False)
def _hermite_g_call(j, s, W, h, S, P):
    return _hermite_g(j, s, W, h, S, P)


@njit(cache=True, error_model="numpy", _nrt=False)
def _stance_root(j, ga, gb, h, S, P, W):
    """Substep length s in (0, h] at which stance event function j is zero.

    The substep is rows _ZA, _KA (start) to _ZB, _KB (end). A first estimate comes
    from the cubic Hermite interpolant of the substep (cheap); one integrator step
    goes there, and secant steps of a short RK4 step from that state, kept inside
    the bracket, converge in a few evaluations. The state at the returned time is
    left in row _OUT.
    """
    if gb == 0.0:
        return h
    # 1) the root of the interpolant, by Illinois on [0, h]
    lo, hi, flo, fhi = 0.0, h, ga, gb
    x = h
    side = 0
    for _ in range(60):
        x = _falsi_point(lo, hi, flo, fhi)
        f = _hermite_g_call(j, x, W, h, S, P)
        if f == 0.0 or hi - lo <= 1e-15 * h:
            break
        lo, hi, flo, fhi, side = _illinois(x, f, lo, hi, flo, fhi, side)
    # 2) one integrator step to the estimate, then secant steps on an RK4 step from
    #    there: the distance left is tiny, so that step is exact to roundoff
    lo, hi, flo, fhi = 0.0, h, ga, gb
    x0 = x
    _step_call(W, _ZA, _KA, x0, S, P, _BASE)
    l, fx, fy = _deriv_call(W, _BASE, _KBASE, S, P)
    _stance_g_at(W, _BASE, l, fy, 12, S, P)
    f = W[12, j]
    for i in range(NZ):
        W[_OUT, i] = W[_BASE, i]
    if abs(f) <= _G_TOL[j]:
        return x0
    # slope of the event function from the interpolant, for the first secant step
    eps = 1e-6 * h
    slope = (_hermite_g_call(j, min(x0 + eps, h), W, h, S, P)
             - _hermite_g_call(j, max(x0 - eps, 0.0), W, h, S, P)) / (
                 min(x0 + eps, h) - max(x0 - eps, 0.0))
    x, x_prev, f_prev = x0, x0, f
    x_new = x0 - f / slope if slope != 0.0 else 0.5 * (lo + hi)
    for it in range(_ROOT_ITERS):
        if (f > 0.0) == (fhi > 0.0):
            hi, fhi = x, f
        else:
            lo, flo = x, f
        if hi - lo <= 1e-15:
            break
        if not (lo < x_new < hi) or it >= 20:
            x_new = _falsi_point(lo, hi, flo, fhi) if it < 40 else 0.5 * (lo + hi)
        if abs(x_new - x0) > 1e-4:
            # too far for one RK4 step: a new integrator step from the substep start
            x0 = x_new
            _step_call(W, _ZA, _KA, x0, S, P, _BASE)
            _deriv_call(W, _BASE, _KBASE, S, P)
            for i in range(NZ):
                W[_OUT, i] = W[_BASE, i]
        else:
            _rk4_call(W, _BASE, _KBASE, x_new - x0, S, P, _OUT)
        l, fx, fy = _deriv_call(W, _OUT, _KT, S, P)
        _stance_g_at(W, _OUT, l, fy, 12, S, P)
        x_prev, f_prev, x, f = x, f, x_new, W[12, j]
        if abs(f) <= _G_TOL[j]:
            return x
        x_new = x - f * (x - x_prev) / (f - f_prev) if f != f_prev else -1.0
    # the bracket end `hi` keeps the sign of gb: the event condition holds there
    _step_call(W, _ZA, _KA, hi, S, P, _OUT)
    return hi


@njit(cache=True, error_model="numpy", _nrt=False)
def _stance_segment(S, P, t_end, W):
    """Integrate stance from S[T] to t_end or the first stance event.

    Returns (event type, reason); -1 if none. S holds the state at the stop time.
    """
    t0 = S[T]
    h_max = P[P_HCONT] if P[P_CONT] > 0.5 else P[P_HMAX]
    n = int(ceil((t_end - t0) / h_max - 1e-9))
    if n < 1:
        n = 1
    h = (t_end - t0) / n
    for i in range(6):
        W[_ZA, i] = S[X + i]
    for i in range(N_ACC):
        W[_ZA, 6 + i] = S[ACC0 + i]
    x, y, th, xd, yd, thd = S[X], S[Y], S[TH], S[XD], S[YD], S[THD]
    c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate = _geometry(W, x, y, th, xd, yd, thd, S, P)
    l, fx, fy = _rhs_from(W, _KA, x, y, th, xd, yd, thd, l, ux, uy, ld, comp, fax, lrate, c_, s_,
                          S, P)
    _stance_g_at(W, _ZA, l, fy, _GA, S, P)
    for i_sub in range(n):
        ta = t0 + i_sub * h
        tb = t_end if i_sub == n - 1 else t0 + (i_sub + 1) * h
        hs = tb - ta
        _step(W, _ZA, _KA, hs, S, P, _ZB)
        x, y, th, xd, yd, thd = W[_ZB, 0], W[_ZB, 1], W[_ZB, 2], W[_ZB, 3], W[_ZB, 4], W[_ZB, 5]
        c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate = _stance_geometry(x, y, th, xd, yd, thd, S, P)
        # also the next substep's k1
        l, fx, fy = _rhs_from(W, _KB, x, y, th, xd, yd, thd, l, ux, uy, ld, comp, fax, lrate, c_,
                              s_, S, P)
        _stance_g_at(W, _ZB, l, fy, _GB, S, P)
        best_s = 2.0 * hs
        best_j = -1
        for j in range(N_G_STANCE):
            ga, gb = W[_GA, j], W[_GB, j]
            hit = False
            if j == 0:
                hit = gb >= 0.0 and ga < 0.0
            elif j == 1:
                hit = gb <= 0.0 and ga > 0.0
            elif j == 2:
                hit = S[MID] > 0.5 and gb <= 0.0 and ga > 0.0
            else:
                hit = gb < 0.0 and ga >= 0.0
            if hit:
                s = _stance_root(j, ga, gb, hs, S, P, W)
                # GRF and leg force vanish together at l0 when tau = 0: a tie within
                # roundoff is reported as the leg-length condition
                if s < (best_s - 1e-12 if best_j == 0 else best_s):
                    best_s = s
                    best_j = j
                    for i in range(NZ):
                        W[_BEST, i] = W[_OUT, i]
        if best_j < 0 and i_sub == 0 and W[_GA, 0] >= 0.0 and W[_GB, 0] >= 0.0:
            best_s = 0.0          # leg never compressed: contact ends where it began
            best_j = 0
        if best_j >= 0:
            src = _BEST if best_s > 0.0 else _ZA     # the state the root ended on
            _store_stance(S, W, src, ta + best_s if best_s < hs else tb)
            if best_j == 0:
                return EV_TAKEOFF, R_LEG_LENGTH
            if best_j == 1:
                return EV_TAKEOFF, R_GRF_ZERO
            if best_j == 2:
                return EV_DAMPING, R_DAMPING
            if best_j == 3:
                return EV_FALL, R_COM_LOW
            if best_j == 4:
                return EV_FALL, R_COM_HIGH
            return EV_FALL, R_PITCH
        # no event in this substep
        if W[_ZB, 4] > 0.0:
            S[MID] = 1.0
        if fy > S[PEAK_FY]:
            S[PEAK_FY] = fy
        if fx > S[PEAK_FX]:
            S[PEAK_FX] = fx
        if fx < S[MIN_FX]:
            S[MIN_FX] = fx
        for i in range(NZ):
            W[_ZA, i] = W[_ZB, i]
            W[_KA, i] = W[_KB, i]
        for j in range(N_G_STANCE):
            W[_GA, j] = W[_GB, j]
    _store_stance(S, W, _ZA, t_end)
    _keep_geometry(W, x, y, th, xd, yd, thd, c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate, S, P)
    return -1, R_NONE


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _store_stance(S, W, rz, t):
    S[T] = t
    for i in range(6):
        S[X + i] = W[rz, i]
    for i in range(N_ACC):
        S[ACC0 + i] = W[rz, 6 + i]


# --------------------------------------------------------------------------
# flight (closed form)
# --------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _flight_g(j, S, P, s, foot_drop):
    """Flight event function j at time S[T] + s, from the anchor state S.

    foot_drop = l0 sin(theta_td): how far the rest-length leg reaches below the hip."""
    y = S[Y] + S[YD] * s - 0.5 * P[P_G] * s * s
    th = S[TH] + S[THD] * s
    if j == 0:       # touch-down: foot of the rest-length leg at theta_td reaches the ground
        return y - P[P_DH] * sin(th) - foot_drop - S[GROUND]
    if j == 1:
        return y - S[GROUND] - P[P_YMIN]
    if j == 2:
        return P[P_YMAX] - (y - S[GROUND])
    if j == 3:
        return th - P[P_THMIN]
    return P[P_THMAX] - th


@njit(cache=True, error_model="numpy", _nrt=False)
def touchdown_clearance(S, P):
    """How far the foot of the commanded leg is above the ground now: the touch-down event
    function as _flight_segment evaluates it."""
    return _flight_g(0, S, P, 0.0, P[P_L0] * S[TD_S])


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _flight_move(S, P, s):
    """Advance the flight anchor S by s seconds (closed form) and accumulate int(theta)."""
    g = P[P_G]
    S[I_TH_FLIGHT] += S[TH] * s + 0.5 * S[THD] * s * s
    S[X] = S[X] + S[XD] * s
    S[Y] = S[Y] + S[YD] * s - 0.5 * g * s * s
    S[YD] = S[YD] - g * s
    S[TH] = S[TH] + S[THD] * s
    S[T] = S[T] + s


@njit(cache=True, error_model="numpy", _nrt=False)
def _flight_segment(S, P, t_end, W):
    """Advance flight from S[T] to t_end or the first flight event."""
    t0 = S[T]
    span = t_end - t0
    td_on = S[DESC] > 0.5 and S[AWAIT] < 0.5
    foot_drop = P[P_L0] * S[TD_S]
    if td_on and _flight_g(0, S, P, 0.0, foot_drop) < 0.0:
        return EV_FALL, R_TRIP      # the ground rose above the foot: no tunnelling
    # apex in closed form
    s_ap = 2.0 * span + 1.0
    if S[DESC] < 0.5:
        s_ap = max(S[YD], 0.0) / P[P_G]
    # substeps only bracket sign changes here (flight is closed form)
    h_max = P[P_HCONT] if P[P_CONT] > 0.5 else P[P_HMAX]
    n = int(ceil(span / h_max - 1e-9))
    if n < 1:
        n = 1
    h = span / n
    for j in range(N_G_FLIGHT):
        W[_GF, j] = _flight_g(j, S, P, 0.0, foot_drop)
    for i_sub in range(n):
        sa = i_sub * h
        sb = span if i_sub == n - 1 else (i_sub + 1) * h
        best_s = 2.0 * span + 1.0
        best_j = -1
        if s_ap <= sb:
            best_s = s_ap
            best_j = 5
        for j in range(N_G_FLIGHT):
            if j == 0 and not td_on:
                continue
            ga = W[_GF, j]
            gb = _flight_g(j, S, P, sb, foot_drop)
            hit = (gb <= 0.0 and ga > 0.0) if j == 0 else (gb < 0.0 and ga >= 0.0)
            if hit:
                # roots are found on the anchor's own clock, relative to sa
                s = sa + _flight_root_from(j, S, P, sa, ga, gb, sb - sa, foot_drop)
                if s < best_s:
                    best_s = s
                    best_j = j
            W[_GF, j] = gb
        if best_j >= 0:
            _flight_move(S, P, best_s)
            if best_j == 5:
                S[YD] = 0.0
                return EV_APEX, R_NONE
            if best_j == 0:
                return EV_TOUCHDOWN, R_NONE
            if best_j == 1:
                return EV_FALL, R_COM_LOW
            if best_j == 2:
                return EV_FALL, R_COM_HIGH
            return EV_FALL, R_PITCH
    _flight_move(S, P, span)
    S[T] = t_end
    return -1, R_NONE


@njit(cache=True, error_model="numpy", _nrt=False)
def _flight_root_from(j, S, P, sa, ga, gb, h, foot_drop):
    """Root of flight event j in (sa, sa + h], as an offset from sa."""
    if gb == 0.0:
        return h
    lo, hi = 0.0, h
    flo, fhi = ga, gb
    s = h
    side = 0
    for _ in range(_ROOT_ITERS):
        s = _falsi_point(lo, hi, flo, fhi)
        f = _flight_g(j, S, P, sa + s, foot_drop)
        if f == 0.0:
            return s
        lo, hi, flo, fhi, side = _illinois(s, f, lo, hi, flo, fhi, side)
        if hi - lo <= 1e-15:
            break
    return hi


# --------------------------------------------------------------------------
# observation, events, public entry points
# --------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", _nrt=False)
def observe(S, P, out):
    """Fill out[N_O] with what the plant reports (State.msg) for the kernel state S."""
    out[O_T] = S[T]
    out[O_PHASE] = S[PHASE]
    out[O_STEP] = S[STEP]
    out[O_X] = S[X]
    out[O_Y] = S[Y]
    out[O_XD] = S[XD]
    out[O_YD] = S[YD]
    out[O_TH] = S[TH]
    out[O_THD] = S[THD]
    out[O_GROUND] = S[GROUND]
    if S[PHASE] > 0.5:
        l, ld, fax, tau, fx, fy, p_sp, p_dp, p_hip, hx, hy = _stance_forces(
            S[X], S[Y], S[TH], S[XD], S[YD], S[THD], S, P)
        out[O_FX] = S[FOOT_X]
        out[O_FY] = S[FOOT_Y]
        out[O_L] = l
        out[O_LD] = ld
        out[O_LA] = atan2(hy - S[FOOT_Y], S[FOOT_X] - hx)
        out[O_FAX] = fax
        out[O_GX] = fx
        out[O_GY] = fy
        out[O_TAU] = tau
    else:
        hx = S[X] - P[P_DH] * cos(S[TH])
        hy = S[Y] - P[P_DH] * sin(S[TH])
        out[O_FX] = hx + P[P_L0] * cos(S[THTD])
        out[O_FY] = hy - P[P_L0] * S[TD_S]
        out[O_L] = P[P_L0]
        out[O_LD] = 0.0
        out[O_LA] = S[THTD]
        out[O_FAX] = 0.0
        out[O_GX] = 0.0
        out[O_GY] = 0.0
        out[O_TAU] = 0.0


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _tau_now(S, P, W):
    """The sampled VP law for the state the plant reports now: equal, bit for bit, to
    vp.sampled_hip_torque(observe(S), S[RVP], S[THVP], S[VPFRAME], P[P_DH]) (what the
    controller computes from the State message: the same leg_vector, vp_direction and
    vp_torque_on_leg on the same floats; S[VP_C] is cos(theta_vp)), without building
    the observation, and on the geometry kept from the last tick."""
    if S[PHASE] < 0.5:
        return 0.0
    x, y = S[X], S[Y]
    c_, s_, hx, hy, l, ux, uy, ld, comp, fax, lrate = _geometry(W, x, y, S[TH], S[XD], S[YD],
                                                                S[THD], S, P)
    ex, ey = vp_direction(c_, s_, S[VP_C], S[VP_S], S[VPFRAME])
    return vp_torque_on_leg(x, y, S[FOOT_X], S[FOOT_Y], ux, uy, l, fax, S[RVP], ex, ey)


@njit(cache=True, error_model="numpy", _nrt=False)
def sampled_tau(S, P, W):
    """_tau_now from Python."""
    _forget_geometry(W)
    return _tau_now(S, P, W)


@njit(cache=True, error_model="numpy", _nrt=False)
def _record(S, P, E, n_ev, etype, reason):
    if n_ev < MAX_EVENTS:
        E[n_ev, E_TYPE] = etype
        E[n_ev, E_REASON] = reason
        observe(S, P, E[n_ev, E_OBS:E_OBS + N_O])
    return n_ev + 1


@njit(cache=True, error_model="numpy", _nrt=False)
def _handle_event(S, P, Q, E, n_ev, etype, reason):
    if etype == EV_TOUCHDOWN:
        n_ev = _record(S, P, E, n_ev, etype, reason)
        hx = S[X] - P[P_DH] * cos(S[TH])
        S[FOOT_X] = hx + P[P_L0] * cos(S[THTD])
        S[FOOT_Y] = S[GROUND]
        S[PHASE] = 1.0
        S[MID] = 0.0
        S[TAU] = 0.0        # the torque of this tick was sent for flight: zero until the next tick
        S[T_TD] = S[T]
    elif etype == EV_TAKEOFF:
        n_ev = _record(S, P, E, n_ev, etype, reason)
        S[PHASE] = 0.0
        S[DESC] = 0.0
        S[TAU] = 0.0
        S[T_TO] = S[T]
        S[THD_TO] = S[THD]
        S[TO_REASON] = reason
    elif etype == EV_APEX:
        for i in range(N_S):    # the finished step, for the step summary
            Q[i] = S[i]
        S[STEP] += 1.0
        S[GROUND] = S[GROUND_NEXT]
        S[T_APEX] = S[T]
        S[T_TD] = -1.0
        S[T_TO] = -1.0
        for i in range(N_ACC):
            S[ACC0 + i] = 0.0
        S[I_TH_FLIGHT] = 0.0
        S[PEAK_FY] = 0.0
        S[PEAK_FX] = 0.0
        S[MIN_FX] = 0.0
        S[DESC] = 1.0
        S[AWAIT] = 1.0
        n_ev = _record(S, P, E, n_ev, etype, reason)
    else:                   # fall or damping limit: terminal
        n_ev = _record(S, P, E, n_ev, etype, reason)
        S[DONE] = 1.0
    return n_ev


@njit(cache=True, error_model="numpy", _nrt=False)
def set_command(S, theta_td, r_vp, theta_vp, frame):
    """Put a touch-down command in force (ends the wait that began at the apex)."""
    S[THTD] = theta_td
    S[RVP] = r_vp
    S[THVP] = theta_vp
    S[VPFRAME] = frame
    S[VP_C] = cos(theta_vp)
    S[VP_S] = sin(theta_vp)
    S[TD_S] = sin(theta_td)
    S[AWAIT] = 0.0


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _advance_from(S, P, Q, E, W, t_end, stop_at_apex, n_ev):
    """advance(), appending events to E from row n_ev on; returns the new count."""
    if S[DONE] > 0.5:
        return n_ev
    while S[T] < t_end and S[DONE] < 0.5:
        if S[PHASE] < 0.5:
            etype, reason = _flight_segment(S, P, t_end, W)
        else:
            etype, reason = _stance_segment(S, P, t_end, W)
        if etype >= 0:
            _forget_geometry(W)
            n_ev = _handle_event(S, P, Q, E, n_ev, etype, reason)
            if etype == EV_APEX and stop_at_apex:
                break
        if S[DONE] < 0.5 and S[T] - S[T_APEX] > P[P_TSTEPMAX]:
            n_ev = _handle_event(S, P, Q, E, n_ev, EV_FALL, R_TIME)
        if n_ev >= MAX_EVENTS:
            break
    return n_ev


@njit(cache=True, error_model="numpy", _nrt=False)
def advance(S, P, Q, E, W, t_end, stop_at_apex):
    """Integrate from S[T] to t_end, or to the first apex when stop_at_apex.

    Events are written to E (at most MAX_EVENTS); returns their number.
    W: scratch from work_arrays().
    """
    _forget_geometry(W)
    return _advance_from(S, P, Q, E, W, t_end, stop_at_apex, 0)


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _tick_from(S, P, Q, E, W, t_end, tau, n_ev):
    S[TAU] = tau if S[PHASE] > 0.5 else 0.0
    return _advance_from(S, P, Q, E, W, t_end, False, n_ev)


@njit(cache=True, error_model="numpy", _nrt=False)
def tick(S, P, Q, E, W, t_end, tau):
    """One control tick in sampled mode: hold `tau` from S[T] to t_end."""
    _forget_geometry(W)
    return _tick_from(S, P, Q, E, W, t_end, tau, 0)


@njit(cache=True, error_model="numpy", _nrt=False)
def run_sampled(S, P, Q, E, W, period, k, max_ticks, obs, rec):
    """Plant + sampled VP hip law, tick by tick, until an event or max_ticks.

    The same observation -> hip law -> `tick` sequence the plant and controller
    nodes perform over DDS. If rec has rows, the observation after each tick is
    stored there (the caller flushes it). Returns (k, n_events, n_rec); n_events
    is -1 if the hip law asked for a torque beyond the limit (not integrated).
    """
    n_rec = 0
    _forget_geometry(W)
    for _ in range(max_ticks):
        tau = _tau_now(S, P, W)
        if not abs(tau) <= P[P_TAUMAX]:
            observe(S, P, obs)
            return k, -1, n_rec
        n = _tick_from(S, P, Q, E, W, (k + 1) * period, tau, 0)
        k += 1
        if n_rec < rec.shape[0]:
            # state k as the plant node publishes it: before any command for it
            observe(S, P, rec[n_rec])
            n_rec += 1
        if n > 0 or S[DONE] > 0.5 or (rec.shape[0] > 0 and n_rec == rec.shape[0]):
            return k, n, n_rec
    return k, 0, n_rec


# --------------------------------------------------------------------------
# batches: each member to its next apex
# --------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", _nrt=False)
def close_steps(S, P, Q, E, A, R, n):
    """After a call that recorded n events in E: the result row of a step finished at
    an apex into R[0] (A, the observation at the apex that began it, becomes this
    apex's), that of a step ended by a terminal event into R[1] (Q becomes the final
    state). Returns (index of the apex event or -1, 1 if a terminal event else 0)."""
    m = min(n, MAX_EVENTS)
    apex = -1
    for j in range(m):           # at most one apex per call: a command is due there
        if E[j, E_TYPE] == EV_APEX:
            step_row(Q, E[j, E_OBS:E_OBS + N_O], A, P, True, R[0])
            for i in range(N_O):
                A[i] = E[j, E_OBS + i]
            apex = j
            break
    if m > 0 and S[DONE] > 0.5 and (E[m - 1, E_TYPE] == EV_FALL or E[m - 1, E_TYPE] == EV_DAMPING):
        for i in range(N_S):
            Q[i] = S[i]
        step_row(Q, E[m - 1, E_OBS:E_OBS + N_O], A, P, False, R[1])
        return apex, 1
    return apex, 0


@njit(cache=True, error_model="numpy", _nrt=False)
def _member_to_apex(S, P, Q, E, W, k, max_ticks, rec, rec_rows, each):
    """One member to the end of the tick holding its next apex (or its end, or its first
    event if `each`). Returns (code, ticks, n_events, n_rec): code RUN_* says why it
    stopped. E[j, E_TICK] is the tick of event j."""
    _forget_geometry(W)          # W was another member's
    if S[DONE] > 0.5:
        return RUN_END, k, 0, 0
    if S[AWAIT] > 0.5:
        return RUN_AWAIT, k, 0, 0
    if P[P_CONT] > 0.5:
        n = advance(S, P, Q, E, W, S[T] + P[P_TSTEPMAX] + 1.0, True)
        for j in range(min(n, MAX_EVENTS)):
            E[j, E_TICK] = k
        if S[DONE] > 0.5:
            return RUN_END, k, n, 0
        for j in range(min(n, MAX_EVENTS)):
            if E[j, E_TYPE] == EV_APEX:
                return RUN_APEX, k, n, 0
        return RUN_FLUSH, k, n, 0
    n = 0
    n_rec = 0
    period = P[P_PERIOD]
    for _ in range(max_ticks):
        tau = _tau_now(S, P, W)
        if not abs(tau) <= P[P_TAUMAX]:
            return RUN_TORQUE, k, n, n_rec
        n0 = n
        n = _tick_from(S, P, Q, E, W, (k + 1) * period, tau, n)
        k += 1
        if n_rec < rec_rows:
            # state k as the plant node publishes it: before any command for it
            observe(S, P, rec[n_rec])
            n_rec += 1
        for j in range(n0, min(n, MAX_EVENTS)):
            E[j, E_TICK] = k
        if S[DONE] > 0.5:
            return RUN_END, k, n, n_rec
        for j in range(n0, min(n, MAX_EVENTS)):
            if E[j, E_TYPE] == EV_APEX:
                return RUN_APEX, k, n, n_rec
        if (each and n > 0) or n > MAX_EVENTS - 4 or (rec_rows > 0 and n_rec == rec_rows):
            return RUN_FLUSH, k, n, n_rec
    return RUN_FLUSH, k, n, n_rec


@njit(cache=True, error_model="numpy", _nrt=False)
def run_batch(S, P, Q, E, W, A, I, R, rec):
    """Every active member of a batch to the end of the tick holding its next apex (or
    its end).

    Member b: rows S[b], P[b], Q[b] (kernel state, parameters, step snapshot), E[b]
    (its events of this call), A[b] (the observation at the apex that began its
    current step), R[b] (close_steps' two result rows) and I[b] (layout.I_*, int64:
    active, code, ticks, n_events, n_rec, max_ticks, apex event, terminal, stop at
    each event). Members not active are left alone. rec: the tick observations of
    member 0 (the engine's single run), as the plant node publishes them; it may
    have no rows. Members run one after the other on the same code as `tick`.
    """
    for b in range(S.shape[0]):
        I[b, I_NEV] = 0
        I[b, I_NREC] = 0
        I[b, I_APEX] = -1
        I[b, I_TERMINAL] = 0
        if I[b, I_ACTIVE] == 0:
            I[b, I_CODE] = RUN_IDLE
            continue
        Sb, Pb, Qb, Eb = S[b], P[b], Q[b], E[b]
        code, k, n, n_rec = _member_to_apex(Sb, Pb, Qb, Eb, W, I[b, I_TICKS], I[b, I_MAXTICKS],
                                            rec, rec.shape[0] if b == 0 else 0, I[b, I_EACH] != 0)
        I[b, I_CODE], I[b, I_TICKS], I[b, I_NEV], I[b, I_NREC] = code, k, n, n_rec
        I[b, I_APEX], I[b, I_TERMINAL] = close_steps(Sb, Pb, Qb, Eb, A[b], R[b], n)


# --------------------------------------------------------------------------
# whole runs: the apex laws in the loop
# --------------------------------------------------------------------------
# why a touch-down command is refused (engine.Plant.validate_command says it in words)
(CMD_OK, CMD_THTD_NOT_FINITE, CMD_RVP_NOT_FINITE, CMD_THVP_NOT_FINITE, CMD_THTD_RANGE,
 CMD_RVP_ZERO, CMD_DAMPING, CMD_FRAME, CMD_STEP) = range(9)
# run_members: how a member ended (bits of OUT[b, 2])
END_COMPLETED, END_STOPPED, END_REFUSED = 1, 2, 4


@njit(cache=True, error_model="numpy", _nrt=False)
def command_fault(theta_td, r_vp, theta_vp, leg_damping, frame, step, plant_step):
    """CMD_OK, or the first reason the plant refuses this touch-down command (CMD_*);
    leg_damping < 0 or NaN is refused (pass 0.0 for a command without one)."""
    if not (np.isfinite(theta_td) and np.isfinite(r_vp) and np.isfinite(theta_vp)):
        if not np.isfinite(theta_td):
            return CMD_THTD_NOT_FINITE
        if not np.isfinite(r_vp):
            return CMD_RVP_NOT_FINITE
        return CMD_THVP_NOT_FINITE
    if not 0.0 < theta_td < np.pi:
        return CMD_THTD_RANGE
    if r_vp == 0.0:
        return CMD_RVP_ZERO
    if not (np.isfinite(leg_damping) and leg_damping >= 0.0):
        return CMD_DAMPING
    if not (frame == FRAME_BODY or frame == FRAME_WORLD):
        return CMD_FRAME
    if step != plant_step:
        return CMD_STEP
    return CMD_OK


@njit(cache=True, error_model="numpy", _nrt=False)
def off_bounds(x_dot, theta, speed, theta_target, speed_tol, pitch_tol):
    """A step's apex speed or mean pitch beyond its bound (relative speed_tol of speed,
    pitch_tol rad); NaN never is."""
    e_v = abs(x_dot - speed) / (speed_tol * speed)
    e_th = abs(theta - theta_target) / pitch_tol
    return not (np.isnan(e_v) or np.isnan(e_th)) and (e_v > 1.0 or e_th > 1.0)


@njit(cache=True, error_model="numpy", _nrt=False)
def run_members(S, P, Q, E, W, A, I, R, rec, C, G, N, B, ROWS, OUT):
    """Every active member of a batch to the end of its run: what batch.simulate's loop
    of run_batch and the members' Python (Member.after_call, command_next) does, the
    apex laws on the member's row C[b] (apex.apex_law), in one call.

    G[b, i]: the ground of step i (terrain.ground); N[b]: the steps to run; B[b]: the
    stop rule, (first row judged or -1 for none, speed, mean pitch, speed_tol,
    pitch_tol): the run stops after a step off those bounds (off_bounds). ROWS[b, j]:
    result row j of run b (its steps, then its terminal one). OUT[b] = (rows, steps,
    END_* bits). I[b] holds the member's last run_batch-style call (I_NEV, I_TERMINAL,
    I_CODE...): a terminal event or a refused torque is the caller's to account; a
    refused command (END_REFUSED) is left in C[b]'s command slots, not applied.
    rec: no rows (nothing recorded)."""
    for b in range(S.shape[0]):
        if I[b, I_ACTIVE] == 0:
            continue
        Sb, Pb, Qb, Eb, Ab, Rb, Cb = S[b], P[b], Q[b], E[b], A[b], R[b], C[b]
        n_rows = 0
        steps = 0
        end = 0
        while True:
            code, k, n, n_rec = _member_to_apex(Sb, Pb, Qb, Eb, W, I[b, I_TICKS],
                                                I[b, I_MAXTICKS], rec, 0, False)
            I[b, I_CODE], I[b, I_TICKS], I[b, I_NEV], I[b, I_NREC] = code, k, n, n_rec
            apex, terminal = close_steps(Sb, Pb, Qb, Eb, Ab, Rb, n)
            I[b, I_APEX], I[b, I_TERMINAL] = apex, terminal
            if apex >= 0:
                # the ground that becomes current at the apex after this one
                Sb[GROUND_NEXT] = G[b, int(Sb[STEP]) + 1]
                for i in range(N_R):
                    ROWS[b, n_rows, i] = Rb[0, i]
                n_rows += 1
                steps += 1
                if steps >= N[b]:
                    end |= END_COMPLETED
                elif (B[b, 0] >= 0 and n_rows - 1 >= B[b, 0]
                      and off_bounds(Rb[0, R_APEX_X_DOT], Rb[0, R_MEAN_THETA_STEP],
                                     B[b, 1], B[b, 2], B[b, 3], B[b, 4])):
                    end |= END_STOPPED
                else:
                    theta_td, r_vp, theta_vp, c = apex_law(
                        Cb, Ab[O_STEP], Ab[O_Y], Ab[O_XD], Ab[O_TH], Ab[O_GROUND],
                        Rb[0, R_MEAN_THETA_STEP], Rb[0, R_MEAN_THETA_STANCE], Qb[THD_TO])
                    if command_fault(theta_td, r_vp, theta_vp, c, Cb[C_FRAME], Ab[O_STEP],
                                     Sb[STEP]) != CMD_OK:
                        end |= END_REFUSED
                    else:
                        set_command(Sb, theta_td, r_vp, theta_vp, Cb[C_FRAME])
                        Pb[P_C] = c
            if terminal:
                for i in range(N_R):
                    ROWS[b, n_rows, i] = Rb[1, i]
                n_rows += 1
            if end != 0 or Sb[DONE] > 0.5 or code == RUN_TORQUE or code == RUN_END \
                    or code == RUN_AWAIT:
                break
        OUT[b, 0], OUT[b, 1], OUT[b, 2] = n_rows, steps, end
