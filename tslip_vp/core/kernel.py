"""The one simulation kernel: TSLIP hybrid dynamics with located events (numba).

Flight is ballistic and evaluated in closed form; stance is integrated with
classical RK4 on substeps of at most P[P_HMAX] together with the step's
work/impulse integrals. Every event (apex, touch-down, take-off, damping limit,
fall) is located inside its substep by regula falsi (Illinois) on the same
integrator, so event times are not rounded to a tick or a substep.

The plant node calls `observe` and `tick` once per control tick; the
in-process engine runs `run_sampled` (the same two calls in a compiled loop)
or `advance(..., stop_at_apex=True)` in continuous mode. Same code, same
floating-point operations: results are bit-identical across callers.
Conventions (frames, angles, signs): CONVENTIONS.md.
"""
from math import atan2, cos, sin, sqrt, ceil

import numpy as np
from numba import njit

from .layout import (
    T, X, Y, TH, XD, YD, THD, PHASE, FOOT_X, FOOT_Y, GROUND, GROUND_NEXT, STEP, TAU,
    THTD, RVP, THVP, VPFRAME, MID, AWAIT, DONE, DESC, T_APEX, T_TD, T_TO, THD_TO,
    TO_REASON, ACC0, N_ACC, I_TH_FLIGHT, PEAK_FY, PEAK_FX, MIN_FX, VP_C, VP_S,
    P_M, P_J, P_L0, P_K, P_C, P_DH, P_G, P_HMAX, P_YMIN, P_YMAX, P_THMIN, P_THMAX,
    P_TSTEPMAX, P_CONT, P_TAUMAX, P_HCONT,
    O_T, O_PHASE, O_STEP, O_X, O_Y, O_XD, O_YD, O_TH, O_THD, O_FX, O_FY, O_L, O_LD,
    O_LA, O_FAX, O_GX, O_GY, O_TAU, O_GROUND, N_O,
    E_TYPE, E_REASON, E_OBS, MAX_EVENTS,
    EV_TOUCHDOWN, EV_TAKEOFF, EV_APEX, EV_FALL, EV_DAMPING,
    R_NONE, R_LEG_LENGTH, R_GRF_ZERO, R_DAMPING, R_COM_LOW, R_COM_HIGH, R_PITCH,
    R_TRIP, R_TIME,
)
from .vp import sampled_hip_torque, vp_direction, vp_torque_on_leg

NZ = 6 + N_ACC          # stance ODE: 6 states + the step integrals
# root-finding stops once |g| is below these (m, N, m/s, m, m, rad, rad): far
# inside what the tests demand (|l - l0| <= 1e-9 m, |F_y| <= 1e-9 BW)
_G_TOL = (1e-13, 1e-10, 1e-13, 1e-13, 1e-13, 1e-13, 1e-13)
N_G_STANCE = 7          # stance event functions (see _stance_g)
N_G_FLIGHT = 5          # flight event functions (see _flight_g)
_ROOT_ITERS = 200


# --------------------------------------------------------------------------
# stance
# --------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _stance_forces(z, S, P):
    """Leg geometry, forces and powers in stance for the state z[0:6]."""
    x, y, th, xd, yd, thd = z[0], z[1], z[2], z[3], z[4], z[5]
    dh = P[P_DH]
    c_, s_ = cos(th), sin(th)
    hx = x - dh * c_
    hy = y - dh * s_
    hxd = xd + dh * s_ * thd
    hyd = yd - dh * c_ * thd
    dx = hx - S[FOOT_X]
    dy = hy - S[FOOT_Y]
    l = sqrt(dx * dx + dy * dy)
    ux = dx / l
    uy = dy / l
    ld = ux * hxd + uy * hyd
    comp = P[P_L0] - l
    fax = comp * (P[P_K] - P[P_C] * ld)          # spring + bilinear damper, on the body along u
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
    p_hip = tau * ((ux * hyd - uy * hxd) / l - thd)   # tau * (leg rate - trunk rate)
    return l, ld, fax, tau, fx, fy, p_sp, p_dp, p_hip, hx, hy


