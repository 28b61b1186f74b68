"""A plain scipy.integrate.solve_ivp implementation of the same TSLIP + VP equations.

Written independently of the kernel, from the paper's eqs. (1)-(2) and
tslip_vp/core/CONVENTIONS.md: the benchmark's speed baseline and the test
suite's accuracy cross-check (continuous hip law, open-loop commands).
"""
import math

import numpy as np
from scipy.integrate import solve_ivp


class ReferenceTSLIP:
    def __init__(self, m=80.0, J=4.58, l0=1.0, k=20000.0, d_hip=0.1, g=9.81, c=0.0,
                 theta_td=1.17, r_vp=-0.3, theta_vp=0.0, body_frame=False, rtol=1e-12, atol=1e-12):
        self.m, self.J, self.l0, self.k, self.dh, self.g, self.c = m, J, l0, k, d_hip, g, c
        self.theta_td, self.r_vp, self.theta_vp, self.body = theta_td, r_vp, theta_vp, body_frame
        self.rtol, self.atol = rtol, atol

    # --- equations ------------------------------------------------------
    def hip(self, s):
        x, y, th = s[0], s[1], s[2]
        return x - self.dh * math.cos(th), y - self.dh * math.sin(th)

    def stance_forces(self, s, foot):
        x, y, th, xd, yd, thd = s
        hx, hy = self.hip(s)
        hxd = xd + self.dh * math.sin(th) * thd
        hyd = yd - self.dh * math.cos(th) * thd
        d = np.array([hx - foot[0], hy - foot[1]])
        l = math.hypot(*d)
        u = d / l
        n = np.array([-u[1], u[0]])
        ld = u @ np.array([hxd, hyd])
        fa = (self.l0 - l) * (self.k - self.c * ld)
        ang = th + self.theta_vp if self.body else math.pi / 2 + self.theta_vp
        vp = np.array([x, y]) + self.r_vp * np.array([math.cos(ang), math.sin(ang)])
        w = vp - np.asarray(foot)
        ft = fa * (w @ n) / (w @ u)          # GRF parallel to foot -> VP
        F = fa * u + ft * n
        return F, l

    def stance_rhs(self, t, s, foot):
        F, _ = self.stance_forces(s, foot)
        x, y = s[0], s[1]
        rcf = np.array([foot[0] - x, foot[1] - y])
        thdd = (rcf[0] * F[1] - rcf[1] * F[0]) / self.J
        return [s[3], s[4], s[5], F[0] / self.m, F[1] / self.m - self.g, thdd]

    def flight_rhs(self, t, s):
        return [s[3], s[4], s[5], 0.0, -self.g, 0.0]

    # --- one apex-to-apex step -----------------------------------------
    def step(self, apex, ground=0.0):
        """apex = (x, y, theta, x_dot, theta_dot) -> next apex, same layout."""
        x, y, th, xd, thd = apex
        s = np.array([x, y, th, xd, 0.0, thd])
        o = dict(rtol=self.rtol, atol=self.atol, method="DOP853")

        def touchdown(t, s):
            return s[1] - self.dh * math.sin(s[2]) - self.l0 * math.sin(self.theta_td) - ground
        touchdown.terminal, touchdown.direction = True, -1
        r = solve_ivp(self.flight_rhs, (0, 5), s, events=touchdown, **o)
        s = r.y_events[0][0]
        t = r.t_events[0][0]
        hx, hy = self.hip(s)
        foot = (hx + self.l0 * math.cos(self.theta_td), ground)

        def leg_length(t, s, foot):
            return self.stance_forces(s, foot)[1] - self.l0
        leg_length.terminal, leg_length.direction = True, 1

        def grf_zero(t, s, foot):
            return self.stance_forces(s, foot)[0][1]
        grf_zero.terminal, grf_zero.direction = True, -1
        # start just inside stance: both functions are 0 at touch-down
        r = solve_ivp(self.stance_rhs, (t, t + 5), s, args=(foot,),
                      events=[leg_length, grf_zero], first_step=1e-6, **o)
        hits = [(te[0], ye[0]) for te, ye in zip(r.t_events, r.y_events) if len(te)]
        t, s = min(hits, key=lambda h: h[0])

        def apex_ev(t, s):
            return s[4]
        apex_ev.terminal, apex_ev.direction = True, -1
        r = solve_ivp(self.flight_rhs, (t, t + 5), s, events=apex_ev, **o)
        s = r.y_events[0][0]
        return (s[0], s[1], s[2], s[3], s[5]), r.t_events[0][0]

    def run(self, apex, n_steps):
        """n_steps apex-to-apex steps (commands held); returns the apexes and total time."""
        out, t_total = [], 0.0
        for _ in range(n_steps):
            nxt, dt = self.step((0.0,) + tuple(apex[1:]))
            apex = (apex[0] + nxt[0],) + tuple(nxt[1:])
            t_total += dt
            out.append(apex)
        return out, t_total