@njit(cache=True, error_model="numpy")
def _deriv(z, S, P, dz):
    """Stance ODE right-hand side; returns (l, fx, fy) for the event functions."""
    l, ld, fax, tau, fx, fy, p_sp, p_dp, p_hip, hx, hy = _stance_forces(z, S, P)
    m = P[P_M]
    dz[0] = z[3]
    dz[1] = z[4]
    dz[2] = z[5]
    dz[3] = fx / m
    dz[4] = fy / m - P[P_G]
    # J thdd = (r_CF x F): moment of the GRF about the CoM (paper eq. 2)
    dz[5] = ((S[FOOT_X] - z[0]) * fy - (S[FOOT_Y] - z[1]) * fx) / P[P_J]
    dz[6] = z[2]
    dz[7] = fy
    dz[8] = min(fx, 0.0)
    dz[9] = max(fx, 0.0)
    dz[10] = max(p_sp, 0.0)
    dz[11] = min(p_sp, 0.0)
    dz[12] = p_dp
    dz[13] = max(p_hip, 0.0)
    dz[14] = min(p_hip, 0.0)
    return l, fx, fy


@njit(cache=True, error_model="numpy")
def _rk4(za, k1, h, S, P, out, k2, k3, k4, tmp):
    """One classical RK4 step of length h from za, whose derivative k1 is given.

    The step integrals (entries 6..) do not feed back into the dynamics, so the
    intermediate stages carry only the 6 mechanical states.
    """
    for i in range(6):
        tmp[i] = za[i] + 0.5 * h * k1[i]
    _deriv(tmp, S, P, k2)
    for i in range(6):
        tmp[i] = za[i] + 0.5 * h * k2[i]
    _deriv(tmp, S, P, k3)
    for i in range(6):
        tmp[i] = za[i] + h * k3[i]
    _deriv(tmp, S, P, k4)
    for i in range(NZ):
        out[i] = za[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


# Gragg-Bulirsch-Stoer: modified midpoint with these substep counts, then
# polynomial (Aitken-Neville) extrapolation in h^2: order 10, 31 evaluations.
_GBS_N = (2, 4, 6, 8, 10)
_GBS_K = 5
_W_GBS = 14                 # first work row of the extrapolation table (K x K rows)


@njit(cache=True, error_model="numpy")
def _midpoint(za, ka, H, n, S, P, out, zm, zn, kk):
    h = H / n
    for i in range(NZ):
        zm[i] = za[i]
        zn[i] = za[i] + h * ka[i]
    for _ in range(1, n):
        _deriv(zn, S, P, kk)
        for i in range(NZ):
            t = zm[i] + 2.0 * h * kk[i]
            zm[i] = zn[i]
            zn[i] = t
    _deriv(zn, S, P, kk)
    for i in range(NZ):
        out[i] = 0.5 * (zn[i] + zm[i] + h * kk[i])


@njit(cache=True, error_model="numpy")
def _gbs(za, ka, H, S, P, out, w):
    """One extrapolated step of length H from za (derivative ka given)."""
    K2 = _GBS_K * _GBS_K
    for j in range(_GBS_K):
        nj = _GBS_N[j]
        _midpoint(za, ka, H, nj, S, P, w[_W_GBS + _GBS_K * j], w[_W_GBS + K2],
                  w[_W_GBS + K2 + 1], w[_W_GBS + K2 + 2])
        for k in range(1, j + 1):
            r = (nj / _GBS_N[j - k]) ** 2 - 1.0
            cur = w[_W_GBS + _GBS_K * j + k]
            a = w[_W_GBS + _GBS_K * j + k - 1]
            b = w[_W_GBS + _GBS_K * (j - 1) + k - 1]
            for i in range(NZ):
                cur[i] = a[i] + (a[i] - b[i]) / r
    fin = w[_W_GBS + K2 - 1]
    for i in range(NZ):
        out[i] = fin[i]


@njit(cache=True, error_model="numpy")
def _step(za, ka, h, S, P, out, w):
    """The stance stepper: RK4 (sampled mode) or order-8 extrapolation (continuous)."""
    if P[P_CONT] > 0.5:
        _gbs(za, ka, h, S, P, out, w)
    else:
        _rk4(za, ka, h, S, P, out, w[4], w[5], w[6], w[7])


@njit(cache=True, error_model="numpy")
def _stance_g(z, l, fy, S, P, g):
    """Stance event functions; each event is a sign change of one entry."""
    hgt = z[1] - S[GROUND]
    g[0] = l - P[P_L0]          # take-off: leg back at rest length (crosses to >= 0)
    g[1] = fy                   # take-off: vertical GRF zero (crosses to <= 0)
    g[2] = z[4]                 # damping limit: ydot back to zero after mid-stance
    g[3] = hgt - P[P_YMIN]      # falls (cross to < 0)
    g[4] = P[P_YMAX] - hgt
    g[5] = z[2] - P[P_THMIN]
    g[6] = P[P_THMAX] - z[2]


@njit(cache=True, error_model="numpy")
def _falsi_point(lo, hi, flo, fhi):
    """The regula falsi point of a bracket (its middle if that falls outside)."""
    x = (lo * fhi - hi * flo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
    if not (lo < x < hi):
        x = 0.5 * (lo + hi)
    return x


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _hermite_g(j, s, za, ka, zb, kb, h, S, P, zh, g):
    """Event function j on the cubic Hermite interpolant of the substep (no integration)."""
    t = s / h
    t2 = t * t
    t3 = t2 * t
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = (t3 - 2.0 * t2 + t) * h
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = (t3 - t2) * h
    for i in range(6):
        zh[i] = h00 * za[i] + h10 * ka[i] + h01 * zb[i] + h11 * kb[i]
    l, ld, fax, tau, fx, fy, p_sp, p_dp, p_hip, hx, hy = _stance_forces(zh, S, P)
    _stance_g(zh, l, fy, S, P, g)
    return g[j]


@njit(cache=True, error_model="numpy")
def _stance_root(j, za, ka, zb, kb, ga, gb, h, S, P, w):
    """Substep length s in (0, h] at which stance event function j is zero.

    A first estimate comes from the cubic Hermite interpolant of the substep
    (cheap); one integrator step goes there, and secant steps of a short RK4 step
    from that state, kept inside the bracket, converge in a few evaluations.
    The state at the returned time is left in w[8].
    """
    out, kt, g, zh = w[8], w[9], w[12], w[13]
    if gb == 0.0:
        return h
    # 1) the root of the interpolant, by Illinois on [0, h]
    lo, hi, flo, fhi = 0.0, h, ga, gb
    x = h
    side = 0
    for _ in range(60):
        x = _falsi_point(lo, hi, flo, fhi)
        f = _hermite_g(j, x, za, ka, zb, kb, h, S, P, zh, g)
        if f == 0.0 or hi - lo <= 1e-15 * h:
            break
        lo, hi, flo, fhi, side = _illinois(x, f, lo, hi, flo, fhi, side)
    # 2) one integrator step to the estimate, then secant steps on an RK4 step from
    #    there: the distance left is tiny, so that step is exact to roundoff
    base, kbase = w[_W_ROOT], w[_W_ROOT + 1]
    lo, hi, flo, fhi = 0.0, h, ga, gb
    x0 = x
    _step(za, ka, x0, S, P, base, w)
    l, fx, fy = _deriv(base, S, P, kbase)
    _stance_g(base, l, fy, S, P, g)
    f = g[j]
    for i in range(NZ):
        out[i] = base[i]
    if abs(f) <= _G_TOL[j]:
        return x0
    # slope of the event function from the interpolant, for the first secant step
    eps = 1e-6 * h
    slope = (_hermite_g(j, min(x0 + eps, h), za, ka, zb, kb, h, S, P, zh, g)
             - _hermite_g(j, max(x0 - eps, 0.0), za, ka, zb, kb, h, S, P, zh, g)) / (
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
            _step(za, ka, x0, S, P, base, w)
            _deriv(base, S, P, kbase)
            for i in range(NZ):
                out[i] = base[i]
        else:
            _rk4(base, kbase, x_new - x0, S, P, out, w[4], w[5], w[6], w[7])
        l, fx, fy = _deriv(out, S, P, kt)
        _stance_g(out, l, fy, S, P, g)
        x_prev, f_prev, x, f = x, f, x_new, g[j]
        if abs(f) <= _G_TOL[j]:
            return x
        x_new = x - f * (x - x_prev) / (f - f_prev) if f != f_prev else -1.0
    # the bracket end `hi` keeps the sign of gb: the event condition holds there
    _step(za, ka, hi, S, P, out, w)
    return hi


@njit(cache=True, error_model="numpy")
def _stance_segment(S, P, t_end, w):
    """Integrate stance from S[T] to t_end or the first stance event.

    Returns (event type, reason); -1 if none. S holds the state at the stop time.
    """
    za, zb, ka, kb = w[0], w[1], w[2], w[3]
    ga, gb = w[10], w[11]
    t0 = S[T]
    h_max = P[P_HCONT] if P[P_CONT] > 0.5 else P[P_HMAX]
    n = int(ceil((t_end - t0) / h_max - 1e-9))
    if n < 1:
        n = 1
    h = (t_end - t0) / n
    for i in range(6):
        za[i] = S[X + i]
    for i in range(N_ACC):
        za[6 + i] = S[ACC0 + i]
    l, fx, fy = _deriv(za, S, P, ka)
    _stance_g(za, l, fy, S, P, ga)
    for i_sub in range(n):
        ta = t0 + i_sub * h
        tb = t_end if i_sub == n - 1 else t0 + (i_sub + 1) * h
        hs = tb - ta
        _step(za, ka, hs, S, P, zb, w)
        l, fx, fy = _deriv(zb, S, P, kb)      # also the next substep's k1
        _stance_g(zb, l, fy, S, P, gb)
        best_s = 2.0 * hs
        best_j = -1
        for j in range(N_G_STANCE):
            hit = False
            if j == 0:
                hit = gb[0] >= 0.0 and ga[0] < 0.0
            elif j == 1:
                hit = gb[1] <= 0.0 and ga[1] > 0.0
            elif j == 2:
                hit = S[MID] > 0.5 and gb[2] <= 0.0 and ga[2] > 0.0
            else:
                hit = gb[j] < 0.0 and ga[j] >= 0.0
            if hit:
                s = _stance_root(j, za, ka, zb, kb, ga[j], gb[j], hs, S, P, w)
                # GRF and leg force vanish together at l0 when tau = 0: a tie within
                # roundoff is reported as the leg-length condition
                if s < (best_s - 1e-12 if best_j == 0 else best_s):
                    best_s = s
                    best_j = j
                    zbest = w[_W_ROOT + 2]
                    for i in range(NZ):
                        zbest[i] = w[8][i]
        if best_j < 0 and i_sub == 0 and ga[0] >= 0.0 and gb[0] >= 0.0:
            best_s = 0.0          # leg never compressed: contact ends where it began
            best_j = 0
        if best_j >= 0:
            src = w[_W_ROOT + 2] if best_s > 0.0 else za     # the state the root ended on
            for i in range(NZ):
                zb[i] = src[i]
            _store_stance(S, zb, ta + best_s if best_s < hs else tb, P)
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
        if zb[4] > 0.0:
            S[MID] = 1.0
        if fy > S[PEAK_FY]:
            S[PEAK_FY] = fy
        if fx > S[PEAK_FX]:
            S[PEAK_FX] = fx
        if fx < S[MIN_FX]:
            S[MIN_FX] = fx
        for i in range(NZ):
            za[i] = zb[i]
            ka[i] = kb[i]
        for j in range(N_G_STANCE):
            ga[j] = gb[j]
    _store_stance(S, za, t_end, P)
    return -1, R_NONE


@njit(cache=True, error_model="numpy")
def _store_stance(S, z, t, P):
    S[T] = t
    for i in range(6):
        S[X + i] = z[i]
    for i in range(N_ACC):
        S[ACC0 + i] = z[6 + i]


# --------------------------------------------------------------------------
# flight (closed form)
# --------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _flight_g(j, S, P, s):
    """Flight event function j at time S[T] + s, from the anchor state S."""
    y = S[Y] + S[YD] * s - 0.5 * P[P_G] * s * s
    th = S[TH] + S[THD] * s
    if j == 0:       # touch-down: foot of the rest-length leg at theta_td reaches the ground
        return y - P[P_DH] * sin(th) - P[P_L0] * sin(S[THTD]) - S[GROUND]
    if j == 1:
        return y - S[GROUND] - P[P_YMIN]
    if j == 2:
        return P[P_YMAX] - (y - S[GROUND])
    if j == 3:
        return th - P[P_THMIN]
    return P[P_THMAX] - th


@njit(cache=True, error_model="numpy")
def _flight_move(S, P, s):
    """Advance the flight anchor S by s seconds (closed form) and accumulate int(theta)."""
    g = P[P_G]
    S[I_TH_FLIGHT] += S[TH] * s + 0.5 * S[THD] * s * s
    S[X] = S[X] + S[XD] * s
    S[Y] = S[Y] + S[YD] * s - 0.5 * g * s * s
    S[YD] = S[YD] - g * s
    S[TH] = S[TH] + S[THD] * s
    S[T] = S[T] + s


@njit(cache=True, error_model="numpy")
def _flight_segment(S, P, t_end, w):
    """Advance flight from S[T] to t_end or the first flight event."""
    t0 = S[T]
    span = t_end - t0
    td_on = S[DESC] > 0.5 and S[AWAIT] < 0.5
    if td_on and _flight_g(0, S, P, 0.0) < 0.0:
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
    ga = w[13]
    for j in range(N_G_FLIGHT):
        ga[j] = _flight_g(j, S, P, 0.0)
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
            gb = _flight_g(j, S, P, sb)
            hit = (gb <= 0.0 and ga[j] > 0.0) if j == 0 else (gb < 0.0 and ga[j] >= 0.0)
            if hit:
                # roots are found on the anchor's own clock, relative to sa
                s = sa + _flight_root_from(j, S, P, sa, ga[j], gb, sb - sa)
                if s < best_s:
                    best_s = s
                    best_j = j
            ga[j] = gb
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


@njit(cache=True, error_model="numpy")
def _flight_root_from(j, S, P, sa, ga, gb, h):
    """Root of flight event j in (sa, sa + h], as an offset from sa."""
    if gb == 0.0:
        return h
    lo, hi = 0.0, h
    flo, fhi = ga, gb
    s = h
    side = 0
    for _ in range(_ROOT_ITERS):
        s = _falsi_point(lo, hi, flo, fhi)
        f = _flight_g(j, S, P, sa + s)
        if f == 0.0:
            return s
        lo, hi, flo, fhi, side = _illinois(s, f, lo, hi, flo, fhi, side)
        if hi - lo <= 1e-15:
            break
    return hi


# --------------------------------------------------------------------------
# observation, events, public entry points
# --------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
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
        l, ld, fax, tau, fx, fy, p_sp, p_dp, p_hip, hx, hy = _stance_forces(S[X:X + 6], S, P)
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
        out[O_FY] = hy - P[P_L0] * sin(S[THTD])
        out[O_L] = P[P_L0]
        out[O_LD] = 0.0
        out[O_LA] = S[THTD]
        out[O_FAX] = 0.0
        out[O_GX] = 0.0
        out[O_GY] = 0.0
        out[O_TAU] = 0.0


@njit(cache=True, error_model="numpy")
def _record(S, P, E, n_ev, etype, reason):
    if n_ev < MAX_EVENTS:
        E[n_ev, E_TYPE] = etype
        E[n_ev, E_REASON] = reason
        observe(S, P, E[n_ev, E_OBS:E_OBS + N_O])
    return n_ev + 1


@njit(cache=True, error_model="numpy")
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
        Q[:] = S[:]         # the finished step, for the step summary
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


_W_ROOT = _W_GBS + _GBS_K * _GBS_K + 3      # root finding: base state, its derivative, best state
N_WORK = _W_ROOT + 3


def work_arrays():
    """Scratch rows for `advance`: allocated once by each caller, not per tick."""
    return np.zeros((N_WORK, NZ))


@njit(cache=True, error_model="numpy")
def set_command(S, theta_td, r_vp, theta_vp, frame):
    """Put a touch-down command in force (ends the wait that began at the apex)."""
    S[THTD] = theta_td
    S[RVP] = r_vp
    S[THVP] = theta_vp
    S[VPFRAME] = frame
    S[VP_C] = cos(theta_vp)
    S[VP_S] = sin(theta_vp)
    S[AWAIT] = 0.0


@njit(cache=True, error_model="numpy")
def advance(S, P, Q, E, W, t_end, stop_at_apex):
    """Integrate from S[T] to t_end, or to the first apex when stop_at_apex.

    Events are written to E (at most MAX_EVENTS); returns their number.
    W: scratch from work_arrays().
    """
    n_ev = 0
    if S[DONE] > 0.5:
        return 0
    while S[T] < t_end and S[DONE] < 0.5:
        if S[PHASE] < 0.5:
            etype, reason = _flight_segment(S, P, t_end, W)
        else:
            etype, reason = _stance_segment(S, P, t_end, W)
        if etype >= 0:
            n_ev = _handle_event(S, P, Q, E, n_ev, etype, reason)
            if etype == EV_APEX and stop_at_apex:
                break
        if S[DONE] < 0.5 and S[T] - S[T_APEX] > P[P_TSTEPMAX]:
            n_ev = _handle_event(S, P, Q, E, n_ev, EV_FALL, R_TIME)
        if n_ev >= MAX_EVENTS:
            break
    return n_ev


@njit(cache=True, error_model="numpy")
def tick(S, P, Q, E, W, t_end, tau):
    """One control tick in sampled mode: hold `tau` from S[T] to t_end."""
    S[TAU] = tau if S[PHASE] > 0.5 else 0.0
    return advance(S, P, Q, E, W, t_end, False)


@njit(cache=True, error_model="numpy")
def run_sampled(S, P, Q, E, W, period, k, max_ticks, obs, rec):
    """Plant + sampled VP hip law, tick by tick, until an event or max_ticks.

    The same `observe` -> `sampled_hip_torque` -> `tick` sequence the plant and
    controller nodes perform over DDS. If rec has rows, the observation after each
    tick is stored there (the caller flushes it). Returns (k, n_events, n_rec).
    """
    n_rec = 0
    for _ in range(max_ticks):
        observe(S, P, obs)
        tau = sampled_hip_torque(obs, S[RVP], S[THVP], S[VPFRAME], P[P_DH])
        if not abs(tau) <= P[P_TAUMAX]:
            return k, -1, n_rec
        n = tick(S, P, Q, E, W, (k + 1) * period, tau)
        k += 1
        if n_rec < rec.shape[0]:
            # state k as the plant node publishes it: before any command for it
            observe(S, P, rec[n_rec])
            n_rec += 1
        if n > 0 or S[DONE] > 0.5 or (rec.shape[0] > 0 and n_rec == rec.shape[0]):
            return k, n, n_rec
    return k, 0, n_rec
